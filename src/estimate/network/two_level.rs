//! The two-level preconditioner of the matrix-free CG: damped block-Jacobi smoothing on the
//! particles and an exact coarse correction on the rigid-body motions of particle clusters
//! (`aggregates`, `prolongator`, `coarse`), combined symmetrically (pre-smooth, coarse
//! correction, post-smooth with the same smoother), so the preconditioner is symmetric positive
//! definite and CG stays valid:
//!
//! `z = S r`, `z += P A_c⁻¹ Pᵀ (r - K z)`, `z += S (r - K z)`, with `S = ω D⁻¹`.
//!
//! Block Jacobi alone removes the error within each particle's block; what is left, and what
//! makes its iteration count grow with the packing's size, are the smooth, long-wavelength
//! motions, which are locally rigid: the coarse space of cluster-wise rigid motions holds them.
//! The fine level stays matrix-free (two products with `K` per application).

use super::aggregates::Aggregates;
use super::block_jacobi::BlockJacobi;
use super::coarse::Coarse;
use super::element::Layout;
use super::iterative::dots;
use super::prolongator::Prolongator;
use super::stream::Elements;
use crate::error::Result;
use rayon::prelude::*;
use std::sync::Mutex;

/// Greedy aggregation passes (2: clusters about two contacts across, some 20-60 spheres).
const PASSES: usize = 2;
/// Power iterations for the largest eigenvalue of `D⁻¹ K`.
const POWER: usize = 12;

/// What the two-level preconditioner holds.
pub(super) struct TwoLevel {
    jacobi: BlockJacobi,
    omega: f64,
    prol: Prolongator,
    coarse: Coarse,
    m: usize,
    /// Two fine vectors and two coarse ones of scratch.
    scratch: Mutex<[Vec<f64>; 4]>,
}

/// What the setup found, for the report.
#[derive(Debug, Clone, Copy)]
pub(super) struct TwoLevelStats {
    /// Aggregates.
    pub aggregates: usize,
    /// Coarse unknowns.
    pub coarse: usize,
    /// The smoother's damping `ω`.
    pub omega: f64,
}

impl TwoLevel {
    /// The preconditioner of the operator `apply` (on the rows where `free` holds), with the
    /// smoother `jacobi`.
    pub fn new(
        elems: &Elements,
        free: &[bool],
        jacobi: BlockJacobi,
        apply: &dyn Fn(&[f64], &mut [f64]),
    ) -> Result<TwoLevel> {
        let (net, lay) = (elems.net, elems.lay);
        let active = active_particles(free, &lay, net.n_particles);
        let edges = net.contacts.iter().map(|c| (c.a, c.b));
        let agg = Aggregates::new(net.n_particles, edges, &active, PASSES);
        let prol = Prolongator::new(net, elems.radii, &lay, free, agg);
        let coarse = Coarse::new(elems, &prol, lay.m)?;
        let omega = 4.0 / (3.0 * largest_eigenvalue(&jacobi, apply, free, lay.m));
        let len = free.len() * lay.m;
        let clen = prol.aggregates() * prol.k * lay.m;
        Ok(TwoLevel {
            jacobi,
            omega,
            prol,
            coarse,
            m: lay.m,
            scratch: Mutex::new([vec![0.0; len], vec![0.0; len], vec![0.0; clen], vec![0.0; clen]]),
        })
    }

    /// The sizes of the coarse level.
    pub fn stats(&self) -> TwoLevelStats {
        TwoLevelStats {
            aggregates: self.prol.aggregates(),
            coarse: self.coarse.n,
            omega: self.omega,
        }
    }

    /// `z = M⁻¹ r`, every column; `apply` is the product with `K`.
    pub fn apply(&self, r: &[f64], z: &mut [f64], apply: &dyn Fn(&[f64], &mut [f64])) {
        let m = self.m;
        let mut guard = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let [t, u, rc, ec] = &mut *guard;
        self.jacobi.apply(r, u);
        scale_into(z, u, self.omega);
        apply(z, t);
        residual(t, r);
        self.prol.restrict(t, rc, m);
        self.coarse.solve(rc, ec, self.prol.k, m);
        self.prol.prolong_add(ec, z, m);
        apply(z, t);
        residual(t, r);
        self.jacobi.apply(t, u);
        add_scaled(z, u, self.omega);
    }
}

/// The particles with a solved row.
fn active_particles(free: &[bool], lay: &Layout, n: usize) -> Vec<bool> {
    (0..n)
        .map(|p| free[p * lay.per..(p + 1) * lay.per].iter().any(|f| *f))
        .collect()
}

/// `λ_max(D⁻¹ K)` by power iterations from fixed start vectors (one per column; the largest
/// of their last ratios `‖D⁻¹ K v‖ / ‖v‖`), so that `ω` is the same for any thread count.
fn largest_eigenvalue(
    jacobi: &BlockJacobi,
    apply: &dyn Fn(&[f64], &mut [f64]),
    free: &[bool],
    m: usize,
) -> f64 {
    let mut v: Vec<f64> = (0..free.len() * m)
        .map(|i| {
            if free[i / m] {
                // A fixed pseudo-random start (Weyl sequence), not correlated with the layout.
                ((i as f64 * 0.618_033_988_749_895).fract() - 0.5) * 2.0
            } else {
                0.0
            }
        })
        .collect();
    let (mut kv, mut w) = (vec![0.0; v.len()], vec![0.0; v.len()]);
    let mut lambda = 1.0;
    for _ in 0..POWER {
        apply(&v, &mut kv);
        jacobi.apply(&kv, &mut w);
        let (vv, ww) = (dots(&v, &v, m), dots(&w, &w, m));
        lambda = (0..m)
            .filter(|&b| vv[b] > 0.0)
            .map(|b| (ww[b] / vv[b]).sqrt())
            .fold(0.0, f64::max);
        for b in 0..m {
            let s = if ww[b] > 0.0 { 1.0 / ww[b].sqrt() } else { 0.0 };
            for (x, y) in v.chunks_mut(m).zip(w.chunks(m)) {
                x[b] = y[b] * s;
            }
        }
    }
    if lambda > 0.0 { lambda } else { 1.0 }
}

/// `z = ω u`.
fn scale_into(z: &mut [f64], u: &[f64], omega: f64) {
    z.par_chunks_mut(4096)
        .zip(u.par_chunks(4096))
        .for_each(|(a, b)| a.iter_mut().zip(b).for_each(|(x, y)| *x = omega * y));
}

/// `z += ω u`.
fn add_scaled(z: &mut [f64], u: &[f64], omega: f64) {
    z.par_chunks_mut(4096)
        .zip(u.par_chunks(4096))
        .for_each(|(a, b)| a.iter_mut().zip(b).for_each(|(x, y)| *x += omega * y));
}

/// `t = r - t`.
fn residual(t: &mut [f64], r: &[f64]) {
    t.par_chunks_mut(4096)
        .zip(r.par_chunks(4096))
        .for_each(|(a, b)| a.iter_mut().zip(b).for_each(|(x, y)| *x = y - *x));
}
