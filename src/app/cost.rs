//! What accuracy costs in time: for one packing, every estimate and every network-solver
//! setting with its wall time and its error in `B` and `G` against the exact response, and
//! the piece-wise estimate from random subsets of particle groups (the paper's Sec. 5.4
//! represents a packing by its particle groups) against the full one.
//!
//! The exact response is the direct solve up to the automatic network limit
//! ([`NETWORK_AUTO_LIMIT`]: its time grows as N² and its memory by ~200 kB a particle) and CG to
//! [`REFERENCE_TOL`] beyond it, whose error against the direct solve is far below the
//! tolerances the table compares (a test checks the two references' errors against each other).

use crate::analysis::PreparedFrame;
use crate::app::chart::{Chart, Legend, Series, Style};
use crate::config::AnalysisConfig;
use crate::contact::{ContactLaw, Contacts, Coordination, RattlerCriterion};
use crate::error::Result;
use crate::estimate::fabric::{self, LocalPolicy};
use crate::estimate::network::{NetworkOptions, Preconditioner, Solver, network};
use crate::estimate::piecewise::{PiecewiseForm, piecewise};
use crate::estimate::{FrameView, best_fit::best_fit, voigt::voigt};
use crate::packing::Packing;
use crate::plan::{NETWORK_AUTO_LIMIT, Plan};
use crate::tensor::Isotropic;
use serde::Serialize;
use std::time::Instant;

/// One line of the cost table.
#[derive(Debug, Clone, Serialize)]
pub struct CostRow {
    /// What was computed.
    pub method: String,
    /// Wall time, seconds (the estimate alone: contacts, stiffness and volumes are shared).
    pub seconds: f64,
    /// Its moduli.
    pub moduli: Isotropic,
    /// `(B - B_ref) / B_ref`.
    pub error_bulk: f64,
    /// `(G - G_ref) / G_ref`.
    pub error_shear: f64,
    /// What the error is measured against.
    pub reference: Reference,
}

/// What a row's error is measured against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Reference {
    /// The exact network response (by [`ExactBy`]).
    #[serde(rename = "exact")]
    Exact,
    /// The piece-wise estimate from all particle groups.
    #[serde(rename = "piecewise")]
    Piecewise,
}

impl std::fmt::Display for Reference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Reference::Exact => "exact",
            Reference::Piecewise => "piecewise",
        })
    }
}

/// How the exact network response is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExactBy {
    /// The direct solve.
    Direct,
    /// Block-Jacobi CG to [`REFERENCE_TOL`].
    TightCg,
}

impl ExactBy {
    /// The direct solve up to [`NETWORK_AUTO_LIMIT`] particles, tight CG beyond.
    pub fn for_particles(n: usize) -> ExactBy {
        if n > NETWORK_AUTO_LIMIT {
            ExactBy::TightCg
        } else {
            ExactBy::Direct
        }
    }

    fn solver(self) -> Solver {
        match self {
            ExactBy::Direct => Solver::Direct,
            ExactBy::TightCg => Solver::Cg {
                tol: REFERENCE_TOL,
                max_iter: 1_000_000,
                precond: Preconditioner::BlockJacobi,
            },
        }
    }

    fn method(self) -> String {
        match self {
            ExactBy::Direct => "network direct".into(),
            ExactBy::TightCg => format!("network reference cg tol {REFERENCE_TOL:.0e}"),
        }
    }
}

/// The tolerance of the CG that stands for the exact response where the direct solve does not
/// run: two decades below the tightest tolerance compared (`1e-10`), so that the errors it
/// shows are the compared solve's, not its own.
pub const REFERENCE_TOL: f64 = 1e-12;

/// The options of a cost run.
#[derive(Debug, Clone)]
pub struct CostOptions {
    /// The contact law.
    pub law: ContactLaw,
    /// CG tolerances to try.
    pub tolerances: Vec<f64>,
    /// CG preconditioners to try, each at every tolerance (rows `network cg tol T` for block
    /// Jacobi, `network cg two-level tol T` for the two-level one).
    pub preconditioners: Vec<Preconditioner>,
    /// Subset sizes for the piece-wise estimate from particle groups.
    pub group_counts: Vec<usize>,
    /// Seed of the random subsets.
    pub seed: u64,
    /// How the exact response is computed.
    pub exact_by: ExactBy,
}

impl Default for CostOptions {
    fn default() -> Self {
        CostOptions {
            law: ContactLaw::Linear {
                kn: 1.0,
                ks: crate::contact::law::Tangential::Ratio(0.4),
            },
            tolerances: (2..=10).map(|k| 10f64.powi(-k)).collect(),
            preconditioners: vec![Preconditioner::BlockJacobi, Preconditioner::TwoLevel],
            group_counts: vec![10, 30, 100, 300, 1000],
            seed: 1,
            exact_by: ExactBy::Direct,
        }
    }
}

/// The method name of a CG row.
fn cg_method(precond: Preconditioner, tol: f64) -> String {
    match precond {
        Preconditioner::BlockJacobi => format!("network cg tol {tol:.0e}"),
        Preconditioner::TwoLevel => format!("network cg two-level tol {tol:.0e}"),
    }
}

fn rel(x: f64, r: f64) -> f64 {
    if r != 0.0 { (x - r) / r } else { x - r }
}

/// Times `f`, returning its wall time and its moduli.
fn timed(f: &mut dyn FnMut() -> Result<Isotropic>) -> Result<(f64, Isotropic)> {
    let t = Instant::now();
    let m = f()?;
    Ok((t.elapsed().as_secs_f64(), m))
}

/// A row of `method`, timed at `seconds`, against `reference` (`of`).
fn row(
    method: String,
    (seconds, m): (f64, Isotropic),
    of: Isotropic,
    reference: Reference,
) -> CostRow {
    CostRow {
        method,
        seconds,
        moduli: m,
        error_bulk: rel(m.bulk, of.bulk),
        error_shear: rel(m.shear, of.shear),
        reference,
    }
}

/// Time every estimate and solver setting on one packing.
pub fn cost(p: &Packing, contacts: &Contacts, opts: &CostOptions) -> Result<Vec<CostRow>> {
    let plan = Plan::for_packing(&AnalysisConfig::new(opts.law.clone()), p);
    let frame = PreparedFrame::new(&plan, p, contacts)?;
    let net = frame.view();
    let boundary = crate::analysis::boundary_particles(p);
    let solve = |solver: Solver| -> Result<Isotropic> {
        let o = NetworkOptions {
            rotations: true,
            solver,
        };
        Ok(network(&net, &p.radii, &boundary, &o, None)?
            .stiffness
            .isotropic())
    };
    let (t_exact, exact) = timed(&mut || solve(opts.exact_by.solver()))?;
    let (mut rows, local) = estimate_rows(&net, exact)?;
    for &precond in &opts.preconditioners {
        for &tol in &opts.tolerances {
            let r = timed(&mut || {
                solve(Solver::Cg {
                    tol,
                    max_iter: 1_000_000,
                    precond,
                })
            })?;
            rows.push(row(cg_method(precond, tol), r, exact, Reference::Exact));
        }
    }
    rows.push(row(
        opts.exact_by.method(),
        (t_exact, exact),
        exact,
        Reference::Exact,
    ));
    let full_pw = rows
        .iter()
        .find(|r| r.method == "piecewise")
        .map(|r| r.moduli);
    if let Some(full_pw) = full_pw {
        rows.extend(group_rows(p, contacts, &frame, &local, full_pw, opts));
    }
    Ok(rows)
}

/// The closed-form estimates' rows against the exact response, and the local fabrics the
/// piece-wise estimate used.
fn estimate_rows(
    net: &FrameView,
    exact: Isotropic,
) -> Result<(Vec<CostRow>, fabric::LocalFabrics)> {
    let mut rows = Vec::new();
    let mut push = |method: &str, r: (f64, Isotropic)| {
        rows.push(row(method.into(), r, exact, Reference::Exact));
    };
    push("voigt", timed(&mut || Ok(voigt(net).moduli))?);
    push(
        "best_fit",
        timed(&mut || Ok(best_fit(net, &fabric::global(net)?).moduli))?,
    );
    let mut local = None;
    push(
        "piecewise",
        timed(&mut || {
            let l = fabric::local(net, LocalPolicy::default());
            let m = piecewise(net, &l, PiecewiseForm::Paper).moduli;
            local = Some(l);
            Ok(m)
        })?,
    );
    push(
        "piecewise_energy",
        timed(&mut || {
            Ok(piecewise(
                net,
                &fabric::local(net, LocalPolicy::default()),
                PiecewiseForm::EnergyConsistent,
            )
            .moduli)
        })?,
    );
    let local = local.unwrap_or_else(|| fabric::local(net, LocalPolicy::default()));
    Ok((rows, local))
}

/// Piece-wise from `m` random particle groups against all groups (`full_pw`): the groups of a
/// random subset `S` stand for the packing, with `V_S = Σ_{a∈S} V^a`.
fn group_rows(
    p: &Packing,
    contacts: &Contacts,
    frame: &PreparedFrame,
    l: &fabric::LocalFabrics,
    full_pw: Isotropic,
    opts: &CostOptions,
) -> Vec<CostRow> {
    let net = frame.view();
    let z = Coordination::new(contacts, RattlerCriterion::Iterative(1));
    let candidates: Vec<usize> = (0..p.len())
        .filter(|&a| l.included[a] && z.per_particle[a] > 0)
        .collect();
    let mut state = opts.seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut rows = Vec::new();
    for &m in opts.group_counts.iter().filter(|&&m| m < candidates.len()) {
        let t = Instant::now();
        // A random subset of m groups (partial Fisher-Yates).
        let mut pool = candidates.clone();
        for i in 0..m {
            let j = i + (next() as usize) % (pool.len() - i);
            pool.swap(i, j);
        }
        let mut sub = l.clone();
        sub.included = vec![false; p.len()];
        let mut v_s = 0.0;
        for &a in &pool[..m] {
            sub.included[a] = true;
            v_s += frame.volumes.local[a];
        }
        let sub_net = FrameView { volume: v_s, ..net };
        let moduli = piecewise(&sub_net, &sub, PiecewiseForm::Paper).moduli;
        rows.push(row(
            format!("piecewise {m} groups"),
            (t.elapsed().as_secs_f64(), moduli),
            full_pw,
            Reference::Piecewise,
        ));
    }
    rows
}

/// The cost table as text.
pub fn table(rows: &[CostRow]) -> String {
    let mut s = format!(
        "{:<26} {:>10} {:>12} {:>12} {:>11} {:>11}  {}\n",
        "method", "seconds", "B", "G", "error B", "error G", "against"
    );
    for r in rows {
        s.push_str(&format!(
            "{:<26} {:>10.4} {:>12.5e} {:>12.5e} {:>+11.3e} {:>+11.3e}  {}\n",
            r.method,
            r.seconds,
            r.moduli.bulk,
            r.moduli.shear,
            r.error_bulk,
            r.error_shear,
            r.reference
        ));
    }
    s
}

/// The cost table as CSV.
pub fn csv(rows: &[CostRow]) -> String {
    let mut s = String::from("method,seconds,bulk,shear,error_bulk,error_shear,reference\n");
    for r in rows {
        s.push_str(&format!(
            "{},{:?},{:?},{:?},{:?},{:?},{}\n",
            r.method,
            r.seconds,
            r.moduli.bulk,
            r.moduli.shear,
            r.error_bulk,
            r.error_shear,
            r.reference
        ));
    }
    s
}

/// `max(|error B|, |error G|)` of a row, floored at `1e-16` so that the exact reference shows on
/// a log axis.
fn shown_error(r: &CostRow) -> f64 {
    r.error_bulk.abs().max(r.error_shear.abs()).max(1e-16)
}

/// What accuracy costs in time, as charts: (1) wall time against the error in `B`, `G` of every
/// estimate and solver setting against the exact response (the direct solve, the reference,
/// drawn at an error of 1e-16); (2) the error of the piece-wise estimate from `m` random
/// particle groups against `m`, with its time.
pub fn charts(rows: &[CostRow]) -> [Chart; 2] {
    let mut series = Vec::new();
    for (prefix, name) in [
        ("network cg tol", "network, CG block Jacobi"),
        ("network cg two-level", "network, CG two-level"),
    ] {
        let cg: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.method.starts_with(prefix))
            .map(|r| (r.seconds, shown_error(r)))
            .collect();
        if cg.is_empty() {
            continue;
        }
        series.push(Series::new(
            &format!("{name} (tol 1e-2 ... 1e-10)"),
            cg.clone(),
            Style::Line,
        ));
        series.push(Series::new(&format!("{name}, points"), cg, Style::Markers));
    }
    for r in rows
        .iter()
        .filter(|r| r.reference == Reference::Exact && !r.method.starts_with("network cg"))
    {
        series.push(Series::new(
            &r.method,
            vec![(r.seconds, shown_error(r))],
            Style::Markers,
        ));
    }
    let time_error = Chart {
        title: "What accuracy costs in time (error in B, G against the exact response)".into(),
        x_label: "wall time (s)".into(),
        y_label: "max(|error B|, |error G|)".into(),
        x_log: true,
        y_log: true,
        series,
        legend: Legend::LowerLeft,
    };
    let groups: Vec<(usize, f64, f64)> = rows
        .iter()
        .filter_map(|r| {
            let m = r
                .method
                .strip_prefix("piecewise ")?
                .strip_suffix(" groups")?;
            Some((m.parse().ok()?, shown_error(r), r.seconds))
        })
        .collect();
    let by_groups = Chart {
        title: "Piece-wise estimate from m random particle groups, against all groups".into(),
        x_label: "m (particle groups)".into(),
        y_label: "max(|error B|, |error G|) / wall time (s)".into(),
        x_log: true,
        y_log: true,
        series: vec![
            Series::new(
                "error",
                groups.iter().map(|&(m, e, _)| (m as f64, e)).collect(),
                Style::Line,
            ),
            Series::new(
                "time (s)",
                groups.iter().map(|&(m, _, t)| (m as f64, t)).collect(),
                Style::Line,
            ),
        ],
        legend: Legend::LowerLeft,
    };
    [time_error, by_groups]
}

/// Write the table as CSV to `csv` and the charts (time against error; piece-wise error
/// against groups) as SVG + CSV into `plots`, each when given; the paths written.
pub fn write_files(
    rows: &[CostRow],
    csv_path: Option<&std::path::Path>,
    plots: Option<&std::path::Path>,
) -> Result<Vec<std::path::PathBuf>> {
    let mut wrote = Vec::new();
    if let Some(path) = csv_path {
        crate::io::write::write_file(path, |w| std::io::Write::write_all(w, csv(rows).as_bytes()))?;
        wrote.push(path.to_path_buf());
    }
    if let Some(dir) = plots {
        let [time_error, groups] = charts(rows);
        for (name, chart) in [("cost_time_error", time_error), ("cost_groups", groups)] {
            wrote.extend(crate::app::report::plots::write(dir, name, &chart)?);
        }
    }
    Ok(wrote)
}
