//! The Python extension module `granmod._granmod`: granmod's library from Python, numpy in and
//! out. Packings are read from dumps or made from arrays, contacts are searched or handed
//! over, and an analysis is configured by the keywords of a scene file's tables into the
//! library's one `AnalysisConfig`. Every computation runs with the GIL released; errors are
//! the Python exceptions of `granmod._errors`, with the command line's messages.
//!
//! The pure-Python package around it (`python/granmod/`) adds the OVITO and freud adapters,
//! the Dask trajectory runner and the exception classes.

mod analysis;
mod arrays;
mod config;
mod contacts;
mod errors;
mod frames;
mod packing;

use pyo3::prelude::*;

/// granmod's Python module.
#[pymodule]
fn _granmod(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<packing::PyPacking>()?;
    m.add_class::<contacts::PyContacts>()?;
    m.add_class::<analysis::PyConfig>()?;
    m.add_class::<analysis::PyAnalysis>()?;
    m.add_class::<analysis::PyEstimate>()?;
    m.add_class::<analysis::PyModuli>()?;
    m.add_class::<frames::PyFrameIndex>()?;
    m.add_function(wrap_pyfunction!(packing::read_dump, m)?)?;
    m.add_function(wrap_pyfunction!(contacts::contacts, m)?)?;
    m.add_function(wrap_pyfunction!(contacts::contacts_from_pairs, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::analyze, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::estimate_names, m)?)?;
    Ok(())
}
