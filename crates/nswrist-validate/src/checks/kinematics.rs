//! `kinematics`: IK then one FK step round trips, and the Jacobian N (eq. 11) against a
//! central difference of the inverse kinematics (eq. 5).

use nalgebra::{Rotation3, Vector2, Vector3};
use serde_json::json;

use nswrist_geometry::{Euler, GeometrySpec, Sig};
use nswrist_kinematics::{
    Estimator, EstimatorOptions, FkMethod, Jacobian, limb_lengths, orientation_error,
};

use super::regulation::{geometry_of, smc_params};
use crate::check::{AtMost, Check, angles};
use crate::stats::{FirstFailure, Repro, Stat, comment};
use crate::trial::{self, Stream};
use crate::{Config, Sabotage, Section, accumulator};

/// The largest orientation error after IK then one FK step, rad.
pub const FK_ROUND_TRIP: AtMost = AtMost(1e-10);
/// The largest relative error of N against the central difference.
pub const JACOBIAN_RELATIVE: AtMost = AtMost(1e-6);

/// The check.
#[derive(Clone, Copy, Debug)]
pub struct Kinematics;

accumulator! {
    /// IK/FK round trips and Jacobian errors.
    pub struct KinematicsAcc {
        /// Trials run.
        pub trials: u64,
        /// Angle between the FK estimate and the true pose after one step, rad.
        pub fk_error: Stat,
        /// max_i |ḋ_i(N) − ḋ_i(central difference)| / max(|ḋ|, 1e-3), relative.
        pub jacobian_error: Stat,
        /// Trials whose FK step was refused.
        pub fk_refused: u64,
        /// cond(D⁻¹N) at the drawn poses.
        pub condition: Stat,
        /// The first failing trial.
        pub first_failure: FirstFailure,
    }
}

impl Check for Kinematics {
    type Acc = KinematicsAcc;
    const NAME: &'static str = "kinematics";

    fn trials(&self, cfg: &Config) -> u64 {
        5 * cfg.samples
    }

    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> KinematicsAcc {
        let g = geometry_of(&cfg.base);
        let c = smc_params(&cfg.base).c.value();
        // The design workspace of the default geometry (design notes): |α|, |β| ≤ c, |γ| ≤ 1.
        let q0 = Euler::new(
            trial::symmetric(d, c),
            trial::symmetric(d, c),
            trial::symmetric(d, 1.0),
        );
        let r0 = q0.rotation();
        let axis = trial::uniform(d, 0.0, std::f64::consts::TAU);
        let angle = trial::uniform(d, 1e-5, 0.05);
        let phi = Vector3::new(axis.cos(), axis.sin(), 0.0) * angle;
        let r1 = Rotation3::new(phi) * r0;
        let mut acc = KinematicsAcc {
            trials: 1,
            ..KinematicsAcc::default()
        };
        let failed = match Estimator::new(g.clone(), r0, FkMethod::Screw, EstimatorOptions::default())
            .and_then(|mut e| e.update(&limb_lengths(&g, &r1)).map(|_| e))
        {
            Ok(e) => {
                let mut estimate = *e.rotation();
                if cfg.sabotaged(Sabotage::FkEstimateOff) {
                    estimate = Rotation3::new(Vector3::new(0.0, 0.0, 1e-8)) * estimate;
                }
                let err = orientation_error(&estimate, &r1);
                acc.fk_error.push(err);
                (!FK_ROUND_TRIP.admits(err))
                    .then(|| format!("FK error {} rad at {}", Sig(err), angles(q0.to_array())))
            }
            Err(e) => {
                acc.fk_refused += 1;
                Some(format!("FK refused at {}: {e}", angles(q0.to_array())))
            }
        };
        if let Some(why) = failed {
            let inputs = fk_inputs(cfg, index, &q0, &r1, &why);
            acc.first_failure.set_with(index, why, inputs);
        }
        // N against a central difference of eq. 5 along a horizontal ω.
        let w = Vector3::new(trial::symmetric(d, 1.0), trial::symmetric(d, 1.0), 0.0);
        let h = 1e-6;
        let jac = Jacobian::at(&g, &r0);
        let mut analytic = jac.limb_rates(&w);
        if cfg.sabotaged(Sabotage::JacobianScaled) {
            analytic *= 1.0 + 1e-5;
        }
        let plus = limb_lengths(&g, &(Rotation3::new(w * h) * r0));
        let minus = limb_lengths(&g, &(Rotation3::new(w * -h) * r0));
        let numeric: Vector2<f64> = (plus - minus) / (2.0 * h);
        let scale = analytic.amax().max(1e-3);
        acc.jacobian_error.push((analytic - numeric).amax() / scale);
        acc.condition.push(jac.condition());
        acc
    }

    fn judge(&self, k: &KinematicsAcc) -> Section {
        Section {
            name: Self::NAME,
            passed: k.trials > 0
                && k.fk_refused == 0
                && FK_ROUND_TRIP.admits(k.fk_error.max)
                && JACOBIAN_RELATIVE.admits(k.jacobian_error.max),
            judged: true,
            trials: k.trials,
            figures: json!({
                "fk_round_trip_error": k.fk_error.to_json(),
                "jacobian_relative_error": k.jacobian_error.to_json(),
                "fk_refused": k.fk_refused,
                "condition_D_inv_N": k.condition.to_json(),
            }),
            thresholds: vec![
                format!("IK then one FK step recovers the pose to <= {FK_ROUND_TRIP} rad"),
                format!(
                    "N agrees with a central difference of IK to <= {JACOBIAN_RELATIVE} (relative)"
                ),
                "no FK step refused".into(),
            ],
            ..Section::failure(&k.first_failure)
        }
    }
}

/// The `nswrist fk` run that repeats a failed trial: the limb readings at `q0` and at
/// `r1` (true lengths minus the geometry's offsets) as a CSV, and the command that
/// integrates them by the screw method from `q0`; with the base scenario's geometry as a
/// file when it has one.
fn fk_inputs(cfg: &Config, index: u64, q0: &Euler, r1: &Rotation3<f64>, why: &str) -> Repro {
    let g = geometry_of(&cfg.base);
    let name = format!("{}-trial-{index}", Kinematics::NAME);
    let reading = |r: &Rotation3<f64>| {
        let d = limb_lengths(&g, r);
        let o = g.length_offsets();
        format!("{},{}", d[0] - o[0], d[1] - o[1])
    };
    let expected = Euler::from_rotation(r1).map_or_else(|e| e.to_string(), |q| angles(q.to_array()));
    let mut text = format!(
        "{}# the check requires the estimate after one step within {FK_ROUND_TRIP} rad of {expected}\n",
        comment(&format!("{} trial {index}: {why}", Kinematics::NAME))
    );
    let mut geometry_flag = String::new();
    if cfg.base.geometry.is_some() {
        let spec = GeometrySpec::from(g.clone());
        let rows = |v: &[[f64; 3]; 2]| {
            format!("[[{}, {}, {}], [{}, {}, {}]]", v[0][0], v[0][1], v[0][2], v[1][0], v[1][1], v[1][2])
        };
        text.push_str(&format!(
            "cat > {name}-geometry.toml <<'EOF'\nbase_joints = {}\nplatform_joints = {}\nlength_offsets = [{}, {}]\nEOF\n",
            rows(&spec.base_joints),
            rows(&spec.platform_joints),
            spec.length_offsets[0],
            spec.length_offsets[1]
        ));
        geometry_flag = format!(" --geometry {name}-geometry.toml");
    }
    let [a, b, c] = q0.to_array();
    text.push_str(&format!(
        "cat > {name}.csv <<'EOF'\nt,d1,d2\n0,{}\n0.001,{}\nEOF\nnswrist fk --initial={a},{b},{c} --lengths {name}.csv --method screw{geometry_flag}\n",
        reading(&q0.rotation()),
        reading(r1)
    ));
    Repro::Inputs(text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nswrist_geometry::Geometry;

    #[test]
    fn the_fk_inputs_hold_the_two_readings_and_the_command() {
        let cfg = Config::new(1, 1).unwrap();
        let q0 = Euler::new(0.3, -0.2, 0.5);
        let r1 = Rotation3::new(Vector3::new(0.01, -0.02, 0.0)) * q0.rotation();
        let Repro::Inputs(text) = fk_inputs(&cfg, 4, &q0, &r1, "why") else {
            panic!("not inputs");
        };
        println!("{text}");
        let g = Geometry::default();
        let row = |r: &Rotation3<f64>| {
            let d = limb_lengths(&g, r);
            format!("{},{}", d[0], d[1])
        };
        assert!(text.starts_with("# kinematics trial 4: why\n"), "{text}");
        assert!(text.contains(&format!("\nt,d1,d2\n0,{}\n0.001,{}\nEOF\n", row(&q0.rotation()), row(&r1))), "{text}");
        assert!(
            text.ends_with("nswrist fk --initial=0.3,-0.2,0.5 --lengths kinematics-trial-4.csv --method screw\n"),
            "{text}"
        );
        // A base scenario with its own geometry passes it as a file.
        let mut with_geometry = cfg.clone();
        with_geometry.base.geometry = Some(g);
        let Repro::Inputs(text) = fk_inputs(&with_geometry, 4, &q0, &r1, "why") else {
            panic!("not inputs");
        };
        assert!(text.contains("cat > kinematics-trial-4-geometry.toml <<'EOF'\nbase_joints = [["), "{text}");
        assert!(text.ends_with(" --geometry kinematics-trial-4-geometry.toml\n"), "{text}");
    }
}

#[cfg(test)]
mod fault_tests {
    use super::*;
    use crate::Sabotage;
    use crate::checks::fails_under;

    /// An FK estimate 1e-8 rad off (100× the round-trip bound) or a Jacobian 1e-5 off
    /// (10× the relative bound) fails the check, which passes without them.
    #[test]
    fn a_wrong_fk_or_jacobian_fails_kinematics() {
        let cfg = Config::new(4, 1).unwrap();
        fails_under(Kinematics::NAME, &cfg, Sabotage::JacobianScaled);
        let bad = fails_under(Kinematics::NAME, &cfg, Sabotage::FkEstimateOff);
        assert!(bad.first_failure.unwrap().contains("FK error 1e-08 rad"));
    }
}
