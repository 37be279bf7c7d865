//! Fig. 5: the piece-wise `E` against `Ks/Kn` from sets of random particle groups, one set
//! per coordination number `N^a` (disks 3 to 6 as in the paper; spheres 4 to 12), with the
//! Voigt and best-fit estimates of the same groups. The spread of an estimate from one set is
//! measured, not assumed: independent replica sets (other seeds) give its standard deviation.

use crate::app::chart::{Chart, Legend, Series, Style};
use crate::cell::Dim;
use crate::error::Result;
use crate::estimate::fabric::LocalCounts;
use crate::groups::{GroupOptions, GroupSet, random_groups};

/// One point of Fig. 5.
#[derive(Debug, Clone)]
pub struct GroupRow {
    /// Neighbours per group.
    pub neighbours: usize,
    /// `Ks/Kn`.
    pub ratio: f64,
    /// Voigt `E` of the main set.
    pub voigt: f64,
    /// Best-fit `E` of the main set.
    pub best_fit: f64,
    /// Piece-wise `E` of the main set.
    pub piecewise: f64,
    /// Standard deviation of the piece-wise `E` over the replica sets (0 without replicas).
    pub piecewise_sd: f64,
    /// Piece-wise over best-fit `E` of the main set: the effect of the local fabrics alone.
    pub relative: f64,
    /// Its standard deviation over the replica sets.
    pub relative_sd: f64,
    /// Local fabric classes of the main set's centres.
    pub centres: LocalCounts,
}

/// What Fig. 5 is computed from.
#[derive(Debug, Clone, Copy)]
pub struct GroupFigure {
    /// 2D or 3D.
    pub dim: Dim,
    /// Groups per set.
    pub groups: usize,
    /// Replica sets for the standard deviations.
    pub replicas: usize,
    /// Seed of the main set (replica `k` uses `seed + k`).
    pub seed: u64,
    /// Void ratio of the packing the groups stand for.
    pub void_ratio: f64,
    /// Particle radius.
    pub radius: f64,
    /// Normal contact stiffness.
    pub kn: f64,
}

fn sd(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

/// Every `(N^a, ratio)` point.
pub fn rows(fig: &GroupFigure, neighbours: &[usize], ratios: &[f64]) -> Result<Vec<GroupRow>> {
    let mut out = Vec::new();
    for &n in neighbours {
        let sets: Vec<GroupSet> = (0..=fig.replicas as u64)
            .map(|k| {
                let o = GroupOptions::new(fig.dim, n, fig.radius, fig.void_ratio, fig.seed + k);
                random_groups(&o, fig.groups)
            })
            .collect::<Result<_>>()?;
        for &ratio in ratios {
            let est = sets
                .iter()
                .map(|s| s.estimates(fig.kn, ratio * fig.kn, Default::default()))
                .collect::<Result<Vec<_>>>()?;
            let pw: Vec<f64> = est[1..].iter().map(|e| e.piecewise.moduli.youngs).collect();
            let rel: Vec<f64> = est[1..]
                .iter()
                .map(|e| e.piecewise.moduli.youngs / e.best_fit.moduli.youngs)
                .collect();
            let main = &est[0];
            out.push(GroupRow {
                neighbours: n,
                ratio,
                voigt: main.voigt.moduli.youngs,
                best_fit: main.best_fit.moduli.youngs,
                piecewise: main.piecewise.moduli.youngs,
                piecewise_sd: sd(&pw),
                relative: main.piecewise.moduli.youngs / main.best_fit.moduli.youngs,
                relative_sd: sd(&rel),
                centres: main.centres,
            });
        }
    }
    Ok(out)
}

/// The charts: `E` (piece-wise lines, Voigt markers) and piece-wise over best fit.
pub fn charts(fig: &GroupFigure, rows: &[GroupRow]) -> [Chart; 2] {
    let mut ns: Vec<usize> = rows.iter().map(|r| r.neighbours).collect();
    ns.dedup();
    let what = match fig.dim {
        Dim::Two => "disks",
        Dim::Three => "spheres",
    };
    let pick = |n: usize, f: &dyn Fn(&GroupRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.neighbours == n)
            .map(|r| (r.ratio, f(r)))
            .collect()
    };
    let mut e = Vec::new();
    for &n in &ns {
        e.push(Series::new(
            &format!("piece-wise N^a={n}"),
            pick(n, &|r| r.piecewise),
            Style::Line,
        ));
    }
    // Voigt for the extreme coordinations only: the lines in between are ordered alike.
    let mut extremes: Vec<usize> = ns.first().copied().into_iter().collect();
    if let Some(&last) = ns.last().filter(|&&l| Some(l) != ns.first().copied()) {
        extremes.push(last);
    }
    for &n in &extremes {
        e.push(Series::new(
            &format!("Voigt N^a={n}"),
            pick(n, &|r| r.voigt),
            Style::Markers,
        ));
    }
    let rel = ns
        .iter()
        .map(|&n| Series::new(&format!("N^a={n}"), pick(n, &|r| r.relative), Style::Line))
        .collect();
    let d = 2.0 * fig.radius;
    [
        Chart {
            title: format!(
                "Fig. 5: piece-wise E, {} random groups of {what} (e = {})",
                fig.groups, fig.void_ratio
            ),
            x_label: "Ks/Kn".into(),
            y_label: format!("E / Kn (diameter {d})"),
            x_log: true,
            y_log: true,
            series: e,
            legend: Legend::LowerRight,
        },
        Chart {
            title: format!("Fig. 5b: piece-wise over best-fit E, random groups of {what}"),
            x_label: "Ks/Kn".into(),
            y_label: "E_piecewise / E_bestfit".into(),
            x_log: true,
            y_log: false,
            series: rel,
            legend: Legend::MiddleLeft,
        },
    ]
}
