//! The simulator's use of the core crates' shared pieces: controller names, the FK method
//! in scenario files.
#![allow(clippy::unwrap_used)]

use nswrist_control::{Controller, names};
use nswrist_kinematics::FkMethod;
use nswrist_sim::{BUILTIN, ControllerSpec, Scenario};

/// serde's `kind` tag, the simulator's `kind()` and the controllers' `name()` agree.
#[test]
fn controller_kinds_are_the_control_crate_names() {
    let mut seen = Vec::new();
    for &nswrist_sim::Builtin { name, .. } in BUILTIN {
        let s = Scenario::builtin(name).unwrap();
        let text = s.to_toml_string().unwrap();
        let table: toml::Table = toml::from_str(&text).unwrap();
        let tag = table["controller"]["kind"].as_str().unwrap().to_string();
        assert_eq!(tag, s.controller.kind(), "{name}");
        let controller = nswrist_sim::build_controller(&s).unwrap();
        assert_eq!(controller.name(), s.controller.kind(), "{name}");
        seen.push(tag);
    }
    for name in names::ALL {
        assert!(seen.iter().any(|s| s == name), "no built-in uses {name}");
    }
    // A kind that is no controller is refused by name.
    let text = BUILTIN[0].toml.replace("hierarchical-smc", "sliding");
    let e = Scenario::from_toml_str(&text, "bad.toml", &[]).unwrap_err();
    assert!(e.to_string().contains("sliding"), "{e}");
    let _ = ControllerSpec::Tracking(Default::default()).kind();
}

#[test]
fn sensor_fk_is_the_kinematics_method_or_the_filter() {
    let text = BUILTIN.iter().find(|b| b.name == "robot-smc").unwrap().toml;
    for m in FkMethod::ALL {
        let s = Scenario::from_toml_str(text, "robot", &[("sensor.fk".into(), m.name().into())])
            .unwrap();
        assert_eq!(s.sensor.fk.fk_method(), Some(m));
        assert_eq!(s.sensor.fk, m.into());
        let back = Scenario::from_toml_str(&s.to_toml_string().unwrap(), "back", &[]).unwrap();
        assert_eq!(back.sensor.fk, m.into());
    }
    let s = Scenario::from_toml_str(text, "robot", &[("sensor.fk".into(), "predictive".into())])
        .unwrap();
    assert_eq!(s.sensor.fk, nswrist_sim::EstimatorKind::Predictive);
    assert_eq!(s.sensor.fk.fk_method(), None);
    let e = Scenario::from_toml_str(text, "robot", &[("sensor.fk".into(), "euler".into())])
        .unwrap_err();
    assert!(e.to_string().contains("euler"), "{e}");
}

/// A scenario's `[geometry]` goes through the geometry file's count checks.
#[test]
fn scenario_geometry_with_three_joints_is_refused_by_key() {
    let text = BUILTIN.iter().find(|b| b.name == "robot-smc").unwrap().toml;
    let g = nswrist_sim::geometry_to_toml_string(&nswrist_geometry::Geometry::default());
    let ok = format!("{text}\n[geometry]\n{g}");
    assert!(Scenario::from_toml_str(&ok, "ok.toml", &[]).is_ok());
    let three = g.replacen("]]", "], [0.1, 0.1, -0.3]]", 1);
    let e = Scenario::from_toml_str(&format!("{text}\n[geometry]\n{three}"), "bad.toml", &[])
        .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("base_joints") && msg.contains("found 3"),
        "{msg}"
    );
}

/// Without the predictive filter an `[estimator]` key is refused unless it repeats the
/// filter's default (as the six defaults in scenarios written by earlier versions do).
#[test]
fn estimator_keys_without_the_filter_are_refused_unless_defaults() {
    let text = BUILTIN.iter().find(|b| b.name == "robot-smc").unwrap().toml;
    let set = |pairs: &[(&str, &str)]| -> Vec<(String, String)> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    };
    let old_file = format!(
        "{text}\n[estimator]\nrate_std = 0.001\nbias_std = 0.2\nbias_rate = 1.0\ngate = 13.8\nmax_rejections = 3\nlost_bound = 0.05\n"
    );
    let old = Scenario::from_toml_str(&old_file, "old.toml", &[]).unwrap();
    assert_eq!(old.check_unused_keys(), Ok(()));
    for (key, value) in [("estimator.gate", "20.0"), ("estimator.sensor_delay", "2")] {
        let s = Scenario::from_toml_str(text, "robot", &set(&[(key, value)])).unwrap();
        let e = s.check_unused_keys().unwrap_err();
        assert_eq!(e.key().as_deref(), Some(key), "{e}");
    }
    let predictive = set(&[("sensor.fk", "predictive"), ("estimator.gate", "20.0")]);
    let s = Scenario::from_toml_str(text, "robot", &predictive).unwrap();
    assert_eq!(s.check_unused_keys(), Ok(()));
    assert_eq!(s.estimator.gate, Some(20.0));
}
