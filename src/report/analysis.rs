//! `granmod analyze`: the analysis as a readable table and as the full JSON record (schema
//! `granmod.analysis/1`), with all components of every tensor under the estimate's name.

use crate::analysis::Analysis;
use crate::estimate::Kind;
use crate::tensor::Tensor4;
use serde_json::{Value, json};
use std::fmt::Write as _;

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
pub fn to_json(a: &Analysis, input: Value, law: Value) -> Value {
    let mut estimates = serde_json::Map::new();
    for e in &a.estimates {
        let cf = a
            .closed_forms
            .iter()
            .find(|(n, _)| *n == e.name)
            .map(|(_, c)| c);
        let mut rec = json!({
            "kind": e.kind,
            "components": tensor_json(&e.raw),
            "components_note": match e.kind {
                Kind::Stiffness if e.name == "network" => "C_ijkl of the network response, row-major in (i,j,k,l), symmetric by construction",
                Kind::Stiffness => "C_ijkl as eqn 26 defines it, row-major in (i,j,k,l), unsymmetrized",
                Kind::Flexibility => "H_ijkl as the estimate's sum defines it, row-major in (i,j,k,l), unsymmetrized",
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
        estimates.insert(e.name.clone(), rec);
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
        "estimates": Value::Object(estimates),
        "notes": a.notes,
        "below_voigt_min_eigenvalue": a.below_voigt.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
        "timings_seconds": a.timings.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
    })
}

/// The table a user reads.
pub fn table(a: &Analysis, header: &str, law: &str) -> String {
    let mut s = String::new();
    let what = if a.dimension == 2 { "disks" } else { "spheres" };
    let _ = writeln!(s, "{header}");
    let _ = writeln!(
        s,
        "packing   {} {what} ({}D), V = {:.6e}, void ratio e = {:.6}",
        a.particles, a.dimension, a.volumes.total, a.volumes.void_ratio
    );
    let _ = writeln!(
        s,
        "contacts  {}, z = {:.4} ({:.4} without {} rattlers)",
        a.contacts,
        a.coordination.mean,
        a.coordination.mean_without_rattlers,
        a.coordination.rattlers
    );
    let _ = writeln!(s, "law       {law}");
    if !a.uniform_stiffness {
        let _ = writeln!(
            s,
            "          kn mean {:.4e} (min {:.3e}, max {:.3e}); ks mean {:.4e}",
            a.kn.mean, a.kn.min, a.kn.max, a.ks.mean
        );
    }
    if let Some(f) = &a.fabric {
        let d = a.dimension;
        let ev: Vec<String> = f.eigenvalues[..d]
            .iter()
            .map(|v| format!("{v:.5e}"))
            .collect();
        let tr: f64 = f.eigenvalues[..d].iter().sum();
        let dev = f.eigenvalues[..d]
            .iter()
            .map(|v| (v - tr / d as f64).abs())
            .fold(0.0, f64::max)
            / (tr / d as f64);
        let _ = writeln!(
            s,
            "fabric    eigenvalues {} (max deviation from isotropy {:.3e}; condition {:.3}, inversion residual {:.1e})",
            ev.join(" "),
            dev,
            f.condition,
            f.residual
        );
    }
    if let Some(c) = a.local {
        let _ = writeln!(
            s,
            "local     {} regular, {} singular, {} ill-conditioned, {} without contacts (policy {:?})",
            c.regular, c.singular, c.ill_conditioned, c.no_contacts, a.local_policy
        );
    }
    if let Some(c) = a.local_conditions {
        let _ = writeln!(
            s,
            "          condition median {:.3e}, max of the regular ones {:.3e}, max overall {:.3e} (singular and ill-conditioned ones under the policy); inversion residual max {:.1e}",
            c.median, c.max_regular, c.max_finite, c.max_residual
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:<17} {:>12} {:>9} {:>12} {:>12} {:>8} | {:>12} {:>9} {:>9} {:>9}",
        "estimate", "E", "nu", "B", "G", "aniso", "closed E", "nu", "dev E", "dev B"
    );
    for e in &a.estimates {
        let m = e.moduli;
        let _ = write!(
            s,
            "{:<17} {:>12.5e} {:>9.5} {:>12.5e} {:>12.5e} {:>8.4}",
            e.name, m.youngs, m.poisson, m.bulk, m.shear, e.anisotropy
        );
        if let Some((_, c)) = a.closed_forms.iter().find(|(n, _)| *n == e.name) {
            let _ = write!(
                s,
                " | {:>12.5e} {:>9.5} {:>+9.2e} {:>+9.2e}",
                c.rms_half_branch.youngs,
                c.rms_half_branch.poisson,
                c.deviation_youngs,
                c.deviation_bulk
            );
        }
        let _ = writeln!(s);
    }
    let used: Vec<String> = a
        .estimates
        .iter()
        .filter_map(|e| {
            let u = e.contacts?;
            let soft = match u.policy {
                Some(p) if u.below_floor > 0 => {
                    format!(", {} below the floor ({p})", u.below_floor)
                }
                _ => String::new(),
            };
            Some(format!(
                "{} {} ({} with kn = 0 left out{soft})",
                e.name, u.used, u.zero_stiffness
            ))
        })
        .collect();
    if !used.is_empty() {
        let _ = writeln!(s, "contacts used: {}", used.join("; "));
    }
    let inversions: Vec<String> = a
        .estimates
        .iter()
        .filter_map(|e| {
            e.inversion.map(|r| {
                format!(
                    "{} condition {:.3e} residual {:.1e}{}",
                    e.name,
                    r.condition,
                    r.residual,
                    if r.dropped > 0 {
                        format!(" ({} dropped)", r.dropped)
                    } else {
                        String::new()
                    }
                )
            })
        })
        .collect();
    if !inversions.is_empty() {
        let _ = writeln!(
            s,
            "inversions (scaled flexibility to stiffness): {}",
            inversions.join("; ")
        );
    }
    let _ = writeln!(
        s,
        "closed forms: eqns {} for the Voigt row, {} for the others, with r = sqrt(mean |l|²/4) = {:.6e} (mean radius {:.6e}, mean |l|/2 {:.6e})",
        if a.dimension == 3 { "42" } else { "43" },
        if a.dimension == 3 { "44" } else { "45" },
        a.radii.rms_half_branch,
        a.radii.nominal,
        a.radii.mean_half_branch
    );
    if let Some((_, c)) = a.closed_forms.first() {
        let _ = writeln!(
            s,
            "  with the mean radius instead: E = {:.5e}; with mean |l|/2: E = {:.5e} ({} form)",
            c.nominal_radius.youngs, c.mean_half_branch.youngs, c.form
        );
    }
    if !a.below_voigt.is_empty() {
        let parts: Vec<String> = a
            .below_voigt
            .iter()
            .map(|(n, v)| {
                format!(
                    "{n} {} ({:+.2e})",
                    if *v >= -1e-10 { "below" } else { "NOT below" },
                    v
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "energy ordering against Voigt (min eigenvalue of C_V - C over max of C_V): {}",
            parts.join(", ")
        );
    }
    if let Some(r) = &a.network {
        let worst = r.residuals.iter().copied().fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "network: {} DOFs ({} per particle: translations{}{}{}), {} empty rows removed, {} fixed, {} solved, {} nonzeros; {}; residual {:.2e}{}{}",
            r.dof_total,
            r.dof_per_particle,
            if r.rotations { " + rotations" } else { "" },
            if r.tangential {
                ", tangential springs"
            } else {
                ", normal springs only"
            },
            if r.prestress { ", prestress" } else { "" },
            r.dof_empty,
            r.dof_fixed,
            r.dof_solved,
            r.nonzeros,
            r.solver,
            worst,
            if r.iterations.is_empty() {
                String::new()
            } else {
                format!(", iterations {:?}", r.iterations)
            },
            r.condition
                .map_or(String::new(), |k| format!(", condition ~{k:.2e}"))
        );
    }
    for n in &a.notes {
        let _ = writeln!(s, "note: {n}");
    }
    s
}

/// The one-line-per-estimate result that `--quiet` prints.
pub fn quiet(a: &Analysis) -> String {
    let mut s = String::new();
    for e in &a.estimates {
        let m = e.moduli;
        let _ = writeln!(
            s,
            "{} E={:.6e} nu={:.6} B={:.6e} G={:.6e}",
            e.name, m.youngs, m.poisson, m.bulk, m.shear
        );
    }
    s
}
