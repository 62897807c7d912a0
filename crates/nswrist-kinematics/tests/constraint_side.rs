//! The printed (uncorrected) readings of eqs. 6–7 fail where the corrected ones hold.
// Tests may unwrap; clippy's `allow-unwrap-in-tests` does not reach the helper
// functions of an integration test, hence the attribute.
#![allow(clippy::unwrap_used)]

mod common;

use common::{FINE_STEP, run, truth};
use nalgebra::{Matrix2, Rotation3, Vector2, Vector3};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{FkMethod, limb_lengths, orientation_error};

/// FK with the increment on the RIGHT, R(k) = R(k−1) exp([ψ]×), ψ = (ψx, ψy, 0):
/// a platform-frame horizontal increment. Solved by Newton with a central-difference
/// Jacobian (test code only). Returns the final error against the truth.
fn right_side_final_error(truth: &[Euler], stride: usize) -> f64 {
    let geometry = Geometry::default();
    let mut r = truth[0].rotation();
    let mut psi = Vector2::zeros();
    let mut last = r;
    for q in truth.iter().step_by(stride).skip(1) {
        last = q.rotation();
        let target = limb_lengths(&geometry, &last);
        let f = |p: &Vector2<f64>| {
            limb_lengths(
                &geometry,
                &(r * Rotation3::new(Vector3::new(p.x, p.y, 0.0))),
            ) - target
        };
        for _ in 0..20 {
            let res = f(&psi);
            if res.abs().max() < 1e-14 {
                break;
            }
            let h = 1e-7;
            let mut jac = Matrix2::zeros();
            for j in 0..2 {
                let dh = Vector2::ith(j, h);
                jac.set_column(j, &((f(&(psi + dh)) - f(&(psi - dh))) / (2.0 * h)));
            }
            psi -= jac.try_inverse().unwrap() * res;
        }
        assert!(f(&psi).abs().max() < 1e-12, "right-side Newton failed");
        r *= Rotation3::new(Vector3::new(psi.x, psi.y, 0.0));
    }
    orientation_error(&r, &last)
}

#[test]
fn increment_on_the_right_drifts_far_more() {
    // The motion has γ̇ = sin β · v1 ≠ 0 and a tilted platform, so a platform-frame
    // horizontal axis is not base-frame horizontal: the right-side reading violates the
    // constraint at first order and its error does not shrink with T.
    let truth = truth(10.0);
    let stride = (1e-3 / FINE_STEP).round() as usize;
    let left = run(&truth, stride, FkMethod::Screw).unwrap().final_error;
    let right = right_side_final_error(&truth, stride);
    println!("10 s at 1 kHz: left (corrected) {left:e} rad, right (printed reading) {right:e} rad");
    assert!(left < 1e-7);
    assert!(right > 1e-3, "right-side error {right:e}");
    assert!(right > 1e4 * left);
}
