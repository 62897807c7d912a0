//! The calibration model: parameter vector, residuals and their analytic Jacobian.

use nalgebra::{Rotation3, Vector3};
use nswrist_geometry::{Euler, Geometry, GeometryError, MIN_JOINT_DISTANCE};
use serde::{Deserialize, Serialize};

/// The number of calibrated parameters: A_1, A_2, B_1, B_2 (3 each) and o_1, o_2.
pub const PARAMETERS: usize = 14;

/// The names of the parameters, in the order of the parameter vector p, as the keys of a
/// geometry file: p = (A_1, A_2, B_1, B_2, o_1, o_2).
pub const PARAMETER_NAMES: [&str; PARAMETERS] = [
    "base_joints[0][0]",
    "base_joints[0][1]",
    "base_joints[0][2]",
    "base_joints[1][0]",
    "base_joints[1][1]",
    "base_joints[1][2]",
    "platform_joints[0][0]",
    "platform_joints[0][1]",
    "platform_joints[0][2]",
    "platform_joints[1][0]",
    "platform_joints[1][1]",
    "platform_joints[1][2]",
    "length_offsets[0]",
    "length_offsets[1]",
];

/// One measured pose and the two limb readings taken there.
///
/// ```
/// use nswrist_calib::{Measurement, parameters, residuals};
/// use nswrist_geometry::{Euler, Geometry};
/// let g = Geometry::default();
/// let euler = Euler::new(1.0, 0.5, 0.1);
/// let d = nswrist_kinematics::limb_lengths(&g, &euler.rotation());
/// // Readings the nominal wrist would give, limb 2 read 1 mm long.
/// let m = Measurement { euler, readings: [d[0], d[1] + 1e-3] };
/// let r = residuals(&parameters(&g), &[m]);
/// assert!(r[0].abs() < 1e-15 && (r[1] + 1e-3).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    /// The measured orientation (fixed XYZ Euler angles α, β, γ), rad.
    pub euler: Euler,
    /// The encoder readings of limbs 1 and 2, m: true length = reading + o_i.
    pub readings: [f64; 2],
}

/// The parameter vector p of a geometry (order of [`PARAMETER_NAMES`]), m.
///
/// ```
/// use nswrist_calib::{PARAMETER_NAMES, parameters};
/// use nswrist_geometry::Geometry;
/// let g = Geometry::default().with_length_offsets([1e-3, -2e-3]).unwrap();
/// let p = parameters(&g);
/// // A_1 = (0.2 cos 45°, 0.2 sin 45°, −0.3) m, and the offsets last.
/// assert!((p[0] - 0.2 * std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
/// assert_eq!((PARAMETER_NAMES[2], p[2]), ("base_joints[0][2]", -0.3));
/// assert_eq!(p[12..], [1e-3, -2e-3]);
/// ```
pub fn parameters(g: &Geometry) -> [f64; PARAMETERS] {
    let mut p = [0.0; PARAMETERS];
    for i in 0..2 {
        let (a, b) = (g.base_joint(i), g.platform_joint(i));
        p[3 * i..3 * i + 3].copy_from_slice(a.as_slice());
        p[6 + 3 * i..6 + 3 * i + 3].copy_from_slice(b.as_slice());
    }
    p[12..14].copy_from_slice(&g.length_offsets());
    p
}

/// The geometry of a parameter vector, validated.
///
/// # Errors
/// The validation errors of [`Geometry::new`] and [`Geometry::with_length_offsets`].
///
/// ```
/// use nswrist_calib::{geometry, parameters};
/// use nswrist_geometry::{Geometry, GeometryError};
/// let mut p = parameters(&Geometry::default());
/// p[13] = 2e-3; // o_2 = 2 mm
/// assert_eq!(geometry(&p).unwrap().length_offsets(), [0.0, 2e-3]);
/// p.copy_within(0..3, 6); // B_1 = A_1: no limb 1 left at home
/// assert!(matches!(geometry(&p), Err(GeometryError::DegenerateLimb { limb: 1, .. })));
/// ```
pub fn geometry(p: &[f64; PARAMETERS]) -> Result<Geometry, GeometryError> {
    let v = |k: usize| Vector3::new(p[k], p[k + 1], p[k + 2]);
    Geometry::new([v(0), v(3)], [v(6), v(9)])?.with_length_offsets([p[12], p[13]])
}

/// A parameter vector split into joints, for evaluation (no validation).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Joints {
    a: [Vector3<f64>; 2],
    b: [Vector3<f64>; 2],
    o: [f64; 2],
}

impl Joints {
    pub(crate) fn new(p: &[f64; PARAMETERS]) -> Self {
        let v = |k: usize| Vector3::new(p[k], p[k + 1], p[k + 2]);
        Self {
            a: [v(0), v(3)],
            b: [v(6), v(9)],
            o: [p[12], p[13]],
        }
    }

    /// Residual of limb `i` (0 or 1) at rotation `r` with reading `d`, and the base-frame
    /// vector R·B_i − A_i, m.
    #[inline]
    pub(crate) fn residual(&self, r: &Rotation3<f64>, d: f64, i: usize) -> (f64, Vector3<f64>) {
        let w = r * self.b[i] - self.a[i];
        (w.norm() - (d + self.o[i]), w)
    }
}

/// The stacked residuals r (m), row 2k + i for pose k and limb i + 1:
///
/// r_{k,i} = |R(α_k, β_k, γ_k)·B_i − A_i| − (reading_{k,i} + o_i).
///
/// ```
/// use nswrist_calib::{Measurement, parameters, residuals};
/// use nswrist_geometry::{Euler, Geometry};
/// // At home both limbs are √(0.05² + 0.35²) = 0.35355 m long.
/// let home = Measurement { euler: Euler::new(0.0, 0.0, 0.0), readings: [0.35, 0.36] };
/// let r = residuals(&parameters(&Geometry::default()), &[home]);
/// let d = 0.05f64.hypot(0.35);
/// assert!((r[0] - (d - 0.35)).abs() < 1e-15 && (r[1] - (d - 0.36)).abs() < 1e-15);
/// ```
pub fn residuals(p: &[f64; PARAMETERS], data: &[Measurement]) -> Vec<f64> {
    let joints = Joints::new(p);
    let mut r = Vec::with_capacity(2 * data.len());
    for m in data {
        let rot = m.euler.rotation();
        for i in 0..2 {
            r.push(joints.residual(&rot, m.readings[i], i).0);
        }
    }
    r
}

/// The analytic Jacobian ∂r/∂p (dimensionless), row-major, 2N rows of [`PARAMETERS`]:
/// with u = (R·B_i − A_i)/|R·B_i − A_i| (base frame),
///
/// ∂r_{k,i}/∂A_i = −uᵀ, ∂r_{k,i}/∂B_i = uᵀR, ∂r_{k,i}/∂o_i = −1, and 0 for limb j ≠ i.
///
/// # Errors
/// `(row, limb)` of a pose where |R·B_i − A_i| < [`MIN_JOINT_DISTANCE`].
///
/// ```
/// use nswrist_calib::{Measurement, jacobian, parameters, residuals};
/// use nswrist_geometry::{Euler, Geometry};
/// let m = [Measurement { euler: Euler::new(1.0, 0.5, 0.1), readings: [0.35, 0.36] }];
/// let p = parameters(&Geometry::default());
/// let j = jacobian(&p, &m).unwrap();
/// // ∂r_1/∂A_1,z by a central difference, and ∂r_2/∂o_2 = −1.
/// let h = 1e-6;
/// let (mut plus, mut minus) = (p, p);
/// (plus[2], minus[2]) = (p[2] + h, p[2] - h);
/// let fd = (residuals(&plus, &m)[0] - residuals(&minus, &m)[0]) / (2.0 * h);
/// assert!((j[0][2] - fd).abs() < 1e-8 && j[1][13] == -1.0);
/// ```
pub fn jacobian(
    p: &[f64; PARAMETERS],
    data: &[Measurement],
) -> Result<Vec<[f64; PARAMETERS]>, (usize, usize)> {
    let joints = Joints::new(p);
    let mut rows = Vec::with_capacity(2 * data.len());
    for (k, m) in data.iter().enumerate() {
        let rot = m.euler.rotation();
        for i in 0..2 {
            let (_, w) = joints.residual(&rot, m.readings[i], i);
            let length = w.norm();
            if length.is_nan() || length < MIN_JOINT_DISTANCE {
                return Err((k, i + 1));
            }
            let u = w / length;
            let ur = rot.inverse() * u; // (uᵀR)ᵀ = Rᵀu
            let mut row = [0.0; PARAMETERS];
            for c in 0..3 {
                row[3 * i + c] = -u[c];
                row[6 + 3 * i + c] = ur[c];
            }
            row[12 + i] = -1.0;
            rows.push(row);
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn data() -> Vec<Measurement> {
        (0..5)
            .map(|k| {
                let t = f64::from(k);
                Measurement {
                    euler: Euler::new(0.3 * t.sin(), -0.2 * t.cos(), 0.4 - 0.1 * t),
                    readings: [0.35 + 0.01 * t, 0.36 - 0.005 * t],
                }
            })
            .collect()
    }

    #[test]
    fn parameters_round_trip_through_geometry() {
        let g = Geometry::default()
            .with_length_offsets([1e-3, -2e-3])
            .unwrap();
        let p = parameters(&g);
        assert_eq!(p[2], -0.3);
        assert_eq!(p[13], -2e-3);
        assert_eq!(geometry(&p).unwrap(), g);
    }

    #[test]
    fn residual_is_zero_for_exact_readings() {
        let g = Geometry::default()
            .with_length_offsets([1e-3, -2e-3])
            .unwrap();
        let q = Euler::new(0.2, -0.3, 0.5);
        let d = nswrist_kinematics::limb_lengths(&g, &q.rotation());
        let m = Measurement {
            euler: q,
            readings: [d[0] - 1e-3, d[1] + 2e-3],
        };
        let r = residuals(&parameters(&g), &[m]);
        assert!(r.iter().all(|x| x.abs() < 1e-15), "{r:?}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn jacobian_matches_central_differences(
            dp in proptest::collection::vec(-4e-3..4e-3f64, PARAMETERS),
        ) {
            let mut p = parameters(&Geometry::default());
            for (x, d) in p.iter_mut().zip(&dp) {
                *x += d;
            }
            let data = data();
            let analytic = jacobian(&p, &data).unwrap();
            let h = 1e-6;
            for j in 0..PARAMETERS {
                let (mut plus, mut minus) = (p, p);
                plus[j] += h;
                minus[j] -= h;
                let (rp, rm) = (residuals(&plus, &data), residuals(&minus, &data));
                for (row, a) in analytic.iter().enumerate() {
                    let fd = (rp[row] - rm[row]) / (2.0 * h);
                    // Truncation ~h²/d ≈ 3e-12, round-off ~ε·0.4/h ≈ 1e-10.
                    prop_assert!((a[j] - fd).abs() < 1e-9,
                        "row {row}, {}: {} vs {fd}", PARAMETER_NAMES[j], a[j]);
                }
            }
        }
    }
}
