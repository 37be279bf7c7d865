//! The exact quasi-static response of the contact network: the particle displacements (and
//! rotations) that minimise the elastic energy `½ Σ_c Δ·K·Δ` under an imposed mean strain, and
//! the stiffness that follows, `C = C_voigt - (1/V) K_feᵀ K_ff⁺ K_fe`.
//!
//! At a contact between `a` and `b` with contact arms `ρ_a`, `ρ_b` (`ρ_a + ρ_b = |l|`):
//! `Δ = ũ_b - ũ_a + ε·l - (ρ_a θ_a + ρ_b θ_b) × n`. In periodic cells the fluctuations `ũ` are
//! periodic and the mean strain enters through the branch vectors. Along non-periodic axes the
//! particles touching the box faces move affinely (their fluctuations are held at zero).
//!
//! Only the degrees of freedom a scene needs are built: rotations only when some contact has
//! tangential stiffness (and the caller asks for them), `d` translations per particle otherwise.
//! Rows that carry no stiffness at all (rattlers; spins when `ks = 0`) are removed before any
//! solve and reported.

use super::Network;
use crate::cell::Dim;
use crate::error::{Error, Result};
use crate::tensor::{SymTensor4, sym_dim, vd_coords};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Mat, Par};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Which linear solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Solver {
    /// Sparse Cholesky with a fill-reducing ordering (faer), after removing empty rows and
    /// fixing the translation gauge; a small reported diagonal shift only if the matrix is
    /// still singular (floppy modes).
    Direct,
    /// Conjugate gradients with a block-Jacobi preconditioner (one block per particle), to a
    /// relative residual `tol`.
    Cg {
        /// Relative residual.
        tol: f64,
        /// Iteration limit per right-hand side.
        max_iter: usize,
    },
}

/// What the network solve is asked to include.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NetworkOptions {
    /// Particle rotations (used only if some contact has `ks > 0`).
    pub rotations: bool,
    /// The solver.
    pub solver: Solver,
}

impl Default for NetworkOptions {
    fn default() -> Self {
        NetworkOptions {
            rotations: true,
            solver: Solver::Direct,
        }
    }
}

/// What the solve did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NetworkReport {
    /// Degrees of freedom per particle (`d`, or `d` + rotations).
    pub dof_per_particle: usize,
    /// Whether rotations were assembled.
    pub rotations: bool,
    /// Whether tangential springs entered.
    pub tangential: bool,
    /// Degrees of freedom before reduction.
    pub dof_total: usize,
    /// Rows removed because they carry no stiffness (rattlers, free spins).
    pub dof_empty: usize,
    /// Rows fixed: affine boundary particles and the translation gauge.
    pub dof_fixed: usize,
    /// Unknowns solved for.
    pub dof_solved: usize,
    /// Nonzeros of the stiffness matrix (lower triangle and diagonal).
    pub nonzeros: usize,
    /// The solver used.
    pub solver: String,
    /// Diagonal shift (relative to each diagonal entry) used by the direct solver, if any.
    pub shift: f64,
    /// CG iterations per right-hand side.
    pub iterations: Vec<usize>,
    /// True relative residual `‖K x - b‖ / ‖b‖` per right-hand side, recomputed after the solve.
    pub residuals: Vec<f64>,
    /// Estimated 2-norm condition number of the matrix the direct solver factored (`K`, or
    /// `K + μ diag(K)` when the network has floppy modes): the largest eigenvalue from
    /// [`CONDITION_ITERATIONS`] power iterations over the smallest from as many inverse
    /// iterations with the factor. Both are Rayleigh quotients, so this is a lower bound, close
    /// when the extreme eigenvalues are separated. `None` for the CG solver.
    pub condition: Option<f64>,
    /// Particles held affine at non-periodic boundaries.
    pub boundary_particles: usize,
    /// Whether the geometric stiffness of the contact forces was assembled.
    pub prestress: bool,
}

/// Power and inverse iterations behind [`NetworkReport::condition`].
pub const CONDITION_ITERATIONS: usize = 20;

/// `λ_max / λ_min` of the symmetric positive definite `M` (see [`NetworkReport::condition`]),
/// given `M x` and `M⁻¹ x`.
fn condition_estimate(
    n: usize,
    apply: impl Fn(&Mat<f64>) -> Mat<f64>,
    solve: impl Fn(&Mat<f64>) -> Mat<f64>,
) -> f64 {
    if n == 0 {
        return 1.0;
    }
    // A fixed start with a component along every eigenvector of practical interest.
    let start = Mat::from_fn(n, 1, |i, _| 1.0 + ((i * 7919) % 97) as f64 / 97.0);
    let rayleigh = |x: &Mat<f64>, mx: &Mat<f64>| {
        (0..n).map(|i| x[(i, 0)] * mx[(i, 0)]).sum::<f64>()
            / (0..n).map(|i| x[(i, 0)] * x[(i, 0)]).sum::<f64>()
    };
    let normalized = |x: Mat<f64>| {
        let s = x.norm_l2();
        if s > 0.0 && s.is_finite() {
            x * faer::Scale(1.0 / s)
        } else {
            x
        }
    };
    let mut x = normalized(start.clone());
    let mut top = 0.0;
    for _ in 0..CONDITION_ITERATIONS {
        let mx = apply(&x);
        top = rayleigh(&x, &mx);
        x = normalized(mx);
    }
    let mut y = normalized(start);
    let mut low = f64::INFINITY;
    for _ in 0..CONDITION_ITERATIONS {
        let z = solve(&y);
        // y·M⁻¹y / y·y bounds 1/λ_min from below.
        low = 1.0 / rayleigh(&y, &z);
        y = normalized(z);
    }
    if low > 0.0 && low.is_finite() {
        top / low
    } else {
        f64::INFINITY
    }
}

/// The result of the network solve.
#[derive(Debug, Clone)]
pub struct NetworkResponse {
    /// The exact stiffness, symmetric, in the volumetric-deviatoric basis.
    pub stiffness: SymTensor4,
    /// The Voigt stiffness from the same assembly (`K_ee / V`).
    pub voigt: SymTensor4,
    /// Fluctuating translations per particle for each basis strain (`[basis][particle]`).
    pub fluctuations: Vec<Vec<[f64; 3]>>,
    /// What was done.
    pub report: NetworkReport,
}

/// The orthonormal basis tensors of symmetric strain, in Cartesian components.
fn basis_tensors(dim: Dim) -> Vec<[[f64; 3]; 3]> {
    let m = sym_dim(dim);
    let mut out = Vec::with_capacity(m);
    // vd_coords(sym(a⊗b)) = Qᵀ mandel: read the basis back from unit pairs e_i ⊗ e_j.
    for k in 0..m {
        let mut t = [[0.0; 3]; 3];
        for i in 0..dim.n() {
            for j in 0..dim.n() {
                let mut a = [0.0; 3];
                let mut b = [0.0; 3];
                a[i] = 1.0;
                b[j] = 1.0;
                let mut u = [0.0; 6];
                vd_coords(dim, a, b, &mut u);
                // For i ≠ j, u is the coordinate of sym(e_i⊗e_j) = (E_ij + E_ji)/2.
                t[i][j] = u[k];
            }
        }
        out.push(t);
    }
    out
}

fn cross_matrix(n: [f64; 3]) -> [[f64; 3]; 3] {
    [[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]]
}

/// The exact response of the network.
///
/// `prestress`, when given, holds the compressive normal force of each contact (`≥ 0`); it
/// adds the geometric stiffness `-(f/|l|)(I - n⊗n)` on the relative displacement of the
/// centres, which matters where shear stiffness is small (frictionless packings).
pub fn network(
    net: &Network,
    radii: &[f64],
    boundary: &[bool],
    opts: &NetworkOptions,
    prestress: Option<&[f64]>,
) -> Result<NetworkResponse> {
    let d = net.dim.n();
    let m = sym_dim(net.dim);
    let tangential = net.ks.iter().any(|k| *k > 0.0);
    let rot = opts.rotations && tangential;
    let r = if rot { if d == 3 { 3 } else { 1 } } else { 0 };
    let per = d + r;
    let n = net.n_particles;
    let ndof = n * per;
    let basis = basis_tensors(net.dim);

    // Element matrices per contact: Δ = G q + E ε with q = [u_a, θ_a, u_b, θ_b].
    let nloc = 2 * per;
    type Elem = (Vec<f64>, Vec<f64>, [f64; 36]);
    let elems: Vec<Elem> = (0..net.contacts.len())
        .into_par_iter()
        .map(|c| {
            let k = &net.contacts[c];
            let (kn, ks) = (net.kn[c], net.ks[c]);
            let nn = k.n();
            let mut kmat = [[0.0; 3]; 3];
            for i in 0..d {
                for j in 0..d {
                    let p = nn[i] * nn[j];
                    kmat[i][j] = kn * p + ks * (f64::from(u8::from(i == j)) - p);
                }
            }
            // Contact arms: split |l| in proportion to the radii.
            let len = k.length();
            let (ra, rb) = (radii[k.a], radii[k.b]);
            let rho_a = len * ra / (ra + rb);
            let rho_b = len * rb / (ra + rb);
            // G: d × nloc. The rotational unknowns are arc lengths φ = r θ, not angles, so that
            // every unknown is a length: the matrix is then free of the length scale (an angle
            // unknown makes rotational rows s² smaller than translational ones at scale s, and
            // at s = 1e-9 they fell below the empty-row threshold).
            let mut g = vec![0.0; d * nloc];
            for i in 0..d {
                g[i * nloc + i] = -1.0;
                g[i * nloc + per + i] = 1.0;
            }
            if r == 3 {
                let cx = cross_matrix(nn);
                for i in 0..3 {
                    for j in 0..3 {
                        g[i * nloc + d + j] = rho_a / ra * cx[i][j];
                        g[i * nloc + per + d + j] = rho_b / rb * cx[i][j];
                    }
                }
            } else if r == 1 {
                let t = [-nn[1], nn[0]];
                for i in 0..2 {
                    g[i * nloc + d] = -rho_a / ra * t[i];
                    g[i * nloc + per + d] = -rho_b / rb * t[i];
                }
            }
            // KG: d × nloc.
            let mut kg = vec![0.0; d * nloc];
            for i in 0..d {
                for q in 0..nloc {
                    kg[i * nloc + q] = (0..d).map(|j| kmat[i][j] * g[j * nloc + q]).sum();
                }
            }
            // Element stiffness Gᵀ K G (nloc × nloc).
            let mut ke = vec![0.0; nloc * nloc];
            for p in 0..nloc {
                for q in 0..nloc {
                    ke[p * nloc + q] = (0..d).map(|i| g[i * nloc + p] * kg[i * nloc + q]).sum();
                }
            }
            // Δ per basis strain: E_m l.
            let mut el = [[0.0; 3]; 6];
            for (b, e) in basis.iter().enumerate() {
                for i in 0..d {
                    el[b][i] = (0..d).map(|j| e[i][j] * k.l[j]).sum();
                }
            }
            // Coupling Gᵀ K (E l): nloc × m, and K_ee contribution (E l)ᵀ K (E l): m × m.
            let mut kfe = vec![0.0; nloc * m];
            for p in 0..nloc {
                for b in 0..m {
                    kfe[p * m + b] = (0..d).map(|i| kg[i * nloc + p] * el[b][i]).sum();
                }
            }
            let mut kee = [0.0; 36];
            for a in 0..m {
                for b in 0..m {
                    kee[a * m + b] = (0..d)
                        .map(|i| el[a][i] * (0..d).map(|j| kmat[i][j] * el[b][j]).sum::<f64>())
                        .sum();
                }
            }
            if let Some(f) = prestress {
                // Geometric stiffness on Δ_c = u_b - u_a + ε l (no rotation terms).
                let kg = -f[c].max(0.0) / len;
                if kg != 0.0 {
                    let mut pm = [[0.0; 3]; 3];
                    for i in 0..d {
                        for j in 0..d {
                            pm[i][j] = kg * (f64::from(u8::from(i == j)) - nn[i] * nn[j]);
                        }
                    }
                    // Translation blocks: ±pm between (a, a), (a, b), (b, a), (b, b).
                    for (sa, oa) in [(-1.0, 0), (1.0, per)] {
                        for (sb, ob) in [(-1.0, 0), (1.0, per)] {
                            for i in 0..d {
                                for j in 0..d {
                                    ke[(oa + i) * nloc + ob + j] += sa * sb * pm[i][j];
                                }
                            }
                        }
                        for b in 0..m {
                            for i in 0..d {
                                kfe[(oa + i) * m + b] +=
                                    sa * (0..d).map(|j| pm[i][j] * el[b][j]).sum::<f64>();
                            }
                        }
                    }
                    for a in 0..m {
                        for b in 0..m {
                            kee[a * m + b] += (0..d)
                                .map(|i| {
                                    el[a][i] * (0..d).map(|j| pm[i][j] * el[b][j]).sum::<f64>()
                                })
                                .sum::<f64>();
                        }
                    }
                }
            }
            (ke, kfe, kee)
        })
        .collect();

    // Global DOF of local index q of contact c.
    let gdof = |c: usize, q: usize| {
        let k = &net.contacts[c];
        let p = if q < per { k.a } else { k.b };
        p * per + q % per
    };
    // Diagonal, to find the empty rows; K_fe dense.
    let mut diag = vec![0.0; ndof];
    let mut kfe = Mat::<f64>::zeros(ndof, m);
    let mut kee = Mat::<f64>::zeros(m, m);
    for (c, (ke, kf, ko)) in elems.iter().enumerate() {
        for p in 0..nloc {
            let gp = gdof(c, p);
            for q in 0..nloc {
                if gdof(c, q) == gp {
                    diag[gp] += ke[p * nloc + q];
                }
            }
            for b in 0..m {
                kfe[(gp, b)] += kf[p * m + b];
            }
        }
        for a in 0..m {
            for b in 0..m {
                kee[(a, b)] += ko[a * m + b];
            }
        }
    }
    let scale_diag = diag.iter().copied().fold(0.0, f64::max);
    // Fixed rows: boundary particles (all their DOFs), and one particle's translations as the
    // gauge when the cell is periodic in every in-plane axis.
    let mut fixed = vec![false; ndof];
    let mut boundary_particles = 0;
    for (p, b) in boundary.iter().enumerate() {
        if *b {
            boundary_particles += 1;
            for q in 0..per {
                fixed[p * per + q] = true;
            }
        }
    }
    let empty: Vec<bool> = diag.iter().map(|v| *v <= 1e-14 * scale_diag).collect();
    if boundary_particles == 0 {
        // Pin the translations of the best-connected particle.
        if let Some(p) = (0..n).max_by(|&a, &b| diag[a * per].total_cmp(&diag[b * per])) {
            if !empty[p * per] {
                for q in 0..d {
                    fixed[p * per + q] = true;
                }
            }
        }
    }
    let mut map = vec![usize::MAX; ndof];
    let mut nfree = 0;
    for i in 0..ndof {
        if !empty[i] && !fixed[i] {
            map[i] = nfree;
            nfree += 1;
        }
    }
    let dof_empty = empty.iter().filter(|e| **e).count();
    let dof_fixed = (0..ndof).filter(|&i| fixed[i] && !empty[i]).count();

    // Sparse K_ff (lower triangle for Cholesky, full for products).
    let mut trip = Vec::with_capacity(elems.len() * nloc * nloc);
    for (c, (ke, _, _)) in elems.iter().enumerate() {
        for p in 0..nloc {
            let gp = map[gdof(c, p)];
            if gp == usize::MAX {
                continue;
            }
            for q in 0..nloc {
                let gq = map[gdof(c, q)];
                if gq == usize::MAX {
                    continue;
                }
                let v = ke[p * nloc + q];
                if v != 0.0 {
                    trip.push(Triplet::new(gp, gq, v));
                }
            }
        }
    }
    let kff = SparseColMat::<usize, f64>::try_new_from_triplets(nfree, nfree, &trip)
        .map_err(|e| Error::Invalid(format!("network stiffness assembly failed: {e:?}")))?;
    // The right-hand sides: the rows of K_fe of the unknowns.
    let mut rhs = Mat::<f64>::zeros(nfree, m);
    for g in 0..ndof {
        if map[g] != usize::MAX {
            for b in 0..m {
                rhs[(map[g], b)] = kfe[(g, b)];
            }
        }
    }
    let lower_nnz = trip.iter().filter(|t| t.row >= t.col).count();

    let apply_shifted = |x: &Mat<f64>, mu: f64| {
        let mut out = Mat::<f64>::zeros(nfree, 1);
        faer::sparse::linalg::matmul::sparse_dense_matmul(
            out.as_mut(),
            Accum::Replace,
            kff.as_ref(),
            x.as_ref(),
            1.0,
            Par::Seq,
        );
        if mu > 0.0 {
            for g in 0..ndof {
                if map[g] != usize::MAX {
                    out[(map[g], 0)] += mu * diag[g] * x[(map[g], 0)];
                }
            }
        }
        out
    };
    let (x, iterations, shift, solver_name, condition) = match opts.solver {
        Solver::Direct => {
            let lower: Vec<Triplet<usize, usize, f64>> =
                trip.iter().filter(|t| t.row >= t.col).copied().collect();
            let factor = |shift: f64| {
                let mut l2 = lower.clone();
                if shift > 0.0 {
                    for g in 0..ndof {
                        if map[g] != usize::MAX {
                            l2.push(Triplet::new(map[g], map[g], shift * diag[g]));
                        }
                    }
                }
                let a = SparseColMat::<usize, f64>::try_new_from_triplets(nfree, nfree, &l2)
                    .map_err(|e| {
                        Error::Invalid(format!("network stiffness assembly failed: {e:?}"))
                    })?;
                a.sp_cholesky(faer::Side::Lower)
                    .map_err(|e| Error::Invalid(format!("sparse Cholesky failed: {e:?}")))
            };
            match factor(0.0) {
                Ok(llt) => (
                    llt.solve(&rhs),
                    vec![],
                    0.0,
                    "direct (sparse Cholesky)".to_string(),
                    Some(condition_estimate(
                        nfree,
                        |x| apply_shifted(x, 0.0),
                        |x| llt.solve(x),
                    )),
                ),
                Err(_) => {
                    // Floppy modes: factor K + μ D and refine against K itself. The right-hand
                    // side is consistent (it lies in the range of K), so refinement converges
                    // to a solution of K x = b; floppy components stay where they started.
                    // A shift too small for the rounding of a badly conditioned matrix still
                    // meets a negative pivot: grow it until the factorization succeeds (the
                    // refinement below removes its effect on the solution).
                    let mut mu = 1e-10;
                    let llt = loop {
                        match factor(mu) {
                            Ok(l) => break l,
                            Err(e) if mu >= 1e-2 => return Err(e),
                            Err(_) => mu *= 100.0,
                        }
                    };
                    let mut x = llt.solve(&rhs);
                    let mut steps = 0;
                    let mut previous = f64::INFINITY;
                    for _ in 0..200 {
                        let mut res = rhs.clone();
                        faer::sparse::linalg::matmul::sparse_dense_matmul(
                            res.as_mut(),
                            Accum::Add,
                            kff.as_ref(),
                            x.as_ref(),
                            -1.0,
                            Par::Seq,
                        );
                        let worst = (0..m)
                            .map(|b| {
                                let bn = rhs.col(b).norm_l2();
                                if bn > 0.0 {
                                    res.col(b).norm_l2() / bn
                                } else {
                                    0.0
                                }
                            })
                            .fold(0.0, f64::max);
                        if worst < 1e-13 {
                            break;
                        }
                        if !worst.is_finite() || worst > 1e3 * previous.min(1.0) {
                            // Refinement diverges only if K is not positive semi-definite:
                            // an unstable equilibrium, not a numerical accident.
                            return Err(Error::Invalid(format!(
                                "the network stiffness is not positive semi-definite: some mechanism of the network has negative stiffness (the refinement of the solve diverged at relative residual {worst:.2e}){}",
                                if prestress.is_some() {
                                    "; with the geometric stiffness of the prestress, rolling or hinge mechanisms that friction alone holds become unstable under compression: run without --prestress"
                                } else {
                                    ""
                                }
                            )));
                        }
                        previous = previous.min(worst);
                        x += llt.solve(&res);
                        steps += 1;
                    }
                    let condition =
                        condition_estimate(nfree, |x| apply_shifted(x, mu), |x| llt.solve(x));
                    (
                        x,
                        vec![steps],
                        mu,
                        format!(
                            "direct (sparse Cholesky of K + {mu:e} diag(K): the network has floppy modes; {steps} refinement steps against K)"
                        ),
                        Some(condition),
                    )
                }
            }
        }
        Solver::Cg { tol, max_iter } => {
            let (x, it) = cg(&kff, &rhs, &map, per, tol, max_iter);
            (x, it, 0.0, format!("cg (block Jacobi, tol {tol:e})"), None)
        }
    };
    // True residuals.
    let mut kx = Mat::<f64>::zeros(nfree, m);
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        kx.as_mut(),
        Accum::Replace,
        kff.as_ref(),
        x.as_ref(),
        1.0,
        Par::Seq,
    );
    let residuals: Vec<f64> = (0..m)
        .map(|b| {
            let bn: f64 = (0..nfree).map(|i| rhs[(i, b)].powi(2)).sum::<f64>().sqrt();
            let rn: f64 = (0..nfree)
                .map(|i| (kx[(i, b)] - rhs[(i, b)]).powi(2))
                .sum::<f64>()
                .sqrt();
            if bn > 0.0 { rn / bn } else { 0.0 }
        })
        .collect();
    // C = (K_ee - K_feᵀ x) / V, symmetrized.
    let mut c = Mat::<f64>::zeros(m, m);
    for a in 0..m {
        for b in 0..m {
            let corr: f64 = (0..nfree).map(|i| rhs[(i, a)] * x[(i, b)]).sum();
            c[(a, b)] = (kee[(a, b)] - corr) / net.volume;
        }
    }
    let voigt = SymTensor4::new(net.dim, Mat::from_fn(m, m, |a, b| kee[(a, b)] / net.volume));
    // Fluctuations: x = -K_ff⁺ K_fe ε; the displacement for basis strain b is -x[:, b].
    let mut fluctuations = vec![vec![[0.0; 3]; n]; m];
    for (b, fl) in fluctuations.iter_mut().enumerate() {
        for p in 0..n {
            for i in 0..d {
                let g = map[p * per + i];
                if g != usize::MAX {
                    fl[p][i] = -x[(g, b)];
                }
            }
        }
    }
    Ok(NetworkResponse {
        stiffness: SymTensor4::new(net.dim, c),
        voigt,
        fluctuations,
        report: NetworkReport {
            dof_per_particle: per,
            rotations: rot,
            tangential,
            dof_total: ndof,
            dof_empty,
            dof_fixed,
            dof_solved: nfree,
            nonzeros: lower_nnz,
            solver: solver_name,
            shift,
            iterations,
            residuals,
            condition,
            boundary_particles,
            prestress: prestress.is_some(),
        },
    })
}

/// Preconditioned conjugate gradients for every column of `b`, in parallel over columns.
fn cg(
    k: &SparseColMat<usize, f64>,
    b: &Mat<f64>,
    map: &[usize],
    per: usize,
    tol: f64,
    max_iter: usize,
) -> (Mat<f64>, Vec<usize>) {
    let n = b.nrows();
    // Block Jacobi: the diagonal block of each particle, inverted (pseudo-inverse by eigen).
    let mut blocks: Vec<(Vec<usize>, Mat<f64>)> = Vec::new();
    let nparticles = map.len() / per.max(1);
    let dense_k = |i: usize, j: usize| -> f64 {
        // Column j of a CSC matrix: find row i.
        let col = k.as_ref();
        let rows = col.row_idx_of_col_raw(j);
        let vals = col.val_of_col(j);
        rows.iter().position(|r| *r == i).map_or(0.0, |p| vals[p])
    };
    for p in 0..nparticles {
        let idx: Vec<usize> = (0..per)
            .map(|q| map[p * per + q])
            .filter(|g| *g != usize::MAX)
            .collect();
        if idx.is_empty() {
            continue;
        }
        let blk = Mat::from_fn(idx.len(), idx.len(), |a, c| dense_k(idx[a], idx[c]));
        let inv = match blk.self_adjoint_eigen(faer::Side::Lower) {
            Ok(e) => {
                let s = e.S();
                let u = e.U();
                let top = (0..idx.len()).map(|i| s[i].abs()).fold(0.0, f64::max);
                Mat::from_fn(idx.len(), idx.len(), |a, c| {
                    (0..idx.len())
                        .filter(|&t| s[t] > 1e-12 * top)
                        .map(|t| u[(a, t)] * u[(c, t)] / s[t])
                        .sum()
                })
            }
            Err(_) => Mat::identity(idx.len(), idx.len()),
        };
        blocks.push((idx, inv));
    }
    let precond = |r: &[f64]| -> Vec<f64> {
        let mut z = vec![0.0; n];
        for (idx, inv) in &blocks {
            for (a, &ga) in idx.iter().enumerate() {
                z[ga] = idx
                    .iter()
                    .enumerate()
                    .map(|(c, &gc)| inv[(a, c)] * r[gc])
                    .sum();
            }
        }
        z
    };
    let matvec = |x: &[f64]| -> Vec<f64> {
        let xm = faer::MatRef::from_column_major_slice(x, n, 1);
        let mut y = Mat::<f64>::zeros(n, 1);
        faer::sparse::linalg::matmul::sparse_dense_matmul(
            y.as_mut(),
            Accum::Replace,
            k.as_ref(),
            xm,
            1.0,
            Par::Seq,
        );
        (0..n).map(|i| y[(i, 0)]).collect()
    };
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let cols: Vec<(Vec<f64>, usize)> = (0..b.ncols())
        .into_par_iter()
        .map(|col| {
            let rhs: Vec<f64> = (0..n).map(|i| b[(i, col)]).collect();
            let bn = dot(&rhs, &rhs).sqrt();
            let mut x = vec![0.0; n];
            if bn == 0.0 {
                return (x, 0);
            }
            let mut r = rhs.clone();
            let mut z = precond(&r);
            let mut p = z.clone();
            let mut rz = dot(&r, &z);
            let mut it = 0;
            while it < max_iter {
                let ap = matvec(&p);
                let pap = dot(&p, &ap);
                if pap <= 0.0 {
                    break;
                }
                let alpha = rz / pap;
                for i in 0..n {
                    x[i] += alpha * p[i];
                    r[i] -= alpha * ap[i];
                }
                it += 1;
                if dot(&r, &r).sqrt() <= tol * bn {
                    break;
                }
                z = precond(&r);
                let rz2 = dot(&r, &z);
                let beta = rz2 / rz;
                rz = rz2;
                for i in 0..n {
                    p[i] = z[i] + beta * p[i];
                }
            }
            (x, it)
        })
        .collect();
    let mut x = Mat::<f64>::zeros(n, b.ncols());
    let mut its = Vec::new();
    for (c, (v, it)) in cols.into_iter().enumerate() {
        for i in 0..n {
            x[(i, c)] = v[i];
        }
        its.push(it);
    }
    (x, its)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn condition_estimate_of_a_known_spectrum() {
        // M = Q diag(λ) Qᵀ with a Householder Q, λ from 1e-3 to 1e5 with gaps at both ends
        // (0.5 below the top, 3× above the bottom): κ = 1e8, which 20 power and inverse
        // iterations resolve to well under a percent, and never overestimate.
        let n = 40;
        let lam: Vec<f64> = (0..n)
            .map(|i| match i {
                0 => 1e-3,
                i if i == n - 1 => 1e5,
                i => 3e-3 + (5e4 - 3e-3) * i as f64 / n as f64,
            })
            .collect();
        let v = Mat::from_fn(n, 1, |i, _| ((i * 37) % 11) as f64 - 5.0);
        let vv = v.norm_l2().powi(2);
        let q = Mat::from_fn(n, n, |i, j| {
            (if i == j { 1.0 } else { 0.0 }) - 2.0 * v[(i, 0)] * v[(j, 0)] / vv
        });
        let m = &q * Mat::from_fn(n, n, |i, j| if i == j { lam[i] } else { 0.0 }) * q.transpose();
        let minv =
            &q * Mat::from_fn(n, n, |i, j| if i == j { 1.0 / lam[i] } else { 0.0 }) * q.transpose();
        let k = condition_estimate(n, |x| &m * x, |x| &minv * x);
        assert!(k <= 1e8 * (1.0 + 1e-9), "{k:e} overestimates");
        assert!(k > 0.99e8, "{k:e}");
    }
}
