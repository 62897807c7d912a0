//! The held-input flow's tabulation keeps its sample length.

use nswrist_model::{HeldFlow, Sinusoid};

#[test]
fn the_sample_length_is_the_one_given() {
    for h in [1e-3, 0.25] {
        let f = HeldFlow::new(h, 0.1, &[Sinusoid::new(0.5, 2.0, 0.3)]).unwrap();
        assert_eq!(f.h(), h);
    }
}
