//! The boundary-layer (chattering-reduced) sliding mode of Remark 2.

mod common;

use common::{PAPER_START, TS, max_alpha_beta, paper_disturbance, run};
use nswrist_control::{
    BoundaryLayerParams, BoundaryLayerSmc, ControlError, Controller, HierarchicalSmc, SmcParams,
};
use nswrist_geometry::Euler;

fn bl(phi: f64) -> BoundaryLayerSmc {
    BoundaryLayerSmc::new(
        Euler::ZERO,
        BoundaryLayerParams {
            phi,
            ..Default::default()
        },
        TS,
    )
    .expect("valid parameters")
}

/// max |β| and the largest step of u2 between samples, over t > 10 s.
fn tail(c: &mut dyn Controller) -> (f64, f64, Euler) {
    let (trace, end) = run(c, PAPER_START, 20.0, &paper_disturbance).expect("the run succeeds");
    assert!(max_alpha_beta(&trace) <= 1.0);
    let tail: Vec<_> = trace.iter().filter(|s| s.t > 10.0).collect();
    let beta = tail.iter().map(|s| s.q.beta.abs()).fold(0.0, f64::max);
    let du2 = tail
        .windows(2)
        .map(|w| (w[1].u.u2 - w[0].u.u2).abs())
        .fold(0.0, f64::max);
    (beta, du2, end)
}

#[test]
fn rejects_a_disturbance_below_the_gain_up_to_a_residual_of_order_phi() {
    // |d| ≤ D = 0.2 < k3 = k4 = 1: inside the layer s settles at about φ·d·cos β / k.
    let (d, k) = (0.2, 1.0);
    let mut residuals = Vec::new();
    for phi in [0.02, 0.05] {
        let (beta, du2, end) = tail(&mut bl(phi));
        println!("phi {phi}: max |beta| (t > 10 s) {beta:.5}, max |du2| {du2:.2e}, end {end:?}");
        assert!(beta <= 1.05 * phi * d / k, "residual {beta} above φ·D/k");
        assert!(
            beta >= 0.5 * phi * d / k,
            "residual {beta}: the layer should leave one"
        );
        assert!(end.alpha.abs() <= 2e-3, "{end:?}");
        // |e3| ends within ε plus the residual leaked through ė3 = e2·u1 during S4.
        assert!(end.gamma.abs() <= 2e-3 + phi * d / k, "{end:?}");
        // No chattering: u2 moves by far less than the 2·k4 jumps of sign().
        assert!(du2 < 0.05, "u2 jumps by {du2}");
        residuals.push(beta);
    }
    // The residual scales with φ.
    let ratio = residuals[1] / residuals[0];
    assert!((ratio - 2.5).abs() < 0.3, "ratio {ratio}");
    // The hard switch chatters instead, with u2 jumping by 2·k4.
    let (beta, du2, _) =
        tail(&mut HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), TS).unwrap());
    println!("sign: max |beta| (t > 10 s) {beta:.5}, max |du2| {du2:.2}");
    assert!(du2 > 1.9);
}

#[test]
fn phi_is_validated() {
    for phi in [0.0, -0.01, f64::NAN] {
        assert!(matches!(
            BoundaryLayerSmc::new(
                Euler::ZERO,
                BoundaryLayerParams {
                    phi,
                    ..Default::default()
                },
                TS
            ),
            Err(ControlError::InvalidParameter {
                parameter: "phi",
                ..
            })
        ));
    }
    assert_eq!(bl(0.01).name(), "boundary-layer-smc");
}
