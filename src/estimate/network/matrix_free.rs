//! The CG solver without a stored matrix: the elements are streamed once for the diagonal
//! blocks, `K_ee` and the right-hand sides, the products go through [`ContactOperator`], all
//! strain columns advance in lockstep (`iterative`), and at the end the elements are streamed
//! again for the TRUE residual `‖K x - b‖` and `K_feᵀ x`. If the true residual of a column is
//! above the tolerance (a recurrence that drifted), CG restarts from the true residual.
//!
//! The translation gauge of a periodic cell is not pinned during the solve (pinning one
//! particle would break the translation symmetry that keeps CG on a tiled packing in the
//! sector of its base cell); the solution is shifted afterwards so that the particle the direct
//! solver pins has zero fluctuation, which is the same solution.

use super::Preconditioner;
use super::assembly::free_dofs;
use super::block_jacobi::BlockJacobi;
use super::element::Layout;
use super::iterative::{Translations, block_cg, dots};
use super::operator::ContactOperator;
use super::stream::Elements;
use super::two_level::TwoLevel;
use super::{NetworkReport, NetworkResponse};
use crate::error::Result;
use crate::tensor::SymTensor4;
use faer::Mat;

/// Restarts from the true residual allowed after the first run of CG.
const RESTARTS: usize = 2;

/// The network response by matrix-free preconditioned CG to relative residual `tol`.
pub(super) fn solve_cg(
    elems: &Elements,
    boundary: &[bool],
    tol: f64,
    max_iter: usize,
    kind: Preconditioner,
) -> Result<NetworkResponse> {
    let (net, lay) = (elems.net, elems.lay);
    let (n, per, m) = (net.n_particles, lay.per, lay.m);
    let setup = elems.setup();
    let dofs = free_dofs(&setup.diag, boundary, &lay, n, true);
    let free = free_rows(&setup.diag, &dofs.map, dofs.gauge, &lay);
    let null = translations(&free, &lay, n, dofs.boundary_particles == 0);
    // Memory: 2 · 8 bytes per unknown that the solve no longer needs.
    drop(dofs.map);
    drop(setup.diag);
    let mut r = setup.rhs;
    mask(&mut r, &free, m);
    null.project(&mut r, m);
    let bnorm: Vec<f64> = dots(&r, &r, m).iter().map(|s| s.sqrt()).collect();
    let jacobi = BlockJacobi::new(&setup.blocks, &free, per, m);
    drop(setup.blocks);
    let op = ContactOperator::new(net, elems.radii, &lay, elems.prestress.map(|p| p.normal))?;
    let apply = |v: &[f64], out: &mut [f64]| op.apply(v, out, &free);
    let pre = Precond::new(kind, elems, &free, jacobi)?;
    let precond = |v: &[f64], out: &mut [f64]| pre.apply(v, out);
    let mut x = vec![0.0; r.len()];
    let mut iterations = vec![0; m];
    let mut restarts = 0;
    let (corr, residuals) = loop {
        let left = max_iter.saturating_sub(iterations.iter().copied().max().unwrap_or(0));
        let out = block_cg(
            m, &mut x, &mut r, &bnorm, tol, left, &apply, &precond, &null,
        );
        for (t, i) in iterations.iter_mut().zip(&out.iterations) {
            *t += i;
        }
        if let Some(pg) = dofs.gauge {
            shift_gauge(&mut x, pg, &null, &lay);
        }
        let (corr, residuals) = true_residual(elems, &apply, &x, &mut r, &free, &bnorm);
        if restarts == RESTARTS || residuals.iter().all(|e| *e <= tol) || left == 0 {
            break (corr, residuals);
        }
        restarts += 1;
        r.iter_mut().for_each(|v| *v = -*v);
        null.project(&mut r, m);
    };
    drop(r);
    let c = Mat::from_fn(m, m, |a, b| {
        (setup.kee[(a, b)] - corr[a * m + b]) / net.volume
    });
    let voigt = SymTensor4::new(
        net.dim,
        Mat::from_fn(m, m, |a, b| setup.kee[(a, b)] / net.volume),
    );
    Ok(NetworkResponse {
        stiffness: SymTensor4::new(net.dim, c),
        voigt,
        fluctuations: fluctuations(&x, &lay, n),
        report: NetworkReport {
            dof_per_particle: per,
            rotations: lay.r > 0,
            tangential: net.ks.iter().any(|k| *k > 0.0),
            dof_total: n * per,
            dof_empty: dofs.dof_empty,
            dof_fixed: dofs.dof_fixed,
            dof_solved: dofs.nfree,
            nonzeros: 0,
            solver: solver_name(m, tol, restarts, &pre),
            shift: 0.0,
            iterations,
            residuals,
            condition: None,
            boundary_particles: dofs.boundary_particles,
            prestress: elems.prestress.is_some(),
            terms: elems.prestress.map(|p| p.terms),
            stress_rate: elems.prestress.map(|p| p.rate),
            symmetric: true,
            unstable: None,
        },
    })
}

/// The true relative residual `‖K x - b‖ / ‖b‖` of each column (with `K x - b` left in `r`),
/// and `K_feᵀ x`.
fn true_residual(
    elems: &Elements,
    apply: &dyn Fn(&[f64], &mut [f64]),
    x: &[f64],
    r: &mut [f64],
    free: &[bool],
    bnorm: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let m = bnorm.len();
    apply(x, r);
    let corr = elems.subtract_rhs(r, x, free);
    let rn = dots(r, r, m);
    let residuals = (0..m)
        .map(|b| {
            if bnorm[b] > 0.0 {
                rn[b].sqrt() / bnorm[b]
            } else {
                0.0
            }
        })
        .collect();
    (corr, residuals)
}

fn solver_name(m: usize, tol: f64, restarts: usize, pre: &Precond) -> String {
    format!(
        "cg (matrix-free, {}, {m} strain columns in lockstep, tol {tol:e}{})",
        pre.name(),
        if restarts > 0 {
            format!(", {restarts} restarts from the true residual")
        } else {
            String::new()
        }
    )
}

/// The fluctuating translations per basis strain: `-x`.
fn fluctuations(x: &[f64], lay: &Layout, n: usize) -> Vec<Vec<[f64; 3]>> {
    let (per, m) = (lay.per, lay.m);
    (0..m)
        .map(|b| {
            (0..n)
                .map(|p| {
                    let mut u = [0.0; 3];
                    for (i, ui) in u.iter_mut().enumerate().take(lay.d) {
                        *ui = -x[(p * per + i) * m + b];
                    }
                    u
                })
                .collect()
        })
        .collect()
}

/// The rows solved for: those the direct solver keeps, plus the gauge particle's translations
/// (the gauge is fixed after the solve instead).
fn free_rows(diag: &[f64], map: &[usize], gauge: Option<usize>, lay: &Layout) -> Vec<bool> {
    let scale = diag.iter().copied().fold(0.0, f64::max);
    (0..map.len())
        .map(|g| {
            map[g] != usize::MAX
                || (gauge == Some(g / lay.per) && g % lay.per < lay.d && diag[g] > 1e-14 * scale)
        })
        .collect()
}

/// The translations of a cell with no particle held, on the solved translation rows.
fn translations(free: &[bool], lay: &Layout, n: usize, periodic: bool) -> Translations {
    let mut t = Translations::none(free.len());
    if periodic {
        for p in 0..n {
            for i in 0..lay.d {
                let g = p * lay.per + i;
                if free[g] {
                    t.dir[g] = 1 + i as u8;
                    t.count[i] += 1;
                }
            }
        }
    }
    t
}

fn mask(v: &mut [f64], free: &[bool], m: usize) {
    for (g, f) in free.iter().enumerate() {
        if !f {
            v[g * m..(g + 1) * m].fill(0.0);
        }
    }
}

/// Shifts every column by a translation so that particle `pg` does not move.
fn shift_gauge(x: &mut [f64], pg: usize, null: &Translations, lay: &Layout) {
    let m = lay.m;
    let s: Vec<Vec<f64>> = (0..lay.d)
        .map(|i| x[(pg * lay.per + i) * m..][..m].to_vec())
        .collect();
    for (g, &k) in null.dir.iter().enumerate() {
        if k > 0 {
            for (v, t) in x[g * m..(g + 1) * m].iter_mut().zip(&s[k as usize - 1]) {
                *v -= t;
            }
        }
    }
}

/// The preconditioner of one solve.
enum Precond {
    Jacobi(BlockJacobi),
    TwoLevel(Box<TwoLevel>),
}

impl Precond {
    fn new(
        kind: Preconditioner,
        elems: &Elements,
        free: &[bool],
        jacobi: BlockJacobi,
    ) -> Result<Precond> {
        Ok(match kind {
            Preconditioner::BlockJacobi => Precond::Jacobi(jacobi),
            Preconditioner::TwoLevel => {
                Precond::TwoLevel(Box::new(TwoLevel::new(elems, free, jacobi)?))
            }
        })
    }

    fn apply(&self, r: &[f64], z: &mut [f64]) {
        match self {
            Precond::Jacobi(j) => j.apply(r, z),
            Precond::TwoLevel(t) => t.apply(r, z),
        }
    }

    fn name(&self) -> String {
        match self {
            Precond::Jacobi(_) => "block Jacobi".into(),
            Precond::TwoLevel(t) => {
                let s = t.stats();
                format!(
                    "two-level additive: block Jacobi and a rigid-body coarse space of {} aggregates, {} coarse unknowns, {} coarse nonzeros, coarse shift {:e}",
                    s.aggregates, s.coarse, s.nonzeros, s.shift
                )
            }
        }
    }
}
