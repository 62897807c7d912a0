//! A fit as the front ends report it: `nswrist calibrate --json` prints it and the Python
//! package returns it, from this one assembly.

use std::collections::BTreeMap;

use nswrist_geometry::{Geometry, Sig};
use serde::Serialize;

use crate::model::{PARAMETER_NAMES, PARAMETERS, parameters};
use crate::solve::Calibration;

/// The figures of a [`Calibration`]: the fitted joints and offsets, the correction and
/// standard deviation of each parameter, the residuals and the identifiability.
///
/// # Example
/// ```
/// use nswrist_calib::{CalibOptions, CalibReport, Noise, PoseBox, calibrate, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let nominal = Geometry::default();
/// let exact = Noise { reading_std: 0.0, angle_std: 0.0 };
/// let data = synthetic_data(&nominal, &PoseBox::WORKSPACE, 40, exact, 1, 0);
/// let fit = calibrate(&nominal, &data, &CalibOptions::default()).unwrap();
/// let report = CalibReport::new(&fit, &nominal, data.len());
/// // Exact data of the nominal wrist: every parameter identified, nothing to correct.
/// assert!(report.identified && report.rank == 14);
/// assert!(report.correction.values().all(|c| c.abs() < 1e-9));
/// assert!(report.text_lines().last().unwrap().starts_with("every parameter is well identified"));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CalibReport {
    /// Measured poses.
    pub poses: usize,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// A_1, A_2 (base frame), m.
    pub base_joints: [[f64; 3]; 2],
    /// B_1, B_2 (platform frame), m.
    pub platform_joints: [[f64; 3]; 2],
    /// o_1, o_2: true length = reading + o, m.
    pub length_offsets: [f64; 2],
    /// Fitted − nominal per parameter, m.
    pub correction: BTreeMap<&'static str, f64>,
    /// Standard deviation per parameter, m (null when unidentifiable).
    pub std: BTreeMap<&'static str, f64>,
    /// RMS residual of the fit, m.
    pub rms_residual: f64,
    /// RMS residual of the nominal geometry, m.
    pub rms_residual_nominal: f64,
    /// Residual standard deviation √(SSR / (2N − rank)), m.
    pub sigma: f64,
    /// Singular values of the Jacobian.
    pub singular_values: Vec<f64>,
    /// Their ratio, largest to smallest.
    pub condition: f64,
    /// The numerical rank of the Jacobian (14 when every combination is estimated).
    pub rank: usize,
    /// Every parameter identified: full rank and every std ≤ `max_std`.
    pub identified: bool,
    /// The largest std of an identified parameter, m.
    pub max_std: f64,
    /// The parameters whose std exceeds `max_std`.
    pub unidentified: Vec<&'static str>,
    /// The weak directions, worded.
    pub warnings: Vec<String>,
    /// Each parameter's fitted value, nominal value and std, in [`PARAMETER_NAMES`]'
    /// order, m (for the text report; the JSON has the correction and std by name).
    #[serde(skip)]
    pub table: Vec<[f64; 3]>,
}

impl CalibReport {
    /// The report of `fit` of `poses` measured poses, against the `nominal` geometry.
    ///
    /// ```
    /// use nswrist_calib::{CalibOptions, CalibReport, Noise, PoseBox, calibrate, synthetic_data};
    /// use nswrist_geometry::Geometry;
    /// let nominal = Geometry::default();
    /// let truth = Geometry::default().with_length_offsets([1e-3, 0.0]).unwrap();
    /// let exact = Noise { reading_std: 0.0, angle_std: 0.0 };
    /// let data = synthetic_data(&truth, &PoseBox::WORKSPACE, 40, exact, 1, 0);
    /// let fit = calibrate(&nominal, &data, &CalibOptions::default()).unwrap();
    /// let report = CalibReport::new(&fit, &nominal, data.len());
    /// // The correction is fitted − nominal: o_1 gains 1 mm, A_1,x nothing.
    /// assert!((report.correction["length_offsets[0]"] - 1e-3).abs() < 1e-12);
    /// assert!(report.correction["base_joints[0][0]"].abs() < 1e-12);
    /// ```
    pub fn new(fit: &Calibration, nominal: &Geometry, poses: usize) -> Self {
        let g = &fit.geometry;
        let point = |v: nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        let id = &fit.identifiability;
        let nominal = parameters(nominal);
        let table = (fit.parameters.iter().zip(&nominal).zip(&id.std))
            .map(|((&p, &q), &s)| [p, q, s])
            .collect();
        Self {
            poses,
            iterations: fit.iterations,
            base_joints: [point(g.base_joint(0)), point(g.base_joint(1))],
            platform_joints: [point(g.platform_joint(0)), point(g.platform_joint(1))],
            length_offsets: g.length_offsets(),
            correction: PARAMETER_NAMES
                .iter()
                .zip(fit.parameters.iter().zip(&nominal))
                .map(|(n, (p, q))| (*n, p - q))
                .collect(),
            std: PARAMETER_NAMES
                .iter()
                .copied()
                .zip(id.std.iter().copied())
                .collect(),
            rms_residual: fit.rms_residual,
            rms_residual_nominal: fit.rms_residual_nominal,
            sigma: id.sigma,
            singular_values: id.singular_values.clone(),
            condition: id.condition,
            rank: id.rank,
            identified: id.is_identified(),
            max_std: id.max_std,
            unidentified: id.unidentified.iter().map(|u| u.parameter).collect(),
            warnings: id.warnings.iter().map(ToString::to_string).collect(),
            table,
        }
    }

    /// The report as text, one line an entry (what `nswrist calibrate` prints): the
    /// residuals, the rank, a row a parameter, and the verdict.
    ///
    /// ```
    /// use nswrist_calib::{CalibOptions, CalibReport, Noise, PoseBox, calibrate, synthetic_data};
    /// use nswrist_geometry::Geometry;
    /// let g = Geometry::default();
    /// let data = synthetic_data(&g, &PoseBox::WORKSPACE, 8, Noise::ISSUE, 1, 0);
    /// let fit = calibrate(&g, &data, &CalibOptions::default()).unwrap();
    /// let lines = CalibReport::new(&fit, &g, data.len()).text_lines();
    /// // Two summary lines, a header, 14 parameters and the verdict.
    /// assert_eq!(lines.len(), 18);
    /// assert!(lines[0].starts_with("8 poses"));
    /// assert!(lines[15].starts_with("length_offsets[0]") && lines[15].ends_with("> max-std"));
    /// assert!(lines[17].starts_with("NOT IDENTIFIED"));
    /// ```
    pub fn text_lines(&self) -> Vec<String> {
        let mut lines = vec![
            format!(
                "{} poses, {} iterations: rms residual {} m (nominal geometry {} m)",
                self.poses,
                self.iterations,
                Sig(self.rms_residual),
                Sig(self.rms_residual_nominal)
            ),
            format!(
                "rank {} of {PARAMETERS}, condition number of the Jacobian {}, residual std {} m",
                self.rank,
                Sig(self.condition),
                Sig(self.sigma)
            ),
            format!(
                "{:<24} {:>14} {:>14} {:>11}",
                "parameter", "fitted (m)", "correction", "std (m)"
            ),
        ];
        for (n, [fitted, nominal, std]) in PARAMETER_NAMES.iter().zip(&self.table) {
            let (fitted, nominal, std) = (*fitted, *nominal, *std);
            let flag = if self.unidentified.contains(n) {
                "  > max-std"
            } else {
                ""
            };
            lines.push(format!(
                "{n:<24} {fitted:>14.9} {:>+14.3e} {std:>11.2e}{flag}",
                fitted - nominal
            ));
        }
        lines.push(if self.identified {
            format!(
                "every parameter is well identified (rank {PARAMETERS}, every std <= {} m)",
                Sig(self.max_std)
            )
        } else {
            format!(
                "NOT IDENTIFIED: rank {} of {PARAMETERS}, {} parameters with std above {} m",
                self.rank,
                self.unidentified.len(),
                Sig(self.max_std)
            )
        });
        lines
    }
}
