//! The closed-form flow of eq. 16 for tiny v2·dt, where it uses the Taylor series of sinc.

use nswrist_geometry::Euler;
use nswrist_model::{EulerInput, flow};

/// Inside the Taylor branch (|v2·dt/2| < 1e-4) γ still matches
/// γ + v1·dt·sin(β + v2·dt/2)·sin(x)/x with sin(x)/x evaluated directly (no cancellation
/// at this x), to round-off: the series' first term, x²/6 ≈ 1e-9 here, must be there
/// with its sign.
#[test]
fn taylor_branch_of_sinc_matches_the_direct_quotient() {
    let q = Euler::new(0.1, 0.7, -0.2);
    for x in [9e-5, -9e-5, 5e-5] {
        let (v1, dt) = (1.5, 0.01);
        let v2 = 2.0 * x / dt;
        let got = flow(&q, EulerInput::new(v1, v2), dt);
        let want = q.gamma + v1 * dt * (q.beta + x).sin() * (x.sin() / x);
        let step = want - q.gamma;
        assert!(
            (got.gamma - want).abs() < 1e-14 * step.abs(),
            "x {x}: {} vs {want}",
            got.gamma
        );
    }
}
