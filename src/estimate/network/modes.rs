//! Unstable modes of a prestressed network, named: the negative eigenvalues of the symmetric
//! part of the stiffness `K_s = (K + Kᵀ)/2` (the second-order work `dqᵀ K dq` is negative along
//! them). How many there are is the inertia of the `L D Lᵀ` (or `L B Lᵀ`) factor the solve
//! uses anyway (exact, by Sylvester's law). The worst of them is found by LOBPCG ([`lobpcg`]) from the
//! lowest eigenvectors of the most negative particle blocks ([`particle_blocks`](super::particle_blocks)),
//! preconditioned by the Cholesky factor of `K_s + σ I` (on a large network, of its
//! restriction to a neighbourhood of the most negative blocks: [`mode_neighbourhood`]), `σ` the
//! first of [`mode_shift`]'s shifts that factors (just above the most negative eigenvalue's
//! magnitude), so that the most negative eigenvalues are the ones converged to, measured in a length that does not depend
//! on which particle pins the translations (see [`GaugeMetric`]). The report says how many there are,
//! the most negative relative to the typical contact stiffness, and where the worst one lives.

use super::assembly::Assembly;
use super::element::Layout;
use super::lobpcg;
use super::mode_neighbourhood::{self, Restricted};
use super::mode_shift;
use super::particle_blocks::ParticleBlocks;
use super::symmetric_factor::{Expect, SymmetricFactor};
use super::symmetric_part::SymmetricPart;
use faer::Mat;
use faer::linalg::solvers::Solve;
use serde::Serialize;

/// The negative modes of the symmetric part of the stiffness.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnstableModes {
    /// Negative eigenvalues of `K_s` (the negative pivots of its `L D Lᵀ` or `L B Lᵀ` factor).
    pub count: usize,
    /// The eigenvectors iterated together to find the worst mode.
    pub searched: usize,
    /// The shift `σ` over the median diagonal entry `s` of the first `K_s + σ I` that factored
    /// by Cholesky (`mode_shift`): the search's preconditioner.
    pub shift: f64,
    /// The shifted Cholesky factorizations tried, the successful one included.
    pub attempts: usize,
    /// The particles whose `K_s + σ I` was factored when the search's preconditioner was a
    /// neighbourhood of the most negative blocks (`mode_neighbourhood`), `None` when it was
    /// the whole network.
    pub neighbourhood: Option<usize>,
    /// The block solves (with the shifted factor) the search took.
    pub solves: usize,
    /// The worst mode's residual `‖K_s x - λ M x‖ / |λ|` (`‖x‖_M = 1`): how far it is from
    /// an eigenvector.
    pub residual: f64,
    /// The most negative eigenvalue over the median contact normal stiffness.
    pub lowest_relative: f64,
    /// Particles (indices into the packing) carrying 90% of the worst mode's squared
    /// amplitude, largest first.
    pub particles_90: Vec<usize>,
    /// The share of the worst mode's squared amplitude in rotations (arc lengths).
    pub rotational_share: f64,
    /// Whether the worst mode is a rolling one (rotations carry more than half of it).
    pub rolling: bool,
    /// The worst mode per particle: translation and arc-length rotation (zero where not
    /// solved), normalised to unit length.
    pub mode: Vec<[f64; 6]>,
}

/// The length the modes are measured in. Pinning one particle's translations (the gauge) does
/// not change the energy of a displacement (a rigid translation costs nothing) but does change
/// its length: the pinned representative `x` of a mode is longer than the shortest one,
/// `x - t̄`, `t̄` the mean translation over the particles. The eigenvalues of `K_s x = λ M x`
/// with `xᵀ M x = |x - t̄|²` are therefore those of the unpinned stiffness on displacements
/// without a mean translation, whichever particle was pinned; without a gauge `M = I`.
struct GaugeMetric {
    /// Per direction: the solved translation rows and `1/N`, `N` counting the pinned particle.
    sets: Vec<(Vec<usize>, f64)>,
}

impl GaugeMetric {
    fn new(asm: &Assembly, lay: &Layout, n_particles: usize) -> GaugeMetric {
        if asm.gauge.is_none() {
            return GaugeMetric { sets: Vec::new() };
        }
        let sets = (0..lay.d)
            .map(|q| {
                let rows: Vec<usize> = (0..n_particles)
                    .map(|p| asm.map[p * lay.per + q])
                    .filter(|&g| g != usize::MAX)
                    .collect();
                let w = 1.0 / (rows.len() + 1) as f64;
                (rows, w)
            })
            .collect();
        GaugeMetric { sets }
    }

    /// The mean translation `t̄` of a displacement, per direction.
    fn means(&self, x: faer::ColRef<'_, f64>) -> Vec<f64> {
        self.sets
            .iter()
            .map(|(rows, w)| w * rows.iter().map(|&g| x[g]).sum::<f64>())
            .collect()
    }

    /// `U` with `M = I - U Uᵀ`: one column per direction, `√(1/N)` on its translation rows.
    fn low_rank(&self, n: usize) -> Mat<f64> {
        let mut u = Mat::<f64>::zeros(n, self.sets.len());
        for (q, (rows, w)) in self.sets.iter().enumerate() {
            for &g in rows {
                u[(g, q)] = w.sqrt();
            }
        }
        u
    }
}

impl lobpcg::Metric for GaugeMetric {
    fn apply(&self, w: &Mat<f64>) -> Mat<f64> {
        let mut out = w.clone();
        for c in 0..w.ncols() {
            let t = self.means(w.col(c));
            for ((rows, _), t) in self.sets.iter().zip(t) {
                for &g in rows {
                    out[(g, c)] -= t;
                }
            }
        }
        out
    }
}

/// `(K_s + σ M)⁻¹` from the factor of `K_s + σ I` and the rank-`d` correction
/// `M = I - U Uᵀ` (Woodbury), or `None` when `K_s + σ M` is not positive definite.
struct ShiftedInverse<'s> {
    llt: SymmetricFactor<'s>,
    /// `σ (K_s + σ I)⁻¹ U`.
    z: Mat<f64>,
    /// `I - σ Uᵀ (K_s + σ I)⁻¹ U`, factored.
    capacitance: Option<faer::linalg::solvers::Llt<f64>>,
    u: Mat<f64>,
}

impl<'s> ShiftedInverse<'s> {
    fn new(llt: SymmetricFactor<'s>, metric: &GaugeMetric, n: usize, sigma: f64) -> Option<Self> {
        let u = metric.low_rank(n);
        if u.ncols() == 0 {
            return Some(ShiftedInverse {
                llt,
                z: u.clone(),
                capacitance: None,
                u,
            });
        }
        let z = llt.solve(&u) * faer::Scale(sigma);
        let c = Mat::<f64>::identity(u.ncols(), u.ncols()) - u.transpose() * &z;
        let capacitance = Some(c.llt(faer::Side::Lower).ok()?);
        Some(ShiftedInverse {
            llt,
            z,
            capacitance,
            u,
        })
    }

    fn solve(&self, w: &Mat<f64>) -> Mat<f64> {
        let y = self.llt.solve(w);
        match &self.capacitance {
            None => y,
            Some(c) => {
                let coef = c.solve(self.u.transpose() * &y);
                y + &self.z * coef
            }
        }
    }
}

/// Finds the unstable modes of `K_s`, which has `negative` negative eigenvalues (the inertia of
/// its factor), from its particle blocks, or `None` when it has none or the search fails.
/// `kn_typical` scales the eigenvalue; `unknowns` bounds the neighbourhood the search's
/// preconditioner factors ([`mode_neighbourhood::UNKNOWNS`] for the solve; a network of more
/// than twice as many unknowns is not factored whole unless the neighbourhood's search fails).
#[allow(clippy::too_many_arguments)]
pub(super) fn unstable_modes(
    asm: &Assembly,
    ks: &SymmetricPart,
    negative: usize,
    blocks: &ParticleBlocks,
    lay: &Layout,
    n_particles: usize,
    kn_typical: f64,
    unknowns: usize,
) -> Option<UnstableModes> {
    let n = asm.nfree;
    if n == 0 || kn_typical <= 0.0 || negative == 0 {
        return None;
    }
    let metric = GaugeMetric::new(asm, lay, n_particles);
    let start = blocks.start(n, lobpcg::BLOCK.min(n));
    let beta = blocks.lowest_eigenvalue();
    let local = neighbourhood_search(ks, &metric, blocks, beta, &start, unknowns);
    let (attempts, sigma, found, neighbourhood) = match local {
        Some((a, s, f, p)) => (a, s, f, Some(p)),
        None => {
            let (a, s, f) = shifted_cholesky_search(asm, ks, &metric, beta, &start)?;
            (a, s, f, None)
        }
    };
    let mode = particle_mode(asm, lay, &metric, found.vectors.col(0), n_particles);
    let (particles_90, rotational_share) = participation(&mode, lay);
    Some(UnstableModes {
        count: negative,
        searched: lobpcg::BLOCK.min(n),
        shift: sigma / ks.median_diag,
        attempts,
        neighbourhood,
        solves: found.iterations,
        residual: found.residual,
        lowest_relative: found.values[0].min(0.0) / kn_typical,
        particles_90,
        rotational_share,
        rolling: rotational_share > 0.5,
        mode,
    })
}

/// The search preconditioned on a neighbourhood of the most negative blocks of at most
/// `unknowns` unknowns ([`mode_neighbourhood`]): the factorizations tried, `σ`, the pairs found
/// and the neighbourhood's particles; `None` when the network is small enough to factor
/// whole, has no negative block, or the search did not settle to
/// [`mode_neighbourhood::ACCEPT`].
fn neighbourhood_search(
    ks: &SymmetricPart,
    metric: &GaugeMetric,
    blocks: &ParticleBlocks,
    beta: f64,
    start: &Mat<f64>,
    unknowns: usize,
) -> Option<(usize, f64, lobpcg::Eigenpairs, usize)> {
    if beta >= 0.0 {
        return None;
    }
    let seeds = blocks.most_negative(start.ncols());
    let restricted = Restricted::new(ks, blocks, &seeds, unknowns)?;
    let (attempts, sigma, inverse) =
        first_shift(beta, ks, |sigma| restricted.inverse(blocks, sigma))?;
    let found = lobpcg::lowest_eigenpairs(&ks.lower, |r| inverse.solve(r), metric, start)?;
    (found.residual <= mode_neighbourhood::ACCEPT).then_some((
        attempts,
        sigma,
        found,
        inverse.particles,
    ))
}

/// The search preconditioned by the Cholesky factor of `K_s + σ I`, `σ` the first of
/// [`mode_shift::shifts`] that factors: the factorizations tried, `σ` and the pairs found.
fn shifted_cholesky_search(
    asm: &Assembly,
    ks: &SymmetricPart,
    metric: &GaugeMetric,
    beta: f64,
    start: &Mat<f64>,
) -> Option<(usize, f64, lobpcg::Eigenpairs)> {
    let (attempts, sigma, inverse) = first_shift(beta, ks, |sigma| {
        let llt = ks
            .factor(&ks.shifted(|_| sigma), Expect::Semidefinite)
            .ok()??;
        ShiftedInverse::new(llt, metric, asm.nfree, sigma)
    })?;
    let found = lobpcg::lowest_eigenpairs(&ks.lower, |r| inverse.solve(r), metric, start)?;
    Some((attempts, sigma, found))
}

/// The first of [`mode_shift::shifts`] at which `make` gives the search's preconditioner (it
/// fails below the most negative eigenvalue's magnitude): the shifts tried, `σ` and it.
fn first_shift<T>(
    beta: f64,
    ks: &SymmetricPart,
    make: impl Fn(f64) -> Option<T>,
) -> Option<(usize, f64, T)> {
    mode_shift::shifts(beta, ks.median_diag)
        .into_iter()
        .enumerate()
        .find_map(|(k, sigma)| Some((k + 1, sigma, make(sigma)?)))
}

/// The mode per particle (translation, arc-length rotation in slots 3-5, 2D rotation in 5),
/// with the mean translation taken out, so the pinned particle shows its own motion.
fn particle_mode(
    asm: &Assembly,
    lay: &Layout,
    metric: &GaugeMetric,
    x: faer::ColRef<'_, f64>,
    n_particles: usize,
) -> Vec<[f64; 6]> {
    let t = metric.means(x);
    let mut mode = vec![[0.0; 6]; n_particles];
    for (p, m) in mode.iter_mut().enumerate() {
        for q in 0..lay.per {
            let g = asm.map[p * lay.per + q];
            let slot = if q < lay.d || lay.d == 3 { q } else { 5 };
            let shift = if q < lay.d { t.get(q).copied() } else { None };
            m[slot] = match (g, shift) {
                (usize::MAX, Some(tq)) if asm.gauge == Some(p) => -tq,
                (usize::MAX, _) => 0.0,
                (g, Some(tq)) => x[g] - tq,
                (g, None) => x[g],
            };
        }
    }
    mode
}

/// Where the worst mode lives: the particles carrying 90% of its squared amplitude (largest
/// first) and the share of it in rotations.
fn participation(mode: &[[f64; 6]], lay: &Layout) -> (Vec<usize>, f64) {
    let weight: Vec<f64> = mode.iter().map(|m| m.iter().map(|v| v * v).sum()).collect();
    let total: f64 = weight.iter().sum();
    let rot: f64 = mode
        .iter()
        .map(|m| m[lay.d.min(3)..].iter().map(|v| v * v).sum::<f64>())
        .sum();
    let mut order: Vec<usize> = (0..mode.len()).collect();
    order.sort_by(|&a, &b| weight[b].total_cmp(&weight[a]));
    let mut acc = 0.0;
    let mut particles_90 = Vec::new();
    for p in order {
        if acc >= 0.9 * total {
            break;
        }
        acc += weight[p];
        particles_90.push(p);
    }
    (particles_90, if total > 0.0 { rot / total } else { 0.0 })
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::cell::Dim;
    use faer::sparse::{SparseColMat, Triplet};

    /// An assembly of `K` (dense, symmetric) on two particles' 12 unknowns, all solved.
    pub(in crate::estimate::network) fn assembly(k: &Mat<f64>) -> Assembly {
        let n = k.nrows();
        let mut trip = Vec::new();
        for i in 0..n {
            for j in 0..n {
                if k[(i, j)] != 0.0 {
                    trip.push(Triplet::new(i, j, k[(i, j)]));
                }
            }
        }
        let kff = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip).unwrap();
        Assembly {
            kff,
            trip,
            rhs: Mat::zeros(n, 6),
            lhs: None,
            kee: Mat::zeros(6, 6),
            diag: (0..n).map(|i| k[(i, i)].abs()).collect(),
            map: (0..n).collect(),
            nfree: n,
            dof_empty: 0,
            dof_fixed: 0,
            boundary_particles: 0,
            gauge: None,
            lower_nnz: 0,
        }
    }

    /// The search as the network runs it: the symmetric part, its factor's inertia, the modes.
    fn search(asm: &Assembly, lay: &Layout) -> Option<UnstableModes> {
        let ks = SymmetricPart::new(asm).unwrap();
        let f0 = ks.factor(&ks.lower, Expect::Unknown).unwrap().unwrap();
        let negative = f0.inertia().negative;
        let blocks = ParticleBlocks::new(asm, &ks, lay);
        unstable_modes(asm, &ks, negative, &blocks, lay, 2, 1e5, usize::MAX)
    }

    #[test]
    fn the_negative_modes_of_a_known_matrix() {
        // Diagonal 1e5 with two negative entries on particle 0's rotations, coupled weakly:
        // the reference spectrum is faer's dense symmetric eigensolver on the same matrix.
        let n = 12;
        let k = Mat::from_fn(n, n, |i, j| {
            if i == j {
                match i {
                    3 => -40.0,
                    4 => -15.0,
                    _ => 1e5 * (1.0 + 0.1 * i as f64),
                }
            } else {
                let (a, b) = (i.min(j), i.max(j));
                ((a * 31 + b * 17) % 7) as f64 - 3.0
            }
        });
        let eig = k.self_adjoint_eigen(faer::Side::Lower).unwrap();
        let mut lam: Vec<f64> = (0..n).map(|i| eig.S()[i]).collect();
        lam.sort_by(f64::total_cmp);
        assert!(lam[0] < 0.0 && lam[1] < 0.0 && lam[2] > 0.0, "{lam:?}");
        let asm = assembly(&k);
        let lay = Layout::new(Dim::Three, true);
        let u = search(&asm, &lay).expect("negative modes");
        assert_eq!(u.count, 2);
        assert!(
            (u.lowest_relative - lam[0] / 1e5).abs() < 1e-9 * lam[0].abs() / 1e5 + 1e-14,
            "{} vs {}",
            u.lowest_relative,
            lam[0] / 1e5
        );
        // Particle 0's rotation 3 carries the worst mode: a rolling mode of one particle.
        assert_eq!(u.particles_90, vec![0]);
        assert!(u.rolling && u.rotational_share > 0.99);
        let norm: f64 = u.mode.iter().flatten().map(|v| v * v).sum();
        assert!((norm - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_positive_definite_matrix_has_none() {
        let n = 12;
        let k = Mat::from_fn(n, n, |i, j| if i == j { 1e5 } else { 1.0 });
        let lay = Layout::new(Dim::Three, true);
        assert!(search(&assembly(&k), &lay).is_none());
    }
}
