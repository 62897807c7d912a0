//! Every key a scenario file (or `--set`) takes, with its unit, default and range:
//! what `nswrist scenarios --keys` prints. A test holds this list equal to the keys the
//! file format really has.

/// One scenario key.
///
/// ```
/// use nswrist_sim::{ConvergenceSpec, KEYS};
/// let doc = |key: &str| KEYS.iter().find(|k| k.key == key).unwrap();
/// assert_eq!((doc("sample_time").unit, doc("sample_time").default), ("s", "required"));
/// // The documented defaults are the ones the file format uses.
/// let defaults = ConvergenceSpec::default();
/// assert_eq!(doc("convergence.tolerance").default.parse(), Ok(defaults.tolerance));
/// assert_eq!(doc("convergence.hold").default.parse(), Ok(defaults.hold));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KeyDoc {
    /// The dotted key, e.g. `controller.k1`.
    pub key: &'static str,
    /// Its unit (`-` when it has none).
    pub unit: &'static str,
    /// Its default (`required` when it has none).
    pub default: &'static str,
    /// The values accepted.
    pub range: &'static str,
    /// What it does, and which kinds read it.
    pub about: &'static str,
}

const fn key(
    key: &'static str,
    unit: &'static str,
    default: &'static str,
    range: &'static str,
    about: &'static str,
) -> KeyDoc {
    KeyDoc {
        key,
        unit,
        default,
        range,
        about,
    }
}

/// Every scenario key, table by table.
pub const KEYS: &[KeyDoc] = &[
    key(
        "name",
        "-",
        "required",
        "1-64 of A-Z a-z 0-9 . _ -, not starting with a dot",
        "Name of the run; the default output folder is out/<name>/",
    ),
    key(
        "duration",
        "s",
        "required",
        "> 0, at most 1e8 samples",
        "Length of the run",
    ),
    key(
        "sample_time",
        "s",
        "required",
        "> 0",
        "Sample period Ts of the controller",
    ),
    key(
        "substeps",
        "-",
        "4",
        "1 to 256 (chain), 1 to 64 (robot)",
        "RK4 steps of the plant per sample; read only with integrator = rk4",
    ),
    key(
        "integrator",
        "-",
        "exact (chain), rk4 (robot)",
        "exact | rk4 (robot: rk4 only)",
        "Between samples: the held-input flow in closed form with Gauss-Legendre on gamma (to round-off), or RK4",
    ),
    key(
        "mode",
        "-",
        "sampled",
        "sampled | continuous (chain plant, discontinuous law)",
        "Sampled-data loop, or the controller inside the ODE (adaptive Dormand-Prince 8(5,3), dense output on the sample grid)",
    ),
    key(
        "ode.rtol",
        "-",
        "1e-9",
        "> 0",
        "mode = continuous: relative tolerance per step",
    ),
    key(
        "ode.atol",
        "rad",
        "1e-12",
        "> 0",
        "mode = continuous: absolute tolerance per step",
    ),
    key(
        "plant",
        "-",
        "chain",
        "chain | robot",
        "The paper's model, or limb actuators, length sensors and sensorless FK",
    ),
    key(
        "workspace_bound",
        "rad",
        "controller.c",
        "(0, pi/2)",
        "|alpha|, |beta| above it end the run (default: the controller's or plan's c, else 1.5)",
    ),
    key(
        "initial.euler",
        "rad",
        "required",
        "finite, inside the workspace",
        "Start (alpha, beta, gamma)",
    ),
    key(
        "goal.euler",
        "rad",
        "[0, 0, 0]",
        "finite, inside the workspace",
        "Goal (alpha, beta, gamma)",
    ),
    key(
        "controller.kind",
        "-",
        "required",
        "discontinuous | hierarchical-smc | multi-pass-smc | boundary-layer-smc | tracking | implicit-smc | super-twisting-smc",
        "The control law; --set switches to its defaults",
    ),
    key(
        "controller.k",
        "1/s",
        "0.5",
        "> 0",
        "discontinuous: gain of u1 = -k e1 (eq. 19)",
    ),
    key(
        "controller.poles",
        "1/s",
        "[-1, -2]",
        "negative, real, distinct",
        "discontinuous: poles of the (w2, w3) loop (eq. 20, corrected)",
    ),
    key(
        "controller.c",
        "rad",
        "1",
        "(0, pi/2)",
        "sliding-mode laws: workspace bound |alpha|, |beta| <= c (eq. 21)",
    ),
    key(
        "controller.z2_star",
        "-",
        "0.2",
        "|z2*| <= sin c, or \"auto\"",
        "sliding-mode laws: level of sin(beta) during S2 (multi-pass: its cap)",
    ),
    key(
        "controller.k1",
        "1/s",
        "20 (tracking 5)",
        "> 0",
        "sliding-mode laws: S2 gain of u1 = -k1 z2* e3; tracking: gain of u1",
    ),
    key(
        "controller.k2",
        "1/s",
        "2 (tracking 60)",
        "> 0",
        "sliding-mode laws: S4 gain of u1 = -k2 e1; tracking: gain of the surface s",
    ),
    key(
        "controller.k3",
        "1/s (tracking s)",
        "1 (tracking 20)",
        "> 0; sliding modes: above the disturbance bound",
        "sliding-mode laws: switching gain of u2 in S1-S2; tracking: backstepping gain",
    ),
    key(
        "controller.k4",
        "1/s",
        "1",
        "> 0, above the disturbance bound",
        "sliding-mode laws: switching gain of u2 in S3-S4",
    ),
    key(
        "controller.epsilon",
        "rad",
        "0.001",
        "> 0",
        "sliding-mode laws: the |e3| < epsilon band that ends S2",
    ),
    key(
        "controller.phi",
        "-",
        "0.01",
        "> 0",
        "boundary-layer-smc: width of sat(s/phi) (Remark 2)",
    ),
    key(
        "controller.margin",
        "rad",
        "0.05",
        "(0, c)",
        "multi-pass-smc: room kept inside c by the sweeps",
    ),
    key(
        "controller.disturbance_bound",
        "rad/s",
        "0.2",
        "(0, min(k3, k4))",
        "super-twisting-smc: the bound D of |d(t)| its gains are chosen for",
    ),
    key(
        "controller.disturbance_rate_bound",
        "rad/s^2",
        "0.2",
        ">= 0",
        "super-twisting-smc: the bound of |d'(t)|; L = rate + D (k tan c + D sin c), kappa = 2L, lambda = sqrt(12 L)",
    ),
    key(
        "controller.ki",
        "1/s^2",
        "900",
        ">= 0",
        "tracking: integral gain on s",
    ),
    key(
        "controller.integral_limit",
        "1/s",
        "1",
        "> 0",
        "tracking: bound on |ki * integral of s| (anti-windup)",
    ),
    key(
        "plan.duration",
        "s",
        "required",
        "> 0, at least the shortest feasible",
        "tracking: duration of the planned motion",
    ),
    key(
        "plan.c",
        "rad",
        "1",
        "(0, pi/2)",
        "tracking: workspace bound of the plan",
    ),
    key(
        "plan.v1_max",
        "rad/s",
        "1",
        "> 0",
        "tracking: limit on |v1| along the plan",
    ),
    key(
        "plan.v2_max",
        "rad/s",
        "1",
        "> 0",
        "tracking: limit on |v2| along the plan",
    ),
    key(
        "plan.margin",
        "rad",
        "0.01",
        "[0, c)",
        "tracking: room kept inside c for the tracking error",
    ),
    key(
        "plan.a1_max",
        "rad/s^2",
        "10",
        "> 0",
        "tracking: limit on |dv1/dt| along the plan",
    ),
    key(
        "plan.a2_max",
        "rad/s^2",
        "10",
        "> 0",
        "tracking: limit on |dv2/dt| along the plan",
    ),
    key(
        "plan.objective",
        "-",
        "feasible",
        "feasible | energy | time",
        "tracking: the fixed-family plan, the least-energy one for plan.duration, or the least-time one",
    ),
    key(
        "disturbance.kind",
        "-",
        "none",
        "none | sine | constant | random",
        "Disturbance on v2 (beta' = v2 + d(t)); --set switches to its defaults",
    ),
    key(
        "disturbance.amplitude",
        "rad/s",
        "0.2",
        ">= 0",
        "sine, random: bound on |d(t)|",
    ),
    key(
        "disturbance.frequency",
        "rad/s",
        "1",
        "finite",
        "sine: angular frequency of d(t) = amplitude sin(frequency t + phase)",
    ),
    key("disturbance.phase", "rad", "0", "finite", "sine: phase"),
    key(
        "disturbance.value",
        "rad/s",
        "0.2",
        "finite",
        "constant: d(t) = value",
    ),
    key(
        "disturbance.bandwidth",
        "rad/s",
        "5",
        "> 0",
        "random: highest angular frequency of the sum of sinusoids",
    ),
    key(
        "disturbance.seed",
        "-",
        "0",
        "0 to 2^64 - 1",
        "random: seed of the signal",
    ),
    key(
        "convergence.tolerance",
        "rad",
        "0.01",
        "> 0",
        "Band of time_to_converge and of the stop rule: every |error| below it",
    ),
    key(
        "convergence.hold",
        "s",
        "1",
        ">= 0",
        "How long inside the band before the stop rule ends the run",
    ),
    key(
        "convergence.stop",
        "-",
        "false",
        "true | false",
        "End the run once converged",
    ),
    key(
        "convergence.steady_window",
        "s",
        "none",
        "> 0 (sampled mode)",
        "The summary's steady figures (max error, max |e2|, variation and sign changes of v1, v2 per second) over the last this many seconds",
    ),
    key(
        "geometry.base_joints",
        "m",
        "default layout",
        "two points, finite, apart",
        "Base joints A1, A2 (base frame); exactly two",
    ),
    key(
        "geometry.platform_joints",
        "m",
        "default layout",
        "two points, finite, apart",
        "Platform joints B1, B2 (platform frame); exactly two",
    ),
    key(
        "geometry.length_offsets",
        "m",
        "[0, 0]",
        "|offset| below the bound",
        "Encoder zero offsets: reading = true length - offset",
    ),
    key(
        "true_geometry.base_joints",
        "m",
        "= geometry",
        "as geometry",
        "robot: the wrist as built, which only the plant sees",
    ),
    key(
        "true_geometry.platform_joints",
        "m",
        "= geometry",
        "as geometry",
        "robot: the wrist as built",
    ),
    key(
        "true_geometry.length_offsets",
        "m",
        "= geometry",
        "as geometry",
        "robot: the encoders as built",
    ),
    key(
        "sensor.fk",
        "-",
        "magnus",
        "screw | magnus | predictive",
        "The estimator: incremental forward kinematics (eqs. 6-7), or the predictive filter ([estimator])",
    ),
    key(
        "sensor.quantization",
        "m",
        "0",
        ">= 0, finite",
        "Resolution of the length readings (0: none); checked on every plant",
    ),
    key(
        "sensor.noise_std",
        "m",
        "0",
        ">= 0, finite",
        "Standard deviation of Gaussian reading noise; checked on every plant",
    ),
    key(
        "sensor.seed",
        "-",
        "0",
        "0 to 2^64 - 1",
        "Seed of the noise stream",
    ),
    key(
        "actuator.stroke",
        "m",
        "[0.15, 0.6]",
        "[min, max], 0 < min < max",
        "Limb stroke; checked on every plant",
    ),
    key(
        "actuator.max_speed",
        "m/s",
        "1",
        "> 0",
        "Limb speed limit; checked on every plant",
    ),
    key(
        "actuator.command",
        "-",
        "secant",
        "secant | tangent",
        "Limb-rate command: the secant over one sample, or the tangent (\"exact\" and \"jacobian\" are read as aliases)",
    ),
    key(
        "actuator.lag",
        "s",
        "0",
        ">= 0, finite",
        "robot: time constant of the first-order lag from commanded to actual limb rate (0: none), exact over a sample",
    ),
    key(
        "actuator.delay",
        "samples",
        "0",
        "0 to 32",
        "robot: samples between a rate command and its effect",
    ),
    key(
        "actuator.rate_limit",
        "m/s^2",
        "0",
        ">= 0, finite",
        "robot: largest change of the commanded limb rate (0: none)",
    ),
    key(
        "actuator.guard",
        "m",
        "0",
        ">= 0, finite",
        "robot: drive-fault guard tolerance (0: off); a sample whose readings stray more than this from the drives' travel, across the disturbance's direction, holds the other limb",
    ),
    key(
        "actuator.guard_after",
        "samples",
        "2",
        "1 to 1000",
        "robot: samples in a row over actuator.guard, each explained by the same limb at rest, before the guard holds the drives",
    ),
    key(
        "sensor.delay",
        "samples",
        "0",
        "0 to 32",
        "robot: how many samples old the readings are when they arrive",
    ),
    key(
        "sensor.dropout",
        "-",
        "0",
        "[0, 1)",
        "robot: probability that a burst of missing readings (NaN) starts at a sample",
    ),
    key(
        "sensor.dropout_burst",
        "samples",
        "1",
        "1 to 1000",
        "robot: samples in each burst of missing readings",
    ),
    key(
        "sensor.outlier_rate",
        "-",
        "0",
        "[0, 1]",
        "robot: probability that a sample's reading of one random limb is an outlier",
    ),
    key(
        "sensor.outlier_size",
        "m",
        "0.001",
        ">= 0, finite",
        "robot: size of an outlier, added with a random sign",
    ),
    key(
        "fault.stuck_limb",
        "-",
        "0",
        "0 (none), 1, 2",
        "robot: the limb whose rate is zero from fault.stuck_from to fault.stuck_until",
    ),
    key(
        "fault.stuck_from",
        "s",
        "0",
        ">= 0, finite",
        "robot: when the limb sticks",
    ),
    key(
        "fault.stuck_until",
        "s",
        "0",
        ">= fault.stuck_from, finite",
        "robot: when the stuck limb moves again",
    ),
    key(
        "fault.frozen_encoder",
        "-",
        "0",
        "0 (none), 1, 2",
        "robot: the encoder that keeps its reading from fault.frozen_from to fault.frozen_until",
    ),
    key(
        "fault.frozen_from",
        "s",
        "0",
        ">= 0, finite",
        "robot: when the encoder freezes",
    ),
    key(
        "fault.frozen_until",
        "s",
        "0",
        ">= fault.frozen_from, finite",
        "robot: when the frozen encoder reads again",
    ),
    key(
        "fault.outlier_limb",
        "-",
        "0",
        "0 (none), 1, 2",
        "robot: the encoder that reads one outlier of sensor.outlier_size at fault.outlier_at",
    ),
    key(
        "fault.outlier_at",
        "s",
        "0",
        ">= 0, finite",
        "robot: when that outlier is read (the first sample at or after it)",
    ),
    key(
        "estimator.length_std",
        "m",
        "sqrt(noise_std^2 + quantization^2/12), at least 1e-9",
        "> 0, finite",
        "predictive: standard deviation of a length reading (the filter's R)",
    ),
    key(
        "estimator.rate_std",
        "rad/s",
        "0.001",
        ">= 0, finite",
        "predictive: white horizontal angular velocity neither the commands nor the bias explain (process noise)",
    ),
    key(
        "estimator.bias_std",
        "rad/s",
        "0.2",
        ">= 0, finite",
        "predictive: standard deviation of the horizontal rate bias at the start (the disturbance's bound)",
    ),
    key(
        "estimator.bias_rate",
        "rad/s^2",
        "1",
        ">= 0, finite",
        "predictive: how fast the bias may change (random walk)",
    ),
    key(
        "estimator.gate",
        "-",
        "13.8",
        "> 0, finite",
        "predictive: chi-square (2 dof) of the innovation above which readings are refused as outliers",
    ),
    key(
        "estimator.max_rejections",
        "-",
        "3",
        "1 to 1000",
        "predictive: refusals in a row after which readings are taken anyway, uncertainty widened (re-acquisition)",
    ),
    key(
        "estimator.lost_bound",
        "rad",
        "0.05",
        "(0, 1]",
        "predictive: predicted standard deviation beyond which the estimate is lost and zero rates commanded",
    ),
    key(
        "estimator.sensor_delay",
        "samples",
        "sensor.delay",
        "0 to 32",
        "predictive: the readings' delay the filter predicts through",
    ),
    key(
        "estimator.actuator_lag",
        "s",
        "actuator.lag",
        ">= 0, finite",
        "predictive: the drives' lag the filter predicts with",
    ),
    key(
        "estimator.actuator_delay",
        "samples",
        "actuator.delay",
        "0 to 32",
        "predictive: the drives' delay the filter predicts through (the controller reads the pose where its command takes effect)",
    ),
    key(
        "estimator.actuator_rate_limit",
        "m/s^2",
        "actuator.rate_limit",
        ">= 0, finite",
        "predictive: the drives' rate limit the filter predicts with",
    ),
];

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use super::KEYS;
    use crate::{BUILTIN, ControllerSpec, DisturbanceSpec, Scenario, Simulation};

    fn leaves(prefix: &str, value: &toml::Value, out: &mut BTreeSet<String>) {
        match value {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    leaves(&key, v, out);
                }
            }
            _ => {
                out.insert(prefix.to_string());
            }
        }
    }

    /// Every key the file format writes, over every built-in scenario and every kind.
    fn format_keys() -> BTreeSet<String> {
        let mut out = BTreeSet::new();
        let mut add = |s: &Scenario| {
            let mut resolved = Simulation::new(s, crate::Record::Summary)
                .map_or_else(|_| s.clone(), |sim| sim.resolved_scenario().clone());
            // The optional keys, which are written only when set.
            resolved.workspace_bound = Some(1.0);
            resolved.convergence.steady_window = Some(5.0);
            resolved.geometry = resolved
                .geometry
                .map(|g| g.with_length_offsets([1e-3, -1e-3]).unwrap());
            resolved.true_geometry = resolved.geometry.clone();
            resolved.estimator =
                crate::resolve_estimator(&resolved.estimator, &resolved.sensor, &resolved.actuator);
            let value: toml::Value = toml::Value::try_from(&resolved).unwrap();
            leaves("", &value, &mut out);
        };
        for &crate::Builtin { toml: text, .. } in BUILTIN {
            let base = Scenario::from_toml_str(text, "builtin", &[]).unwrap();
            add(&base);
            for kind in ControllerSpec::KINDS {
                let mut s = base.clone();
                s.controller = ControllerSpec::default_for(kind).unwrap();
                add(&s);
            }
            for kind in DisturbanceSpec::KINDS {
                let mut s = base.clone();
                s.disturbance = DisturbanceSpec::default_for(kind).unwrap();
                add(&s);
            }
        }
        out
    }

    #[test]
    fn the_list_is_the_format() {
        let documented: BTreeSet<String> = KEYS.iter().map(|k| k.key.to_string()).collect();
        assert_eq!(documented.len(), KEYS.len(), "a key is listed twice");
        let real = format_keys();
        let missing: Vec<_> = real.difference(&documented).collect();
        let extra: Vec<_> = documented.difference(&real).collect();
        assert!(missing.is_empty(), "keys not documented: {missing:?}");
        assert!(
            extra.is_empty(),
            "documented keys that do not exist: {extra:?}"
        );
    }
}
