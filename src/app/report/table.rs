//! `granmod analyze`: the analysis of one frame as the table a user reads, and as one line
//! per estimate (`--quiet`).

use crate::analysis::AnalysisResult;
use std::fmt::Write as _;

/// The table a user reads: the packing, its fabrics, one row per estimate with the closed
/// forms beside it, the inversions, the energy ordering, the network solve and the notes.
pub fn table(a: &AnalysisResult, header: &str, law: &str) -> String {
    let mut s = format!("{header}\n");
    packing_lines(&mut s, a, law);
    local_lines(&mut s, a);
    estimate_rows(&mut s, a);
    used_line(&mut s, a);
    inversion_line(&mut s, a);
    closed_form_lines(&mut s, a);
    if let Some(r) = &a.network {
        network_line(&mut s, r);
    }
    if let Some(w) = &a.walls {
        s.push_str(&super::walls::lines(w));
    }
    for n in &a.notes {
        let _ = writeln!(s, "note: {n}");
    }
    s
}

/// The packing, its contacts, the law and the global fabric.
fn packing_lines(s: &mut String, a: &AnalysisResult, law: &str) {
    let what = if a.dimension == 2 { "disks" } else { "spheres" };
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
}

/// The local fabric classes and their conditions.
fn local_lines(s: &mut String, a: &AnalysisResult) {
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
}

/// One row per estimate, with its closed form beside it.
fn estimate_rows(s: &mut String, a: &AnalysisResult) {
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
            e.kind, m.youngs, m.poisson, m.bulk, m.shear, e.anisotropy
        );
        if let Some((_, c)) = a.closed_forms.iter().find(|(k, _)| *k == e.kind) {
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
}

/// The contacts each estimate used, and those it left out.
fn used_line(s: &mut String, a: &AnalysisResult) {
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
                e.kind, u.used, u.zero_stiffness
            ))
        })
        .collect();
    if !used.is_empty() {
        let _ = writeln!(s, "contacts used: {}", used.join("; "));
    }
}

/// What each inversion from flexibility to stiffness did.
fn inversion_line(s: &mut String, a: &AnalysisResult) {
    let inversions: Vec<String> = a
        .estimates
        .iter()
        .filter_map(|e| {
            e.inversion.map(|r| {
                format!(
                    "{} condition {:.3e} residual {:.1e}{}",
                    e.kind,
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
}

/// Which closed forms, with which radius, and the energy ordering against Voigt.
fn closed_form_lines(s: &mut String, a: &AnalysisResult) {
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
}

/// What the network solve did.
fn network_line(s: &mut String, r: &crate::estimate::network::NetworkReport) {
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

/// The one-line-per-estimate result that `--quiet` prints.
pub fn quiet(a: &AnalysisResult) -> String {
    let mut s = String::new();
    for e in &a.estimates {
        let m = e.moduli;
        let _ = writeln!(
            s,
            "{} E={:.6e} nu={:.6} B={:.6e} G={:.6e}",
            e.kind, m.youngs, m.poisson, m.bulk, m.shear
        );
    }
    s
}
