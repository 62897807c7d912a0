//! Seeded synthetic data and the recovery study (issue 7, for `cargo xtask validate`).

use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::limb_lengths;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::Serialize;

use crate::model::{Measurement, PARAMETERS, geometry, parameters};
use crate::{CalibError, CalibOptions, calibrate};

/// Measurement noise of synthetic data.
///
/// ```
/// use nswrist_calib::{Noise, PoseBox, parameters, residuals, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let g = Geometry::default();
/// let noise = Noise { reading_std: 1e-5, angle_std: 0.0 };
/// let data = synthetic_data(&g, &PoseBox::WORKSPACE, 500, noise, 3, 0);
/// // At the true wrist the residuals are the reading noise: rms ≈ 1e-5 m.
/// let r = residuals(&parameters(&g), &data);
/// let rms = (r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64).sqrt();
/// assert!((rms / 1e-5 - 1.0).abs() < 0.1, "{rms}");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Noise {
    /// Standard deviation of each limb reading, m.
    pub reading_std: f64,
    /// Standard deviation of each measured Euler angle, rad.
    pub angle_std: f64,
}

impl Noise {
    /// The issue's measurement noise: 1e-5 m on readings, 1e-4 rad on angles.
    pub const ISSUE: Self = Self {
        reading_std: 1e-5,
        angle_std: 1e-4,
    };
}

/// A box of poses, uniform in each Euler angle: centre ± half-width, rad.
///
/// ```
/// use nswrist_calib::{Noise, PoseBox, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let exact = Noise { reading_std: 0.0, angle_std: 0.0 };
/// let patch = PoseBox { centre: [1.0, 0.5, 0.1], half_width: [0.05; 3] };
/// let data = synthetic_data(&Geometry::default(), &patch, 50, exact, 1, 0);
/// assert!(data.iter().all(|m| (m.euler.alpha - 1.0).abs() <= 0.05
///     && (m.euler.beta - 0.5).abs() <= 0.05 && (m.euler.gamma - 0.1).abs() <= 0.05));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PoseBox {
    /// (α, β, γ) at the centre, rad.
    pub centre: [f64; 3],
    /// Half-widths in (α, β, γ), rad.
    pub half_width: [f64; 3],
}

impl PoseBox {
    /// The design workspace: |α|, |β|, |γ| ≤ 1 rad.
    pub const WORKSPACE: Self = Self {
        centre: [0.0; 3],
        half_width: [1.0; 3],
    };
}

/// The ChaCha8 generator of one (seed, stream) pair: every draw of the crate comes from
/// one of these, through `rand` and `rand_distr`.
fn stream_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// Uniform in [c − h, c + h) from one standard uniform draw (never panics, whatever h).
fn uniform_around(rng: &mut ChaCha8Rng, centre: f64, half_width: f64) -> f64 {
    let u: f64 = rng.random();
    centre + half_width * (2.0 * u - 1.0)
}

/// N(0, std²).
fn gaussian(rng: &mut ChaCha8Rng, std: f64) -> f64 {
    let z: f64 = rng.sample(StandardNormal);
    std * z
}

/// `count` measurements of the wrist `truth`: true poses uniform in `poses`; the measured
/// pose is the true one plus N(0, angle_std²) per angle, and the reading of limb i is
/// |R·B_i − A_i| − o_i + N(0, reading_std²). Deterministic in (`seed`, `stream`).
///
/// ```
/// use nswrist_calib::{Noise, PoseBox, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let g = Geometry::default().with_length_offsets([1e-3, -1e-3]).unwrap();
/// let exact = Noise { reading_std: 0.0, angle_std: 0.0 };
/// let data = synthetic_data(&g, &PoseBox::WORKSPACE, 20, exact, 7, 0);
/// // A reading is the true length less its offset.
/// let d = nswrist_kinematics::limb_lengths(&g, &data[0].euler.rotation());
/// assert!((data[0].readings[0] - (d[0] - 1e-3)).abs() < 1e-15);
/// // Same seed and stream, same data; another stream, other poses.
/// assert_eq!(data, synthetic_data(&g, &PoseBox::WORKSPACE, 20, exact, 7, 0));
/// assert_ne!(data, synthetic_data(&g, &PoseBox::WORKSPACE, 20, exact, 7, 1));
/// ```
pub fn synthetic_data(
    truth: &Geometry,
    poses: &PoseBox,
    count: usize,
    noise: Noise,
    seed: u64,
    stream: u64,
) -> Vec<Measurement> {
    let mut rng = stream_rng(seed, stream);
    let [o1, o2] = truth.length_offsets();
    (0..count)
        .map(|_| {
            let q: [f64; 3] = std::array::from_fn(|j| {
                uniform_around(&mut rng, poses.centre[j], poses.half_width[j])
            });
            let d = limb_lengths(truth, &Euler::from_array(q).rotation());
            let measured = q.map(|x| x + gaussian(&mut rng, noise.angle_std));
            Measurement {
                euler: Euler::from_array(measured),
                readings: [
                    d[0] - o1 + gaussian(&mut rng, noise.reading_std),
                    d[1] - o2 + gaussian(&mut rng, noise.reading_std),
                ],
            }
        })
        .collect()
}

/// `nominal` with every joint coordinate moved uniformly within ±`joint` m and every
/// length offset drawn uniformly within ±`offset` m. Deterministic in (`seed`, `stream`).
///
/// # Errors
/// The validation errors of the geometry, as [`CalibError::Geometry`].
///
/// ```
/// use nswrist_calib::{parameters, perturbed_geometry};
/// use nswrist_geometry::Geometry;
/// let nominal = Geometry::default();
/// let g = perturbed_geometry(&nominal, 4e-3, 1e-3, 2026, 0).unwrap();
/// let (p, q) = (parameters(&g), parameters(&nominal));
/// // Joints within ±4 mm, offsets within ±1 mm, and something moved.
/// assert!((0..12).all(|j| (p[j] - q[j]).abs() <= 4e-3));
/// assert!((12..14).all(|j| (p[j] - q[j]).abs() <= 1e-3) && p != q);
/// ```
pub fn perturbed_geometry(
    nominal: &Geometry,
    joint: f64,
    offset: f64,
    seed: u64,
    stream: u64,
) -> Result<Geometry, CalibError> {
    let mut rng = stream_rng(seed, stream);
    let mut p = parameters(nominal);
    for (j, x) in p.iter_mut().enumerate() {
        *x = uniform_around(&mut rng, *x, if j < 12 { joint } else { offset });
    }
    Ok(geometry(&p)?)
}

/// The number of poses of a [`recovery_trial`].
pub const TRIAL_POSES: usize = 300;
/// The joint perturbation of a [`recovery_trial`], ± m.
pub const TRIAL_JOINT_ERROR: f64 = 4e-3;
/// The offset perturbation of a [`recovery_trial`], ± m.
pub const TRIAL_OFFSET_ERROR: f64 = 1e-3;

/// The outcome of one [`recovery_trial`].
///
/// ```
/// use nswrist_calib::{Noise, recovery_trial};
/// let t = recovery_trial(2026, 3, Noise::ISSUE).unwrap();
/// assert_eq!((t.seed, t.trial, t.errors.len()), (2026, 3, 14));
/// // The worst error is the largest |fitted − true| of the 14, and it is sub-millimetre.
/// let worst = t.errors.iter().fold(0.0f64, |m, e| m.max(e.abs()));
/// assert!(t.max_abs_error == worst && worst < 2e-4);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecoveryTrial {
    /// The study seed.
    pub seed: u64,
    /// The trial number (the ChaCha stream).
    pub trial: u64,
    /// The noise of the data.
    pub noise: Noise,
    /// Fitted − true, per parameter (order of [`PARAMETER_NAMES`](crate::PARAMETER_NAMES)), m.
    pub errors: Vec<f64>,
    /// (fitted − true) / std, per parameter: about N(0, 1) when the reported std is right.
    pub normalized_errors: Vec<f64>,
    /// max |fitted − true|, m.
    pub max_abs_error: f64,
    /// max |normalized error|.
    pub max_normalized_error: f64,
    /// The fit's rms residual, m.
    pub rms_residual: f64,
    /// The rms residual at the nominal (default) geometry, m.
    pub rms_residual_nominal: f64,
    /// The condition number of the Jacobian at the solution.
    pub condition: f64,
    /// The number of weak directions reported (0 expected: the poses are spread).
    pub warnings: usize,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
}

/// One seeded calibration trial: draw a wrist around the default geometry (joints
/// ±[`TRIAL_JOINT_ERROR`], offsets ±[`TRIAL_OFFSET_ERROR`], uniform), measure
/// [`TRIAL_POSES`] poses uniform over [`PoseBox::WORKSPACE`] with `noise`, calibrate
/// from the default geometry, and compare. Every draw comes from ChaCha8 seeded with
/// `seed` on stream `2·trial` (geometry) and `2·trial + 1` (data), so a trial is the
/// same on every machine and independent of the others.
///
/// ```
/// use nswrist_calib::{Noise, recovery_trial};
/// let t = recovery_trial(7, 0, Noise::ISSUE).unwrap();
/// // Joints 4 mm off: millimetres of rms residual before, about the noise after.
/// assert!(t.rms_residual_nominal > 1e-3 && t.rms_residual < 3e-5);
/// assert!(t.max_abs_error < 2e-4 && t.warnings == 0);
/// ```
///
/// # Errors
/// A [`CalibError`] if the fit fails (not expected for any seed).
pub fn recovery_trial(seed: u64, trial: u64, noise: Noise) -> Result<RecoveryTrial, CalibError> {
    let nominal = Geometry::default();
    let stream = trial.wrapping_mul(2);
    let truth = perturbed_geometry(
        &nominal,
        TRIAL_JOINT_ERROR,
        TRIAL_OFFSET_ERROR,
        seed,
        stream,
    )?;
    let data = synthetic_data(
        &truth,
        &PoseBox::WORKSPACE,
        TRIAL_POSES,
        noise,
        seed,
        stream.wrapping_add(1),
    );
    let fit = calibrate(&nominal, &data, &CalibOptions::default())?;
    let true_p = parameters(&truth);
    let errors: Vec<f64> = fit
        .parameters
        .iter()
        .zip(&true_p)
        .map(|(a, b)| a - b)
        .collect();
    let normalized_errors: Vec<f64> = errors
        .iter()
        .zip(&fit.identifiability.std)
        .map(|(e, s)| e / s)
        .collect();
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    debug_assert_eq!(errors.len(), PARAMETERS);
    Ok(RecoveryTrial {
        seed,
        trial,
        noise,
        max_abs_error: max_abs(&errors),
        max_normalized_error: max_abs(&normalized_errors),
        errors,
        normalized_errors,
        rms_residual: fit.rms_residual,
        rms_residual_nominal: fit.rms_residual_nominal,
        condition: fit.identifiability.condition,
        warnings: fit.identifiability.warnings.len(),
        iterations: fit.iterations,
    })
}
