//! The figures of the paper, recomputed (`granmod paper --out DIR`): Figs 1-4 (closed forms
//! with the code's estimates on DEM fixtures on top, [`closed_form_figures`]), Fig. 5 (piece-wise `E`
//! from random particle groups, [`random_groups`]) and Fig. 6 (Voigt, piece-wise and the exact
//! network response on the DEM fixtures, [`fixtures`]; in 3D also on the dense frictionless
//! fixture), each in 2D and 3D, written as SVG
//! charts with their points as CSV, and one table CSV per figure with every number computed.

pub mod closed_form_figures;
pub mod fixtures;
pub mod random_groups;

use crate::app::chart::{Chart, Legend, Series, Style, write_csv, write_svg};
use crate::cell::Dim;
use crate::error::{Error, Result};
use fixtures::{Fixture, SweepRow};
use random_groups::{GroupFigure, GroupRow};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What `granmod paper` computes.
#[derive(Debug, Clone)]
pub struct PaperOptions {
    /// Groups per set in Fig. 5 (the paper used 800).
    pub groups: usize,
    /// Replica sets of groups for the standard deviations of Fig. 5.
    pub replicas: usize,
    /// Seed of the random groups.
    pub seed: u64,
    /// Ratios `Ks/Kn` per decade on the log axis (the sweep runs from 1e-3 to 1).
    pub ratios_per_decade: usize,
    /// The fixtures folder (holding `lmp_2d_disks/`, `lmp_hooke_history/` and
    /// `lmp_hooke_frictionless/`).
    pub fixtures: PathBuf,
    /// Void ratio the 2D groups stand for.
    pub void_ratio_2d: f64,
    /// Void ratio the 3D groups stand for.
    pub void_ratio_3d: f64,
}

impl Default for PaperOptions {
    fn default() -> Self {
        PaperOptions {
            groups: 800,
            replicas: 4,
            seed: 1,
            ratios_per_decade: 4,
            fixtures: PathBuf::from("fixtures"),
            // The void ratios of the two DEM fixtures (area fraction 0.804, volume fraction
            // 0.569), so that Figs 5 and 6 compare groups and packings at the same density.
            void_ratio_2d: 0.25,
            void_ratio_3d: 0.75,
        }
    }
}

/// The lowest `Ks/Kn` of the sweeps.
pub const RATIO_MIN: f64 = 1e-3;
/// The highest.
pub const RATIO_MAX: f64 = 1.0;

impl PaperOptions {
    /// The ratios of the sweeps: `ratios_per_decade` per decade from 1e-3 to 1.
    pub fn ratios(&self) -> Vec<f64> {
        let decades = (RATIO_MAX / RATIO_MIN).log10().round() as usize;
        closed_form_figures::log_range(
            RATIO_MIN,
            RATIO_MAX,
            decades * self.ratios_per_decade.max(1) + 1,
        )
    }
}

/// Everything computed for the figures.
pub struct PaperData {
    /// The 2D fixture and its sweep.
    pub disks: (Fixture, Vec<SweepRow>),
    /// The 3D fixture and its sweep.
    pub spheres: (Fixture, Vec<SweepRow>),
    /// The dense frictionless 3D fixture (mean coordination 6.5, nearer the paper's dense
    /// disks than the frictional fixtures) and its sweep.
    pub dense: (Fixture, Vec<SweepRow>),
    /// Fig. 5 for disks, its parameters and points.
    pub groups_2d: (GroupFigure, Vec<GroupRow>),
    /// Fig. 5 for spheres.
    pub groups_3d: (GroupFigure, Vec<GroupRow>),
}

/// Neighbours per group in Fig. 5: the paper's 3 to 6 for disks, 4 to 12 for spheres.
pub fn neighbour_range(dim: Dim) -> Vec<usize> {
    match dim {
        Dim::Two => (3..=6).collect(),
        Dim::Three => (4..=12).collect(),
    }
}

/// Compute every figure's numbers.
pub fn compute(opts: &PaperOptions) -> Result<PaperData> {
    if opts.groups == 0 {
        return Err(Error::Invalid(
            "--groups 0: expected at least one group".into(),
        ));
    }
    let ratios = opts.ratios();
    let disks = Fixture::load(&opts.fixtures.join("lmp_2d_disks"))?;
    let spheres = Fixture::load(&opts.fixtures.join("lmp_hooke_history"))?;
    let sweep_2d = fixtures::sweep(&disks, &ratios)?;
    let sweep_3d = fixtures::sweep(&spheres, &ratios)?;
    let dense = Fixture::load(&opts.fixtures.join("lmp_hooke_frictionless"))?;
    let sweep_dense = fixtures::sweep(&dense, &ratios)?;
    let fig = |dim: Dim, void_ratio: f64| GroupFigure {
        dim,
        groups: opts.groups,
        replicas: opts.replicas,
        seed: opts.seed,
        void_ratio,
        radius: 0.5,
        kn: fixtures::KN,
    };
    let f2 = fig(Dim::Two, opts.void_ratio_2d);
    let f3 = fig(Dim::Three, opts.void_ratio_3d);
    let g2 = random_groups::rows(&f2, &neighbour_range(Dim::Two), &ratios)?;
    let g3 = random_groups::rows(&f3, &neighbour_range(Dim::Three), &ratios)?;
    Ok(PaperData {
        disks: (disks, sweep_2d),
        spheres: (spheres, sweep_3d),
        dense: (dense, sweep_dense),
        groups_2d: (f2, g2),
        groups_3d: (f3, g3),
    })
}

/// Fig. 6: Voigt, best fit, piece-wise and the network response on a fixture.
pub fn fig6(fx: &Fixture, rows: &[SweepRow]) -> Chart {
    let pick = |f: &dyn Fn(&SweepRow) -> f64| rows.iter().map(|r| (r.ratio, f(r))).collect();
    Chart {
        title: format!(
            "Fig. 6: E on {} ({} particles, {} contacts)",
            fx.name,
            fx.packing.len(),
            fx.contacts.len()
        ),
        x_label: "Ks/Kn".into(),
        y_label: format!("E (Kn = {:e})", fixtures::KN),
        x_log: true,
        y_log: true,
        series: vec![
            Series::new("Voigt", pick(&|r| r.voigt.youngs), Style::Line),
            Series::new("network (exact)", pick(&|r| r.network.youngs), Style::Line),
            Series::new("piece-wise", pick(&|r| r.piecewise.youngs), Style::Line),
            Series::new("best fit", pick(&|r| r.best_fit.youngs), Style::Markers),
        ],
        legend: Legend::LowerRight,
    }
}

fn sweep_table(rows: &[SweepRow]) -> String {
    let mut s = String::from(
        "ratio,E_voigt,E_best_fit,E_piecewise,E_network,nu_voigt,nu_best_fit,nu_piecewise,nu_network,B_voigt,B_network,B_piecewise,G_voigt,G_network,G_piecewise,min_eig_voigt_minus_network,min_eig_network_minus_piecewise,network_seconds\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            r.ratio,
            r.voigt.youngs,
            r.best_fit.youngs,
            r.piecewise.youngs,
            r.network.youngs,
            r.voigt.poisson,
            r.best_fit.poisson,
            r.piecewise.poisson,
            r.network.poisson,
            r.voigt.bulk,
            r.network.bulk,
            r.piecewise.bulk,
            r.voigt.shear,
            r.network.shear,
            r.piecewise.shear,
            r.voigt_minus_network,
            r.network_minus_piecewise,
            r.network_seconds
        );
    }
    s
}

fn group_table(rows: &[GroupRow]) -> String {
    let mut s = String::from(
        "neighbours,ratio,E_voigt,E_best_fit,E_piecewise,E_piecewise_sd,E_piecewise_over_best_fit,E_piecewise_over_best_fit_sd,centres_regular,centres_singular,centres_ill_conditioned\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{},{}",
            r.neighbours,
            r.ratio,
            r.voigt,
            r.best_fit,
            r.piecewise,
            r.piecewise_sd,
            r.relative,
            r.relative_sd,
            r.centres.regular,
            r.centres.singular,
            r.centres.ill_conditioned
        );
    }
    s
}

/// Write every chart (`NAME.svg`, `NAME.csv`) and table (`NAME_table.csv`) into `out`,
/// creating it; returns the files written.
pub fn write(out: &Path, data: &PaperData) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).map_err(|e| Error::Io {
        file: out.to_path_buf(),
        source: e,
    })?;
    let mut written = Vec::new();
    let mut chart = |name: &str, c: &Chart| -> Result<()> {
        let svg = out.join(format!("{name}.svg"));
        let csv = out.join(format!("{name}.csv"));
        write_svg(&svg, c)?;
        write_csv(&csv, c)?;
        written.push(svg);
        written.push(csv);
        Ok(())
    };
    let (dfx, drows) = &data.disks;
    let (sfx, srows) = &data.spheres;
    let [f1, f2] = closed_form_figures::charts(sfx, srows, RATIO_MIN, RATIO_MAX);
    let [f3, f4] = closed_form_figures::charts(dfx, drows, RATIO_MIN, RATIO_MAX);
    chart("fig1_spheres_E", &f1)?;
    chart("fig2_spheres_nu", &f2)?;
    chart("fig3_disks_E", &f3)?;
    chart("fig4_disks_nu", &f4)?;
    let (g2, r2) = &data.groups_2d;
    let (g3, r3) = &data.groups_3d;
    let [f5, f5b] = random_groups::charts(g2, r2);
    chart("fig5_disks_groups_E", &f5)?;
    chart("fig5b_disks_groups_relative", &f5b)?;
    let [f5, f5b] = random_groups::charts(g3, r3);
    chart("fig5_spheres_groups_E", &f5)?;
    chart("fig5b_spheres_groups_relative", &f5b)?;
    chart("fig6_disks_fixture", &fig6(dfx, drows))?;
    chart("fig6_spheres_fixture", &fig6(sfx, srows))?;
    let (nfx, nrows) = &data.dense;
    chart("fig6_spheres_dense_fixture", &fig6(nfx, nrows))?;
    let mut table = |name: &str, text: String| -> Result<()> {
        let p = out.join(format!("{name}_table.csv"));
        crate::io::atomic::write_text(&p, &text)?;
        written.push(p);
        Ok(())
    };
    table("fig5_disks", group_table(r2))?;
    table("fig5_spheres", group_table(r3))?;
    table("fig6_disks", sweep_table(drows))?;
    table("fig6_spheres", sweep_table(srows))?;
    table("fig6_spheres_dense", sweep_table(nrows))?;
    Ok(written)
}

/// Compute everything and write it into `out` (what `granmod paper` does).
pub fn write_all(out: &Path, opts: &PaperOptions) -> Result<Vec<PathBuf>> {
    write(out, &compute(opts)?)
}
