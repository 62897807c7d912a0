//! Benchmarks of the kinematics layer (divan).
//!
//! `CARGO_TARGET_DIR=/work/main/target-kin cargo bench -p nswrist-kinematics --bench kinematics`

use divan::{Bencher, black_box};
use nalgebra::{Rotation3, Vector2, Vector3};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, Jacobian, limb_lengths};

/// Counts heap allocations per iteration; divan prints them beside the timings, so an
/// allocation in IK, the Jacobian or an FK step would show up here (none do).
#[global_allocator]
static ALLOC: divan::AllocProfiler = divan::AllocProfiler::system();

fn main() {
    divan::main();
}

/// A pose well inside the workspace, away from home.
fn pose() -> Rotation3<f64> {
    Euler::new(0.3, -0.2, 0.4).rotation()
}

#[divan::bench]
fn ik(bencher: Bencher<'_, '_>) {
    let (g, r) = (Geometry::default(), pose());
    bencher.bench_local(|| limb_lengths(black_box(&g), black_box(&r)));
}

#[divan::bench]
fn jacobian_at(bencher: Bencher<'_, '_>) {
    let (g, r) = (Geometry::default(), pose());
    bencher.bench_local(|| Jacobian::at(black_box(&g), black_box(&r)));
}

#[divan::bench]
fn angular_velocity(bencher: Bencher<'_, '_>) {
    let j = Jacobian::at(&Geometry::default(), &pose());
    let rates = j.limb_rates(&Vector3::new(0.2, -0.1, 0.0));
    bencher.bench_local(|| black_box(&j).angular_velocity(black_box(&rates)));
}

#[divan::bench]
fn condition(bencher: Bencher<'_, '_>) {
    let j = Jacobian::at(&Geometry::default(), &pose());
    bencher.bench_local(|| black_box(&j).condition());
}

/// One update of an estimator in the middle of a smooth motion sampled at 1 kHz
/// (ω = (0.3 sin 0.7t, 0.2 cos 1.1t, 0) rad/s), so Newton starts from a realistic
/// previous increment. The estimator is cloned outside the timed region.
#[divan::bench(args = FkMethod::ALL)]
fn fk_step(bencher: Bencher<'_, '_>, method: FkMethod) {
    let g = Geometry::default();
    let period = 1e-3;
    let mut truth = pose();
    let mut est = Estimator::new(g.clone(), truth, method, EstimatorOptions::default())
        .expect("valid options");
    let mut next = Vector2::zeros();
    for k in 0..=500 {
        let t = (f64::from(k) + 0.5) * period;
        let omega = Vector3::new(0.3 * (0.7 * t).sin(), 0.2 * (1.1 * t).cos(), 0.0);
        truth = Rotation3::new(omega * period) * truth;
        next = limb_lengths(&g, &truth);
        if k < 500 {
            est.update(&next).expect("smooth motion");
        }
    }
    bencher
        .with_inputs(|| (est.clone(), next))
        .bench_local_refs(|(e, lengths)| e.update(black_box(lengths)));
}

/// A refused update (a 5 cm jump of limb 1 after a smooth start): the error path, to show
/// that it does not allocate either.
#[divan::bench]
fn fk_step_refused(bencher: Bencher<'_, '_>) {
    let g = Geometry::default();
    let mut est = Estimator::new(
        g.clone(),
        pose(),
        FkMethod::Magnus,
        EstimatorOptions::default(),
    )
    .expect("valid options");
    let next = Rotation3::new(Vector3::new(1e-3, 0.0, 0.0)) * pose();
    est.update(&limb_lengths(&g, &next)).expect("small step");
    let jump = limb_lengths(&g, &next) + Vector2::new(0.05, 0.0);
    bencher.bench_local(|| black_box(&mut est).update(black_box(&jump)).is_err());
}
