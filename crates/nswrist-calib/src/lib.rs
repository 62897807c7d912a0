//! Kinematic calibration of the nS-2SPU wrist: fit the joint layout and the encoder
//! offsets to measured poses and limb readings, and say how well the data identify each
//! parameter.
//!
//! Equation, Theorem and Remark numbers refer to *Motion Control of an Underactuated
//! Parallel Robot with First Order Nonholonomic Constraint*, the paper nswrist implements
//! (with the project's errata applied).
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
//! Levenberg–Marquardt from the nominal geometry; all dense linear algebra runs on faer.
//! At each iterate one Householder QR of the stacked 2N × 15 matrix [J r] = Q [R c; 0 ρ]
//! reduces ‖J Δp + r‖² to ‖R Δp + c‖² + ρ², and each trial step is the least-squares
//! solution, by QR of the (14 + q) × q stacked matrix, of
//!
//! ```text
//!     [ R V_q ]        [ −c ]
//!     [ √λ I  ] y  ≈   [  0 ],      Δp = V_q y,
//! ```
//!
//! the minimiser of ‖J Δp + r‖² + λ‖Δp‖² within the span of V_q, the q right singular
//! vectors with σ_k ≥ σ_1/κ (κ = [`CalibOptions::max_condition`]; from the SVD of R,
//! which has the singular values and V of J, taken where a pass starts). It equals the
//! truncated SVD step Δp = −Σ_{k ≤ q} v_k σ_k (Uᵀr)_k / (σ_k² + λ), and at full rank the
//! normal-equation step (JᵀJ + λI)Δp = −Jᵀr (both tested). λ is divided by 10 after a
//! step that lowers ‖r‖² and multiplied by 10 until one does. It stops when the gradient
//! is stationary to round-off, when max |Δp_j| ≤ `step_tolerance`, or when the cost falls
//! by less than 1e-10 of itself; if the rank at the solution differs from the pass's q,
//! a new pass starts there.
//!
//! # Identifiability and the covariance
//! At the solution, from the SVD J = U Σ Vᵀ, the numerical rank q counts the σ_k ≥
//! σ_1/κ (and above σ_1·2N·ε); only these q combinations are estimated, the other
//! 14 − q are held at nominal and each is reported as a [`WeakDirection`] naming the
//! parameters with the largest components of v_k (together ≥ 90 % of it). Then
//!
//! ```text
//!     s² = ‖r‖² / (2N − q),     cov(p) = s² V Σ⁻² Vᵀ,     std_j = √cov_jj,
//! ```
//!
//! the sum over every σ_k > 0 (a held direction contributes the s²/σ_k² the data leave
//! along it). The covariance assumes i.i.d. residuals: reading noise is, angle noise
//! (through pose-dependent levers) only approximately. A test pins the std against the
//! spread of 12 000 refits under fresh reading noise to 0.2 % (tests/std_monte_carlo.rs),
//! enough to catch the 1.2 % of s² = ‖r‖²/2N on 300 poses.
//!
//! The data identify the wrist ([`Identifiability::is_identified`]) when q = 14 and
//! every std_j ≤ [`CalibOptions::max_std`] (default 1e-4 m); otherwise
//! [`Calibration::identified`] refuses the fit with [`CalibError::NotIdentifiable`],
//! and `nswrist calibrate` exits 1 without writing a geometry (unless `--force`).
//!
//! # Invariants
//! - A [`Calibration`] that exists holds a valid geometry (it passed
//!   [`Geometry::new`](nswrist_geometry::Geometry::new) and
//!   [`Geometry::with_length_offsets`](nswrist_geometry::Geometry::with_length_offsets)).
//! - Bad data never panic: each refusal is a [`CalibError`] naming the row, field,
//!   option or parameter. SI units: metres and radians; rows are 0-based.
//! - Everything random ([`synthetic_data`], [`perturbed_geometry`], [`recovery_trial`])
//!   is drawn through `rand` (standard uniform) and `rand_distr` (`StandardNormal`) from
//!   a ChaCha8 stream seeded by its arguments: the same call gives the same numbers.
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
//! wanders by centimetres), the step is restricted to σ_k ≥ σ_1/κ: weak combinations keep
//! their nominal values, the report names them, and the fit counts as not identified
//! (it would be a lie to call the nominal values fitted). κ = 1e3 lies between
//! the spreads measured: 118–136 for |α|, |β|, |γ| ≤ 1 rad, ~330 with γ fixed, ~480 for
//! ±0.5 rad, 5e3–5e4 for a ±0.05 rad patch.
//!
//! # How well it works (measured, 2026-12-14)
//! - 100 [`recovery_trial`]s (seed 2026): 300 poses of a wrist with joints up to 4 mm and
//!   offsets up to 1 mm off, 1e-5 m reading noise and 1e-4 rad angle noise. The rms
//!   residual is 1.2–6.4 mm at the nominal geometry and 1.5–1.8e-5 m after (the noise:
//!   1e-5 m of reading plus 1e-4 rad through a ~0.12 m lever); the worst parameter error
//!   per trial is 5e-5 m in the median and 1.7e-4 m at most; condition numbers 109–146;
//!   every trial identified (the largest std, 6.2e-5 m, is below the 1e-4 m limit). The
//!   weakest parameters are each offset o_i and the height of its base joint A_i,z, which
//!   lengthen the limb alike (std ≈ 5e-5 m each, against 2–5e-6 m for the platform
//!   joints). With the angle noise the rms of (fit − true)/std is 0.94 (tested in
//!   [0.8, 1.25]); with reading noise alone the std is exact to 0.2 % (above).
//! - Data that cannot identify the wrist are refused: the first 8 of those poses (rank
//!   14, but the offsets' std is 1.2e-3 and 2.0e-3 m), or 300 readings of one pose (rank
//!   2), or poses from a small patch (weak directions held at nominal).
//! - Closed loop, built-in scenario `robot-smc-miscalibrated` (joints 2.5–3.5 mm off,
//!   offsets +1.0/−1.2 mm): with the nominal geometry the largest estimate error is
//!   3.6e-2 rad and the wrist stops 1.41e-2 rad from the goal; with the geometry fitted
//!   to 300 simulated measurements, 1.4e-5 rad and 2.08e-4 rad (68× closer; test
//!   `tests/closed_loop.rs`).
//!
//! # Contents
//! - [`calibrate`] with [`CalibOptions`] → [`Calibration`] ([`Calibration::identified`]
//!   to refuse an unidentified fit), [`Identifiability`], [`WeakDirection`],
//!   [`Unidentified`]; errors [`CalibError`]; [`CalibReport`], the fit as the front ends
//!   report it.
//! - The model: [`Measurement`], [`parameters`], [`geometry`], [`residuals`], [`jacobian`].
//! - Studies: [`synthetic_data`] (seeded measurements of a wrist, [`Noise`], [`PoseBox`]),
//!   [`perturbed_geometry`], and [`recovery_trial`], the seeded trial for
//!   `cargo xtask validate`: a random wrist around the default (joints ±4 mm, offsets
//!   ±1 mm), 300 spread poses, calibration, and the recovered-minus-true errors in metres
//!   and in units of the fit's own std ([`RecoveryTrial`]).
#![deny(missing_docs)]

mod error;
mod model;
mod report;
mod solve;
mod study;

pub use error::CalibError;
pub use model::{
    Measurement, PARAMETER_NAMES, PARAMETERS, geometry, jacobian, parameters, residuals,
};
pub use report::CalibReport;
pub use solve::{
    CalibOptions, Calibration, Component, Identifiability, MAX_POSES, MIN_POSES, Unidentified,
    WeakDirection, calibrate,
};
pub use study::{
    Noise, PoseBox, RecoveryTrial, TRIAL_JOINT_ERROR, TRIAL_OFFSET_ERROR, TRIAL_POSES,
    perturbed_geometry, recovery_trial, synthetic_data,
};
