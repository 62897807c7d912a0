//! The plants and the loop against closed forms and against each other.
#![allow(clippy::unwrap_used)]

use nalgebra::Vector2;
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::Jacobian;
use nswrist_model::{EulerInput, angular_velocity};
use nswrist_sim::{ChainPlant, Disturbance, DisturbanceSpec, RobotPlant};

fn no_disturbance() -> Disturbance {
    Disturbance::new(&DisturbanceSpec::None).unwrap()
}

/// Constant v1, v2 with d = 0: α = α0 + v1 t, β = β0 + v2 t,
/// γ = γ0 − (v1 / v2)(cos(β0 + v2 t) − cos β0).
fn arc(q0: Euler, v: [f64; 2], t: f64) -> Euler {
    Euler::new(
        q0.alpha + v[0] * t,
        q0.beta + v[1] * t,
        q0.gamma - v[0] / v[1] * ((q0.beta + v[1] * t).cos() - q0.beta.cos()),
    )
}

fn run_chain(q0: Euler, v: [f64; 2], t_end: f64, ts: f64, substeps: usize) -> Euler {
    let mut p = ChainPlant { q: q0 };
    let d = no_disturbance();
    let n = (t_end / ts).round() as usize;
    for k in 0..n {
        p.advance(k as f64 * ts, ts / substeps as f64, substeps, v, &d);
    }
    p.q
}

fn max_diff(a: &Euler, b: &Euler) -> f64 {
    (a.alpha - b.alpha)
        .abs()
        .max((a.beta - b.beta).abs())
        .max((a.gamma - b.gamma).abs())
}

#[test]
fn constant_inputs_follow_closed_form_arcs() {
    let q0 = Euler::new(0.3, -0.4, 0.2);
    let v = [0.7, 0.5];
    let got = run_chain(q0, v, 2.0, 1e-3, 4);
    let want = arc(q0, v, 2.0);
    // RK4 truncation at h = 2.5e-4 s is ~1e-15 here; what remains is the round-off of
    // 8000 additions (~8000 · 1.1e-16 · |α| ≈ 1.5e-12).
    assert!(max_diff(&got, &want) < 2e-12, "{got:?} vs {want:?}");
}

#[test]
fn halving_the_rk4_step_shows_fourth_order() {
    let q0 = Euler::new(0.3, -0.4, 0.2);
    let v = [0.9, 1.3];
    let want = arc(q0, v, 1.0);
    // Few, long steps so that the truncation error stands well above round-off.
    let errors: Vec<f64> = [0.2, 0.1, 0.05]
        .iter()
        .map(|&ts| max_diff(&run_chain(q0, v, 1.0, ts, 1), &want))
        .collect();
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (13.0..19.0).contains(&ratio),
            "errors {errors:?}, ratio {ratio}"
        );
    }
}

#[test]
fn robot_vector_field_equals_the_chain_model() {
    // At any pose, limb rates ḋ = D⁻¹N·E·G·v move the platform exactly as v does.
    let g = Geometry::default();
    for (q, v) in [
        (Euler::new(0.3, -0.2, 0.4), [0.2, -0.5]),
        (Euler::new(-0.9, 0.8, -1.0), [-0.7, 0.3]),
    ] {
        let r = q.rotation();
        let omega = angular_velocity(&q, EulerInput::new(v[0], v[1]));
        let rates = Jacobian::at(&g, &r).limb_rates(&omega);
        // One tiny step of each plant from the same pose.
        let h = 1e-6;
        let mut robot = RobotPlant {
            geometry: g.clone(),
            rotation: r,
        };
        robot.advance(0.0, h, 1, &rates, &no_disturbance()).unwrap();
        let mut chain = ChainPlant { q };
        chain.advance(0.0, h, 1, v, &no_disturbance());
        let robot_q = Euler::from_rotation(&robot.rotation).unwrap();
        // Both integrate the same field; they differ only at O(h²) through the held
        // limb rates, far below this bound.
        assert!(
            max_diff(&robot_q, &chain.q) < 1e-11,
            "{robot_q:?} vs {:?}",
            chain.q
        );
    }
}

#[test]
fn robot_plant_disturbance_enters_beta() {
    let g = Geometry::default();
    let q = Euler::new(0.2, 0.1, 0.5);
    let d = Disturbance::new(&DisturbanceSpec::Constant { value: 0.3 }).unwrap();
    let mut robot = RobotPlant {
        geometry: g,
        rotation: q.rotation(),
    };
    robot.advance(0.0, 1e-3, 10, &Vector2::zeros(), &d).unwrap();
    let got = Euler::from_rotation(&robot.rotation).unwrap();
    // With v = 0 the disturbance alone gives β̇ = d and α̇ = γ̇ = 0.
    assert!(
        max_diff(&got, &Euler::new(0.2, 0.1 + 0.003, 0.5)) < 1e-12,
        "{got:?}"
    );
}

#[test]
fn robot_plant_rk4_is_fourth_order_with_held_rates() {
    let g = Geometry::default();
    let q0 = Euler::new(0.3, -0.2, 0.4);
    let rates = Vector2::new(0.05, -0.03);
    let d = Disturbance::new(&DisturbanceSpec::Sine {
        amplitude: 0.2,
        frequency: 3.0,
        phase: 0.1,
    })
    .unwrap();
    // One sample of 0.4 s split into n RK4 substeps.
    let end = |n: usize| {
        let mut p = RobotPlant {
            geometry: g.clone(),
            rotation: q0.rotation(),
        };
        p.advance(0.0, 0.4 / n as f64, n, &rates, &d).unwrap();
        p.rotation
    };
    let reference = end(64);
    let errors: Vec<f64> = [2, 4, 8]
        .iter()
        .map(|&n| nswrist_kinematics::orientation_error(&end(n), &reference))
        .collect();
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (12.0..20.0).contains(&ratio),
            "errors {errors:?}, ratio {ratio}"
        );
    }
}
