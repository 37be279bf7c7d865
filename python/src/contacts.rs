//! `granmod.Contacts`: the contact network of a packing, from the library's kd-tree search
//! (`contacts`) or from pairs found elsewhere (`contacts_from_pairs`: OVITO's or freud's
//! neighbour lists), with the branch vectors and overlaps as arrays.

use crate::arrays;
use crate::errors::{Context, OrPy};
use crate::packing::PyPacking;
use granmod::{Contacts, DetectOptions};
use pyo3::prelude::*;

/// The contacts of one packing.
#[pyclass(name = "Contacts", module = "granmod", frozen)]
pub struct PyContacts {
    /// The library's contacts.
    pub inner: Contacts,
    /// Where they came from (`kd-tree`, or the name given with the pairs).
    pub source: String,
}

#[pymethods]
impl PyContacts {
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Contacts({} contacts of {} particles, from {})",
            self.inner.len(),
            self.inner.n_particles,
            self.source
        )
    }

    /// Particle indices `(a, b)` of each contact, `a < b`, (M, 2).
    #[getter]
    fn pairs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<i64> = self
            .inner
            .list
            .iter()
            .flat_map(|c| [c.a() as i64, c.b() as i64])
            .collect();
        arrays::shaped(py, v, &[self.inner.len(), 2])
    }

    /// Branch vectors from the centre of `a` to (the image of) `b`, (M, 3).
    #[getter]
    fn branch<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let l: Vec<[f64; 3]> = self.inner.list.iter().map(|c| c.l).collect();
        arrays::rows3(py, &l)
    }

    /// `r_a + r_b - |l|`, (M,).
    #[getter]
    fn overlap<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.inner.list.iter().map(|c| c.overlap).collect();
        arrays::shaped(py, v, &[self.inner.len()])
    }

    /// The periodic image of `b` each branch vector reaches, (M, 3).
    #[getter]
    fn image<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<[i32; 3]> = self.inner.list.iter().map(|c| c.image).collect();
        arrays::rows3(py, &v)
    }

    /// The search tolerance (pairs with `|l| <= r_a + r_b + tol`).
    #[getter]
    fn tol(&self) -> f64 {
        self.inner.tolerance
    }

    /// Where the contacts came from.
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }
}

/// The contacts of a packing by the library's search: pairs with
/// `|l| <= r_a + r_b + tol` over periodic images.
#[pyfunction]
#[pyo3(signature = (packing, tol=0.0))]
pub fn contacts(py: Python<'_>, packing: &PyPacking, tol: f64) -> PyResult<PyContacts> {
    let p = &packing.inner;
    let c = py
        .detach(|| detect_checked(p, tol))
        .or_py(py, Context::Data)?;
    Ok(PyContacts {
        inner: c,
        source: "kd-tree".into(),
    })
}

fn detect_checked(p: &granmod::Packing, tol: f64) -> granmod::Result<Contacts> {
    if !(tol >= 0.0 && tol.is_finite()) {
        return Err(granmod::Error::Invalid(format!(
            "contact tolerance {tol}: expected a finite value >= 0"
        )));
    }
    granmod::detect(p, &DetectOptions { tolerance: tol })
}

/// Contacts from index pairs found elsewhere (an engine's contact list, OVITO's bonds,
/// freud's neighbour list): branch vectors by minimum image; `source` names them in records.
#[pyfunction]
#[pyo3(signature = (packing, pairs, source="pairs".to_string()))]
pub fn contacts_from_pairs(
    py: Python<'_>,
    packing: &PyPacking,
    pairs: &Bound<'_, PyAny>,
    source: String,
) -> PyResult<PyContacts> {
    let (m, _, v) = arrays::rows(pairs, "pairs", &[2])?;
    let mut list = Vec::with_capacity(m);
    for r in v.chunks(2) {
        let ok = |x: f64| x >= 0.0 && x.fract() == 0.0;
        if !(ok(r[0]) && ok(r[1])) {
            return Err(granmod::Error::Invalid(format!(
                "pairs: ({}, {}) are not particle indices",
                r[0], r[1]
            )))
            .or_py(py, Context::Data);
        }
        list.push((r[0] as usize, r[1] as usize));
    }
    let p = &packing.inner;
    let c = py
        .detach(|| granmod::contact::from_list(p, &list))
        .or_py(py, Context::Data)?;
    Ok(PyContacts { inner: c, source })
}
