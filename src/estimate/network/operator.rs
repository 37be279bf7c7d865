//! `K_ff` as an operator over the contact list, never stored as a matrix: each contact keeps
//! its normal, its two arm ratios and its springs (72 bytes), and a product visits every
//! particle's contacts. The product runs in parallel over particles, each row summed in a fixed
//! order, so its bits do not depend on the number of threads; a contact is evaluated once from
//! each end, which costs twice the arithmetic of a scatter but needs no locks and no buffer.
//!
//! It is the same operator as the element of `element.rs` (`Gᵀ K G` plus the geometric
//! stiffness of the prestress on the translations), written out; a unit test checks the two
//! against each other.

use super::super::FrameView;
use super::element::Layout;
use crate::error::{Error, Result};
use crate::vec3::cross;
use rayon::prelude::*;

/// What a product needs of one contact.
#[derive(Debug, Clone, Copy)]
struct Term {
    /// The unit normal.
    n: [f64; 3],
    /// `ρ_a / r_a` and `ρ_b / r_b` (spins are arc lengths).
    arm: [f64; 2],
    /// Normal and tangential stiffness.
    k: [f64; 2],
    /// The geometric stiffness `-f/|l|` (zero without prestress).
    kg: f64,
}

/// The stiffness operator of a network, acting on `m` strain columns at once. Vectors are
/// laid out by particle unknown, then column: entry `(g, b)` at `g * m + b`.
pub(super) struct ContactOperator {
    lay: Layout,
    ends: Vec<[u32; 2]>,
    terms: Vec<Term>,
    /// Per particle, its contacts as `2 c + side` (side 0: it is `a`; 1: it is `b`), in
    /// contact order.
    start: Vec<usize>,
    incident: Vec<u32>,
}

impl ContactOperator {
    /// The operator of `net`. `prestress` as in [`super::network`].
    pub fn new(
        net: &FrameView,
        radii: &[f64],
        lay: &Layout,
        prestress: Option<&[f64]>,
    ) -> Result<Self> {
        let nc = net.contacts.len();
        if net.n_particles >= u32::MAX as usize || 2 * nc >= u32::MAX as usize {
            return Err(Error::Invalid(format!(
                "the matrix-free network solve handles up to 2^31 contacts and 2^32 particles, not {nc} contacts and {} particles",
                net.n_particles
            )));
        }
        let terms: Vec<Term> = (0..nc)
            .into_par_iter()
            .map(|c| {
                let k = &net.contacts[c];
                let len = k.length();
                let (ra, rb) = (radii[k.a], radii[k.b]);
                Term {
                    n: k.n(),
                    arm: [len * ra / (ra + rb) / ra, len * rb / (ra + rb) / rb],
                    k: [net.kn[c], net.ks[c]],
                    kg: prestress.map_or(0.0, |f| -f[c].max(0.0) / len),
                }
            })
            .collect();
        let ends: Vec<[u32; 2]> = net
            .contacts
            .iter()
            .map(|k| [k.a as u32, k.b as u32])
            .collect();
        let mut start = vec![0usize; net.n_particles + 1];
        for e in &ends {
            start[e[0] as usize + 1] += 1;
            start[e[1] as usize + 1] += 1;
        }
        for p in 0..net.n_particles {
            start[p + 1] += start[p];
        }
        let mut fill = start.clone();
        let mut incident = vec![0u32; 2 * nc];
        for (c, e) in ends.iter().enumerate() {
            for (side, &p) in e.iter().enumerate() {
                incident[fill[p as usize]] = (2 * c + side) as u32;
                fill[p as usize] += 1;
            }
        }
        Ok(ContactOperator {
            lay: *lay,
            ends,
            terms,
            start,
            incident,
        })
    }

    /// `out = K x` on all particle unknowns, then rows with `free[g] == false` zeroed; `x` must
    /// be zero on those rows already.
    pub fn apply(&self, x: &[f64], out: &mut [f64], free: &[bool]) {
        let (per, m) = (self.lay.per, self.lay.m);
        out.par_chunks_mut(per * m)
            .enumerate()
            .with_min_len(256)
            .for_each(|(p, row)| {
                row.fill(0.0);
                for &code in &self.incident[self.start[p]..self.start[p + 1]] {
                    self.add_contact(code as usize, x, row);
                }
                for q in 0..per {
                    if !free[p * per + q] {
                        row[q * m..(q + 1) * m].fill(0.0);
                    }
                }
            });
    }

    /// Adds the forces (and moments) of contact `code / 2` on its end `code % 2` to `row`.
    fn add_contact(&self, code: usize, x: &[f64], row: &mut [f64]) {
        let (d, r, per, m) = (self.lay.d, self.lay.r, self.lay.per, self.lay.m);
        let (c, side) = (code / 2, code % 2);
        let t = &self.terms[c];
        let (a, b) = (self.ends[c][0] as usize, self.ends[c][1] as usize);
        let (xa, xb) = (&x[a * per * m..][..per * m], &x[b * per * m..][..per * m]);
        let n = t.n;
        let sign = if side == 0 { -1.0 } else { 1.0 };
        let own = t.arm[side];
        for col in 0..m {
            let at = |v: &[f64], q: usize| v[q * m + col];
            let mut du = [0.0; 3];
            let mut delta = [0.0; 3];
            for i in 0..d {
                du[i] = at(xb, i) - at(xa, i);
                delta[i] = du[i];
            }
            if r == 3 {
                for (arm, v) in [(t.arm[0], xa), (t.arm[1], xb)] {
                    let phi = [at(v, 3), at(v, 4), at(v, 5)];
                    let nxp = cross(n, phi);
                    for i in 0..3 {
                        delta[i] += arm * nxp[i];
                    }
                }
            } else if r == 1 {
                for (arm, v) in [(t.arm[0], xa), (t.arm[1], xb)] {
                    delta[0] -= arm * -n[1] * at(v, 2);
                    delta[1] -= arm * n[0] * at(v, 2);
                }
            }
            let nd: f64 = (0..d).map(|i| n[i] * delta[i]).sum();
            let nu: f64 = (0..d).map(|i| n[i] * du[i]).sum();
            let mut f = [0.0; 3];
            for i in 0..d {
                f[i] = t.k[1] * delta[i] + (t.k[0] - t.k[1]) * nd * n[i];
            }
            for i in 0..d {
                row[i * m + col] += sign * (f[i] + t.kg * (du[i] - nu * n[i]));
            }
            if r == 3 {
                let fxn = cross(f, n);
                for i in 0..3 {
                    row[(3 + i) * m + col] += own * fxn[i];
                }
            } else if r == 1 {
                row[2 * m + col] -= own * (-n[1] * f[0] + n[0] * f[1]);
            }
        }
    }
}
