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

/// Every field is refused by its own name outside its range, and admitted at the edges
/// of it: zero where "not negative" is the rule, 1 and 1000 rejections, a 1 rad lost
/// bound, the longest delays.
#[test]
fn every_field_is_checked_against_its_own_range() {
    let base = PredictiveParams::default();
    let refused = |p: PredictiveParams| p.validate().unwrap_err().parameter().unwrap();
    for bad in [0.0, -1e-5, f64::NAN, f64::INFINITY] {
        assert_eq!(
            refused(PredictiveParams {
                length_std: bad,
                ..base
            }),
            "length_std"
        );
        assert_eq!(refused(PredictiveParams { gate: bad, ..base }), "gate");
        assert_eq!(
            refused(PredictiveParams {
                lost_bound: bad,
                ..base
            }),
            "lost_bound"
        );
    }
    for bad in [-1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(
            refused(PredictiveParams {
                rate_std: bad,
                ..base
            }),
            "rate_std"
        );
        assert_eq!(
            refused(PredictiveParams {
                bias_std: bad,
                ..base
            }),
            "bias_std"
        );
        assert_eq!(
            refused(PredictiveParams {
                bias_rate: bad,
                ..base
            }),
            "bias_rate"
        );
        let lag = PredictiveParams {
            actuator_lag: bad,
            ..base
        };
        assert_eq!(refused(lag), "actuator_lag");
        let limit = PredictiveParams {
            actuator_rate_limit: bad,
            ..base
        };
        assert_eq!(refused(limit), "actuator_rate_limit");
    }
    for bad in [0, 1001] {
        let p = PredictiveParams {
            max_rejections: bad,
            ..base
        };
        assert_eq!(refused(p), "max_rejections");
    }
    assert_eq!(
        refused(PredictiveParams {
            lost_bound: 1.0 + 1e-12,
            ..base
        }),
        "lost_bound"
    );
    let past = nswrist_control::MAX_DELAY + 1;
    assert_eq!(
        refused(PredictiveParams {
            sensor_delay: past,
            ..base
        }),
        "sensor_delay"
    );
    assert_eq!(
        refused(PredictiveParams {
            actuator_delay: past,
            ..base
        }),
        "actuator_delay"
    );
    let edges = PredictiveParams {
        rate_std: 0.0,
        bias_std: 0.0,
        bias_rate: 0.0,
        max_rejections: 1,
        lost_bound: 1.0,
        sensor_delay: nswrist_control::MAX_DELAY,
        actuator_lag: 0.0,
        actuator_delay: nswrist_control::MAX_DELAY,
        actuator_rate_limit: 0.0,
        ..base
    };
    assert_eq!(edges.validate(), Ok(()));
    assert_eq!(
        PredictiveParams {
            max_rejections: 1000,
            ..base
        }
        .validate(),
        Ok(())
    );
}

/// Readings three samples old on a path whose commands change every sample: the filter
/// runs at the readings' time and the present pose is predicted through the three
/// motions since, taken from the ring in their order, for 80 samples (the ring of 33
/// wraps twice). With exact readings and ideal drives, the truth's lengths are the start's
/// plus the commanded travels.
#[test]
fn delayed_readings_on_a_varying_path_keep_the_present_pose() {
    let (g, ts) = (Geometry::default(), 1e-3);
    let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    let delay = 3;
    let params = PredictiveParams {
        sensor_delay: delay,
        ..PredictiveParams::default()
    };
    let mut f = Predictive::new(g.clone(), r0, params, ts).unwrap();
    let mut truth = vec![limb_lengths(&g, &r0)];
    let (mut worst_present, mut worst_filtered) = (0.0f64, 0.0f64);
    for k in 0..80 {
        let t = k as f64;
        let rate = Vector2::new(0.02 * (0.3 * t).sin(), 0.015 * (0.17 * t + 1.0).cos());
        f.commanded(&rate);
        let now = truth[k] + rate * ts;
        truth.push(now);
        let reading = truth[(k + 1).saturating_sub(delay)];
        let status = f.update(&reading).unwrap();
        assert!(
            !status.outlier_rejected && !status.reading_missing,
            "{k}: {status:?}"
        );
        worst_present = worst_present.max((limb_lengths(&g, f.rotation()) - now).amax());
        worst_filtered =
            worst_filtered.max((limb_lengths(&g, f.filtered_rotation()) - reading).amax());
    }
    // Seen: 2.2e-16 and 1.1e-16 m, an ulp of 0.35 m (the FK converges to round-off); the
    // bound is 10× that. A motion taken from the wrong slot of the ring is off by its
    // travel, about 1e-5 m.
    assert!(worst_present < 2e-15, "present {worst_present:e}");
    assert!(worst_filtered < 2e-15, "filtered {worst_filtered:e}");
}

/// A reading is missing when either length is not finite, not only both.
#[test]
fn one_non_finite_length_makes_the_readings_missing() {
    let (g, ts) = (Geometry::default(), 1e-3);
    let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    let d0 = limb_lengths(&g, &r0);
    let mut f = Predictive::new(g, r0, PredictiveParams::default(), ts).unwrap();
    for (k, reading) in [
        Vector2::new(f64::NAN, d0[1]),
        Vector2::new(d0[0], f64::INFINITY),
        Vector2::new(f64::NEG_INFINITY, f64::NAN),
    ]
    .into_iter()
    .enumerate()
    {
        f.commanded(&Vector2::zeros());
        let status = f.update(&reading).unwrap();
        assert!(status.reading_missing && !status.outlier_rejected, "{k}");
        assert_eq!(status.prediction_only, k as u32 + 1);
    }
    f.commanded(&Vector2::zeros());
    assert_eq!(f.update(&d0).unwrap().prediction_only, 0);
}

/// The status's uncertainty is √trace of the present angle covariance (without a delay,
/// the filter's own), and the estimate is lost only once it is strictly above the bound.
#[test]
fn the_estimate_is_lost_strictly_past_its_bound() {
    let (g, ts) = (Geometry::default(), 1e-3);
    let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    let missing = Vector2::new(f64::NAN, f64::NAN);
    let run = |lost_bound: f64| {
        let params = PredictiveParams {
            lost_bound,
            ..PredictiveParams::default()
        };
        let mut f = Predictive::new(g.clone(), r0, params, ts).unwrap();
        (0..40)
            .map(|_| {
                f.commanded(&Vector2::zeros());
                let status = f.update(&missing).unwrap();
                let p = f.covariance();
                let trace = p[(0, 0)] + p[(1, 1)] + p[(2, 2)];
                assert_eq!(status.uncertainty, trace.sqrt());
                status
            })
            .collect::<Vec<_>>()
    };
    let free = run(1.0);
    assert!(free.iter().all(|s| !s.estimate_lost));
    // Without readings the variance grows every sample; take the 20th's as the bound.
    assert!(free.windows(2).all(|w| w[1].uncertainty > w[0].uncertainty));
    let bound = free[19].uncertainty;
    let bounded = run(bound);
    for (k, s) in bounded.iter().enumerate() {
        assert_eq!(s.estimate_lost, k > 19, "{k}: {} vs {bound}", s.uncertainty);
    }
}

/// The readings are the lengths less the encoders' offsets: with offsets of 1 and −0.5 mm
/// exact readings agree with the prediction (no refusal) and keep the pose.
#[test]
fn readings_are_taken_with_the_geometrys_length_offsets() {
    let ts = 1e-3;
    let g = Geometry::default()
        .with_length_offsets([1e-3, -5e-4])
        .unwrap();
    let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    let offsets = Vector2::new(1e-3, -5e-4);
    let mut f = Predictive::new(g.clone(), r0, PredictiveParams::default(), ts).unwrap();
    assert_eq!(f.geometry(), &g);
    let mut d = limb_lengths(&g, &r0);
    let rate = Vector2::new(0.01, -0.005);
    for k in 0..20 {
        f.commanded(&rate);
        d += rate * ts;
        let status = f.update(&(d - offsets)).unwrap();
        assert!(!status.outlier_rejected, "{k}");
        // Seen: at most 1.1e-16 m (an ulp); readings taken without the offsets would be
        // refused, 1 mm from the prediction.
        assert!((limb_lengths(&g, f.rotation()) - d).amax() < 2e-15, "{k}");
    }
}

/// A push the commands do not explain: at rest, the readings walk 0.2 mm and −0.1 mm a
/// sample. The first `max_rejections − 1` = 2 are refused; the third is taken as a
/// re-acquisition (the module's model): the pose is the plain incremental FK's through
/// the three readings from the last corrected pose, and the covariance is the
/// prediction's, widened by a² (angles) and (a / (3·Ts))² (bias), a = |H_h⁻¹y|, then
/// corrected. The correction is recomputed here in the simple form P = (I − KH)P⁻, the
/// filter's being Joseph's. Offsets of 1 and −0.5 mm, so the readings are not the lengths.
#[test]
fn a_re_acquisition_replays_the_readings_path_and_widens_the_covariance() {
    use nalgebra::{Matrix2, SMatrix};
    use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
    let ts = 1e-3;
    let offsets = Vector2::new(1e-3, -5e-4);
    let g = Geometry::default()
        .with_length_offsets([offsets[0], offsets[1]])
        .unwrap();
    let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    let params = PredictiveParams::default();
    assert_eq!(params.max_rejections, 3);
    let mut f = Predictive::new(g.clone(), r0, params, ts).unwrap();
    let step = Vector2::new(2e-4, -1e-4);
    let start = limb_lengths(&g, &r0) - offsets;
    let readings: Vec<_> = (1..=3).map(|k| start + step * k as f64).collect();
    // The filter's covariance and pose before each sample.
    let mut before = Vec::new();
    for (k, reading) in readings.iter().enumerate() {
        before.push((f.covariance().clone_owned(), *f.filtered_rotation()));
        f.commanded(&Vector2::zeros());
        let status = f.update(reading).unwrap();
        let last = k == 2;
        assert_eq!(status.outlier_rejected, !last, "{k}: {status:?}");
        assert_eq!(status.reacquired, last, "{k}");
        assert_eq!(status.prediction_only, if last { 0 } else { k as u32 + 1 });
    }
    // The plain estimator over the same readings.
    let mut plain =
        Estimator::new(g.clone(), r0, FkMethod::Screw, EstimatorOptions::default()).unwrap();
    for reading in &readings {
        plain.update(reading).unwrap();
    }
    let replayed = *plain.rotation();
    let off = left_error(f.filtered_rotation(), &replayed).norm();
    // Seen: 3.7e-14 rad (the correction after the replay, y ≈ 0); bound 10× that. Without
    // the replay, the prior corrected by the two lengths is 4.9e-11 rad away here: this
    // straight path in length space sets little γ, but some.
    assert!(off < 4e-13, "from the replayed pose: {off:e} rad");

    // The covariance: predicted (at rest, no bias yet: R̂⁻ is the pose before), widened.
    let (p_before, prior) = before[2];
    let (w, b) = (params.rate_std * ts, params.bias_rate * ts);
    let mut fm = SMatrix::<f64, 5, 5>::identity();
    fm[(0, 3)] = ts;
    fm[(1, 4)] = ts;
    let mut p = fm * p_before * fm.transpose();
    for (i, q) in [w * w, w * w, 1e-6 * w * w, b * b, b * b]
        .into_iter()
        .enumerate()
    {
        p[(i, i)] += q;
    }
    let h_prior = length_jacobian(&Jacobian::at(&g, &prior));
    let y = readings[2] + offsets - limb_lengths(&g, &prior);
    let horizontal = h_prior.fixed_view::<2, 2>(0, 0).into_owned();
    let angle = (horizontal.try_inverse().unwrap() * y).norm();
    let rate = angle / (3.0 * ts);
    for i in 0..2 {
        p[(i, i)] += angle * angle;
        p[(i + 3, i + 3)] += rate * rate;
    }
    let mut h = SMatrix::<f64, 2, 5>::zeros();
    h.fixed_view_mut::<2, 3>(0, 0)
        .copy_from(&length_jacobian(&Jacobian::at(&g, &replayed)));
    let r = params.length_std * params.length_std;
    let s = h * p * h.transpose() + Matrix2::identity() * r;
    let k = p * h.transpose() * s.try_inverse().unwrap();
    let expected = (SMatrix::<f64, 5, 5>::identity() - k * h) * p;
    // Entry by entry, relative to √(P_ii·P_jj) (the bias's variances are some 1e12 times
    // the angles'): seen at most 5.6e-11, the two forms' round-off; bound 10× that.
    let got = f.covariance();
    for i in 0..5 {
        for j in 0..5 {
            let scale = (expected[(i, i)] * expected[(j, j)]).sqrt();
            let rel = (got[(i, j)] - expected[(i, j)]).abs() / scale;
            assert!(
                rel < 6e-10,
                "P[{i}][{j}]: {:e} vs {:e}",
                got[(i, j)],
                expected[(i, j)]
            );
        }
    }
    assert!(
        got[(3, 3)] > 0.5 * rate * rate,
        "{:e} vs rate² {:e}",
        got[(3, 3)],
        rate * rate
    );
}
