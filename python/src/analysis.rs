//! `granmod.Config`, `granmod.analyze` and what it returns: `Analysis` (estimates by name,
//! the command line's JSON record, the series row, per-particle fields), `Estimate` (tensors
//! as numpy arrays) and `Moduli`.
//!
//! An analysis runs as one frame of a scene (`app::scene::one_frame`): the scene is the
//! packing's input (its file and frame, or `in-memory packing`), the configuration, and JSON
//! output, so that `to_dict()` is the record `granmod analyze FILE --json` prints for the same
//! options, built by the same function.

use crate::arrays;
use crate::config::{self, ConfigArgs};
use crate::contacts::PyContacts;
use crate::errors::{self, Context, OrPy};
use crate::packing::{PyPacking, in_memory_input};
use granmod::app::report::{record, series::SeriesRow};
use granmod::app::scene::one_frame::{GivenContacts, run_packing};
use granmod::app::scene::run::RunResult;
use granmod::app::scene::{Format, Outputs, Scene};
use granmod::estimate::Sum;
use granmod::plan::DataShape;
use granmod::{AnalysisConfig, Estimate, EstimateKind, Isotropic, Plan};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// The configuration of an analysis (the library's `AnalysisConfig`): the keywords of
/// `analyze`, read as the tables of a scene file.
#[pyclass(name = "Config", module = "granmod", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyConfig {
    /// The library's configuration.
    pub inner: AnalysisConfig,
}

#[pymethods]
impl PyConfig {
    /// `Config(kn=..., ks=..., law="linear", estimates=(...), network="direct",
    /// policies={...}, **effects)`: the keywords of `analyze`.
    #[new]
    #[pyo3(signature = (kn=None, ks=None, law=None, estimates=None, *, ks_ratio=None, kt=None, materials=None, network=None, policies=None, **effects))]
    #[allow(clippy::too_many_arguments)]
    fn new<'py>(
        py: Python<'py>,
        kn: Option<f64>,
        ks: Option<f64>,
        law: Option<Bound<'py, PyAny>>,
        estimates: Option<Bound<'py, PyAny>>,
        ks_ratio: Option<f64>,
        kt: Option<f64>,
        materials: Option<Bound<'py, PyAny>>,
        network: Option<Bound<'py, PyAny>>,
        policies: Option<Bound<'py, PyAny>>,
        effects: Option<Bound<'py, PyDict>>,
    ) -> PyResult<PyConfig> {
        let args = ConfigArgs {
            law,
            kn,
            ks,
            ks_ratio,
            kt,
            materials,
            estimates,
            network,
            policies,
            effects,
        };
        Ok(PyConfig {
            inner: config::build(py, &args)?,
        })
    }

    /// The configuration from the tables of a scene file, as `to_dict` gives them.
    #[staticmethod]
    fn from_dict(py: Python<'_>, tables: &Bound<'_, PyAny>) -> PyResult<PyConfig> {
        let text: String = py
            .import("json")?
            .call_method1("dumps", (tables,))?
            .extract()?;
        let inner: AnalysisConfig =
            serde_json::from_str(&text).map_err(|e| errors::config(py, e.to_string()))?;
        inner.validate().or_py(py, Context::Config)?;
        Ok(PyConfig { inner })
    }

    /// The tables of a scene file (`law`, `effects`, `estimates`, `network`, `policies`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = config::tables(&self.inner).map_err(|e| errors::config(py, e))?;
        json_to_py(py, &v)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let from = py.get_type::<PyConfig>().getattr("from_dict")?;
        let tables = slf.get().to_dict(py)?;
        PyTuple::new(py, [from, PyTuple::new(py, [tables])?.into_any()])
    }

    fn __repr__(&self) -> String {
        format!("Config({:?})", self.inner)
    }
}

/// A JSON value as Python objects (through the `json` module: floats round-trip exactly).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| errors::config(py, e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The scene a packing's analysis is one frame of.
pub fn scene_of(packing: &PyPacking, config: AnalysisConfig, tol: f64) -> (Scene, usize) {
    let (mut input, index) = match &packing.source {
        Some(s) => (s.input.clone(), s.index),
        None => (in_memory_input(), 0),
    };
    input.contact_tol = tol;
    let output = Outputs {
        format: Format::Json,
        ..Outputs::default()
    };
    (
        Scene {
            input,
            config,
            output,
        },
        index,
    )
}

/// The isotropic moduli of an estimate.
#[pyclass(name = "Moduli", module = "granmod", frozen)]
#[derive(Clone, Copy)]
pub struct PyModuli {
    /// Bulk modulus.
    #[pyo3(get, name = "B")]
    pub bulk: f64,
    /// Shear modulus.
    #[pyo3(get, name = "G")]
    pub shear: f64,
    /// Young's modulus.
    #[pyo3(get, name = "E")]
    pub youngs: f64,
    /// Poisson ratio.
    #[pyo3(get)]
    pub nu: f64,
}

impl From<Isotropic> for PyModuli {
    fn from(m: Isotropic) -> PyModuli {
        PyModuli {
            bulk: m.bulk,
            shear: m.shear,
            youngs: m.youngs,
            nu: m.poisson,
        }
    }
}

#[pymethods]
impl PyModuli {
    fn __repr__(&self) -> String {
        format!(
            "Moduli(B={:e}, G={:e}, E={:e}, nu={})",
            self.bulk, self.shear, self.youngs, self.nu
        )
    }

    /// `{"B": ..., "G": ..., "E": ..., "nu": ...}`.
    #[pyo3(name = "to_dict")]
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("B", self.bulk)?;
        d.set_item("G", self.shear)?;
        d.set_item("E", self.youngs)?;
        d.set_item("nu", self.nu)?;
        Ok(d)
    }
}

/// One estimate of the elastic tensor.
#[pyclass(name = "Estimate", module = "granmod", frozen)]
pub struct PyEstimate {
    inner: Estimate,
}

#[pymethods]
impl PyEstimate {
    /// `voigt`, `best_fit`, `piecewise`, `piecewise_energy` or `network`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind.name()
    }

    /// The symmetric stiffness `C_ijkl`, (d, d, d, d).
    #[getter]
    fn tensor<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = self.inner.stiffness.to_tensor4();
        let d = t.dim.n();
        arrays::shaped(py, t.components(), &[d, d, d, d])
    }

    /// The tensor the estimate's sum defines, unsymmetrized: a stiffness or a flexibility
    /// (see `sum`), (d, d, d, d).
    #[getter]
    fn raw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = self.inner.raw.dim.n();
        arrays::shaped(py, self.inner.raw.components(), &[d, d, d, d])
    }

    /// `"stiffness"` or `"flexibility"`: what `raw` is.
    #[getter]
    fn sum(&self) -> &'static str {
        match self.inner.sum {
            Sum::Stiffness => "stiffness",
            Sum::Flexibility => "flexibility",
        }
    }

    /// The symmetric stiffness in Mandel form, (6, 6) in 3D, (3, 3) in 2D.
    #[getter]
    fn mandel<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::matrix(py, &self.inner.stiffness.mandel())
    }

    /// The symmetric flexibility in Mandel form, for flexibility estimates (else None).
    #[getter]
    fn flexibility_mandel<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.inner
            .flexibility
            .as_ref()
            .map(|h| arrays::matrix(py, &h.mandel()))
            .transpose()
    }

    /// Isotropic projection of the stiffness.
    #[getter]
    fn moduli(&self) -> PyModuli {
        self.inner.moduli.into()
    }

    /// Relative norm of the non-isotropic part of the stiffness.
    #[getter]
    fn anisotropy(&self) -> f64 {
        self.inner.anisotropy
    }

    fn __repr__(&self) -> String {
        let m = self.inner.moduli;
        format!(
            "Estimate({}: E={:e}, nu={}, B={:e}, G={:e})",
            self.inner.kind.name(),
            m.youngs,
            m.poisson,
            m.bulk,
            m.shear
        )
    }
}

/// The result of analysing one frame.
#[pyclass(name = "Analysis", module = "granmod", frozen)]
pub struct PyAnalysis {
    run: RunResult,
    record: serde_json::Value,
    fields: Option<Vec<granmod::fields::Field>>,
}

impl PyAnalysis {
    fn find(&self, name: &str) -> Option<&Estimate> {
        self.run
            .last
            .analysis
            .estimates
            .iter()
            .find(|e| e.kind.name() == name)
    }
}

/// A series row as a dict with the columns of the command line's `--series` CSV.
pub fn row_dict<'py>(py: Python<'py>, r: &SeriesRow) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("frame", r.frame)?;
    d.set_item("timestep", r.timestep)?;
    d.set_item("particles", r.particles)?;
    d.set_item("contacts", r.contacts)?;
    d.set_item("coordination", r.coordination)?;
    d.set_item(
        "coordination_without_rattlers",
        r.coordination_without_rattlers,
    )?;
    d.set_item("rattlers", r.rattlers)?;
    d.set_item("void_ratio", r.void_ratio)?;
    d.set_item("fabric_anisotropy", r.fabric_anisotropy)?;
    for (kind, m) in &r.moduli {
        let n = kind.name();
        d.set_item(format!("{n}_B"), m.bulk)?;
        d.set_item(format!("{n}_G"), m.shear)?;
        d.set_item(format!("{n}_E"), m.youngs)?;
        d.set_item(format!("{n}_nu"), m.poisson)?;
    }
    Ok(d)
}

#[pymethods]
impl PyAnalysis {
    /// One estimate by name (`analysis["voigt"]`).
    fn __getitem__(&self, name: &str) -> PyResult<PyEstimate> {
        match self.find(name) {
            Some(e) => Ok(PyEstimate { inner: e.clone() }),
            None => Err(pyo3::exceptions::PyKeyError::new_err(format!(
                "no estimate `{name}` in this analysis (it has {})",
                self.estimates().join(", ")
            ))),
        }
    }

    fn __contains__(&self, name: &str) -> bool {
        self.find(name).is_some()
    }

    /// The names of the estimates computed, in the order of the report.
    #[getter]
    fn estimates(&self) -> Vec<&'static str> {
        self.run
            .last
            .analysis
            .estimates
            .iter()
            .map(|e| e.kind.name())
            .collect()
    }

    /// The record `granmod analyze FILE --json` prints for the same scene (schema
    /// `granmod.analysis/1`, with the scene and the plan).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.record)
    }

    /// This frame's row of `granmod analyze --series` (the CSV's columns).
    fn series_row<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = SeriesRow::new(
            self.run.last.index,
            self.run.last.timestep,
            &self.run.last.analysis,
        );
        row_dict(py, &r)
    }

    /// Per-particle fields (coordination, rattler, local volume, local fabric eigenvalues,
    /// ...) by name, when `analyze(..., fields=True)` kept them; else an empty dict.
    #[getter]
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        arrays::field_dict(py, self.fields.iter().flatten())
    }

    /// What was done to keep the numbers finite (the report's notes).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.run.last.analysis.notes.clone()
    }

    /// The plan that ran, as `--explain` prints it.
    #[getter]
    fn plan(&self) -> String {
        self.run.plan.to_string()
    }

    /// Contacts the estimates used.
    #[getter]
    fn contacts(&self) -> usize {
        self.run.last.analysis.contacts
    }

    /// Mean coordination `2 N_c / N`.
    #[getter]
    fn coordination(&self) -> f64 {
        self.run.last.analysis.coordination.mean
    }

    /// Void ratio.
    #[getter]
    fn void_ratio(&self) -> f64 {
        self.run.last.analysis.volumes.void_ratio
    }

    fn __repr__(&self) -> String {
        let a = &self.run.last.analysis;
        let rows: Vec<String> = a
            .estimates
            .iter()
            .map(|e| format!("{} E={:.5e}", e.kind.name(), e.moduli.youngs))
            .collect();
        format!(
            "Analysis({} particles, {} contacts; {})",
            a.particles,
            a.contacts,
            rows.join(", ")
        )
    }
}

/// Run one frame: plan, analyse, and build the record (the GIL released throughout).
fn run_frame(
    scene: &Scene,
    index: usize,
    packing: granmod::Packing,
    given: Option<GivenContacts>,
    fields: bool,
) -> granmod::Result<PyAnalysis> {
    let mut io = scene.io();
    io.particle_fields |= fields;
    let plan = Plan::new(&scene.config, &DataShape::of(&packing), &io);
    let run = run_packing(scene, plan, index, packing, given)?;
    let record = record::run(scene, &run)?;
    let fields = if fields {
        Some(granmod::fields::particle_fields(&run.last.analysis, None)?)
    } else {
        None
    };
    Ok(PyAnalysis {
        run,
        record,
        fields,
    })
}

/// Analyse a packing: the contact law (`kn`, `ks` or `ks_ratio` for the linear law; `law`
/// a kind or a whole `[law]` table), the estimates, the network solver, the policies and the
/// effects (every other keyword) as in a scene file, or a ready `config`. Contacts are searched
/// unless given. `fields=True` keeps the per-particle fields.
#[pyfunction]
#[pyo3(signature = (packing, kn=None, ks=None, law=None, estimates=None, contacts=None, *, config=None, ks_ratio=None, kt=None, materials=None, network=None, policies=None, fields=false, **effects))]
#[allow(clippy::too_many_arguments)]
pub fn analyze<'py>(
    py: Python<'py>,
    packing: &PyPacking,
    kn: Option<f64>,
    ks: Option<f64>,
    law: Option<Bound<'py, PyAny>>,
    estimates: Option<Bound<'py, PyAny>>,
    contacts: Option<PyRef<'py, PyContacts>>,
    config: Option<PyRef<'py, PyConfig>>,
    ks_ratio: Option<f64>,
    kt: Option<f64>,
    materials: Option<Bound<'py, PyAny>>,
    network: Option<Bound<'py, PyAny>>,
    policies: Option<Bound<'py, PyAny>>,
    fields: bool,
    effects: Option<Bound<'py, PyDict>>,
) -> PyResult<PyAnalysis> {
    let args = ConfigArgs {
        law,
        kn,
        ks,
        ks_ratio,
        kt,
        materials,
        estimates,
        network,
        policies,
        effects,
    };
    let config = match config {
        Some(c) if args.is_empty() => c.inner.clone(),
        Some(_) => {
            return Err(errors::config(
                py,
                "give either config= or the configuration's keywords, not both".into(),
            ));
        }
        None => config::build(py, &args)?,
    };
    if let Some(c) = &contacts
        && (c.inner.n_particles != packing.inner.len() || c.inner.dim != packing.inner.dim())
    {
        return Err(granmod::Error::Invalid(format!(
            "contacts of a packing of {} particles ({}D) given for a packing of {} ({}D)",
            c.inner.n_particles,
            c.inner.dim.n(),
            packing.inner.len(),
            packing.inner.dim().n()
        )))
        .or_py(py, Context::Data);
    }
    let tol = contacts.as_ref().map_or(0.0, |c| c.inner.tolerance);
    let (scene, index) = scene_of(packing, config, tol);
    let given = contacts.map(|c| GivenContacts {
        source: c.source.clone(),
        contacts: c.inner.clone(),
    });
    let p = packing.inner.clone();
    py.detach(|| run_frame(&scene, index, p, given, fields))
        .or_py(py, Context::Data)
}

/// Which estimates exist, by name (for documentation and checks).
#[pyfunction]
pub fn estimate_names() -> Vec<&'static str> {
    EstimateKind::ALL.iter().map(|k| k.name()).collect()
}
