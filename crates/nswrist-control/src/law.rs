//! Every law of this crate as one type: [`ControllerSpec`] (a law's name and parameters,
//! the `[controller]` table of a scenario) and [`Law`] (the law built from it), both
//! generated from one list, so that a law added to the list is known to the simulator,
//! the C ABI and the FMU, which all build their controller here.
//!
//! How to add a law: see [`ControllerSpec`].

use nswrist_geometry::Euler;
use nswrist_model::{ChainInput, ChainReference, ChainState, ChartPoint};

use crate::{
    BoundaryLayerParams, BoundaryLayerSmc, ControlError, ControlResult, Controller,
    ControllerStatus, Discontinuous, DiscontinuousParams, HierarchicalSmc, ImplicitSmc, LawStates,
    MultiPassParams, MultiPassSmc, SmcParams, SuperTwistingParams, SuperTwistingSmc, Tracking,
    TrackingParams, names,
};

/// The workspace bound |α|, |β| ≤ c used when the law has no `c` of its own, rad.
pub const DEFAULT_WORKSPACE_BOUND: f64 = 1.5;

/// The one list of laws: `Variant(Law, Params) = name, build, bound;`. `build` turns
/// (goal, params, sample time, reference) into the law; `bound` is the workspace bound c
/// the parameters set, if any.
macro_rules! laws {
    ($(
        $(#[$doc:meta])*
        $variant:ident($law:ty, $params:ty) = $name:expr,
            build: |$goal:ident, $p:ident, $ts:ident, $reference:ident| $build:expr,
            bound: |$q:ident| $bound:expr;
    )*) => {
        /// A law of this crate by name, with its parameters: the `[controller]` table of a
        /// scenario (serde: internally tagged by `kind`, the names of
        /// [`names`](crate::names), with the `std` feature).
        ///
        /// ```
        /// use nswrist_control::{ControllerSpec, Controller, Law, names};
        /// use nswrist_geometry::Euler;
        /// use nswrist_model::ReferencePoint;
        /// # #[derive(Clone, Copy, Debug)] struct Home;
        /// # impl nswrist_model::ChainReference for Home {
        /// #     fn at(&self, _t: f64) -> ReferencePoint { ReferencePoint::default() }
        /// #     fn peak_u1(&self) -> f64 { 0.0 }
        /// # }
        /// let spec = ControllerSpec::default_for(names::HIERARCHICAL_SMC).unwrap();
        /// // Only tracking reads a reference; the others take `None`.
        /// let mut law: Law<Home> = spec.build(Euler::ZERO, 1e-3, None).unwrap();
        /// let q = Euler::new(1.0, 0.5, 0.1);
        /// law.start(0.0, &q).unwrap();
        /// assert_eq!(law.name(), names::HIERARCHICAL_SMC);
        /// assert!(law.control(0.0, &q).is_ok());
        /// ```
        ///
        /// # Adding a law
        /// 1. Write the law in its own module: a type implementing [`Controller`] (the required
        ///    [`Controller::control_chain`], plus [`Controller::start`] for a start-dependent
        ///    check) and its parameters, `Copy`, with serde derives (`deny_unknown_fields` and
        ///    `default`, as [`TrackingParams`](crate::TrackingParams)) and a `Default`.
        /// 2. Give it a name in [`names`](crate::names) (and add it to `names::ALL`): the `kind`
        ///    of the scenario table, the C ABI's `controller.kind` and what
        ///    [`Controller::name`] returns.
        /// 3. Add one line to the `laws!` list at the end of `crates/nswrist-control/src/law.rs`:
        ///    the variant (its kebab-case spelling must be the name; a test checks), the law
        ///    and parameter types, the name, how to build it, and the workspace bound c its
        ///    parameters set, if any.
        /// 4. Document its keys in `nswrist-sim`'s `KEYS` (a test holds that list equal to
        ///    what scenario files accept, and fails until they are there).
        ///
        /// Nothing else: the simulator reads the new `kind` from scenario files, the C ABI
        /// (`nswrist-ffi`) takes it by name with `nswrist_config_set_text(config,
        /// "controller.kind", …)` and its parameters by their keys, and the FMU exposes every
        /// number of its table as a parameter. A law with a continuous-time form also
        /// overrides [`Controller::continuous_states`] and `control_continuous`.
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
        #[cfg_attr(feature = "std", serde(tag = "kind", rename_all = "kebab-case"))]
        pub enum ControllerSpec {
            $( $(#[$doc])* $variant($params), )*
        }

        /// A law of this crate, built by [`ControllerSpec::build`]: an enum rather than a
        /// trait object, so a sample makes no virtual call and nothing is on the heap. `R`
        /// is the reference [`Tracking`] follows (any type for the other laws).
        ///
        /// ```
        /// use nswrist_control::{Controller, ControllerSpec, Discontinuous, DiscontinuousParams, Law};
        /// use nswrist_geometry::Euler;
        /// # use nswrist_model::ReferencePoint;
        /// # #[derive(Clone, Copy, Debug)] struct Home;
        /// # impl nswrist_model::ChainReference for Home {
        /// #     fn at(&self, _t: f64) -> ReferencePoint { ReferencePoint::default() }
        /// #     fn peak_u1(&self) -> f64 { 0.0 }
        /// # }
        /// let spec = ControllerSpec::Discontinuous(DiscontinuousParams::default());
        /// let mut law: Law<Home> = spec.build(Euler::ZERO, 1e-3, None).unwrap();
        /// assert!(matches!(law, Law::Discontinuous(_)));
        /// // The same inputs, to the bit, as the law built by hand.
        /// let mut alone = Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), 1e-3).unwrap();
        /// let q = Euler::new(1.0, 0.5, 0.1);
        /// assert_eq!(law.control(0.0, &q).unwrap(), alone.control(0.0, &q).unwrap());
        /// ```
        #[derive(Clone, Copy, Debug)]
        pub enum Law<R> {
            $( $(#[$doc])* $variant($law), )*
        }

        impl ControllerSpec {
            /// Every `kind`, in the order of the crate's documentation.
            pub const KINDS: [&'static str; [$($name),*].len()] = [$($name),*];

            /// The law of `kind` with its default parameters, or `None` for no such kind.
            ///
            /// ```
            /// use nswrist_control::{ControllerSpec, DiscontinuousParams, names};
            /// let spec = ControllerSpec::default_for(names::DISCONTINUOUS).unwrap();
            /// // The paper's k = 0.5 with the poles (−1, −2).
            /// assert_eq!(spec, ControllerSpec::Discontinuous(DiscontinuousParams::default()));
            /// assert!(ControllerSpec::default_for("sliding").is_none());
            /// ```
            pub fn default_for(kind: &str) -> Option<Self> {
                $( if kind == $name { return Some(Self::$variant(<$params>::default())); } )*
                None
            }

            /// The name of this law (its `kind`).
            ///
            /// ```
            /// use nswrist_control::{ControllerSpec, MultiPassParams, names};
            /// let spec = ControllerSpec::MultiPassSmc(MultiPassParams::default());
            /// assert_eq!(spec.kind(), names::MULTI_PASS_SMC);
            /// // Every kind names its own default law.
            /// for kind in ControllerSpec::KINDS {
            ///     assert_eq!(ControllerSpec::default_for(kind).unwrap().kind(), kind);
            /// }
            /// ```
            pub fn kind(&self) -> &'static str {
                match self { $( Self::$variant(_) => $name, )* }
            }

            /// The workspace bound c (rad) that the parameters set, for the laws that have
            /// one.
            ///
            /// ```
            /// use nswrist_control::{ControllerSpec, DEFAULT_WORKSPACE_BOUND, SmcParams, names};
            /// // The Theorem's law keeps |α|, |β| ≤ c = 1 rad (the paper's).
            /// let smc = ControllerSpec::HierarchicalSmc(SmcParams::default());
            /// assert_eq!(smc.workspace_bound(), Some(1.0));
            /// // The σ-process has no c of its own: callers use the default bound.
            /// let sigma = ControllerSpec::default_for(names::DISCONTINUOUS).unwrap();
            /// assert_eq!(sigma.workspace_bound().unwrap_or(DEFAULT_WORKSPACE_BOUND), 1.5);
            /// ```
            pub fn workspace_bound(&self) -> Option<f64> {
                match self { $( Self::$variant($q) => $bound, )* }
            }

            /// Build the law to the absolute orientation `goal` at the sample time `ts`
            /// (s); `reference` is what [`Tracking`] follows and is ignored by the others.
            ///
            /// # Errors
            /// The law's constructor's [`ControlError`] naming the parameter;
            /// [`ControlError::MissingReference`] for tracking without a reference.
            ///
            /// ```
            /// use nswrist_control::{ControlError, ControllerSpec, SmcParams, names};
            /// use nswrist_geometry::Euler;
        /// # use nswrist_model::ReferencePoint;
        /// # #[derive(Clone, Copy, Debug)] struct Home;
        /// # impl nswrist_model::ChainReference for Home {
        /// #     fn at(&self, _t: f64) -> ReferencePoint { ReferencePoint::default() }
        /// #     fn peak_u1(&self) -> f64 { 0.0 }
        /// # }
            /// let tracking = ControllerSpec::default_for(names::TRACKING).unwrap();
            /// let e = tracking.build::<Home>(Euler::ZERO, 1e-3, None).unwrap_err();
            /// assert_eq!(e, ControlError::MissingReference);
            /// assert!(tracking.build(Euler::ZERO, 1e-3, Some(Home)).is_ok());
            /// // A goal outside the bound c = 1 is refused by the law's constructor.
            /// let smc = ControllerSpec::HierarchicalSmc(SmcParams::default());
            /// let e = smc.build::<Home>(Euler::new(0.0, 1.2, 0.0), 1e-3, None).unwrap_err();
            /// assert!(matches!(e, ControlError::Infeasible { quantity: "goal beta", .. }));
            /// ```
            pub fn build<R: ChainReference>(
                &self,
                goal: Euler,
                ts: f64,
                reference: Option<R>,
            ) -> Result<Law<R>, ControlError> {
                match *self {
                    $( Self::$variant($p) => {
                        let ($goal, $ts, $reference) = (goal, ts, reference);
                        Ok(Law::$variant($build?))
                    } )*
                }
            }

            /// Read the parameters of `kind` alone (a table without `kind`) from `d`:
            /// `None` for no such kind. Lets a file reader place an error at its key,
            /// which serde cannot do inside the internally tagged table.
            ///
            /// ```
            /// use nswrist_control::{ControllerSpec, SmcParams, names};
            /// let table = toml::de::Deserializer::parse("k1 = 10.0\nepsilon = 1e-4").unwrap();
            /// let spec = ControllerSpec::deserialize_params(names::HIERARCHICAL_SMC, table);
            /// let want = SmcParams { k1: 10.0, epsilon: 1e-4, ..SmcParams::default() };
            /// assert_eq!(spec.unwrap().unwrap(), ControllerSpec::HierarchicalSmc(want));
            /// // A misspelt key is refused by name; an unknown kind is no law.
            /// let table = toml::de::Deserializer::parse("k5 = 1.0").unwrap();
            /// let e = ControllerSpec::deserialize_params(names::HIERARCHICAL_SMC, table).unwrap();
            /// assert!(e.unwrap_err().to_string().contains("unknown field `k5`"));
            /// let table = toml::de::Deserializer::parse("k1 = 10.0").unwrap();
            /// assert!(ControllerSpec::deserialize_params("sliding", table).is_none());
            /// ```
            #[cfg(feature = "std")]
            pub fn deserialize_params<'de, D: serde::Deserializer<'de>>(
                kind: &str,
                d: D,
            ) -> Option<Result<Self, D::Error>> {
                $( if kind == $name {
                    return Some(<$params as serde::Deserialize>::deserialize(d).map(Self::$variant));
                } )*
                None
            }
        }

        impl<R: ChainReference> Controller for Law<R> {
            #[inline]
            fn control_chain(&mut self, t: f64, z: &ChainState) -> Result<ChainInput, ControlError> {
                match self { $( Self::$variant(c) => c.control_chain(t, z), )* }
            }

            #[inline]
            fn control_at(&mut self, t: f64, p: &ChartPoint) -> Result<ChainInput, ControlError> {
                match self { $( Self::$variant(c) => c.control_at(t, p), )* }
            }

            fn control(&mut self, t: f64, q: &Euler) -> Result<ChainInput, ControlError> {
                match self { $( Self::$variant(c) => c.control(t, q), )* }
            }

            fn continuous_states(&self) -> Option<usize> {
                match self { $( Self::$variant(c) => c.continuous_states(), )* }
            }

            fn control_continuous(&mut self, t: f64, p: &ChartPoint, w: LawStates<'_>) -> ControlResult {
                match self { $( Self::$variant(c) => c.control_continuous(t, p, w), )* }
            }

            fn is_started(&self) -> bool {
                match self { $( Self::$variant(c) => c.is_started(), )* }
            }

            fn start(&mut self, t0: f64, q0: &Euler) -> Result<(), ControlError> {
                match self { $( Self::$variant(c) => c.start(t0, q0), )* }
            }

            #[inline]
            fn status(&self) -> ControllerStatus {
                match self { $( Self::$variant(c) => c.status(), )* }
            }

            fn name(&self) -> &'static str {
                match self { $( Self::$variant(c) => c.name(), )* }
            }
        }
    };
}

laws! {
    /// The σ-process law (eqs. 19–20, corrected).
    Discontinuous(Discontinuous, DiscontinuousParams) = names::DISCONTINUOUS,
        build: |goal, p, ts, _reference| Discontinuous::new(goal, p, ts),
        bound: |_p| None;
    /// The hierarchical sliding-mode law (eqs. 21–24, the Theorem).
    HierarchicalSmc(HierarchicalSmc, SmcParams) = names::HIERARCHICAL_SMC,
        build: |goal, p, ts, _reference| HierarchicalSmc::new(goal, p, ts),
        bound: |p| Some(p.c.value());
    /// Sliding mode with a boundary layer (Remark 2).
    BoundaryLayerSmc(BoundaryLayerSmc, BoundaryLayerParams) = names::BOUNDARY_LAYER_SMC,
        build: |goal, p, ts, _reference| BoundaryLayerSmc::new(goal, p, ts),
        bound: |p| Some(p.gains.c.value());
    /// Multi-pass hierarchical sliding mode (beyond the paper).
    MultiPassSmc(MultiPassSmc, MultiPassParams) = names::MULTI_PASS_SMC,
        build: |goal, p, ts, _reference| MultiPassSmc::new(goal, p, ts),
        bound: |p| Some(p.gains.c.value());
    /// Tracking of a reference (Jiang–Nijmeijer backstepping with integral action); the
    /// reference carries its own goal and bound.
    Tracking(Tracking<R>, TrackingParams) = names::TRACKING,
        build: |_goal, p, ts, reference| match reference {
            Some(r) => Tracking::new(r, p, ts),
            None => Err(ControlError::MissingReference),
        },
        bound: |_p| None;
    /// The hierarchical sliding mode with the implicit discretization of sign(s).
    ImplicitSmc(ImplicitSmc, SmcParams) = names::IMPLICIT_SMC,
        build: |goal, p, ts, _reference| ImplicitSmc::new(goal, p, ts),
        bound: |p| Some(p.c.value());
    /// The hierarchical sliding mode with the super-twisting algorithm on each stage.
    SuperTwistingSmc(SuperTwistingSmc, SuperTwistingParams) = names::SUPER_TWISTING_SMC,
        build: |goal, p, ts, _reference| SuperTwistingSmc::new(goal, p, ts),
        bound: |p| Some(p.gains.c.value());
}
