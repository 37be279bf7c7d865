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
//!
//! The work is split by stage: `element` builds each contact's stiffness block. The direct
//! solver gathers them into a sparse matrix (`assembly`), takes its symmetric part
//! (`symmetric_part`) and factors it (`symmetric_factor`, `direct`; `gmres` where the
//! prestress makes it non-symmetric; `conditioning` estimates the condition number it
//! reports); with prestress, `modes` names the unstable modes (`particle_blocks` bounds them
//! and starts the search, `mode_shift` picks the shift of a factored
//! preconditioner, `lobpcg` iterates). The CG solver stores no matrix:
//! `matrix_free` streams the elements (`stream`) for the right-hand sides and the block-Jacobi
//! preconditioner (`block_jacobi`), applies the stiffness over the contact list (`operator`)
//! and runs all strain columns in lockstep (`iterative`); the two-level preconditioner
//! (`two_level`) adds a coarse space of rigid cluster motions (`aggregates`, `prolongator`,
//! `coarse`).

mod aggregates;
mod assembly;
mod block_jacobi;
mod coarse;
mod conditioning;
mod direct;
mod element;
pub mod export;
mod gmres;
pub mod incremental;
mod iterative;
mod lobpcg;
mod matrix_free;
mod mode_neighbourhood;
mod mode_shift;
mod modes;
mod operator;
mod particle_blocks;
mod prolongator;
mod stream;
mod symmetric_factor;
mod symmetric_part;
mod two_level;
pub mod walled;

pub use conditioning::CONDITION_ITERATIONS;
pub use incremental::{IncrementalTerms, MomentArms, StressRate};
pub use modes::UnstableModes;

use super::FrameView;
use crate::error::Result;
use crate::tensor::SymTensor4;
use assembly::Assembly;
use element::Layout;
use faer::Mat;
use particle_blocks::ParticleBlocks;
use serde::{Deserialize, Serialize};
use symmetric_factor::Expect;

/// Which linear solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Solver {
    /// Sparse Cholesky with a fill-reducing ordering (faer), after removing empty rows and
    /// fixing the translation gauge; a small reported diagonal shift only if the matrix is
    /// still singular (floppy modes). With prestress, `L D Lᵀ` (or, where that is not
    /// accurate, pivoted `L B Lᵀ`) where the stiffness is indefinite, refinement against `K`
    /// where it is not symmetric (see `direct.rs`).
    Direct,
    /// Conjugate gradients with the preconditioner `precond` (block Jacobi, one block per
    /// particle, or the two-level one), to a relative residual `tol`, matrix-free (nothing of
    /// the size of the matrix is stored), all strain columns in lockstep, and checked against
    /// the true residual at the end.
    Cg {
        /// Relative residual.
        tol: f64,
        /// Iteration limit per right-hand side.
        max_iter: usize,
        /// The preconditioner.
        #[serde(default)]
        precond: Preconditioner,
    },
}

/// The preconditioner of the CG solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Preconditioner {
    /// Each particle's diagonal block, inverted: cheap, but its iteration count grows with the
    /// size of a (non-tiled) packing, about as `N^(1/3)`.
    #[default]
    BlockJacobi,
    /// Two levels (`two_level.rs`, additive): block Jacobi plus an exact coarse correction on
    /// the rigid-body motions of clusters of touching particles (some 50 spheres each). An
    /// iteration costs one product, the block-Jacobi step and a coarse solve; the iteration
    /// count stays flat with `N` on random packings.
    TwoLevel,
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
    /// Nonzeros of the stiffness matrix (lower triangle and diagonal); 0 for the matrix-free CG
    /// solver, which stores none.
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
    /// The force-dependent terms assembled (with prestress).
    pub terms: Option<IncrementalTerms>,
    /// Which stress rate the tangent belongs to (with prestress).
    pub stress_rate: Option<StressRate>,
    /// Whether the assembled stiffness is symmetric.
    pub symmetric: bool,
    /// The negative modes of the stiffness's symmetric part, when it has any.
    pub unstable: Option<UnstableModes>,
}

/// The contact forces of a prestressed network and the terms of the incremental stiffness
/// they enter (see [`incremental`]).
#[derive(Debug, Clone, Copy)]
pub struct Prestress<'a> {
    /// Normal force per contact, compressive positive; a tensile (cohesive) force keeps its
    /// negative sign.
    pub normal: &'a [f64],
    /// Tangential force on `b` per contact, where the engine wrote it.
    pub tangential: Option<&'a [[f64; 3]]>,
    /// The terms assembled.
    pub terms: IncrementalTerms,
    /// The stress the tangent is the rate of.
    pub rate: StressRate,
}

impl Prestress<'_> {
    /// Whether the stiffness these forces and terms give is non-symmetric.
    pub fn non_symmetric(&self) -> bool {
        self.tangential.is_some() && self.terms.non_symmetric()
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

/// What a solver hands back: the solution columns and how it got them.
struct Solved {
    x: Mat<f64>,
    iterations: Vec<usize>,
    shift: f64,
    solver: String,
    condition: Option<f64>,
}

/// The exact response of the network.
///
/// `prestress`, when given, holds the normal force of each contact (compressive positive); it
/// adds the geometric stiffness `-(f/|l|)(I - n⊗n)` on the relative displacement of the
/// centres, which matters where shear stiffness is small (frictionless packings). For the
/// tangential terms see [`network_prestressed`].
pub fn network(
    net: &FrameView,
    radii: &[f64],
    boundary: &[bool],
    opts: &NetworkOptions,
    prestress: Option<&[f64]>,
) -> Result<NetworkResponse> {
    let p = prestress.map(|normal| Prestress {
        normal,
        tangential: None,
        terms: IncrementalTerms {
            normal_geometric: true,
            ..IncrementalTerms::default()
        },
        rate: StressRate::ForceSum,
    });
    network_prestressed(net, radii, boundary, opts, p.as_ref())
}

/// The exact response of the network with the incremental stiffness of the engine's contact
/// law (`prestress`: the contact forces and the terms they enter). Negative modes of the
/// stiffness do not stop the solve: they are named in [`NetworkReport::unstable`].
pub fn network_prestressed(
    net: &FrameView,
    radii: &[f64],
    boundary: &[bool],
    opts: &NetworkOptions,
    prestress: Option<&Prestress>,
) -> Result<NetworkResponse> {
    prestressed_with(
        net,
        radii,
        boundary,
        opts,
        prestress,
        mode_neighbourhood::UNKNOWNS,
    )
}

/// [`network_prestressed`] with the unknowns of the mode search's factored neighbourhood
/// (`mode_neighbourhood`) given.
fn prestressed_with(
    net: &FrameView,
    radii: &[f64],
    boundary: &[bool],
    opts: &NetworkOptions,
    prestress: Option<&Prestress>,
    mode_unknowns: usize,
) -> Result<NetworkResponse> {
    let tangential = net.ks.iter().any(|k| *k > 0.0);
    let rot = opts.rotations && tangential;
    let lay = Layout::new(net.dim, rot);
    let basis = element::basis_tensors(net.dim);
    if let Solver::Cg {
        tol,
        max_iter,
        precond,
    } = opts.solver
    {
        if !prestress.is_none_or(matrix_free_holds) {
            return Err(crate::error::Error::Invalid(
                "the incremental terms beyond the normal force's geometric term are assembled for the direct solver only: use --solver direct".into(),
            ));
        }
        let elems = stream::Elements {
            net,
            radii,
            lay,
            basis: &basis,
            prestress,
        };
        return matrix_free::solve_cg(&elems, boundary, tol, max_iter, precond);
    }
    let asm = assembly::assemble(net, radii, boundary, &lay, &basis, prestress)?;
    let symmetric = !prestress.is_some_and(|p| p.non_symmetric());
    let (solved, unstable) = solve_assembled(net, &asm, &lay, prestress, symmetric, mode_unknowns)?;
    let residuals = true_residuals(&asm, &solved.x, lay.m);
    let (stiffness, voigt) = moduli(net, &asm, &solved.x, lay.m);
    let fluctuations = fluctuations(&asm, &solved.x, &lay, net.n_particles);
    Ok(NetworkResponse {
        stiffness,
        voigt,
        fluctuations,
        report: NetworkReport {
            dof_per_particle: lay.per,
            rotations: rot,
            tangential,
            dof_total: net.n_particles * lay.per,
            dof_empty: asm.dof_empty,
            dof_fixed: asm.dof_fixed,
            dof_solved: asm.nfree,
            nonzeros: asm.lower_nnz,
            solver: solved.solver,
            shift: solved.shift,
            iterations: solved.iterations,
            residuals,
            condition: solved.condition,
            boundary_particles: asm.boundary_particles,
            prestress: prestress.is_some(),
            terms: prestress.map(|p| p.terms),
            stress_rate: prestress.map(|p| p.rate),
            symmetric,
            unstable,
        },
    })
}

/// Whether the matrix-free CG holds the prestress's terms: the normal force's geometric term
/// alone (what `network` asks for). The other incremental terms, and their non-symmetric
/// stiffness, are assembled.
fn matrix_free_holds(p: &Prestress) -> bool {
    p.tangential.is_none()
        && p.rate == StressRate::ForceSum
        && p.terms
            == IncrementalTerms {
                normal_geometric: true,
                ..IncrementalTerms::default()
            }
}

/// Solve the assembled system directly; with prestress, first look for the modes it makes
/// unstable (at most `mode_unknowns` unknowns in their search).
fn solve_assembled(
    net: &FrameView,
    asm: &assembly::Assembly,
    lay: &Layout,
    prestress: Option<&Prestress>,
    symmetric: bool,
    mode_unknowns: usize,
) -> Result<(Solved, Option<UnstableModes>)> {
    let ks = symmetric_part::SymmetricPart::new(asm)?;
    // Without prestress the stiffness is positive semi-definite by construction; with it, a
    // particle block with a negative eigenvalue proves it indefinite (interlacing).
    let blocks = prestress.map(|_| ParticleBlocks::new(asm, &ks, lay));
    let expect = match blocks.as_ref().map(ParticleBlocks::lowest_eigenvalue) {
        None => Expect::Semidefinite,
        Some(b) if b < -ks.zero_pivot => Expect::Indefinite,
        Some(_) => Expect::Unknown,
    };
    let f0 = ks.factor(&ks.lower, expect)?;
    let negative = f0.as_ref().map_or(0, |f| f.inertia().negative);
    let unstable = blocks.as_ref().and_then(|b| {
        modes::unstable_modes(
            asm,
            &ks,
            negative,
            b,
            lay,
            net.n_particles,
            median_kn(net),
            mode_unknowns,
        )
    });
    let solved = direct::solve_direct(asm, &ks, f0.as_ref(), lay.m, symmetric, unstable.as_ref())?;
    Ok((solved, unstable))
}

/// The median normal stiffness of the contacts that have one: the scale of the eigenvalues.
fn median_kn(net: &FrameView) -> f64 {
    let mut k: Vec<f64> = net.kn.iter().copied().filter(|k| *k > 0.0).collect();
    if k.is_empty() {
        return 0.0;
    }
    k.sort_by(f64::total_cmp);
    k[k.len() / 2]
}

/// The true relative residual `‖K x - b‖ / ‖b‖` of each column, recomputed from `K_ff`.
fn true_residuals(asm: &Assembly, x: &Mat<f64>, m: usize) -> Vec<f64> {
    let (nfree, rhs) = (asm.nfree, &asm.rhs);
    let kx = asm.product(x);
    (0..m)
        .map(|b| {
            let bn: f64 = (0..nfree).map(|i| rhs[(i, b)].powi(2)).sum::<f64>().sqrt();
            let rn: f64 = (0..nfree)
                .map(|i| (kx[(i, b)] - rhs[(i, b)]).powi(2))
                .sum::<f64>()
                .sqrt();
            if bn > 0.0 { rn / bn } else { 0.0 }
        })
        .collect()
}

/// `C = (K_ee - S_q x) / V` (`S_q = K_feᵀ` without prestress), and the Voigt `K_ee / V`.
fn moduli(net: &FrameView, asm: &Assembly, x: &Mat<f64>, m: usize) -> (SymTensor4, SymTensor4) {
    let mut c = Mat::<f64>::zeros(m, m);
    let rows = asm.lhs.as_ref().unwrap_or(&asm.rhs);
    for a in 0..m {
        for b in 0..m {
            let corr: f64 = (0..asm.nfree).map(|i| rows[(i, a)] * x[(i, b)]).sum();
            c[(a, b)] = (asm.kee[(a, b)] - corr) / net.volume;
        }
    }
    let voigt = SymTensor4::new(
        net.dim,
        Mat::from_fn(m, m, |a, b| asm.kee[(a, b)] / net.volume),
    );
    (SymTensor4::new(net.dim, c), voigt)
}

/// Fluctuations: x = -K_ff⁺ K_fe ε; the displacement for basis strain b is -x[:, b].
fn fluctuations(asm: &Assembly, x: &Mat<f64>, lay: &Layout, n: usize) -> Vec<Vec<[f64; 3]>> {
    let mut fluctuations = vec![vec![[0.0; 3]; n]; lay.m];
    for (b, fl) in fluctuations.iter_mut().enumerate() {
        for p in 0..n {
            for i in 0..lay.d {
                let g = asm.map[p * lay.per + i];
                if g != usize::MAX {
                    fl[p][i] = -x[(g, b)];
                }
            }
        }
    }
    fluctuations
}

#[cfg(test)]
mod tests;
