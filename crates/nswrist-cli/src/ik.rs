//! `nswrist ik`: limb lengths (eq. 5), Jacobian N (eq. 11) and cond(D⁻¹N) at a pose.

use anyhow::bail;
use nalgebra::{Vector2, Vector3};
use nswrist_geometry::Sig;
use nswrist_kinematics::{Jacobian, limb_lengths};
use serde::Serialize;

use crate::args;

/// Flags of `nswrist ik`.
#[derive(Debug, clap::Args)]
pub struct IkArgs {
    /// Orientation as fixed XYZ Euler angles alpha,beta,gamma in radians.
    #[arg(long, value_parser = args::triple, allow_hyphen_values = true)]
    euler: [f64; 3],
    /// Angular velocity wx,wy,wz in rad/s (base frame): also print the limb rates (eq. 9).
    /// The roller forbids spin about the base z axis (k_b^T omega = 0), so wz must be 0.
    #[arg(long, value_parser = args::triple, allow_hyphen_values = true)]
    omega: Option<[f64; 3]>,
    #[command(flatten)]
    shared: args::WristReport,
}

#[derive(Debug, Serialize)]
struct IkReport {
    euler: [f64; 3],
    /// Limb lengths d1, d2 in metres (eq. 5).
    lengths: [f64; 2],
    /// Rows of N (eq. 11).
    #[serde(rename = "N")]
    n: [[f64; 3]; 3],
    /// Diagonal of D = diag(d1, d2, 1).
    #[serde(rename = "D")]
    d: [f64; 3],
    /// 2-norm condition number of D⁻¹N.
    condition: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    omega: Option<[f64; 3]>,
    /// ḋ1, ḋ2 in m/s for `omega` (eq. 9).
    #[serde(skip_serializing_if = "Option::is_none")]
    limb_rates: Option<[f64; 2]>,
}

/// Run `nswrist ik`.
pub fn run(a: &IkArgs) -> Result<(), crate::Failure> {
    Ok(run_checked(a)?)
}

fn run_checked(a: &IkArgs) -> anyhow::Result<()> {
    let geometry = a.shared.geometry()?;
    let q = args::euler(a.euler);
    args::check_beta(&q, "--euler")?;
    if let Some(w) = a.omega {
        if w[2] != 0.0 {
            bail!(
                "--omega: omega_z = {} rad/s breaks the nonholonomic constraint k_b^T omega = 0 (the roller forbids rotation about the base z axis); give wx,wy,0",
                Sig(w[2])
            );
        }
    }
    let r = q.rotation();
    let lengths: Vector2<f64> = limb_lengths(&geometry, &r);
    let jac = Jacobian::at(&geometry, &r);
    let n = jac.n();
    let limb_rates = a
        .omega
        .map(|w| jac.limb_rates(&Vector3::from(w)))
        .map(|v| [v[0], v[1]]);
    let report = IkReport {
        euler: a.euler,
        lengths: [lengths[0], lengths[1]],
        n: [0, 1, 2].map(|i| [n[(i, 0)], n[(i, 1)], n[(i, 2)]]),
        d: [lengths[0], lengths[1], 1.0],
        condition: jac.condition(),
        omega: a.omega,
        limb_rates,
    };
    if a.shared.json {
        out!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!(
            "pose (alpha, beta, gamma) = ({}, {}, {}) rad",
            Sig(q.alpha),
            Sig(q.beta),
            Sig(q.gamma)
        );
        out!(
            "limb lengths: d1 = {:.9} m, d2 = {:.9} m",
            report.lengths[0],
            report.lengths[1]
        );
        out!("Jacobian N (eq. 11):");
        for row in &report.n {
            out!("  [{:>13.6e} {:>13.6e} {:>13.6e}]", row[0], row[1], row[2]);
        }
        out!("condition number of D^-1 N: {:.3}", report.condition);
        if let Some(r) = report.limb_rates {
            out!(
                "limb rates: d1_dot = {:.9e} m/s, d2_dot = {:.9e} m/s",
                r[0],
                r[1]
            );
        }
    }
    Ok(())
}
