//! `K_ff` as an operator over the contact list, never stored as a matrix: each contact keeps
//! its normal, its arm ratio and its springs (48 bytes, 8 more with prestress for the
//! geometric stiffness), and a product visits every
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
use rayon::prelude::*;

/// What a product needs of one contact.
#[derive(Debug, Clone, Copy)]
struct Term {
    /// The unit normal.
    n: [f64; 3],
    /// `ρ_a / r_a`, which is `ρ_b / r_b` too: the branch splits as the radii do
    /// (`ρ_a = |l| r_a / (r_a + r_b)`), so both ends' arm over radius is `|l| / (r_a + r_b)`
    /// (spins are arc lengths). One number instead of two is 8 bytes a contact.
    arm: f64,
    /// Normal and tangential stiffness.
    k: [f64; 2],
}

/// The stiffness operator of a network, acting on `m` strain columns at once. Vectors are
/// laid out by particle unknown, then column: entry `(g, b)` at `g * m + b`.
pub(super) struct ContactOperator {
    lay: Layout,
    ends: Vec<[u32; 2]>,
    terms: Vec<Term>,
    /// The geometric stiffness `-f/|l|` per contact with prestress; empty without, so that a
    /// solve without prestress neither stores nor reads it.
    kg: Vec<f64>,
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
                Term {
                    n: k.n(),
                    arm: k.length() / (radii[k.a()] + radii[k.b()]),
                    k: [net.kn[c], net.ks[c]],
                }
            })
            .collect();
        let kg: Vec<f64> = prestress.map_or_else(Vec::new, |f| {
            (0..nc)
                .into_par_iter()
                .map(|c| -f[c].max(0.0) / net.contacts[c].length())
                .collect()
        });
        let ends: Vec<[u32; 2]> = net.contacts.iter().map(|k| k.ends()).collect();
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
            kg,
            start,
            incident,
        })
    }

    /// `out = K x` on all particle unknowns, then rows with `free[g] == false` zeroed; `x` must
    /// be zero on those rows already.
    pub fn apply(&self, x: &[f64], out: &mut [f64], free: &[bool]) {
        match self.lay.m {
            6 => self.apply_m::<6>(x, out, free),
            3 => self.apply_m::<3>(x, out, free),
            m => unreachable!("strain columns are 6 (3D) or 3 (2D), not {m}"),
        }
    }

    /// [`Self::apply`] with the column count known to the compiler, so that the columns are the
    /// SIMD lanes of every step of a contact's product.
    fn apply_m<const M: usize>(&self, x: &[f64], out: &mut [f64], free: &[bool]) {
        let per = self.lay.per;
        out.par_chunks_mut(per * M)
            .enumerate()
            .with_min_len(256)
            .for_each(|(p, row)| {
                row.fill(0.0);
                for &code in &self.incident[self.start[p]..self.start[p + 1]] {
                    self.add_contact::<M>(code as usize, x, row);
                }
                for q in 0..per {
                    if !free[p * per + q] {
                        row[q * M..(q + 1) * M].fill(0.0);
                    }
                }
            });
    }

    /// Adds the forces (and moments) of contact `code / 2` on its end `code % 2` to `row`, all
    /// `M` columns at once.
    fn add_contact<const M: usize>(&self, code: usize, x: &[f64], row: &mut [f64]) {
        let (d, r, per) = (self.lay.d, self.lay.r, self.lay.per);
        let (c, side) = (code / 2, code % 2);
        let t = &self.terms[c];
        let (a, b) = (self.ends[c][0] as usize, self.ends[c][1] as usize);
        let (xa, xb) = (&x[a * per * M..][..per * M], &x[b * per * M..][..per * M]);
        let n = t.n;
        let mut du = [[0.0; M]; 3];
        for (i, dui) in du.iter_mut().enumerate().take(d) {
            let (ua, ub) = (load::<M>(xa, i), load::<M>(xb, i));
            for j in 0..M {
                dui[j] = ub[j] - ua[j];
            }
        }
        let mut delta = du;
        for v in [xa, xb] {
            rolling::<M>(&mut delta, t.arm, n, v, r);
        }
        let (mut nd, mut nu) = ([0.0; M], [0.0; M]);
        for i in 0..d {
            for j in 0..M {
                nd[j] += n[i] * delta[i][j];
                nu[j] += n[i] * du[i][j];
            }
        }
        let mut f = [[0.0; M]; 3];
        for i in 0..d {
            for j in 0..M {
                f[i][j] = t.k[1] * delta[i][j] + (t.k[0] - t.k[1]) * nd[j] * n[i];
            }
        }
        let sign = if side == 0 { -1.0 } else { 1.0 };
        // The geometric stiffness acts on the translations alone (no moment).
        let kg = self.kg.get(c).copied().unwrap_or(0.0);
        for i in 0..d {
            let out = &mut row[i * M..(i + 1) * M];
            for j in 0..M {
                out[j] += sign * (f[i][j] + kg * (du[i][j] - nu[j] * n[i]));
            }
        }
        let own = t.arm;
        if r == 3 {
            for i in 0..3 {
                let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
                let out = &mut row[(3 + i) * M..(4 + i) * M];
                for j in 0..M {
                    out[j] += own * (f[i1][j] * n[i2] - f[i2][j] * n[i1]);
                }
            }
        } else if r == 1 {
            let out = &mut row[2 * M..3 * M];
            for j in 0..M {
                out[j] -= own * (-n[1] * f[0][j] + n[0] * f[1][j]);
            }
        }
    }
}

/// Adds `arm · (n × φ)` of one end's spins to the contact displacement `delta` (3D), or its 2D
/// counterpart; nothing without rotations.
fn rolling<const M: usize>(delta: &mut [[f64; M]; 3], arm: f64, n: [f64; 3], v: &[f64], r: usize) {
    if r == 3 {
        let phi = [load::<M>(v, 3), load::<M>(v, 4), load::<M>(v, 5)];
        for i in 0..3 {
            let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
            for j in 0..M {
                delta[i][j] += arm * (n[i1] * phi[i2][j] - n[i2] * phi[i1][j]);
            }
        }
    } else if r == 1 {
        let w = load::<M>(v, 2);
        for j in 0..M {
            delta[0][j] -= arm * -n[1] * w[j];
            delta[1][j] -= arm * n[0] * w[j];
        }
    }
}

/// Unknown `q` of a particle's row, all columns.
fn load<const M: usize>(v: &[f64], q: usize) -> [f64; M] {
    std::array::from_fn(|j| v[q * M + j])
}
