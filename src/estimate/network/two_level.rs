//! The two-level preconditioner of the matrix-free CG: block Jacobi on the particles plus an
//! exact coarse correction on the rigid-body motions of clusters of touching particles
//! (`aggregates`, `prolongator`, `coarse`), added (two-level additive Schwarz):
//!
//! `z = D⁻¹ r + P A_c⁻¹ Pᵀ r`, with `A_c = Pᵀ K P`.
//!
//! Both terms are symmetric positive (semi-)definite, so CG stays valid. Block Jacobi alone
//! removes the error within each particle's block; what is left, and what makes its iteration
//! count grow with the packing's size, are the smooth, long-wavelength motions, which are
//! locally rigid: the coarse space of cluster-wise rigid motions holds them. The fine level
//! stays matrix-free and the preconditioner needs no product with `K`.
//!
//! The symmetric multiplicative form (damped block-Jacobi pre- and post-smoothing around the
//! coarse correction) was tried first: on a generated 16 000-sphere packing it halved the
//! iterations of this additive form (40 against 76, same aggregates) but each iteration costs
//! three products instead of one, and it took 7.6 s against 5.6 s (docs/performance.md).

use super::aggregates::Aggregates;
use super::block_jacobi::BlockJacobi;
use super::coarse::{self, Coarse};
use super::element::Layout;
use super::prolongator::Prolongator;
use super::stream::Elements;
use crate::error::Result;
use std::sync::Mutex;

/// Greedy aggregation passes: the particle and its neighbours, then each such cluster joined
/// with [`CAP`] of its neighbours (some 40-60 spheres an aggregate).
const PASSES: usize = 2;
/// The coarse factor may hold this many numbers a particle (512 bytes); beyond it the
/// aggregates are coarsened by one more capped pass. Without it the factor grows faster than
/// `N`: at 128 000 tiled spheres two passes gave a 0.7 GB factor whose solves took most of the
/// time, and at 1 024 000 the process passed 19 GB.
const FACTOR_BUDGET: usize = 64;
/// The most aggregation passes.
const MAX_PASSES: usize = 8;
/// Neighbouring clusters an aggregate of the second pass takes at most. On generated
/// packings (2000 and 16 000 spheres) 2, 3 and 5 gave 46-48, 49-51 and 51-55 iterations; one
/// pass alone (13 spheres an aggregate) 38-39, with a coarse problem four times larger.
const CAP: usize = 3;

/// What the two-level preconditioner holds.
pub(super) struct TwoLevel {
    jacobi: BlockJacobi,
    prol: Prolongator,
    coarse: Coarse,
    m: usize,
    /// The coarse residual and correction, scratch.
    scratch: Mutex<[Vec<f64>; 2]>,
}

/// What the setup found, for the report.
#[derive(Debug, Clone, Copy)]
pub(super) struct TwoLevelStats {
    /// Aggregates.
    pub aggregates: usize,
    /// Coarse unknowns.
    pub coarse: usize,
    /// Nonzeros of the coarse matrix's lower triangle.
    pub nonzeros: usize,
    /// The relative diagonal shift of the coarse factor.
    pub shift: f64,
}

impl TwoLevel {
    /// The preconditioner of the network of `elems` on the rows where `free` holds, with the
    /// block-Jacobi part `jacobi`.
    pub fn new(elems: &Elements, free: &[bool], jacobi: BlockJacobi) -> Result<TwoLevel> {
        let (net, lay) = (elems.net, elems.lay);
        let active = active_particles(free, &lay, net.n_particles);
        let edges = net.contacts.iter().map(|c| (c.a(), c.b()));
        let mut passes = PASSES;
        let agg = loop {
            let agg = Aggregates::new(net.n_particles, edges.clone(), &active, passes, CAP);
            let size = coarse::factor_size(net, &agg, if lay.d == 3 { 6 } else { 3 })?;
            if size <= FACTOR_BUDGET * net.n_particles || passes == MAX_PASSES {
                break agg;
            }
            passes += 1;
        };
        let prol = Prolongator::new(net, elems.radii, &lay, free, agg);
        let coarse = Coarse::new(elems, &prol, lay.m)?;
        let clen = prol.aggregates() * prol.k * lay.m;
        Ok(TwoLevel {
            jacobi,
            prol,
            coarse,
            m: lay.m,
            scratch: Mutex::new([vec![0.0; clen], vec![0.0; clen]]),
        })
    }

    /// The sizes of the coarse level.
    pub fn stats(&self) -> TwoLevelStats {
        TwoLevelStats {
            aggregates: self.prol.aggregates(),
            coarse: self.coarse.n,
            nonzeros: self.coarse.nonzeros,
            shift: self.coarse.shift,
        }
    }

    /// `z = M⁻¹ r`, every column.
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        let m = self.m;
        let mut guard = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let [rc, ec] = &mut *guard;
        self.jacobi.apply(r, z);
        self.prol.restrict(r, rc, m);
        self.coarse.solve(rc, ec, self.prol.k, m);
        self.prol.prolong_add(ec, z, m);
    }
}

/// The particles with a solved row.
fn active_particles(free: &[bool], lay: &Layout, n: usize) -> Vec<bool> {
    (0..n)
        .map(|p| free[p * lay.per..(p + 1) * lay.per].iter().any(|f| *f))
        .collect()
}

#[cfg(test)]
#[path = "two_level_tests.rs"]
mod tests;
