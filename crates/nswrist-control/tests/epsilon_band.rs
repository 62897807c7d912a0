//! The ε band of the sliding-mode laws is open: |e3| < ε ends the pass (stage S3, Ω1 of
//! the Theorem), |e3| = ε exactly does not, at the start and within a sample.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use nswrist_control::{Controller, HierarchicalSmc, MultiPassParams, MultiPassSmc, SmcParams};
use nswrist_geometry::Euler;

const TS: f64 = 1e-3;
const EPSILON: f64 = 1e-3;

fn stage(c: &dyn Controller) -> u8 {
    c.status().stage.expect("a staged law")
}

/// `make` builds the law at ε = 1e-3; `gamma_far` starts it outside the band.
fn band_is_open(make: impl Fn() -> Box<dyn Controller>, gamma_far: f64) {
    let start = |gamma: f64| {
        let mut c = make();
        c.start(0.0, &Euler::new(0.5, 0.0, gamma)).unwrap();
        c
    };
    assert_eq!(stage(start(0.5 * EPSILON).as_ref()), 3);
    assert_eq!(stage(start(-0.5 * EPSILON).as_ref()), 3);
    assert_eq!(stage(start(EPSILON).as_ref()), 1);
    assert_eq!(stage(start(-EPSILON).as_ref()), 1);
    // Within a sample: from S1, |e3| = ε stays in the pass, |e3| < ε leaves it.
    let mut c = start(gamma_far);
    c.control(0.0, &Euler::new(0.5, 0.0, EPSILON)).unwrap();
    assert!(matches!(stage(c.as_ref()), 1 | 2), "{}", stage(c.as_ref()));
    c.control(0.0, &Euler::new(0.5, 0.0, 0.9 * EPSILON))
        .unwrap();
    assert!(matches!(stage(c.as_ref()), 3 | 4), "{}", stage(c.as_ref()));
}

#[test]
fn hierarchical_smc() {
    assert_eq!(SmcParams::default().epsilon, EPSILON);
    band_is_open(
        || Box::new(HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), TS).unwrap()),
        0.05,
    );
}

#[test]
fn multi_pass_smc() {
    assert_eq!(MultiPassParams::default().gains.epsilon, EPSILON);
    band_is_open(
        || Box::new(MultiPassSmc::new(Euler::ZERO, MultiPassParams::default(), TS).unwrap()),
        0.3,
    );
}
