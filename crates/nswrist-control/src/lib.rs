//! Chain-form controllers of the nS-2SPU wrist: the σ-process (Section V-A) and the
//! hierarchical sliding mode of the Theorem (Section V-B), with the errata applied, plus a
//! chattering-reduced variant (Remark 2), two chattering-free ones (the implicit
//! discretization of the sign law and the super-twisting algorithm), a multi-pass
//! extension beyond the paper, and the tracking of a reference trajectory ([`nswrist_model::ChainReference`], which the planner
//! `nswrist-plan` implements; this crate does not depend on it).
//!
//! Equation, Theorem and Remark numbers refer to *Motion Control of an Underactuated
//! Parallel Robot with First Order Nonholonomic Constraint*, the paper nswrist implements
//! (with the project's errata applied).
//!
//! Every controller implements [`Controller`]: it takes the estimated absolute orientation
//! q = (α, β, γ) and returns chain-form inputs u = (u1, u2) for one sample; the caller turns
//! them into v1 = u1, v2 = u2 / cos β ([`nswrist_model::ChainInput::to_euler_input`]).
//! This crate integrates nothing.
//!
//! # Invariants
//! - Every controller regulates to an arbitrary goal through the error coordinates
//!   e = [`ChainGoal::error`](nswrist_model::ChainGoal::error)(z) (Remark 1); the workspace
//!   bound c applies to the *absolute* α and β, never to their errors.
//! - A controller that exists has valid parameters: gains positive and finite,
//!   0 < c < π/2 (a [`WorkspaceBound`](nswrist_geometry::WorkspaceBound)), 0 < |z2*| ≤ sin c,
//!   ε > 0, Ts > 0, poles negative, real and distinct, and the sampled loop no faster than
//!   the sample (k·Ts < 1 and the like). Refusals are [`ControlError`]s naming the parameter.
//! - Start-dependent checks (eq. 24, the bound on the start) happen in
//!   [`Controller::start`]; `control` calls it itself on first use if the caller did not
//!   ([`Controller::start_once`], written once for every law).
//! - Nothing in a controller step allocates; controllers are `Copy` and `Send`. With
//!   default features off the crate is `#![no_std]` without an allocator.
//! - SI units: rad, s; u1 in rad/s, u2 in 1/s.
//!
//! # Design decision
//! Stage transitions of the sliding-mode family are *latched and forward only*. The paper's
//! "z2 = z2*" and "z2 = 0" are exact equalities that a sampled, chattering loop never meets;
//! they count as reached inside one sample of travel (|s| ≤ k3·Ts, resp. k4·Ts; φ for the
//! boundary layer; the implicit and super-twisting laws keep k·Ts) or when s changes sign
//! between samples. Re-evaluating the sets Ω1–Ω3
//! each sample instead would let chattering bounce the controller between stages and u1
//! between −k1·z2*·e3 and 0.
//!
//! # Laws
//! - [`Discontinuous`] (eqs. 19–20, **corrected** ẇ2 = k·w2 − k·w3):
//!   u1 = −k·e1, u2 = −K1·e3/e1 − K2·e2 with K2 = k − (p1 + p2), K1 = −p1·p2/k − K2.
//!   Domain: e1(0) ≠ 0 (refused otherwise, [`ControlError::SigmaUndefinedAtStart`]) and
//!   |z2d + e3(0)/e1(0)| < 1. Guarantee: exponential convergence without disturbance;
//!   a disturbance on β̇ stays in β. Below |e1| < [`E1_FLOOR`] the w2 term is dropped.
//! - [`HierarchicalSmc`] (eqs. 21–24, Theorem, with the errata's magnitudes
//!   Ω1 = {|z3| < ε}, Ω3 = {z2 = 0, |z3| < ε}):
//!   ```text
//!   u1 = −k1·z2*·e3 in S2,  −k2·e1 in S4,  0 in S1, S3          (eq. 22)
//!   u2 = −k3·sign(e2 − z2*) in S1–S2,  −k4·sign(e2) in S3–S4    (eq. 23)
//!   ```
//!   In S2, e3(t) = e3(0)·exp(−k1·z2*²·t) (errata; the paper prints exp(−k1·z2*·t)) and α ends
//!   at α_d + e1(0) − e3(0)/z2*. Domain: [`check_single_pass`] (eq. 24 and |z2d + z2*| ≤ sin c).
//!   Guarantee: |α|, |β| ≤ c, e → (0, 0, O(ε)), robust to a disturbance on β̇ below k3, k4.
//!   [`Z2Star::Auto`] picks z2* with [`auto_z2_star`].
//! - [`BoundaryLayerSmc`] (Remark 2): sign(s) → sat(s/φ). Continuous u2; a disturbance
//!   |d| ≤ D < k leaves a residual |s| ≤ φ·D/k instead of being rejected exactly.
//! - [`ImplicitSmc`] (beyond the paper; Acary & Brogliato 2010, Huber, Acary & Brogliato
//!   2016): the Theorem's stages with each sign term replaced by its implicit
//!   discretization on the exact hold's one-sample map, a projection in closed form:
//!   ```text
//!   u2 ∈ −k·Sgn(s_{k+1})  ⇔  u2 = clamp(cos β·(asin z_t − β)/Ts, −k, k)
//!   ```
//!   (z_t the stage's surface in sin β). Guarantee: the Theorem's, with no numerical
//!   chattering: |s| ≤ D·Ts under |d| ≤ D < k, and v2 settles to −d.
//! - [`SuperTwistingSmc`] (beyond the paper; Levant 1993, 1998): on each stage
//!   u2 = −λ·√|s|·sign(s) + w, ẇ = −κ·sign(s), with κ = 2L, λ = √(12L) from the bound
//!   L = Ḋ + D·(k·tan c + D·sin c) of d/dt(cos β·d) ([`TwistingGains`]); |u2| ≤ k, w held
//!   while u2 is limited, restarted at a change of surface so u2 is continuous, and a
//!   guard that keeps the overshoot of each surface within one sample of travel.
//!   Guarantee: the Theorem's, a continuous u2, and |s| = O(Ts²).
//! - [`MultiPassSmc`] (beyond the paper): sweeps α across the bound at e2 = ±z2*, each
//!   removing up to 2(c − m)·z2* from |e3|, until one pass of the Theorem fits.
//!   Domain: every start and goal in |α|, |β| ≤ c (goal |β_d| < c − m).
//! - [`Tracking`] (beyond the paper; Jiang & Nijmeijer, Automatica 1997 / IEEE TAC 1999):
//!   follows any [`ChainReference`](nswrist_model::ChainReference) with e = z − z_r,
//!   ```text
//!   u1 = u1r − k1·e1,   s = e2 + k3·u1r·e3
//!   u2 = u2r − k3·(u̇1r·e3 + u1r·ė3) − u1r·e3 − k2·s − ki·∫s dt
//!   ```
//!   Guarantee: e1 → 0 exponentially; (e3, s) → 0 globally exponentially when u1r is
//!   persistently exciting; on a rest-to-rest plan s decays at k2 and e3 by
//!   exp(−k3·∫u1r² dt). The integral rejects a constant disturbance on β̇ and leaves
//!   |s| ≤ D·ω/|ki − ω² + j·k2·ω| for D·sin ωt. Well defined at u1r = 0 (no division).
//!
//! - [`ControllerSpec`] and [`Law`]: every law above as one type, by name and
//!   parameters (a scenario's `[controller]` table) and built; the simulator, the C ABI
//!   and the FMU build their controller here, so a law added to the one list in
//!   `law.rs` reaches all three (the steps: [`ControllerSpec`], "Adding a law").
//! - [`RateCommand`]: v → limb rates ḋ for the robot, the secant through the held arc
//!   ([`nswrist_model::flow`], eqs. 5 and 16) or the tangent D⁻¹N·E·G·v (eqs. 9–15);
//!   [`Actuators`]: the stroke and speed limits on them.
//! - [`RobotCycle`]: the robot-side cycle readings → incremental FK (`nswrist-kinematics`)
//!   → controller → rate command → actuator limits, the one place where readings become
//!   limb rates; it builds without std (`examples/robot_cycle.rs`), and the simulator's
//!   robot plant and the C ABI (`nswrist-ffi`) call it.
//! - [`names`]: the one spelling of each controller's name.
//!
//! # Measured (tests in `tests/`, ZOH at Ts = 1 ms, RK4, d(t) = 0.2·sin t on β̇, 20 s)
//! - Discontinuous, paper start (1, 0.5, 0.1): |α|, |γ| < 1e-3 at 20 s; β keeps oscillating
//!   within ±0.0707 rad; |w2| decays at −1.00 /s (the slowest pole).
//! - Hierarchical, z2* = 0.2: β within 0.01 of asin 0.2 after 0.277 s; S2 / S3 / S4 begin at
//!   0.287 / 6.042 / 6.236 s; end |α| ≈ 5e-13, |β| ≈ 8.5e-4, |γ| ≈ 9.6e-4; max |α|, |β| = 1
//!   (the start). S2 matches the corrected closed form to 0.2 %.
//! - Auto z2* on the paper's start: z2* = 0.597; the ε-band |e3| < ε (entry to S3) is reached
//!   at 0.761 s instead of 6.042 s (×7.9), and |α|, |β| ≤ 2e-3, |γ| ≤ 2ε hold for good from
//!   4.49 s instead of 9.00 s (×2.0), max |α|, |β| = 1 (the start).
//! - Boundary layer: β residual max 0.0040 (φ = 0.02) and 0.0100 (φ = 0.05) = φ·D/k; the
//!   largest step of u2 between samples 2e-4 (sign(): 2.0).
//! - Multi-pass: all 250 starts of the grid α, β ∈ {0, ±0.5, ±0.95}, γ ∈ {0, ±0.5, ±1},
//!   to the goals 0 and (0.3, −0.2, 0.4) — 40 of them with no single-pass z2* — converge
//!   within 7.6 s with max |α|, |β| = 0.956 ≤ c = 1; the errata's (0, 0, 0.9) takes one sweep
//!   (two with |z2*| ≤ 0.2).
//! - Implicit, paper's run: the explicit law's stage times (S2 / S3 / S4 at
//!   0.287 / 6.042 / 6.236 s); after 10 s |β| ≤ 2.0e-4 = D·Ts (explicit: within
//!   (k4 + D)·Ts and chattering), v2 steps by at most 2.0e-4 a sample (explicit: 2.0) and
//!   equals −d(t − Ts/2) to 8.3e-9. Without disturbance s = 0 to 1e-15 in S2, whose γ is
//!   the sampled decay (1 − k1·z2*²·Ts)^k to 1e-9.
//! - Super-twisting, paper's run: after 12 s |β| ≤ 1.9e-6 and v2 steps by at most
//!   4.2e-3 = 3.9·κ·Ts; u2 is continuous at the change of surface (to 1e-12); max |s| in S4
//!   6.8e-6 at Ts = 2 ms, 1.9e-6 at 1 ms (order 1.87); its surfaces are passed by at most
//!   9.3e-4 at 1 ms, 2.3e-4 at 0.25 ms (the guard; 2.3e-3 at every Ts without it). At
//!   the edge (z2* = sin c from β = −0.95, d = 0.8·sin 3t) β passes c by 3.3e-4 (explicit
//!   1.4e-3, implicit stays inside).
//! - Tracking, paper start to home planned in T = 6 s: |error| at T = 2.1e-4 rad (β), worst
//!   distance to the reference 2.2e-4 rad, v2 changes sign once, as v2r does; without the
//!   integral term the worst distance is 2.7e-3 rad. Without disturbance 3e-9 rad at T and
//!   1.4e-7 rad at worst (the zero-order hold, made third order by the mid-sample
//!   feedforward).
//!
//! ```
//! use nswrist_control::{Controller, HierarchicalSmc, SmcParams, Z2Star};
//! use nswrist_geometry::Euler;
//! let params = SmcParams { z2_star: Z2Star::Auto, ..SmcParams::default() };
//! let mut c = HierarchicalSmc::new(Euler::ZERO, params, 1e-3).unwrap();
//! c.start(0.0, &Euler::new(1.0, 0.5, 0.1)).unwrap();
//! assert!((c.z2_star().unwrap() - 0.597).abs() < 0.01);
//! ```
//!
//! A first program: the paper's 20 s run (Section VI) on the chain model, the Theorem's
//! law closing the loop every 1 ms through the exact held-input flow of eq. 16, with the
//! disturbance d = 0.2 sin t on β̇ held over each sample:
//!
//! ```
//! use nswrist_control::{Controller, HierarchicalSmc, SmcParams, Stage};
//! use nswrist_geometry::Euler;
//! use nswrist_model::{EulerInput, flow};
//! let ts = 1e-3;
//! let mut law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
//! let mut q = Euler::new(1.0, 0.5, 0.1);
//! law.start(0.0, &q).unwrap();
//! for k in 0..20_000 {
//!     let t = k as f64 * ts;
//!     let v = law.control(t, &q).unwrap().to_euler_input(q.beta).unwrap();
//!     q = flow(&q, EulerInput::new(v.v1, v.v2 + 0.2 * t.sin()), ts);
//! }
//! assert_eq!(law.stage(), Stage::S4);
//! // S4 drives α by u1 = −k2·e1 (5e-13 rad at 20 s); β chatters within one sample of
//! // travel, (k4 + |d|)·Ts; γ keeps the |e3| < ε that S2 left (7.6e-4 and 9.6e-4 rad).
//! assert!(q.alpha.abs() < 5e-12 && q.beta.abs() < 1.2e-3 && q.gamma.abs() < 1e-3, "{q:?}");
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(missing_docs)]

mod actuators;
mod controller;
mod cycle;
mod discontinuous;
mod drive;
mod error;
mod guard;
mod implicit;
mod law;
mod multipass;
pub mod names;
mod params;
mod predictive;
mod rate;
mod smc;
mod super_twisting;
mod tracking;
mod z2star;

pub use actuators::{Actuators, Saturation};
pub use controller::{
    ControlResult, Controller, ControllerStatus, LawStates, MAX_CONTINUOUS_STATES,
};
pub use cycle::{CycleError, LimbCommand, PoseEstimator, RobotCycle};
pub use discontinuous::{Discontinuous, DiscontinuousParams, E1_FLOOR};
pub use drive::{DriveParams, LimbDrive, LimbMotion, MAX_DELAY};
pub use error::ControlError;
pub use guard::{DriveGuardParams, DriveStatus};
pub use implicit::ImplicitSmc;
pub use law::{ControllerSpec, DEFAULT_WORKSPACE_BOUND, Law};
pub use multipass::{MultiPassParams, MultiPassSmc};
pub use predictive::{
    Covariance, EstimatorStatus, Predictive, PredictiveParams, PredictiveTable, REPLAYED,
    START_STD, length_jacobian,
};
pub use rate::RateCommand;
pub use smc::{
    AUTO_MARGIN_FRACTION, BoundaryLayerParams, BoundaryLayerSmc, HierarchicalSmc, RESTART_BAND,
    SinglePassPlan, SmcParams, Stage, auto_z2_star, check_single_pass,
};
pub use super_twisting::{SuperTwistingParams, SuperTwistingSmc, TwistingGains};
pub use tracking::{Tracking, TrackingParams};
pub use z2star::Z2Star;

/// What the crate's property tests share.
/// The nalgebra this crate's signatures use, so a dependent needs no pinned copy.
pub use nalgebra;

#[cfg(test)]
pub(crate) mod test_support {
    use proptest::prelude::ProptestConfig;
    use proptest::test_runner::RngSeed;

    /// 512 cases drawn from the fixed `seed`, so that every run tries the same states.
    pub(crate) fn fixed_cases(seed: u64) -> ProptestConfig {
        ProptestConfig {
            cases: 512,
            rng_seed: RngSeed::Fixed(seed),
            ..ProptestConfig::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use nswrist_model::{ChainReference, ReferencePoint};

    use super::*;

    /// A reference at rest at home.
    #[derive(Clone, Copy, Debug)]
    struct AtRest;

    impl ChainReference for AtRest {
        fn at(&self, _t: f64) -> ReferencePoint {
            ReferencePoint::default()
        }

        fn peak_u1(&self) -> f64 {
            0.0
        }
    }

    /// The simulator holds `Box<dyn Controller + Send>`.
    #[test]
    fn every_controller_is_an_object_safe_send_controller() {
        fn boxed<C: Controller + Send + 'static>(c: C) -> Box<dyn Controller + Send> {
            Box::new(c)
        }
        let g = nswrist_geometry::Euler::ZERO;
        let all = [
            boxed(Discontinuous::new(g, DiscontinuousParams::default(), 1e-3).unwrap()),
            boxed(HierarchicalSmc::new(g, SmcParams::default(), 1e-3).unwrap()),
            boxed(BoundaryLayerSmc::new(g, BoundaryLayerParams::default(), 1e-3).unwrap()),
            boxed(MultiPassSmc::new(g, MultiPassParams::default(), 1e-3).unwrap()),
            boxed(Tracking::new(AtRest, TrackingParams::default(), 1e-3).unwrap()),
            boxed(ImplicitSmc::new(g, SmcParams::default(), 1e-3).unwrap()),
            boxed(SuperTwistingSmc::new(g, SuperTwistingParams::default(), 1e-3).unwrap()),
        ];
        let names: Vec<_> = all.iter().map(|c| c.name()).collect();
        assert_eq!(
            names,
            [
                "discontinuous",
                "hierarchical-smc",
                "boundary-layer-smc",
                "multi-pass-smc",
                "tracking",
                "implicit-smc",
                "super-twisting-smc"
            ]
        );
        assert_eq!(names, names::ALL);
    }

    /// Every kind of `ControllerSpec` is a name of `names`, in its order, is its own serde
    /// tag, builds (with a reference for tracking) a law of that name whose bound is the
    /// parameters' `c`, and a kind that is no law is none.
    #[test]
    fn every_spec_kind_builds_the_law_of_its_name() {
        assert_eq!(ControllerSpec::KINDS, names::ALL);
        for kind in ControllerSpec::KINDS {
            let spec = ControllerSpec::default_for(kind).unwrap();
            assert_eq!(spec.kind(), kind);
            let text = toml::to_string(&spec).unwrap();
            assert!(text.contains(&format!("kind = \"{kind}\"")), "{text}");
            assert_eq!(toml::from_str::<ControllerSpec>(&text).unwrap(), spec);
            let law = spec
                .build(nswrist_geometry::Euler::ZERO, 1e-3, Some(AtRest))
                .unwrap();
            assert_eq!(law.name(), kind);
            let c = match spec {
                ControllerSpec::HierarchicalSmc(p) => Some(p.c.value()),
                ControllerSpec::BoundaryLayerSmc(p) => Some(p.gains.c.value()),
                ControllerSpec::MultiPassSmc(p) => Some(p.gains.c.value()),
                ControllerSpec::ImplicitSmc(p) => Some(p.c.value()),
                ControllerSpec::SuperTwistingSmc(p) => Some(p.gains.c.value()),
                _ => None,
            };
            assert_eq!(spec.workspace_bound(), c, "{kind}");
        }
        assert!(ControllerSpec::default_for("sliding").is_none());
        let tracking = ControllerSpec::default_for(names::TRACKING).unwrap();
        assert_eq!(
            tracking
                .build::<AtRest>(nswrist_geometry::Euler::ZERO, 1e-3, None)
                .unwrap_err(),
            ControlError::MissingReference
        );
        let params = toml::de::Deserializer::parse("k1 = 3.0").unwrap();
        let read = ControllerSpec::deserialize_params(names::TRACKING, params).unwrap();
        let Ok(ControllerSpec::Tracking(p)) = read else {
            panic!("{read:?}")
        };
        assert_eq!(p.k1, 3.0);
        let params = toml::de::Deserializer::parse("k1 = 3.0").unwrap();
        assert!(ControllerSpec::deserialize_params("sliding", params).is_none());
    }
}
