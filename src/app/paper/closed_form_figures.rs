//! Figs 1-4: `E` and `ν` against `Ks/Kn` from the closed forms (eqns 42-45) as curves, with
//! the Voigt and best-fit estimates the code computes on a DEM fixture as points on top. `E`
//! is shown as `E V / (N r² Kn)`, which makes the curves independent of the packing; the
//! fixture's points use its own `N`, `V` and `r² = mean |l|²/4`.

use super::fixtures::{Fixture, KN, SweepRow};
use crate::app::chart::{Chart, Legend, Series, Style};
use crate::cell::Dim;
use crate::closed_form::{self, ClosedFormInput};

/// Points per closed-form curve.
const CURVE_POINTS: usize = 61;

/// The closed forms at unit `N`, `V`, `r`, `Kn`: `E` comes out as `E V / (N r² Kn)`.
fn unit(dim: Dim, ratio: f64) -> (crate::tensor::Isotropic, crate::tensor::Isotropic) {
    let x = ClosedFormInput {
        n_contacts: 1.0,
        volume: 1.0,
        kn: 1.0,
        ks: ratio,
        r: 1.0,
    };
    (closed_form::voigt(dim, x), closed_form::best_fit(dim, x))
}

/// Log-spaced ratios from `lo` to `hi`.
pub fn log_range(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.log10(), hi.log10());
    (0..n)
        .map(|k| 10f64.powf(a + (b - a) * k as f64 / (n.max(2) - 1) as f64))
        .collect()
}

/// The two charts (`E`, then `ν`) for one dimension: Figs 1-2 (spheres) or 3-4 (disks).
pub fn charts(fx: &Fixture, rows: &[SweepRow], lo: f64, hi: f64) -> [Chart; 2] {
    let dim = fx.dim();
    let (eq_v, eq_b, what, figs) = match dim {
        Dim::Three => ("42", "44", "spheres", (1, 2)),
        Dim::Two => ("43", "45", "disks", (3, 4)),
    };
    let curve = log_range(lo, hi, CURVE_POINTS);
    let line = |f: &dyn Fn(f64) -> f64| curve.iter().map(|&x| (x, f(x))).collect::<Vec<_>>();
    let r = fx.rms_half_branch();
    let norm = fx.contacts.len() as f64 * r * r * KN / fx.packing.cell.volume();
    let e_curves = vec![
        Series::new(
            &format!("Voigt, eqn {eq_v}"),
            line(&|x| unit(dim, x).0.youngs),
            Style::Line,
        ),
        Series::new(
            &format!("best fit, eqn {eq_b}"),
            line(&|x| unit(dim, x).1.youngs),
            Style::Line,
        ),
        Series::new(
            &format!("Voigt on {}", fx.name),
            rows.iter()
                .map(|w| (w.ratio, w.voigt.youngs / norm))
                .collect(),
            Style::Markers,
        ),
        Series::new(
            &format!("best fit on {}", fx.name),
            rows.iter()
                .map(|w| (w.ratio, w.best_fit.youngs / norm))
                .collect(),
            Style::Markers,
        ),
    ];
    let nu_curves = vec![
        Series::new(
            &format!("Voigt, eqn {eq_v}"),
            line(&|x| unit(dim, x).0.poisson),
            Style::Line,
        ),
        Series::new(
            &format!("best fit, eqn {eq_b}"),
            line(&|x| unit(dim, x).1.poisson),
            Style::Line,
        ),
        Series::new(
            &format!("Voigt on {}", fx.name),
            rows.iter().map(|w| (w.ratio, w.voigt.poisson)).collect(),
            Style::Markers,
        ),
        Series::new(
            &format!("best fit on {}", fx.name),
            rows.iter().map(|w| (w.ratio, w.best_fit.poisson)).collect(),
            Style::Markers,
        ),
    ];
    [
        Chart {
            title: format!("Fig. {}: Young's modulus, {what}", figs.0),
            x_label: "Ks/Kn".into(),
            y_label: "E V / (N r² Kn)".into(),
            x_log: true,
            y_log: false,
            series: e_curves,
            legend: Legend::UpperLeft,
        },
        Chart {
            title: format!("Fig. {}: Poisson's ratio, {what}", figs.1),
            x_label: "Ks/Kn".into(),
            y_label: "ν".into(),
            x_log: true,
            y_log: false,
            series: nu_curves,
            legend: Legend::UpperRight,
        },
    ]
}
