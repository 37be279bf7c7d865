//! The particles' diagonal blocks of the symmetric part `K_s`, on each particle's solved
//! unknowns: what the mode search learns from the matrix before it factors anything.
//!
//! - Their lowest eigenvalue `β` bounds the most negative eigenvalue from above (Cauchy's
//!   interlacing: a principal submatrix's lowest eigenvalue is not below the matrix's), so a
//!   negative `β` proves `K_s` indefinite, and `|β|` is where the shifts start
//!   ([`mode_shift`](super::mode_shift)).
//! - Their lowest eigenvectors, on the particles of the most negative blocks, are the start of
//!   the search: on the engines' packings the worst mode is one particle rolling, nearly that
//!   block's own eigenvector (on the 2000-sphere Hertz fixture the search then settles in 3
//!   block solves, where a smooth start took 7).
//!
//! Their inverses, shifted by `σ > -β`, are positive definite. Alone they precondition the
//! search poorly: tried on that fixture, the residual fell by only 0.92 an iteration (the
//! mode's smooth tail is what block Jacobi cannot reach: the reason the CG needs a coarse
//! space), and the prestressed solve took 2.2 s of CPU against 1.05 s with the shifted
//! Cholesky factor (one thread each). Away from a factored neighbourhood of the mode they do
//! the job ([`mode_neighbourhood`](super::mode_neighbourhood)).

use super::assembly::Assembly;
use super::element::Layout;
use super::symmetric_part::SymmetricPart;
use faer::Mat;
use faer::linalg::solvers::DenseSolveCore;

/// One particle's block: its solved rows and the block on them.
struct Block {
    rows: Vec<usize>,
    k: Mat<f64>,
}

/// The particles' diagonal blocks of `K_s`.
pub(super) struct ParticleBlocks {
    blocks: Vec<Block>,
    /// Each block's lowest eigenvalue and its eigenvector (`None` for a particle with no
    /// solved unknown).
    lowest: Vec<Option<(f64, Vec<f64>)>>,
    /// The particle of each solved row.
    owner: Vec<usize>,
}

impl ParticleBlocks {
    /// The blocks of `ks`, the symmetric part of `asm`.
    pub(super) fn new(asm: &Assembly, ks: &SymmetricPart, lay: &Layout) -> ParticleBlocks {
        let per = lay.per;
        let n_particles = asm.map.len() / per;
        let mut owner = vec![(usize::MAX, 0usize); asm.nfree];
        let mut blocks: Vec<Block> = (0..n_particles)
            .map(|p| {
                let rows: Vec<usize> = (0..per)
                    .map(|q| asm.map[p * per + q])
                    .filter(|&g| g != usize::MAX)
                    .collect();
                for (local, &g) in rows.iter().enumerate() {
                    owner[g] = (p, local);
                }
                let k = Mat::zeros(rows.len(), rows.len());
                Block { rows, k }
            })
            .collect();
        let lower = ks.lower.as_ref();
        for (col, &(p, lc)) in owner.iter().enumerate() {
            for (&row, &v) in lower
                .row_idx_of_col_raw(col)
                .iter()
                .zip(lower.val_of_col(col))
            {
                let (pr, lr) = owner[row];
                if pr == p {
                    blocks[p].k[(lr, lc)] = v;
                    blocks[p].k[(lc, lr)] = v;
                }
            }
        }
        let lowest = blocks.iter().map(lowest_pair).collect();
        let owner = owner.into_iter().map(|(p, _)| p).collect();
        ParticleBlocks {
            blocks,
            lowest,
            owner,
        }
    }

    /// `β`: the lowest eigenvalue of any block (`+∞` when no particle has a solved unknown).
    pub(super) fn lowest_eigenvalue(&self) -> f64 {
        self.lowest
            .iter()
            .flatten()
            .map(|(l, _)| *l)
            .fold(f64::INFINITY, f64::min)
    }

    /// The number of particles (blocks, some perhaps without a solved unknown).
    pub(super) fn len(&self) -> usize {
        self.blocks.len()
    }

    /// The particle whose unknown row `g` is.
    pub(super) fn owner(&self, g: usize) -> usize {
        self.owner[g]
    }

    /// Particle `p`'s solved rows.
    pub(super) fn rows(&self, p: usize) -> &[usize] {
        &self.blocks[p].rows
    }

    /// The inverse of particle `p`'s block shifted by `sigma`, or `None` when the shifted block
    /// is not positive definite (or `p` has no solved unknown).
    pub(super) fn shifted_inverse(&self, p: usize, sigma: f64) -> Option<Mat<f64>> {
        let k = &self.blocks[p].k;
        let shifted = Mat::from_fn(k.nrows(), k.ncols(), |i, j| {
            k[(i, j)] + if i == j { sigma } else { 0.0 }
        });
        let llt = shifted.llt(faer::Side::Lower).ok()?;
        Some(llt.inverse())
    }

    /// The `k` particles with the most negative blocks, most negative first (ties by index).
    pub(super) fn most_negative(&self, k: usize) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.blocks.len())
            .filter(|&p| self.lowest[p].is_some())
            .collect();
        let value = |p: usize| self.lowest[p].as_ref().map_or(f64::INFINITY, |l| l.0);
        order.sort_by(|&a, &b| value(a).total_cmp(&value(b)).then(a.cmp(&b)));
        order.truncate(k);
        order
    }

    /// `k` start vectors of the search (`n × k`): the lowest eigenvectors of the `k` most
    /// negative blocks, each on its particle's rows alone (orthogonal to one another), padded
    /// by smooth vectors when fewer particles have a block.
    pub(super) fn start(&self, n: usize, k: usize) -> Mat<f64> {
        let mut start = Mat::from_fn(n, k, |i, j| {
            1.0 + (((i + 1) * (7919 + 104_729 * j)) % 997) as f64 / 997.0
        });
        for (j, p) in self.most_negative(k).into_iter().enumerate() {
            let Some((_, v)) = &self.lowest[p] else {
                continue;
            };
            start.col_mut(j).fill(0.0);
            for (&g, x) in self.blocks[p].rows.iter().zip(v) {
                start[(g, j)] = *x;
            }
        }
        start
    }
}

/// A block's lowest eigenvalue and its unit eigenvector.
fn lowest_pair(b: &Block) -> Option<(f64, Vec<f64>)> {
    if b.rows.is_empty() {
        return None;
    }
    let eig = b.k.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let s = eig.S();
    let j = (0..b.rows.len()).min_by(|&i, &j| s[i].total_cmp(&s[j]))?;
    let v = (0..b.rows.len()).map(|i| eig.U()[(i, j)]).collect();
    Some((s[j], v))
}
