//! Keyword arguments into the library's one configuration, [`AnalysisConfig`]: the keywords
//! are put into the tables of a scene file (`law`, `effects`, `estimates`, `network`,
//! `policies`) and the configuration is read from them by its own serde implementation, so
//! that there is no second option system and an unknown key or a wrong type fails with the
//! message a scene file gets.

use crate::errors::{self, Context, OrPy};
use granmod::config::Estimates;
use granmod::{AnalysisConfig, EstimateKind};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde_json::{Map, Value};

/// The keywords of `analyze` (and of every function that analyses) that make the
/// configuration.
#[derive(Default)]
pub struct ConfigArgs<'py> {
    /// `[law] kind`, or the whole `[law]` table as a dict.
    pub law: Option<Bound<'py, PyAny>>,
    /// `[law] kn`.
    pub kn: Option<f64>,
    /// `[law] ks`.
    pub ks: Option<f64>,
    /// `[law] ks_ratio`.
    pub ks_ratio: Option<f64>,
    /// `[law] kt`.
    pub kt: Option<f64>,
    /// `[law] materials`: a list of `{"youngs_modulus": E, "poisson_ratio": nu}`.
    pub materials: Option<Bound<'py, PyAny>>,
    /// Estimate names (`("voigt", "network")`), or the `[estimates]` table as a dict.
    pub estimates: Option<Bound<'py, PyAny>>,
    /// `"direct"`, `"cg"`, or the `[network]` table as a dict.
    pub network: Option<Bound<'py, PyAny>>,
    /// The `[policies]` table as a dict.
    pub policies: Option<Bound<'py, PyAny>>,
    /// Every other keyword: the `[effects]` table.
    pub effects: Option<Bound<'py, PyDict>>,
}

impl ConfigArgs<'_> {
    /// Whether no keyword was given.
    pub fn is_empty(&self) -> bool {
        self.law.is_none()
            && [self.kn, self.ks, self.ks_ratio, self.kt]
                .iter()
                .all(Option::is_none)
            && self.materials.is_none()
            && self.estimates.is_none()
            && self.network.is_none()
            && self.policies.is_none()
            && self.effects.as_ref().is_none_or(|e| e.is_empty())
    }
}

/// A Python value as JSON (through the `json` module, so that dicts, lists, tuples, numbers,
/// strings and booleans keep their meaning).
fn to_json(py: Python<'_>, what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    let text: String = py
        .import("json")?
        .call_method1("dumps", (obj,))
        .and_then(|s| s.extract())
        .map_err(|e| errors::config(py, format!("{what}: not a plain value ({e})")))?;
    serde_json::from_str(&text).map_err(|e| errors::config(py, format!("{what}: {e}")))
}

/// The `[law]` table: a dict as given, or `kind` (default `linear`), with the law keywords.
fn law_table(py: Python<'_>, a: &ConfigArgs<'_>) -> PyResult<Value> {
    let mut t = match &a.law {
        Some(obj) if obj.is_instance_of::<PyString>() => {
            let mut m = Map::new();
            m.insert("kind".into(), Value::String(obj.extract()?));
            m
        }
        Some(obj) => match to_json(py, "law", obj)? {
            Value::Object(m) => m,
            _ => {
                return Err(errors::config(
                    py,
                    "law: expected a kind (\"linear\", \"hertz-lammps\", \"hertz-mindlin\") or a dict of the [law] table".into(),
                ));
            }
        },
        None => {
            let mut m = Map::new();
            m.insert("kind".into(), Value::String("linear".into()));
            m
        }
    };
    let numbers = [
        ("kn", a.kn),
        ("ks", a.ks),
        ("ks_ratio", a.ks_ratio),
        ("kt", a.kt),
    ];
    let mut keys: Vec<(&str, Value)> = numbers
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| (k, serde_json::json!(v))))
        .collect();
    if let Some(m) = &a.materials {
        keys.push(("materials", to_json(py, "materials", m)?));
    }
    for (k, v) in keys {
        if t.insert(k.to_string(), v).is_some() {
            return Err(errors::config(
                py,
                format!("law: `{k}` given both in the law table and as a keyword"),
            ));
        }
    }
    Ok(Value::Object(t))
}

/// The `[estimates]` table: a dict as given; a name or a sequence of names means exactly
/// those estimates, as the command line's `--estimates` does.
fn estimates_table(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_instance_of::<PyDict>() {
        return to_json(py, "estimates", obj);
    }
    let names: Vec<String> = if obj.is_instance_of::<PyString>() {
        vec![obj.extract()?]
    } else {
        obj.try_iter()
            .and_then(|it| {
                it.map(|n| n.and_then(|n| n.extract::<String>()))
                    .collect()
            })
            .map_err(|_| {
                errors::config(
                    py,
                    "estimates: expected a sequence of names such as (\"voigt\", \"network\") or a dict of the [estimates] table".into(),
                )
            })?
    };
    let kinds = names
        .iter()
        .map(|n| n.parse::<EstimateKind>())
        .collect::<granmod::Result<Vec<_>>>()
        .or_py(py, Context::Config)?;
    serde_json::to_value(Estimates::only(&kinds)).map_err(|e| errors::config(py, e.to_string()))
}

/// The `[network]` table: a solver name or a dict.
fn network_table(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_instance_of::<PyString>() {
        let s: String = obj.extract()?;
        return Ok(serde_json::json!({ "solver": s }));
    }
    to_json(py, "network", obj)
}

/// The configuration the keywords describe, validated as a scene's is.
pub fn build(py: Python<'_>, a: &ConfigArgs<'_>) -> PyResult<AnalysisConfig> {
    let mut tables = Map::new();
    tables.insert("law".into(), law_table(py, a)?);
    if let Some(e) = &a.estimates {
        tables.insert("estimates".into(), estimates_table(py, e)?);
    }
    if let Some(n) = &a.network {
        tables.insert("network".into(), network_table(py, n)?);
    }
    if let Some(p) = &a.policies {
        tables.insert("policies".into(), to_json(py, "policies", p)?);
    }
    if let Some(e) = a.effects.as_ref().filter(|e| !e.is_empty()) {
        tables.insert("effects".into(), to_json(py, "effects", e.as_any())?);
    }
    let config: AnalysisConfig = serde_json::from_value(Value::Object(tables))
        .map_err(|e| errors::config(py, e.to_string()))?;
    config.validate().or_py(py, Context::Config)?;
    Ok(config)
}

/// The configuration as the tables of a scene file (what `config` returns to Python).
pub fn tables(config: &AnalysisConfig) -> Result<Value, String> {
    serde_json::to_value(config).map_err(|e| e.to_string())
}
