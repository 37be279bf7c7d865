//! The JSON records, assembled in one place: the record of one analysed frame (schema
//! `granmod.analysis/1`: every tensor's 81 components under the estimate's name, the symmetric
//! stiffness in Mandel form, fabrics, closed forms, notes, timings), with the scene, the plan
//! and the work counts beside it, and the record of a series (`granmod.run/1`).

use crate::analysis::AnalysisResult;
use crate::app::scene::Scene;
use crate::app::scene::run::{FrameResult, RunResult};
use crate::error::{Error, Result};
use crate::estimate::{EstimateKind, Sum};
use crate::plan::Stage;
use crate::tensor::Tensor4;
use serde_json::{Value, json};

/// The JSON schema identifier written into every record.
pub const SCHEMA: &str = "granmod.analysis/1";

fn mat_rows(m: &faer::Mat<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| json!(m[(i, j)])).collect()))
            .collect(),
    )
}

fn tensor_json(t: &Tensor4) -> Value {
    json!(t.components())
}

/// The full record. `input` describes where the data came from.
pub fn to_json(a: &AnalysisResult, input: Value, law: Value) -> Value {
    let mut estimates = serde_json::Map::new();
    for e in &a.estimates {
        let cf = a.closed_form(e.kind);
        let mut rec = json!({
            "kind": e.sum,
            "components": tensor_json(&e.raw),
            "components_note": match e.sum {
                Sum::Stiffness if e.kind == EstimateKind::Network => "C_ijkl of the network response, row-major in (i,j,k,l), symmetric by construction",
                Sum::Stiffness => "C_ijkl as eqn 26 defines it, row-major in (i,j,k,l), unsymmetrized",
                Sum::Flexibility => "H_ijkl as the estimate's sum defines it, row-major in (i,j,k,l), unsymmetrized",
            },
            "stiffness_symmetric_components": tensor_json(&e.stiffness.to_tensor4()),
            "stiffness_mandel": mat_rows(&e.stiffness.mandel()),
            "moduli": e.moduli,
            "anisotropy": e.anisotropy,
            "symmetry_defects": e.defects,
            "inversion": e.inversion,
            "infinite_compliance_contacts": e.infinite_compliance_contacts,
            "contacts_used": e.contacts,
            "closed_form": cf,
        });
        if let Some(h) = &e.flexibility {
            rec["flexibility_mandel"] = mat_rows(&h.mandel());
        }
        estimates.insert(e.kind.name().to_string(), rec);
    }
    json!({
        "schema": SCHEMA,
        "input": input,
        "law": law,
        "packing": {
            "particles": a.particles,
            "dimension": a.dimension,
            "volume": a.volumes.total,
            "volume_method": a.volumes.method,
            "solid_volume": a.volumes.solid,
            "void_ratio": a.volumes.void_ratio,
        },
        "contacts": {
            "count": a.contacts,
            "mean_coordination": a.coordination.mean,
            "mean_coordination_without_rattlers": a.coordination.mean_without_rattlers,
            "rattlers": a.coordination.rattlers,
            "zero_contacts": a.coordination.zero_contacts,
            "rattler_criterion": a.coordination.criterion,
            "kn": a.kn,
            "ks": a.ks,
            "uniform_stiffness": a.uniform_stiffness,
            "zero_stiffness": a.zero_stiffness,
        },
        "radii": a.radii,
        "fabric": a.fabric,
        "local_fabrics": { "policy": a.local_policy, "counts": a.local, "conditions": a.local_conditions },
        "network": a.network,
        "walls": a.walls,
        "estimates": Value::Object(estimates),
        "notes": a.notes,
        "below_voigt_min_eigenvalue": a.below_voigt.iter().map(|(k, v)| (k.name().to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
        "timings_seconds": a.timings.iter().map(|(k, v)| (stage_name(*k), json!(v))).collect::<serde_json::Map<_, _>>(),
    })
}

fn stage_name(s: Stage) -> String {
    serde_json::to_value(s)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

fn to_value<T: serde::Serialize>(v: &T) -> Result<Value> {
    serde_json::to_value(v).map_err(|e| Error::Invalid(format!("JSON: {e}")))
}

/// The record of one analysed frame of a scene: the analysis record with the contact stage's
/// and the executor's work counts.
pub fn frame(scene: &Scene, r: &FrameResult) -> Result<Value> {
    let input = json!({
        "file": scene.input.dump.display().to_string(),
        "frame": r.index,
        "timestep": r.timestep,
        "contacts_from": r.contacts_source,
    });
    let law = to_value(&LawRecord(&scene.config.law))?;
    let mut v = to_json(&r.analysis, input, law);
    v["work"] = json!({
        "contacts": r.contact_work,
        "analysis": r.analysis.work,
    });
    Ok(v)
}

/// The full record of a run: for one frame, that frame's record; for a series,
/// `granmod.run/1` with every frame's record. Both carry the scene and the plan.
pub fn run(scene: &Scene, r: &RunResult) -> Result<Value> {
    let mut v = if scene.input.frames.is_series() {
        let frames = if r.records.is_empty() {
            vec![frame(scene, &r.last)?]
        } else {
            r.records.clone()
        };
        json!({
            "schema": "granmod.run/1",
            "series": crate::app::report::series::json(&r.series),
            "frames": frames,
        })
    } else {
        frame(scene, &r.last)?
    };
    v["scene"] = to_value(scene)?;
    v["plan"] = to_value(&r.plan)?;
    Ok(v)
}

/// A law as the scene writes it (the `[law]` table).
struct LawRecord<'a>(&'a crate::contact::ContactLaw);

impl serde::Serialize for LawRecord<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        crate::config::law_table::serialize(self.0, s)
    }
}
