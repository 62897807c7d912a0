//! NumPy arrays in and out: one record (shape `(k,)`) or `n` records (shape `(n, k)`).

use std::borrow::Cow;

use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::bad;

/// Records of `width` numbers, row-major, read from a NumPy array or anything NumPy
/// converts (lists, other dtypes).
#[derive(Debug)]
pub struct Records<'a> {
    /// The numbers, row after row (borrowed from a contiguous array, else copied).
    pub data: Cow<'a, [f64]>,
    /// How many records.
    pub n: usize,
    /// Whether the input was a single record, shape `(width,)`.
    pub single: bool,
    /// The argument's name, for messages.
    pub name: &'static str,
}

impl<'a> Records<'a> {
    /// Read `array` as records of `width` numbers.
    ///
    /// # Errors
    /// `ValueError` for another shape.
    pub fn read(
        array: &'a PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        width: usize,
        name: &'static str,
    ) -> PyResult<Self> {
        let shape = array.shape().to_vec();
        let (n, single) = match shape[..] {
            [k] if k == width => (1, true),
            [n, k] if k == width => (n, false),
            _ => {
                return Err(bad(format!(
                    "{name}: expected shape ({width},) or (n, {width}), got {}",
                    shape_text(&shape)
                )));
            }
        };
        let data = match array.as_slice() {
            Ok(s) => Cow::Borrowed(s),
            Err(_) => Cow::Owned(array.as_array().iter().copied().collect()),
        };
        Ok(Self {
            data,
            n,
            single,
            name,
        })
    }

    /// Record `k` as a fixed-size array.
    pub fn row<const K: usize>(&self, k: usize) -> [f64; K] {
        let mut out = [0.0; K];
        out.copy_from_slice(&self.data[k * K..(k + 1) * K]);
        out
    }

    /// How to name record `k` in a message: `euler` for a single record, else `euler[k]`.
    pub fn at(&self, k: usize) -> String {
        if self.single {
            self.name.to_string()
        } else {
            format!("{}[{k}]", self.name)
        }
    }

    /// Refuse a record with a non-finite number.
    ///
    /// # Errors
    /// `ValueError` naming the first such record.
    pub fn check_finite(&self) -> PyResult<()> {
        let width = self.data.len().checked_div(self.n).unwrap_or(1).max(1);
        match self.data.iter().position(|x| !x.is_finite()) {
            Some(i) => Err(bad(format!(
                "{}: {} is not a finite number",
                self.at(i / width),
                self.data[i]
            ))),
            None => Ok(()),
        }
    }

    /// The shape of an output with `inner` numbers per record: `inner` alone for a
    /// single record, else `(n, inner...)`.
    pub fn out_shape(&self, inner: &[usize]) -> Vec<usize> {
        if self.single {
            inner.to_vec()
        } else {
            std::iter::once(self.n)
                .chain(inner.iter().copied())
                .collect()
        }
    }
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [k] => format!("({k},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `data` as a NumPy array of `shape` (no copy of the numbers).
///
/// # Errors
/// Only if `shape` does not hold `data.len()` numbers (a bug).
pub fn to_numpy<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_vec(py, data);
    Ok(flat.reshape(shape.to_vec())?.into_any())
}

/// JSON text as Python objects (`json.loads`): dicts, lists, floats that round-trip.
///
/// # Errors
/// Whatever `json.loads` raises (not for text serde_json wrote).
pub fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}
