//! The mode search's preconditioner on a large network, without a factor of the whole of it.
//!
//! The search ([`lobpcg`](super::lobpcg)) needs an approximation of `(K_s + σ I)⁻¹` that is
//! positive definite and good where the mode lives. The worst modes of the engines' packings
//! are local: on the LIGGGHTS Hertz fixture tiled to 16 000 spheres, 8 particles carry 90% of
//! the worst one, a rolling mode at the most negative particle block. So the factor is made
//! for a neighbourhood only: the particles within a few contacts of the most negative blocks
//! (where the search starts), ring by ring up to a number of unknowns, factored by Cholesky at
//! the shift; every other particle gets its own shifted block inverted (block Jacobi,
//! positive definite since `σ > -β`, `β` the most negative block eigenvalue). At 16 000
//! spheres the whole shifted factor cost as much as the pivoted `L B Lᵀ` factor the solve
//! then needed (20 s of a 48 s prestressed solve); a neighbourhood of 12 000 unknowns costs a
//! fraction of a second.
//!
//! The preconditioner being positive definite, LOBPCG still converges to the lowest
//! eigenpairs of the whole pencil: its speed, not its answer, depends on how much of the mode
//! the neighbourhood holds. A search that does not settle to [`ACCEPT`] falls back to the
//! whole factor (`modes.rs`). What it cannot see quickly is a more negative mode far from
//! every negative block: it would settle on the local one. The worst modes of the engines'
//! packings sit on their most negative blocks (one particle rolling); a collective worst
//! mode, as in a compressed lattice, has no negative block (`β ≥ 0`) and is searched with the
//! whole factor.

use super::particle_blocks::ParticleBlocks;
use super::symmetric_factor::{Symbolic, SymmetricFactor};
use super::symmetric_part::SymmetricPart;
use faer::Mat;
use faer::sparse::{SparseColMat, Triplet};

/// The unknowns of the factored neighbourhood (about 2000 spheres with rotations: the size
/// whose shifted Cholesky factor takes a fraction of a second). A network of at most twice as
/// many unknowns is factored whole.
pub(super) const UNKNOWNS: usize = 12_000;

/// The residual `‖K_s x - λ M x‖ / |λ|` of the worst mode up to which a neighbourhood search is
/// taken: by the Krylov–Weinberg bound an eigenvalue then lies within 10% of the reported
/// one. The bound is loose here: the residual is dominated by the mode's far tail, where block
/// Jacobi converges slowly, while its eigenvalue converges as the square of the vector's
/// error. On the 16 000-sphere Hertz fixture the search stops at its 30 iterations with a
/// residual of 3e-2 and the eigenvalue within 1e-5 of the whole factor's (which settles at a
/// residual of 1e-5); see `docs/incremental_stiffness.md`.
pub(super) const ACCEPT: f64 = 0.1;

/// `(K_s + σ I)⁻¹` on a neighbourhood, the shifted particle blocks' inverses elsewhere.
pub(super) struct NeighbourhoodInverse<'s> {
    /// The neighbourhood's unknowns, ascending.
    rows: &'s [usize],
    /// The Cholesky factor of `K_s + σ I` restricted to `rows`.
    factor: SymmetricFactor<'s>,
    /// Every other particle's rows and the inverse of its shifted block.
    outside: Vec<(Vec<usize>, Mat<f64>)>,
    /// Particles in the neighbourhood.
    pub particles: usize,
}

/// The neighbourhood's matrix `K_s` restricted to its rows (lower triangle) and its analysis,
/// made once for every shift tried.
pub(super) struct Restricted {
    rows: Vec<usize>,
    lower: SparseColMat<usize, f64>,
    symbolic: Symbolic,
    /// Where each row's diagonal entry sits among `lower`'s values.
    diag_at: Vec<usize>,
    in_rows: Vec<bool>,
    particles: usize,
}

impl Restricted {
    /// The neighbourhood of the `seeds` (particles) in `ks`, up to `unknowns` unknowns, or
    /// `None` when the network is too small to need one.
    pub(super) fn new(
        ks: &SymmetricPart,
        blocks: &ParticleBlocks,
        seeds: &[usize],
        unknowns: usize,
    ) -> Option<Restricted> {
        let n = ks.lower.nrows();
        if n <= unknowns.saturating_mul(2) || seeds.is_empty() {
            return None;
        }
        let particles = rings(
            &adjacency(ks, blocks),
            seeds,
            |p| blocks.rows(p).len(),
            unknowns,
        );
        let mut rows: Vec<usize> = particles
            .iter()
            .flat_map(|&p| blocks.rows(p).iter().copied())
            .collect();
        rows.sort_unstable();
        let mut local = vec![usize::MAX; n];
        for (i, &g) in rows.iter().enumerate() {
            local[g] = i;
        }
        let lower = ks.lower.as_ref();
        let mut t = Vec::new();
        for (j, &g) in rows.iter().enumerate() {
            for (&r, &v) in lower.row_idx_of_col_raw(g).iter().zip(lower.val_of_col(g)) {
                if local[r] != usize::MAX {
                    t.push(Triplet::new(local[r], j, v));
                }
            }
        }
        let ns = rows.len();
        let lower = SparseColMat::<usize, f64>::try_new_from_triplets(ns, ns, &t).ok()?;
        let symbolic = Symbolic::new(&lower).ok()?;
        // `K_s` holds every diagonal entry explicitly, so each column's first row is its own.
        let diag_at = lower.symbolic().col_ptr()[..ns].to_vec();
        Some(Restricted {
            in_rows: local.iter().map(|&l| l != usize::MAX).collect(),
            rows,
            lower,
            symbolic,
            diag_at,
            particles: particles.len(),
        })
    }

    /// The preconditioner at shift `sigma`, or `None` when the neighbourhood's `K_s + σ I` is
    /// not positive definite (the shift is below its lowest eigenvalue's magnitude).
    pub(super) fn inverse(
        &self,
        blocks: &ParticleBlocks,
        sigma: f64,
    ) -> Option<NeighbourhoodInverse<'_>> {
        let mut a = self.lower.clone();
        let vals = a.val_mut();
        for &k in &self.diag_at {
            vals[k] += sigma;
        }
        let factor = SymmetricFactor::cholesky(&self.symbolic, &a).ok()??;
        let outside = (0..blocks.len())
            .filter(|&p| blocks.rows(p).first().is_some_and(|&g| !self.in_rows[g]))
            .map(|p| Some((blocks.rows(p).to_vec(), blocks.shifted_inverse(p, sigma)?)))
            .collect::<Option<Vec<_>>>()?;
        Some(NeighbourhoodInverse {
            rows: &self.rows,
            factor,
            outside,
            particles: self.particles,
        })
    }
}

impl NeighbourhoodInverse<'_> {
    /// The preconditioned block `T w`.
    pub(super) fn solve(&self, w: &Mat<f64>) -> Mat<f64> {
        let k = w.ncols();
        let sub = Mat::from_fn(self.rows.len(), k, |i, j| w[(self.rows[i], j)]);
        let zs = self.factor.solve(&sub);
        let mut z = Mat::<f64>::zeros(w.nrows(), k);
        for (i, &g) in self.rows.iter().enumerate() {
            for j in 0..k {
                z[(g, j)] = zs[(i, j)];
            }
        }
        for (rows, inv) in &self.outside {
            for j in 0..k {
                for (a, &ga) in rows.iter().enumerate() {
                    z[(ga, j)] = rows
                        .iter()
                        .enumerate()
                        .map(|(b, &gb)| inv[(a, b)] * w[(gb, j)])
                        .sum();
                }
            }
        }
        z
    }
}

/// Each particle's neighbours in the pattern of `K_s` (sorted, without itself).
fn adjacency(ks: &SymmetricPart, blocks: &ParticleBlocks) -> Vec<Vec<u32>> {
    let mut adj = vec![Vec::new(); blocks.len()];
    let lower = ks.lower.as_ref();
    for c in 0..lower.ncols() {
        let pc = blocks.owner(c);
        for &r in lower.row_idx_of_col_raw(c) {
            let pr = blocks.owner(r);
            if pr != pc {
                adj[pc].push(pr as u32);
                adj[pr].push(pc as u32);
            }
        }
    }
    for a in &mut adj {
        a.sort_unstable();
        a.dedup();
    }
    adj
}

/// The particles reached from `seeds` ring by ring (breadth first, each ring in ascending
/// order) until `size` of them sums to `cap`: the whole of every ring that fits, and of the
/// first that does not, its first particles.
fn rings(
    adj: &[Vec<u32>],
    seeds: &[usize],
    size: impl Fn(usize) -> usize,
    cap: usize,
) -> Vec<usize> {
    let mut seen = vec![false; adj.len()];
    let mut ring: Vec<usize> = seeds.to_vec();
    ring.sort_unstable();
    ring.dedup();
    let mut taken = Vec::new();
    let mut total = 0;
    while !ring.is_empty() {
        for &p in &ring {
            seen[p] = true;
        }
        for &p in &ring {
            if total + size(p) > cap {
                return taken;
            }
            total += size(p);
            taken.push(p);
        }
        let mut next: Vec<usize> = ring
            .iter()
            .flat_map(|&p| adj[p].iter().map(|&q| q as usize))
            .filter(|&q| !seen[q])
            .collect();
        next.sort_unstable();
        next.dedup();
        ring = next;
    }
    taken
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_grow_breadth_first_and_stop_at_the_cap() {
        // A path 0-1-2-3-4-5 with a branch 2-6: from 0, rings {0}, {1}, {2}, {3, 6}, {4}, …
        let edges = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (2, 6)];
        let mut adj = vec![Vec::new(); 7];
        for (a, b) in edges {
            adj[a].push(b as u32);
            adj[b].push(a as u32);
        }
        assert_eq!(rings(&adj, &[0], |_| 6, 6 * 5), vec![0, 1, 2, 3, 6]);
        assert_eq!(rings(&adj, &[0], |_| 6, 6 * 4), vec![0, 1, 2, 3]);
        assert_eq!(rings(&adj, &[5, 0], |_| 6, 6 * 4), vec![0, 5, 1, 4]);
        assert_eq!(rings(&adj, &[0], |_| 6, 1000).len(), 7);
    }
}
