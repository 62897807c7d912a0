//! `integrator = "exact"` against RK4 at 256 substeps over every built-in chain scenario:
//! sample by sample for the smooth laws, by their summaries for the sign-switching ones.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{BUILTIN, PlantKind, RunSummary, Scenario, Simulation, Trace};

fn run(text: &str, name: &str, overrides: &[(&str, &str)]) -> (RunSummary, Trace) {
    let overrides: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let scenario = Scenario::from_toml_str(text, name, &overrides).unwrap();
    Simulation::new(&scenario, nswrist_sim::Record::Trace)
        .unwrap()
        .run()
}

/// The controller's ε (sliding-mode laws), from the scenario's own table.
fn epsilon(s: &Scenario) -> Option<f64> {
    let value = toml::Value::try_from(s.controller).unwrap();
    value.get("epsilon").and_then(toml::Value::as_float)
}

#[test]
fn exact_agrees_with_rk4_at_256_substeps_on_every_chain_scenario() {
    let mut smooth = 0;
    let mut switching = 0;
    for &nswrist_sim::Builtin {
        name, toml: text, ..
    } in BUILTIN
    {
        let scenario = Scenario::from_toml_str(text, name, &[]).unwrap();
        if scenario.plant != PlantKind::Chain {
            continue;
        }
        let ts = scenario.sample_time;
        let (exact, exact_trace) = run(text, name, &[("integrator", "\"exact\"")]);
        let (rk4, rk4_trace) = run(
            text,
            name,
            &[("integrator", "\"rk4\""), ("substeps", "256")],
        );
        assert_eq!(exact_trace.rows.len(), rk4_trace.rows.len(), "{name}");
        let kind = scenario.controller.kind();
        if matches!(
            kind,
            "hierarchical-smc" | "multi-pass-smc" | "super-twisting-smc"
        ) {
            // A round-off difference may flip one sign decision (the super-twisting
            // integral steps by −κ·Ts·sign(s)): compare the summaries.
            switching += 1;
            let band = 2.0 * epsilon(&scenario).unwrap();
            let (a, b) = (exact.metrics.time_to_converge, rk4.metrics.time_to_converge);
            match (a, b) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() <= ts * (1.0 + 1e-9), "{name}: {a} vs {b}")
                }
                _ => assert_eq!(a, b, "{name}"),
            }
            for i in 0..3 {
                let (a, b) = (exact.final_state.error[i], rk4.final_state.error[i]);
                assert!(
                    (a - b).abs() <= band,
                    "{name} error {i}: {a:e} vs {b:e} (band {band:e})"
                );
            }
            assert_eq!(exact.stop_reason, rk4.stop_reason, "{name}");
            eprintln!(
                "{name} ({kind}): time to converge {a:?} vs {b:?}, final errors {:?} vs {:?}",
                exact.final_state.error, rk4.final_state.error
            );
        } else {
            smooth += 1;
            let mut worst = 0.0f64;
            for (a, b) in exact_trace.rows.iter().zip(&rk4_trace.rows) {
                assert_eq!(a.t, b.t);
                for i in 0..3 {
                    worst = worst.max((a.euler[i] - b.euler[i]).abs());
                }
            }
            assert!(worst <= 1e-12, "{name} ({kind}): {worst:e} rad");
            eprintln!("{name} ({kind}): largest difference {worst:e} rad");
            assert_eq!(exact.metrics.stages, rk4.metrics.stages, "{name}");
        }
    }
    // Every smooth law and both sign laws are covered by the built-in set.
    assert!(
        smooth >= 4 && switching >= 3,
        "{smooth} smooth, {switching} switching"
    );
}

/// The random disturbance (a sum of sinusoids, evaluated continuously like on the RK4
/// path) and a constant one go through the same closed forms.
#[test]
fn every_disturbance_kind_agrees_with_rk4() {
    let text = BUILTIN
        .iter()
        .find(|b| b.name == "paper-discontinuous")
        .unwrap()
        .toml;
    for kind in ["none", "sine", "constant", "random"] {
        let set = [("disturbance.kind", kind)];
        let mut exact_set = set.to_vec();
        exact_set.push(("integrator", "exact"));
        let (_, a) = run(text, "paper-discontinuous", &exact_set);
        let (_, b) = run(
            text,
            "paper-discontinuous",
            &[
                ("disturbance.kind", kind),
                ("integrator", "rk4"),
                ("substeps", "256"),
            ],
        );
        let worst = a
            .rows
            .iter()
            .zip(&b.rows)
            .flat_map(|(a, b)| (0..3).map(move |i| (a.euler[i] - b.euler[i]).abs()))
            .fold(0.0, f64::max);
        assert!(worst <= 1e-12, "{kind}: {worst:e}");
    }
}

#[test]
fn the_robot_plant_refuses_exact_by_key() {
    let text = BUILTIN.iter().find(|b| b.name == "robot-smc").unwrap().toml;
    let overrides = vec![("integrator".to_string(), "exact".to_string())];
    let (scenario, source) = Scenario::parse(text, "robot-smc", &overrides).unwrap();
    let e = Simulation::new(&scenario, nswrist_sim::Record::Summary)
        .map_err(|e| source.locate(e))
        .unwrap_err();
    let message = e.to_string();
    assert!(message.contains("integrator"), "{message}");
    assert!(message.contains("rk4"), "{message}");
    // Resolved defaults: exact on the chain plant, rk4 on the robot plant.
    let sim = Simulation::new(
        &Scenario::from_toml_str(text, "robot-smc", &[]).unwrap(),
        nswrist_sim::Record::Summary,
    )
    .unwrap();
    assert_eq!(
        sim.resolved_scenario().integrator,
        Some(nswrist_sim::Integrator::Rk4)
    );
    let chain = Scenario::builtin("paper-smc").unwrap();
    let sim = Simulation::new(&chain, nswrist_sim::Record::Summary).unwrap();
    assert_eq!(
        sim.resolved_scenario().integrator,
        Some(nswrist_sim::Integrator::Exact)
    );
}

/// The sin β, cos β that the exact flow carries from sample to sample are recomputed
/// exactly every `TRIG_RESYNC` samples (then the same bits as `sin_cos`), stay within a
/// few dozen ulp in between, and the point of another β is always computed afresh.
#[test]
fn the_carried_sin_and_cos_of_beta_resynchronise() {
    use nswrist_sim::{ChainPlant, Disturbance, DisturbanceSpec, ExactHold, TRIG_RESYNC};
    let d = Disturbance::new(&DisturbanceSpec::Sine {
        amplitude: 0.2,
        frequency: 1.0,
        phase: 0.0,
    })
    .unwrap();
    let mut hold = ExactHold::new(1e-3, &d).unwrap();
    let mut plant = ChainPlant {
        q: nswrist_geometry::Euler::new(1.0, 0.5, 0.1),
    };
    let (mut exact_hits, mut worst) = (0, 0.0f64);
    for k in 0..10 * TRIG_RESYNC as u64 {
        let p = hold.point(&plant.q).unwrap();
        let (s, c) = plant.q.beta.sin_cos();
        if p.sin_beta() == s && p.cos_beta() == c {
            exact_hits += 1;
        }
        if k % u64::from(TRIG_RESYNC) == 0 {
            assert_eq!((p.sin_beta(), p.cos_beta()), (s, c), "k {k}");
        }
        worst = worst
            .max((p.sin_beta() - s).abs())
            .max((p.cos_beta() - c).abs());
        let v = [-0.3 * plant.q.alpha, (2e-3 * k as f64).cos() - plant.q.beta];
        plant.advance_exact_at(&mut hold, &p, k, v);
    }
    assert!(worst < 64.0 * f64::EPSILON, "{worst:e}");
    assert!(exact_hits >= 10, "{exact_hits}");
    // A β the flow did not produce gets its own sin_cos.
    let other = nswrist_geometry::Euler::new(0.0, 0.25, 0.0);
    let p = hold.point(&other).unwrap();
    assert_eq!((p.sin_beta(), p.cos_beta()), 0.25f64.sin_cos());
}
