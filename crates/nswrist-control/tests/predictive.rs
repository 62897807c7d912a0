//! The predictive filter's math against independent checks: its H against a central
//! difference of eq. 5, its covariance and estimate at rest against the batch
//! least-squares solution (closed form), and its consistency (NEES) on a seeded run whose
//! truth is integrated separately, by RK4 at 50 steps a sample.
#![allow(clippy::unwrap_used)]

use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};
use nswrist_control::{Predictive, PredictiveParams, START_STD, length_jacobian};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Jacobian, limb_lengths};

/// A seeded standard normal stream (SplitMix64 and Box–Muller): the test needs no `rand`.
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn sample(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// log(a·bᵀ) as a vector, rad: the left error of `b` from `a`. From the skew part and an
/// atan2 of the angle, accurate for tiny angles (nalgebra's `scaled_axis` takes an
/// arccosine of the trace, which loses half the digits there).
fn left_error(a: &Rotation3<f64>, b: &Rotation3<f64>) -> Vector3<f64> {
    let m = a.matrix() * b.matrix().transpose();
    let vee = Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) * 0.5;
    let s = vee.norm();
    if s == 0.0 {
        return Vector3::zeros();
    }
    vee * (s.atan2((m.trace() - 1.0) * 0.5) / s)
}

#[test]
fn h_is_the_central_difference_of_eq_5() {
    let g = Geometry::default();
    for q in [
        Euler::new(0.0, 0.0, 0.0),
        Euler::new(1.0, 0.5, 0.1),
        Euler::new(-0.7, 0.9, -1.2),
        Euler::new(0.4, -0.95, 2.5),
    ] {
        let r = q.rotation();
        let h = length_jacobian(&Jacobian::at(&g, &r));
        let step = 1e-6;
        for c in 0..3 {
            let e = Vector3::ith(c, step);
            let fd = (limb_lengths(&g, &(Rotation3::new(e) * r))
                - limb_lengths(&g, &(Rotation3::new(-e) * r)))
                / (2.0 * step);
            // Truncation ~step²·0.2 m, round-off ~ε·0.4/step (m/rad).
            assert!((h.column(c) - fd).amax() < 1e-9, "{q:?} column {c}");
        }
    }
}

/// At rest with no process noise the state is a constant and the filter is recursive
/// least squares: after n readings P_δθ = (P0⁻¹ + n·HᵀH/σ²)⁻¹ and the estimate is the
/// batch solution P_δθ·Hᵀ·Σy_k/σ² (linear to the 1e-10 of these small errors).
#[test]
fn at_rest_the_filter_is_batch_least_squares() {
    let (g, ts) = (Geometry::default(), 1e-3);
    let truth = Euler::new(0.6, -0.3, 0.2).rotation();
    let sigma = 1e-6;
    let params = PredictiveParams {
        length_std: sigma,
        rate_std: 0.0,
        bias_std: 0.0,
        bias_rate: 0.0,
        gate: 1e6,
        ..PredictiveParams::default()
    };
    let mut f = Predictive::new(g.clone(), truth, params, ts).unwrap();
    let mut noise = Normal(11);
    let d = limb_lengths(&g, &truth);
    let h = length_jacobian(&Jacobian::at(&g, &truth));
    let mut sum_y = Vector2::zeros();
    let n = 200;
    f.commanded(&Vector2::zeros());
    for _ in 0..n {
        let y = Vector2::new(noise.sample(), noise.sample()) * sigma;
        sum_y += y;
        f.update(&(d + y)).unwrap();
        f.commanded(&Vector2::zeros());
    }
    let information = Matrix3::identity() / (START_STD * START_STD)
        + h.transpose() * h * (f64::from(n) / (sigma * sigma));
    let covariance = information.try_inverse().unwrap();
    let p = f.covariance().fixed_view::<3, 3>(0, 0).into_owned();
    assert!(
        (p - covariance).amax() < 1e-6 * covariance.amax(),
        "{p} vs {covariance}"
    );
    let batch = covariance * h.transpose() * sum_y / (sigma * sigma);
    let estimate = left_error(f.rotation(), &truth);
    assert!((estimate - batch).amax() < 1e-10, "{estimate} vs {batch}");
    // The readings moved the estimate, by far more than the test's tolerance.
    assert!(batch.amax() > 1e-8);
}

/// The truth of the consistency run, integrated apart from the filter: Ṙ = [ω]×R with
/// ω = (N_h⁻¹D ḋ, 0) + (b, 0), RK4 at `steps` substeps a sample, the limb rates held.
fn truth_step(
    g: &Geometry,
    r: &Rotation3<f64>,
    rates: &Vector2<f64>,
    b: &Vector2<f64>,
    ts: f64,
) -> Rotation3<f64> {
    let steps = 50;
    let h = ts / f64::from(steps);
    let field = |r: &Matrix3<f64>| {
        let rot = Rotation3::from_matrix_unchecked(*r);
        let w =
            Jacobian::at(g, &rot).angular_velocity(rates).unwrap() + Vector3::new(b.x, b.y, 0.0);
        w.cross_matrix() * r
    };
    let mut m = r.into_inner();
    for _ in 0..steps {
        let k1 = field(&m);
        let k2 = field(&(m + k1 * (0.5 * h)));
        let k3 = field(&(m + k2 * (0.5 * h)));
        let k4 = field(&(m + k3 * h));
        m += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    Rotation3::from_matrix(&m)
}

/// NEES of δθ on a run whose truth is in the filter's model class (the bias a random walk
/// of σ_ḃ, readings with σ_d noise): its mean over the run is near 3, the dimension.
#[test]
fn the_filter_is_consistent_on_a_seeded_run() {
    let (g, ts) = (Geometry::default(), 1e-3);
    let start = Euler::new(0.3, 0.2, 0.1).rotation();
    let params = PredictiveParams {
        length_std: 1e-5,
        rate_std: 0.0,
        bias_std: 0.1,
        bias_rate: 1.0,
        gate: 1e6,
        ..PredictiveParams::default()
    };
    let mut f = Predictive::new(g.clone(), start, params, ts).unwrap();
    let mut noise = Normal(3);
    let mut truth = start;
    let mut bias = Vector2::new(noise.sample(), noise.sample()) * params.bias_std;
    let samples = 4000;
    let (mut nees, mut counted) = (0.0, 0);
    for k in 0..samples {
        let t = f64::from(k) * ts;
        // A smooth motion of a few tenths of a radian.
        let rates = Vector2::new(0.03 * (2.0 * t).sin(), -0.02 * (3.0 * t).cos());
        f.commanded(&rates);
        truth = truth_step(&g, &truth, &rates, &bias, ts);
        bias += Vector2::new(noise.sample(), noise.sample()) * (params.bias_rate * ts);
        let d = limb_lengths(&g, &truth)
            + Vector2::new(noise.sample(), noise.sample()) * params.length_std;
        f.update(&d).unwrap();
        if k >= 200 {
            let e = left_error(&truth, f.rotation());
            let p = f.covariance().fixed_view::<3, 3>(0, 0).into_owned();
            nees += (e.transpose() * p.try_inverse().unwrap() * e)[(0, 0)];
            counted += 1;
        }
    }
    let mean = nees / f64::from(counted);
    eprintln!("mean NEES {mean}");
    // 3 for a consistent filter; the samples are correlated, so the band is wide, but an
    // over- or under-confident filter (P off by 2x) falls outside it.
    assert!((2.0..4.5).contains(&mean), "mean NEES {mean}");
}

/// A limb stuck while the cycle commands it: the filter refuses the readings that
/// contradict its drive model, then re-acquires by carrying the pose through the readings
/// it refused. On this nonholonomic wrist the path, not only its end, sets γ: correcting
/// the end pose alone leaves an error of the order of the area the missed motion sweeps.
/// Measured here: 3.9e-7 rad after the fault with the replay, 1.6e-6 rad without it.
#[test]
fn after_a_stuck_limb_the_estimate_follows_the_readings_path() {
    let (g, ts) = (Geometry::default(), 1e-3);
    let start = Euler::new(0.2, -0.1, 0.3).rotation();
    let mut f = Predictive::new(g.clone(), start, PredictiveParams::default(), ts).unwrap();
    let mut truth = start;
    let (mut worst_after, mut reacquired) = (0.0f64, 0);
    for k in 0..300 {
        let commanded = Vector2::new(0.3, -0.25);
        // Limb 2 does not move in samples 100..150, whatever the command.
        let actual = if (100..150).contains(&k) {
            Vector2::new(commanded.x, 0.0)
        } else {
            commanded
        };
        f.commanded(&commanded);
        truth = truth_step(&g, &truth, &actual, &Vector2::zeros(), ts);
        let status = f.update(&limb_lengths(&g, &truth)).unwrap();
        reacquired += usize::from(status.reacquired);
        if k >= 160 {
            worst_after = worst_after.max(left_error(&truth, f.rotation()).norm());
        }
    }
    eprintln!("re-acquisitions {reacquired}, worst error after the fault {worst_after:e} rad");
    assert!(reacquired >= 1, "{reacquired}");
    assert!(worst_after < 1e-6, "{worst_after:e}");
}
