//! Time series: one row per analysed frame (coordination, void ratio, fabric anisotropy and
//! the moduli of every estimate), written as CSV or JSON.

use crate::analysis::AnalysisResult;
use crate::estimate::EstimateKind;
use crate::tensor::Isotropic;
use serde::Serialize;
use std::fmt::Write as _;

/// One frame of a time series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeriesRow {
    /// 0-based frame index.
    pub frame: usize,
    /// The engine's timestep.
    pub timestep: u64,
    /// Particles.
    pub particles: usize,
    /// Contacts the estimates used.
    pub contacts: usize,
    /// `2 N_c / N`.
    pub coordination: f64,
    /// The same without rattlers.
    pub coordination_without_rattlers: f64,
    /// Rattlers.
    pub rattlers: usize,
    /// `e`.
    pub void_ratio: f64,
    /// `(λ_max - λ_min) / mean λ` of the global fabric `F` (0 for an isotropic fabric; 0 when
    /// there is no fabric).
    pub fabric_anisotropy: f64,
    /// Moduli by estimate, in the order the analysis computed them.
    pub moduli: Vec<(EstimateKind, Isotropic)>,
}

impl SeriesRow {
    /// The row of one analysed frame.
    pub fn new(frame: usize, timestep: u64, a: &AnalysisResult) -> SeriesRow {
        let fabric_anisotropy = a.fabric.as_ref().map_or(0.0, |f| {
            let ev = &f.eigenvalues[..a.dimension];
            let mean = ev.iter().sum::<f64>() / ev.len() as f64;
            let (lo, hi) = ev
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(*v), h.max(*v))
                });
            if mean > 0.0 { (hi - lo) / mean } else { 0.0 }
        });
        SeriesRow {
            frame,
            timestep,
            particles: a.particles,
            contacts: a.contacts,
            coordination: a.coordination.mean,
            coordination_without_rattlers: a.coordination.mean_without_rattlers,
            rattlers: a.coordination.rattlers,
            void_ratio: a.volumes.void_ratio,
            fabric_anisotropy,
            moduli: a.estimates.iter().map(|e| (e.kind, e.moduli)).collect(),
        }
    }
}

/// The estimates named in any row, in order of first appearance.
pub fn estimate_names(rows: &[SeriesRow]) -> Vec<EstimateKind> {
    let mut names: Vec<EstimateKind> = Vec::new();
    for r in rows {
        for (n, _) in &r.moduli {
            if !names.contains(n) {
                names.push(*n);
            }
        }
    }
    names
}

/// The series as CSV: one row per frame, four columns (`B`, `G`, `E`, `nu`) per estimate;
/// an estimate absent from a frame leaves its cells empty.
pub fn csv(rows: &[SeriesRow]) -> String {
    let names = estimate_names(rows);
    let mut s = csv_header(&names);
    for r in rows {
        s.push_str(&csv_row(r, &names));
    }
    s
}

/// The CSV header line (with its newline) for the estimates `names`.
pub fn csv_header(names: &[EstimateKind]) -> String {
    let mut s = String::from(
        "frame,timestep,particles,contacts,coordination,coordination_without_rattlers,rattlers,void_ratio,fabric_anisotropy",
    );
    for n in names {
        for m in ["B", "G", "E", "nu"] {
            let _ = write!(s, ",{n}_{m}");
        }
    }
    s.push('\n');
    s
}

/// One CSV line (with its newline) of [`csv`], the columns of `names`.
pub fn csv_row(r: &SeriesRow, names: &[EstimateKind]) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "{},{},{},{},{:e},{:e},{},{:e},{:e}",
        r.frame,
        r.timestep,
        r.particles,
        r.contacts,
        r.coordination,
        r.coordination_without_rattlers,
        r.rattlers,
        r.void_ratio,
        r.fabric_anisotropy
    );
    for n in names {
        match r.moduli.iter().find(|(k, _)| k == n) {
            Some((_, m)) => {
                let _ = write!(
                    s,
                    ",{:e},{:e},{:e},{:e}",
                    m.bulk, m.shear, m.youngs, m.poisson
                );
            }
            None => s.push_str(",,,,"),
        }
    }
    s.push('\n');
    s
}

/// The series as JSON, with a schema version.
pub fn json(rows: &[SeriesRow]) -> serde_json::Value {
    serde_json::json!({
        "schema": "granmod.series/1",
        "estimates": estimate_names(rows),
        "frames": rows.iter().map(|r| serde_json::json!({
            "frame": r.frame,
            "timestep": r.timestep,
            "particles": r.particles,
            "contacts": r.contacts,
            "coordination": r.coordination,
            "coordination_without_rattlers": r.coordination_without_rattlers,
            "rattlers": r.rattlers,
            "void_ratio": r.void_ratio,
            "fabric_anisotropy": r.fabric_anisotropy,
            "moduli": r.moduli.iter().map(|(k, m)| (k.name().to_string(), serde_json::json!(m))).collect::<serde_json::Map<_, _>>(),
        })).collect::<Vec<_>>(),
    })
}

/// The series as a text table (one line per frame: coordination, void ratio, and `E` of each
/// estimate).
pub fn table(rows: &[SeriesRow]) -> String {
    let names = estimate_names(rows);
    let mut s = format!(
        "{:>6} {:>12} {:>9} {:>7} {:>9} {:>9}",
        "frame", "timestep", "contacts", "z", "e", "fabric a"
    );
    for n in &names {
        let _ = write!(s, " {:>12}", format!("E {n}"));
    }
    s.push('\n');
    for r in rows {
        let _ = write!(
            s,
            "{:>6} {:>12} {:>9} {:>7.3} {:>9.4} {:>9.4}",
            r.frame, r.timestep, r.contacts, r.coordination, r.void_ratio, r.fabric_anisotropy
        );
        for n in &names {
            match r.moduli.iter().find(|(k, _)| k == n) {
                Some((_, m)) => {
                    let _ = write!(s, " {:>12.5e}", m.youngs);
                }
                None => {
                    let _ = write!(s, " {:>12}", "-");
                }
            }
        }
        s.push('\n');
    }
    s
}
