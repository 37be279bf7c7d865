//! The plots a run writes (SVG, with the plotted numbers as CSV beside each):
//! - `moduli_vs_ks.svg`: `E` and `ν` of Voigt and best fit against `Ks/Kn`, the closed forms
//!   (eqns 42-45, with the packing's own `N/V` and rms half branch length) as curves and the
//!   estimates computed on the packing as points on them (the paper's Figs 1-4);
//! - `moduli_series.svg`: `E` of every estimate along a trajectory (series runs only);
//! - `contact_normals.svg`: the distribution of the contact normals against the isotropic one.

use crate::analysis::{AnalysisResult, analyze};
use crate::app::chart::{Chart, Legend, Series, Style, write_csv, write_svg};
use crate::app::report::series::SeriesRow;
use crate::closed_form::{self, ClosedFormInput};
use crate::config::AnalysisConfig;
use crate::contact::law::Tangential;
use crate::contact::{ContactLaw, Contacts};
use crate::error::Result;
use crate::estimate::EstimateKind;
use crate::packing::Packing;
use std::path::{Path, PathBuf};

/// The `Ks/Kn` ratios at which the packing's own estimates are computed.
pub const SWEEP_RATIOS: [f64; 7] = [1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0];

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
        .collect()
}

/// `E` and `ν` against `Ks/Kn` (two charts): closed forms as lines, the packing's Voigt and
/// best-fit estimates (linear law with the mean `kn` of the analysis `a` of this packing and
/// its contacts `c`, run with `base`) as markers. The closed forms take the packing's `N`, `V`
/// and `r` as the analysis's own closed-form comparison does.
pub fn moduli_vs_ks(
    p: &Packing,
    c: &Contacts,
    base: &AnalysisConfig,
    a: &AnalysisResult,
) -> Result<[Chart; 2]> {
    let dim = p.dim();
    let kn = a.kn.mean;
    let n_c = c.len() as f64;
    let r = a.radii.rms_half_branch;
    let volume = a.volumes.total;
    let form = |ratio: f64, voigt: bool| {
        let x = ClosedFormInput {
            n_contacts: n_c,
            volume,
            kn,
            ks: ratio * kn,
            r,
        };
        if voigt {
            closed_form::voigt(dim, x)
        } else {
            closed_form::best_fit(dim, x)
        }
    };
    let grid = log_grid(SWEEP_RATIOS[0], 1.0, 61);
    let mut computed = Vec::new();
    for ratio in SWEEP_RATIOS {
        let config = AnalysisConfig {
            law: ContactLaw::Linear {
                kn,
                ks: Tangential::Ratio(ratio),
            },
            ..base.clone()
        }
        .with_estimates(&[EstimateKind::Voigt, EstimateKind::BestFit]);
        let a = analyze(p, c, &config)?;
        computed.push((ratio, a.estimates));
    }
    let chart = |label: &str, pick: fn(&crate::tensor::Isotropic) -> f64| {
        let mut series = Vec::new();
        for (name, voigt) in [("Voigt", true), ("best fit", false)] {
            series.push(Series::new(
                &format!("{name}, closed form"),
                grid.iter().map(|&x| (x, pick(&form(x, voigt)))).collect(),
                Style::Line,
            ));
        }
        for (name, key) in [
            ("Voigt", EstimateKind::Voigt),
            ("best fit", EstimateKind::BestFit),
        ] {
            series.push(Series::new(
                &format!("{name}, this packing"),
                computed
                    .iter()
                    .filter_map(|(x, est)| {
                        est.iter()
                            .find(|e| e.kind == key)
                            .map(|e| (*x, pick(&e.moduli)))
                    })
                    .collect(),
                Style::Markers,
            ));
        }
        Chart {
            title: format!(
                "{label} against Ks/Kn ({} particles, {} contacts, kn = {kn:.4e})",
                p.len(),
                c.len()
            ),
            x_label: "Ks/Kn".into(),
            y_label: label.into(),
            x_log: true,
            y_log: false,
            series,
            legend: Legend::LowerRight,
        }
    };
    Ok([chart("E", |m| m.youngs), chart("nu", |m| m.poisson)])
}

/// `E` of every estimate against the timestep.
pub fn moduli_series(rows: &[SeriesRow]) -> Chart {
    let series = crate::app::report::series::estimate_names(rows)
        .iter()
        .map(|n| {
            Series::new(
                n.name(),
                rows.iter()
                    .filter_map(|r| {
                        r.moduli
                            .iter()
                            .find(|(k, _)| k == n)
                            .map(|(_, m)| (r.timestep as f64, m.youngs))
                    })
                    .collect(),
                Style::Line,
            )
        })
        .collect();
    Chart {
        title: format!(
            "Young's modulus along the trajectory ({} frames)",
            rows.len()
        ),
        x_label: "timestep".into(),
        y_label: "E".into(),
        x_log: false,
        y_log: false,
        series,
        legend: Legend::UpperLeft,
    }
}

/// Bins of the normal distributions.
pub const NORMAL_BINS: usize = 18;

/// The distribution of the contact normals. In 3D: for each axis `k`, the density of
/// `|n · e_k|` on `[0, 1]` (uniform, density 1, for isotropic normals). In 2D: the density of
/// the normal's angle on `[0°, 180°)` (`n` and `-n` are one normal; uniform, density 1/180).
pub fn contact_normals(c: &Contacts) -> Chart {
    let n = c.len().max(1) as f64;
    let mut series = Vec::new();
    let (x_label, y_label, reference) = if c.dim.n() == 3 {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let mut h = [0usize; NORMAL_BINS];
            for ct in &c.list {
                let b = ((ct.n()[k].abs() * NORMAL_BINS as f64) as usize).min(NORMAL_BINS - 1);
                h[b] += 1;
            }
            series.push(Series::new(
                &format!("|n_{axis}|"),
                h.iter()
                    .enumerate()
                    .map(|(b, &m)| {
                        (
                            (b as f64 + 0.5) / NORMAL_BINS as f64,
                            m as f64 / n * NORMAL_BINS as f64,
                        )
                    })
                    .collect(),
                Style::Line,
            ));
        }
        ("|n_k|", "density", vec![(0.0, 1.0), (1.0, 1.0)])
    } else {
        let width = 180.0 / NORMAL_BINS as f64;
        let mut h = [0usize; NORMAL_BINS];
        for ct in &c.list {
            let n = ct.n();
            let deg = n[1].atan2(n[0]).to_degrees().rem_euclid(180.0);
            let b = ((deg / width) as usize).min(NORMAL_BINS - 1);
            h[b] += 1;
        }
        series.push(Series::new(
            "contact normals",
            h.iter()
                .enumerate()
                .map(|(b, &m)| ((b as f64 + 0.5) * width, m as f64 / n / width))
                .collect(),
            Style::Bars { width: width * 0.9 },
        ));
        (
            "angle of the normal (degrees)",
            "density (1/degree)",
            vec![(0.0, 1.0 / 180.0), (180.0, 1.0 / 180.0)],
        )
    };
    series.push(Series::new("isotropic", reference, Style::Line));
    Chart {
        title: format!("Distribution of the {} contact normals", c.len()),
        x_label: x_label.into(),
        y_label: y_label.into(),
        x_log: false,
        y_log: false,
        series,
        legend: Legend::LowerRight,
    }
}

/// Write a chart as `DIR/NAME.svg` and its points as `DIR/NAME.csv`.
pub fn write(dir: &Path, name: &str, chart: &Chart) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|source| crate::error::Error::Io {
        file: dir.to_path_buf(),
        source,
    })?;
    let svg = dir.join(format!("{name}.svg"));
    let csv = dir.join(format!("{name}.csv"));
    write_svg(&svg, chart)?;
    write_csv(&csv, chart)?;
    Ok(vec![svg, csv])
}
