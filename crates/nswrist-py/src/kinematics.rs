//! Geometry, inverse kinematics (eq. 5), the Jacobian (eqs. 9–11), the chain form
//! (eq. 17) and the sensorless forward kinematics (eqs. 6–7), vectorised over records.

use nalgebra::Vector2;
use nswrist_geometry::{Euler, Sig};
use nswrist_kinematics::{FkMethod, Jacobian, limb_lengths};
use nswrist_model::ChainState;
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::prelude::*;
use rayon::prelude::*;

/// Poses per parallel task: large enough to amortise the scheduling.
const CHUNK: usize = 4096;

use crate::array::{Records, to_numpy};
use crate::errors::{bad, value_error, value_error_in};

/// The wrist layout: joint positions A_i (base frame) and B_i (platform frame), m, and
/// the encoder length offsets o_i, m (true length = reading + o_i).
#[pyclass(module = "nswrist._nswrist", frozen)]
#[derive(Clone, Debug)]
pub struct Geometry {
    /// The library's geometry.
    pub inner: nswrist_geometry::Geometry,
}

#[pymethods]
impl Geometry {
    /// The default layout (the paper's proportions, see the README).
    #[staticmethod]
    fn default() -> Self {
        Self {
            inner: nswrist_geometry::Geometry::default(),
        }
    }

    /// Read a geometry TOML file (`base_joints`, `platform_joints`, optional
    /// `length_offsets`, in m), as `nswrist ik --geometry FILE` does.
    ///
    /// Raises ValueError naming the file, line and key when the file is at fault.
    #[staticmethod]
    fn from_toml(path: std::path::PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: read_geometry(&path)?,
        })
    }

    /// The geometry as TOML text, as `nswrist calibrate --out` writes it.
    fn to_toml(&self) -> String {
        nswrist_sim::geometry_to_toml_string(&self.inner)
    }

    /// Base joints A_1, A_2 in the base frame, m: shape (2, 3).
    #[getter]
    fn base_joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let j = self.inner.base_joints();
        to_numpy(
            py,
            j.iter().flat_map(|v| [v.x, v.y, v.z]).collect(),
            &[2, 3],
        )
    }

    /// Platform joints B_1, B_2 in the platform frame, m: shape (2, 3).
    #[getter]
    fn platform_joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let j = self.inner.platform_joints();
        to_numpy(
            py,
            j.iter().flat_map(|v| [v.x, v.y, v.z]).collect(),
            &[2, 3],
        )
    }

    /// Encoder length offsets o_1, o_2, m: shape (2,).
    #[getter]
    fn length_offsets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_numpy(py, self.inner.length_offsets().to_vec(), &[2])
    }

    fn __repr__(&self) -> String {
        let a = self.inner.base_joints();
        let b = self.inner.platform_joints();
        let o = self.inner.length_offsets();
        format!(
            "Geometry(base_joints=[{:?}, {:?}], platform_joints=[{:?}, {:?}], length_offsets={o:?})",
            [a[0].x, a[0].y, a[0].z],
            [a[1].x, a[1].y, a[1].z],
            [b[0].x, b[0].y, b[0].z],
            [b[1].x, b[1].y, b[1].z],
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner.base_joints() == other.inner.base_joints()
            && self.inner.platform_joints() == other.inner.platform_joints()
            && self.inner.length_offsets() == other.inner.length_offsets()
    }
}

/// Read a geometry file with the CLI's messages.
pub fn read_geometry(path: &std::path::Path) -> PyResult<nswrist_geometry::Geometry> {
    let text = nswrist_sim::input::read_text(path, nswrist_sim::input::InputKind::Geometry)
        .map_err(|e| value_error(&e))?;
    nswrist_sim::geometry_from_toml_str(&text, &path.display().to_string())
        .map_err(|e| value_error(&e))
}

/// The geometry argument: the given one or the default layout.
pub fn geometry_or_default(g: Option<PyRef<'_, Geometry>>) -> nswrist_geometry::Geometry {
    g.map_or_else(nswrist_geometry::Geometry::default, |g| g.inner.clone())
}

/// Orientation records, each checked as the CLI checks `--euler`: finite, |β| < π/2.
fn poses<'a>(
    euler: &'a PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    name: &'static str,
) -> PyResult<Records<'a>> {
    let r = Records::read(euler, 3, name)?;
    r.check_finite()?;
    for k in 0..r.n {
        let beta = r.data[3 * k + 1];
        if beta.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(bad(format!(
                "{}: beta = {} is outside |beta| < pi/2",
                r.at(k),
                Sig(beta)
            )));
        }
    }
    Ok(r)
}

/// Limb lengths d_1, d_2 (m, eq. 5) at orientations (α, β, γ) (rad, fixed XYZ Euler
/// angles): `euler` of shape (3,) gives (2,), shape (n, 3) gives (n, 2).
#[pyfunction]
#[pyo3(signature = (euler, geometry = None))]
pub fn ik<'py>(
    py: Python<'py>,
    euler: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    geometry: Option<PyRef<'py, Geometry>>,
) -> PyResult<Bound<'py, PyAny>> {
    let g = geometry_or_default(geometry);
    let r = poses(&euler, "euler")?;
    let data: &[f64] = &r.data;
    let out = py.detach(|| {
        let mut out = vec![0.0; 2 * r.n];
        // Poses are independent: chunks on the rayon pool give the same bytes.
        out.par_chunks_mut(2 * CHUNK)
            .zip(data.par_chunks(3 * CHUNK))
            .for_each(|(out, q)| {
                for (q, d) in q.chunks_exact(3).zip(out.chunks_exact_mut(2)) {
                    let l = limb_lengths(&g, &Euler::new(q[0], q[1], q[2]).rotation());
                    d[0] = l[0];
                    d[1] = l[1];
                }
            });
        out
    });
    to_numpy(py, out, &r.out_shape(&[2]))
}

/// The Jacobian at orientations `euler` (rad): `(N, D, condition)` with N of eq. 11
/// (D·ḋ = N·ω, ω in rad/s in the base frame, ḋ in m/s), D = diag(d_1, d_2, 1) (m), and
/// the 2-norm condition number of D⁻¹N (dimensionless). Shapes (3, 3), (3, 3), () for
/// one pose; (n, 3, 3), (n, 3, 3), (n,) for n poses.
#[pyfunction]
#[pyo3(signature = (euler, geometry = None))]
pub fn jacobian<'py>(
    py: Python<'py>,
    euler: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    geometry: Option<PyRef<'py, Geometry>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let g = geometry_or_default(geometry);
    let r = poses(&euler, "euler")?;
    let data: &[f64] = &r.data;
    let (n_out, d_out, cond) = py.detach(|| {
        let mut n_out = vec![0.0; 9 * r.n];
        let mut d_out = vec![0.0; 9 * r.n];
        let mut cond = vec![0.0; r.n];
        n_out
            .par_chunks_mut(9)
            .zip(d_out.par_chunks_mut(9))
            .zip(cond.par_iter_mut())
            .zip(data.par_chunks(3))
            .for_each(|(((n_out, d_out), cond), q)| {
                let jac = Jacobian::at(&g, &Euler::new(q[0], q[1], q[2]).rotation());
                let n = jac.n();
                let d = jac.d();
                for i in 0..3 {
                    for j in 0..3 {
                        n_out[3 * i + j] = n[(i, j)];
                        d_out[3 * i + j] = d[(i, j)];
                    }
                }
                *cond = jac.condition();
            });
        (n_out, d_out, cond)
    });
    Ok((
        to_numpy(py, n_out, &r.out_shape(&[3, 3]))?,
        to_numpy(py, d_out, &r.out_shape(&[3, 3]))?,
        to_numpy(py, cond, &r.out_shape(&[]))?,
    ))
}

/// The chain state z = (α, sin β, γ) of orientations (α, β, γ) (rad, eq. 17): shape (3,)
/// or (n, 3) in, the same shape out.
#[pyfunction]
pub fn to_chain<'py>(
    py: Python<'py>,
    euler: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
) -> PyResult<Bound<'py, PyAny>> {
    let r = Records::read(&euler, 3, "euler")?;
    let mut out = Vec::with_capacity(3 * r.n);
    for k in 0..r.n {
        let z = ChainState::from_euler(&Euler::from_array(r.row(k)))
            .map_err(|e| value_error_in(&r.at(k), &e))?;
        out.extend(z.to_array());
    }
    to_numpy(py, out, &r.out_shape(&[3]))
}

/// Orientations (α, β, γ) = (z1, asin z2, z3) (rad) of chain states z (eq. 17 inverted):
/// shape (3,) or (n, 3) in, the same shape out.
#[pyfunction]
pub fn from_chain<'py>(
    py: Python<'py>,
    z: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
) -> PyResult<Bound<'py, PyAny>> {
    let r = Records::read(&z, 3, "z")?;
    let mut out = Vec::with_capacity(3 * r.n);
    for k in 0..r.n {
        let [z1, z2, z3] = r.row(k);
        let q = ChainState::new(z1, z2, z3)
            .to_euler()
            .map_err(|e| value_error_in(&r.at(k), &e))?;
        out.extend(q.to_array());
    }
    to_numpy(py, out, &r.out_shape(&[3]))
}

/// Sensorless incremental forward kinematics (eqs. 6–7): follows the orientation from a
/// known start, one pair of limb readings (m) at a time, as `nswrist fk` does.
///
/// `initial` is the start (α, β, γ) in rad; `method` is "magnus" (drift ∝ T³) or
/// "screw" (the paper's, drift ∝ T²). Readings are encoder values: the true length is
/// reading + the geometry's length offset.
#[pyclass(module = "nswrist._nswrist")]
#[derive(Debug)]
pub struct Estimator {
    inner: nswrist_kinematics::Estimator,
}

#[pymethods]
impl Estimator {
    #[new]
    #[pyo3(signature = (initial, geometry = None, method = "magnus"))]
    fn new(
        initial: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        geometry: Option<PyRef<'_, Geometry>>,
        method: &str,
    ) -> PyResult<Self> {
        let g = geometry_or_default(geometry);
        let r = poses(&initial, "initial")?;
        if !r.single {
            return Err(bad("initial: expected one orientation, shape (3,)"));
        }
        let method: FkMethod = method
            .parse()
            .map_err(|e: nswrist_kinematics::KinematicsError| value_error_in("method", &e))?;
        let start = Euler::from_array(r.row(0)).rotation();
        let inner = nswrist_kinematics::Estimator::new(g, start, method, Default::default())
            .map_err(|e| value_error(&e))?;
        Ok(Self { inner })
    }

    /// Take one pair of readings (m, shape (2,)) and return the new estimate (α, β, γ),
    /// rad, shape (3,). On an error (ValueError) the estimate is unchanged.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        readings: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = Records::read(&readings, 2, "readings")?;
        if !r.single {
            return Err(bad(
                "readings: expected one pair, shape (2,); use track for (n, 2)",
            ));
        }
        let q = step(&mut self.inner, r.row(0), &r.at(0))?;
        to_numpy(py, q.to_vec(), &[3])
    }

    /// Take readings of shape (n, 2), m, one row per sample in time order, and return
    /// the estimate after each, shape (n, 3), rad. On an error (ValueError naming the
    /// row) the estimate stays at the last good row.
    fn track<'py>(
        &mut self,
        py: Python<'py>,
        readings: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = Records::read(&readings, 2, "readings")?;
        let inner = &mut self.inner;
        let out = py.detach(|| {
            let mut out = vec![0.0; 3 * r.n];
            for (k, q) in out.chunks_exact_mut(3).enumerate() {
                let [d1, d2] = r.row(k);
                let e = inner
                    .update(&Vector2::new(d1, d2))
                    .and_then(|_| inner.euler());
                match e {
                    Ok(e) => q.copy_from_slice(&e.to_array()),
                    Err(e) => return Err((k, e)),
                }
            }
            Ok(out)
        });
        let out = out.map_err(|(k, e)| {
            value_error_in(&format!("{}: forward kinematics failed", r.at(k)), &e)
        })?;
        to_numpy(py, out, &r.out_shape(&[3]))
    }

    /// The current estimate (α, β, γ), rad, shape (3,).
    #[getter]
    fn euler<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let q = self.inner.euler().map_err(|e| value_error(&e))?;
        to_numpy(py, q.to_array().to_vec(), &[3])
    }

    /// The most Newton iterations any sample has needed so far.
    #[getter]
    fn max_iterations_used(&self) -> usize {
        self.inner.max_iterations_used()
    }

    /// The method, "magnus" or "screw".
    #[getter]
    fn method(&self) -> String {
        self.inner.method().to_string()
    }
}

fn step(
    est: &mut nswrist_kinematics::Estimator,
    readings: [f64; 2],
    at: &str,
) -> PyResult<[f64; 3]> {
    est.update(&Vector2::new(readings[0], readings[1]))
        .and_then(|_| est.euler())
        .map(|q| q.to_array())
        .map_err(|e| value_error_in(&format!("{at}: forward kinematics failed"), &e))
}
