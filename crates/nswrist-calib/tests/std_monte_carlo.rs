//! The reported standard deviations against an independent estimate: the spread of the
//! fits over repeated noise draws, within its sampling error, and tight enough that a
//! std 1.2 % off (s² = SSR/2N instead of SSR/(2N − 14) on 300 poses) fails.
#![allow(clippy::unwrap_used)]

use nalgebra::{DMatrix, DVector};
use nswrist_calib::{
    CalibOptions, Measurement, Noise, PARAMETER_NAMES, PARAMETERS, PoseBox, calibrate, parameters,
    perturbed_geometry, synthetic_data,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Repeated fits. With whitened errors the pooled variance ratio has relative sampling
/// error ≈ √((2/14 + 2/46) / R) (the spread of the errors, and of the reported s²):
/// R = 12 000 gives ≈ 0.4 % on the variance, 0.2 % on the std, so 3 sampling errors
/// (0.6 %) leave room to tell a std 1.2 % off.
const REPEATS: usize = 12_000;
/// Poses per fit: 2N − 14 = 46 residual degrees of freedom.
const POSES: usize = 30;
/// Reading noise, m. Only the readings are noisy: the residuals are then i.i.d., the
/// assumption under which s²(JᵀJ)⁻¹ is the covariance (angle noise is heteroscedastic).
const READING_STD: f64 = 1e-5;

#[test]
fn the_reported_std_matches_the_spread_of_repeated_fits_to_a_fraction_of_a_percent() {
    let truth =
        perturbed_geometry(&nswrist_geometry::Geometry::default(), 4e-3, 1e-3, 31, 0).unwrap();
    let true_p = parameters(&truth);
    let quiet = Noise {
        reading_std: 0.0,
        angle_std: 0.0,
    };
    // One fixed design of poses; only the reading noise is drawn again for each fit.
    let exact = synthetic_data(&truth, &PoseBox::WORKSPACE, POSES, quiet, 31, 1);
    let noise = Normal::new(0.0, READING_STD).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let options = CalibOptions::default();

    let mut errors = Vec::with_capacity(REPEATS);
    let mut covariances = Vec::with_capacity(REPEATS);
    let mut data: Vec<Measurement> = exact.clone();
    for _ in 0..REPEATS {
        for (m, e) in data.iter_mut().zip(&exact) {
            m.readings = e.readings.map(|d| d + noise.sample(&mut rng));
        }
        // Starting at the truth only saves iterations: the minimum is the same.
        let fit = calibrate(&truth, &data, &options).unwrap();
        assert_eq!(fit.identifiability.rank, PARAMETERS);
        let e: Vec<f64> = fit
            .parameters
            .iter()
            .zip(&true_p)
            .map(|(a, b)| a - b)
            .collect();
        errors.push(DVector::from_vec(e));
        covariances.push(DMatrix::from_fn(PARAMETERS, PARAMETERS, |a, b| {
            fit.identifiability.covariance[a][b]
        }));
    }
    let r = REPEATS as f64;
    let mean_cov = covariances
        .iter()
        .fold(DMatrix::zeros(PARAMETERS, PARAMETERS), |acc, c| acc + c)
        / r;
    let inverse = mean_cov.clone().try_inverse().unwrap();

    // Pooled scale: a = eᵀ C̄⁻¹ e / 14 has mean (empirical variance)/(reported variance),
    // c = tr(C̄⁻¹ C) / 14 the spread of the reported covariance around its mean (mean 1).
    let a: Vec<f64> = errors
        .iter()
        .map(|e| (e.transpose() * &inverse * e)[(0, 0)] / PARAMETERS as f64)
        .collect();
    let c: Vec<f64> = covariances
        .iter()
        .map(|cv| (&inverse * cv).trace() / PARAMETERS as f64)
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let var = |v: &[f64]| {
        let m = mean(v);
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    };
    let ratio2 = mean(&a) / mean(&c);
    let se_ratio2 = ((var(&a) + var(&c)) / r).sqrt();
    // ρ = empirical std / reported std, and its sampling error (delta method).
    let rho = ratio2.sqrt();
    let se_rho = se_ratio2 / (2.0 * rho);
    println!("empirical/reported std = {rho:.5} ± {se_rho:.5} over {REPEATS} fits");
    assert!(
        (rho - 1.0).abs() < 3.0 * se_rho,
        "the reported std is off: empirical/reported = {rho} ± {se_rho}"
    );
    // The test has the power to see the wrong degrees of freedom on 300 poses:
    // √(600/586) = 1.012, a std reported 1.2 % too small or too large.
    let wrong = (600.0f64 / 586.0).sqrt();
    assert!((wrong - 1.012).abs() < 1e-3);
    for scaled in [rho / wrong, rho * wrong] {
        assert!(
            (scaled - 1.0).abs() > 3.0 * se_rho,
            "a 1.2 % error would pass: {scaled} ± {se_rho}"
        );
    }
    // And the wrong formula on this problem, s² = SSR/2N: √(60/46) = 1.14.
    let wrong_here = ((2 * POSES) as f64 / (2 * POSES - PARAMETERS) as f64).sqrt();
    assert!((rho * wrong_here - 1.0).abs() > 10.0 * se_rho);

    // Each parameter: the empirical std against √C̄_jj, within 4 sampling errors
    // (14 comparisons), the sampling error of a std from the spread of e² (delta method).
    for (j, name) in PARAMETER_NAMES.iter().enumerate() {
        let e2: Vec<f64> = errors.iter().map(|e| e[j] * e[j]).collect();
        let empirical = mean(&e2).sqrt();
        let se = (var(&e2) / r).sqrt() / (2.0 * empirical);
        let reported = mean_cov[(j, j)].sqrt();
        assert!(
            (empirical - reported).abs() < 4.0 * se,
            "{name}: empirical std {empirical:e} ± {se:e} vs reported {reported:e}"
        );
    }
}
