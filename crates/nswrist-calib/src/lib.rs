//! Kinematic calibration of the nS-2SPU wrist: fit the joint layout and the encoder
//! offsets to measured poses and limb readings, and say how well the data identify each
//! parameter.
//!
//! The sensorless FK integrates limb lengths through the geometry, so joints a few
//! millimetres off and encoder zero offsets become orientation error the estimator
//! cannot see. Given N measured poses (α_k, β_k, γ_k) and the two readings taken at each,
//! [`calibrate`] fits the 14 parameters p = (A_1, A_2, B_1, B_2, o_1, o_2) (names in
//! [`PARAMETER_NAMES`]) and returns the fitted [`Geometry`](nswrist_geometry::Geometry),
//! offsets included, with an [`Identifiability`] report.
//!
//! # The model
//! For pose k and limb i the residual (m) is
//!
//! ```text
//!     r_{k,i}(p) = | R(α_k, β_k, γ_k)·B_i − A_i | − (reading_{k,i} + o_i),      (eq. 5)
//! ```
//!
//! and its analytic Jacobian ([`jacobian`], checked against central differences by a
//! property test), with u = (R·B_i − A_i)/|R·B_i − A_i| in the base frame:
//!
//! ```text
//!     ∂r/∂A_i = −uᵀ,   ∂r/∂B_i = uᵀ R,   ∂r/∂o_i = −1,   0 for the other limb.
//! ```
//!
//! # The algorithm
//! Levenberg–Marquardt from the nominal geometry. At each iterate the stacked
//! 2N × 14 Jacobian is factored by a thin SVD (faer), J = U Σ Vᵀ, and with g = Uᵀ r
//!
//! ```text
//!     Δp = − Σ_{k: σ_k ≥ σ_1/κ}  v_k · σ_k g_k / (σ_k² + λ),
//! ```
//!
//! λ divided by 10 after a step that lowers ‖r‖² and multiplied by 10 until one does;
//! κ = [`CalibOptions::max_condition`]. It stops when max |Δp_j| ≤ `step_tolerance` or
//! the cost falls by less than 1e-10 of itself. At the solution, with s² = ‖r‖²/(2N − 14),
//!
//! ```text
//!     cov(p) = s² (JᵀJ)⁻¹ = s² V Σ⁻² Vᵀ,     std_j = s · √(Σ_k v_jk² / σ_k²),
//! ```
//!
//! and every direction v_k with σ_1/σ_k > κ is reported as a [`WeakDirection`] naming
//! the parameters with the largest components of v_k (together ≥ 90 % of it).
//!
//! # Invariants
//! - A [`Calibration`] that exists holds a valid geometry (it passed
//!   [`Geometry::new`](nswrist_geometry::Geometry::new) and
//!   [`Geometry::with_length_offsets`](nswrist_geometry::Geometry::with_length_offsets)).
//! - Bad data never panic: each refusal is a [`CalibError`] naming the row, field,
//!   option or parameter. SI units: metres and radians; rows are 0-based.
//! - Everything random ([`synthetic_data`], [`perturbed_geometry`], [`recovery_trial`])
//!   is ChaCha8 seeded by its arguments: the same call gives the same numbers anywhere.
//!
//! # Design decision: no gauge, and no step along directions the data cannot see
//! The problem has no structural gauge freedom: the poses are measured in the base and
//! platform frames, which fixes both, and the limbs decouple into two 7-parameter fits
//! whose squared length |A|² + |B|² − 2AᵀRB, a function of every entry of R, pins A and
//! B; the offset then shifts a length that the workspace makes vary by a factor of 2.
//! Numerically, on 300 poses over |α|, |β|, |γ| ≤ 1 rad the condition number is 118–136
//! and noiseless data are fitted to 1e-15 m. (The only continuous degeneracy is a limb
//! with |A_i| = |B_i|, where A_i ↦ (1 + ε)A_i, B_i ↦ (1 − ε)B_i keeps every length.)
//! But data can be *poor*: a small patch of the workspace leaves singular values 1e4–1e5
//! times below the largest. Rather than fit noise along those directions (the fit then
//! wanders by centimetres), the step is truncated to σ_k ≥ σ_1/κ: weak combinations keep
//! their nominal values and the report names them, with their std. κ = 1e3 lies between
//! the spreads measured: 118–136 for |α|, |β|, |γ| ≤ 1 rad, ~330 with γ fixed, ~480 for
//! ±0.5 rad, 5e3–5e4 for a ±0.05 rad patch.
//!
//! # How well it works (measured, 2026-12-14)
//! - 300 poses of a wrist with joints up to 4 mm and offsets up to 1 mm off, 1e-5 m
//!   reading noise and 1e-4 rad angle noise: rms residual 1.8–4.8 mm at the nominal
//!   geometry, 1.6e-5 m after (the noise: 1e-5 m of reading plus 1e-4 rad through a
//!   ~0.12 m lever); every parameter within 2e-4 m, typically 3e-5 m. The weakest
//!   parameters are each offset o_i and the height of its base joint A_i,z, which
//!   lengthen the limb alike (std ≈ 5e-5 m each, against 2–5e-6 m for the platform
//!   joints), so 2e-4 m is about 4 std for them; the reported std matches the scatter
//!   over trials (rms of (fit − true)/std ≈ 1, tested).
//! - Closed loop, built-in scenario `robot-smc-miscalibrated` (joints 2.5–3.5 mm off,
//!   offsets +1.0/−1.2 mm): with the nominal geometry the largest estimate error is
//!   3.6e-2 rad and the wrist stops 1.41e-2 rad from the goal; with the geometry fitted
//!   to 300 simulated measurements, 2.8e-5 rad and 2.07e-4 rad (68× closer; test
//!   `tests/closed_loop.rs`). With robot-smc's hierarchical law instead of the
//!   boundary-layer one, the calibrated run stops 1.36e-3 rad away, the law's own
//!   chattering floor (as on `robot-smc`), against 1.43e-2 rad nominal.
//!
//! # Contents
//! - [`calibrate`] with [`CalibOptions`] → [`Calibration`], [`Identifiability`],
//!   [`WeakDirection`]; errors [`CalibError`].
//! - The model: [`Measurement`], [`parameters`], [`geometry`], [`residuals`], [`jacobian`].
//! - Studies: [`synthetic_data`] (seeded measurements of a wrist, [`Noise`], [`PoseBox`]),
//!   [`perturbed_geometry`], and [`recovery_trial`], the seeded trial for
//!   `cargo xtask validate`: a random wrist around the default (joints ±4 mm, offsets
//!   ±1 mm), 300 spread poses, calibration, and the recovered-minus-true errors in metres
//!   and in units of the fit's own std ([`RecoveryTrial`]).
#![deny(missing_docs)]

mod error;
mod model;
mod solve;
mod study;

pub use error::CalibError;
pub use model::{
    Measurement, PARAMETER_NAMES, PARAMETERS, geometry, jacobian, parameters, residuals,
};
pub use solve::{
    CalibOptions, Calibration, Component, Identifiability, MIN_POSES, Unidentified, WeakDirection,
    calibrate,
};
pub use study::{
    Noise, PoseBox, RecoveryTrial, TRIAL_JOINT_ERROR, TRIAL_OFFSET_ERROR, TRIAL_POSES,
    perturbed_geometry, recovery_trial, synthetic_data,
};
