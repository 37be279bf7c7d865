//! granmod's errors as Python exceptions: the classes live in `granmod/_errors.py`
//! (`GranmodError` and its subclasses); this maps each [`granmod::Error`] variant onto one of
//! them with the command line's own message, and the file and line as attributes.

use granmod::Error;
use pyo3::prelude::*;
use pyo3::types::PyType;

/// Where an error arose, which decides its class where the variant alone does not:
/// [`Error::Invalid`] is a configuration error while the configuration is read, an input error
/// once data is involved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Context {
    /// Reading keyword arguments into an `AnalysisConfig`.
    Config,
    /// Reading files or analysing data.
    Data,
}

/// The exception class `name` of `granmod._errors`.
fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyType>> {
    let module = py.import("granmod._errors")?;
    Ok(module.getattr(name)?.cast_into::<PyType>()?)
}

/// The Python exception for a granmod error: `DumpError` (with `file` and `line`) for what is
/// wrong in or with an input file, `ConfigError` for a configuration, `InputError` for data
/// that does not fit the request.
pub fn to_py(py: Python<'_>, e: Error, ctx: Context) -> PyErr {
    let message = e.to_string();
    let (name, file, line) = class_of(&e, ctx);
    match class(py, name) {
        Ok(ty) => PyErr::from_type(ty, (message, file, line)),
        Err(import_failed) => import_failed,
    }
}

/// The class of an error with its file and line; an error inside a frame of a trajectory is
/// the class of the error itself; an output that could not be written is a plain
/// `GranmodError` naming the output.
fn class_of(e: &Error, ctx: Context) -> (&'static str, Option<String>, Option<usize>) {
    match e {
        Error::Parse { file, line, .. } => {
            ("DumpError", Some(file.display().to_string()), Some(*line))
        }
        Error::Io { file, .. } => ("DumpError", Some(file.display().to_string()), None),
        Error::Write { file, .. } => ("GranmodError", Some(file.display().to_string()), None),
        Error::InFrame { error, .. } => class_of(error, ctx),
        Error::Invalid(_) if ctx == Context::Config => ("ConfigError", None, None),
        Error::Invalid(_) => ("InputError", None, None),
    }
}

/// A configuration error from a message (unknown keys, wrong types: serde's words).
pub fn config(py: Python<'_>, message: String) -> PyErr {
    to_py(py, Error::Invalid(message), Context::Config)
}

/// Map a `granmod::Result` into a `PyResult` in a context.
pub trait OrPy<T> {
    /// The value, or the Python exception of the error.
    fn or_py(self, py: Python<'_>, ctx: Context) -> PyResult<T>;
}

impl<T> OrPy<T> for granmod::Result<T> {
    fn or_py(self, py: Python<'_>, ctx: Context) -> PyResult<T> {
        self.map_err(|e| to_py(py, e, ctx))
    }
}
