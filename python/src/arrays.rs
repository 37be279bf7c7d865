//! numpy in and out: any array-like into a checked shape of `f64` (or integers), and Rust
//! vectors back as numpy arrays of the shape Python expects.

use crate::errors;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// An array-like as a contiguous `f64` array: its shape and its values in C order.
pub fn f64_array(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let py = obj.py();
    let arr = py
        .import("numpy")?
        .call_method1("ascontiguousarray", (obj, "float64"))
        .map_err(|e| input(py, format!("{what}: not an array of numbers ({e})")))?;
    let arr: PyReadonlyArrayDyn<'_, f64> = arr.extract()?;
    let shape = arr.shape().to_vec();
    let values = arr
        .as_slice()
        .map_err(|e| input(py, format!("{what}: {e}")))?
        .to_vec();
    Ok((shape, values))
}

/// An array-like as `n` rows of `k` values, for `k` in `widths` (the width found is returned).
pub fn rows(
    obj: &Bound<'_, PyAny>,
    what: &str,
    widths: &[usize],
) -> PyResult<(usize, usize, Vec<f64>)> {
    let py = obj.py();
    let (shape, v) = f64_array(obj, what)?;
    match shape.as_slice() {
        [n, k] if widths.contains(k) => Ok((*n, *k, v)),
        _ => Err(input(
            py,
            format!("{what}: shape {shape:?}, expected (N, {})", join(widths)),
        )),
    }
}

/// An array-like as a vector of `n` values (`n = None`: any length).
pub fn vector(obj: &Bound<'_, PyAny>, what: &str, n: Option<usize>) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let (shape, v) = f64_array(obj, what)?;
    match (shape.as_slice(), n) {
        ([m], Some(n)) if *m == n => Ok(v),
        ([_], None) => Ok(v),
        _ => Err(input(
            py,
            format!(
                "{what}: shape {shape:?}, expected ({})",
                n.map_or("N".to_string(), |n| n.to_string())
            ),
        )),
    }
}

/// Non-negative integers (ids, types) from an array-like of `n` values.
pub fn integers(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<u64>> {
    let py = obj.py();
    let v = vector(obj, what, Some(n))?;
    v.iter()
        .map(|&x| {
            if x >= 0.0 && x.fract() == 0.0 && x < 2f64.powi(63) {
                Ok(x as u64)
            } else {
                Err(input(
                    py,
                    format!("{what}: {x} is not a non-negative integer"),
                ))
            }
        })
        .collect()
}

fn join(widths: &[usize]) -> String {
    widths
        .iter()
        .map(|w| w.to_string())
        .collect::<Vec<_>>()
        .join(" or ")
}

fn input(py: Python<'_>, message: String) -> PyErr {
    errors::to_py(py, granmod::Error::Invalid(message), errors::Context::Data)
}

/// A flat vector as a numpy array of `shape`.
pub fn shaped<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v).reshape(shape)?.into_any())
}

/// Named per-particle fields as a dict of 1-D arrays, name by name.
pub fn field_dict<'py, 'f>(
    py: Python<'py>,
    fields: impl IntoIterator<Item = &'f granmod::packing::Field>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for f in fields {
        d.set_item(&f.name, shaped(py, f.values.clone(), &[f.values.len()])?)?;
    }
    Ok(d)
}

/// Rows of three as an `(N, 3)` array.
pub fn rows3<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    v: &[[T; 3]],
) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<T> = v.iter().flatten().copied().collect();
    shaped(py, flat, &[v.len(), 3])
}

/// A matrix of the library's tensors as a 2-D array.
pub fn matrix<'py>(py: Python<'py>, m: &faer::Mat<f64>) -> PyResult<Bound<'py, PyAny>> {
    let (r, c) = (m.nrows(), m.ncols());
    let v: Vec<f64> = (0..r)
        .flat_map(|i| (0..c).map(move |j| m[(i, j)]))
        .collect();
    shaped(py, v, &[r, c])
}
