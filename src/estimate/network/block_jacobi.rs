//! The block-Jacobi preconditioner of the matrix-free solve: each particle's diagonal block,
//! restricted to its solved unknowns and pseudo-inverted by its eigen-decomposition (a
//! particle with a floppy direction of its own has a singular block).

use faer::Mat;
use rayon::prelude::*;

/// The inverted diagonal blocks, each symmetric and stored as its lower triangle (row `q`
/// holds columns `0..=q`: `per (per + 1) / 2` numbers a particle, 21 in 3D with rotations
/// instead of 36), zero on rows that are not solved.
pub(super) struct BlockJacobi {
    per: usize,
    m: usize,
    inv: Vec<f64>,
}

/// Numbers in the lower triangle of a `per × per` block.
fn packed(per: usize) -> usize {
    per * (per + 1) / 2
}

impl BlockJacobi {
    /// Inverts `blocks` (as [`super::stream::Setup::blocks`]) on the rows where `free` holds.
    pub fn new(blocks: &[f64], free: &[bool], per: usize, m: usize) -> Self {
        let mut inv = vec![0.0; blocks.len() / (per * per) * packed(per)];
        inv.par_chunks_mut(packed(per))
            .zip(blocks.par_chunks(per * per))
            .enumerate()
            .for_each(|(p, (out, blk))| {
                let idx: Vec<usize> = (0..per).filter(|&q| free[p * per + q]).collect();
                if idx.is_empty() {
                    return;
                }
                let k = idx.len();
                let a = Mat::from_fn(k, k, |i, j| blk[idx[i] * per + idx[j]]);
                let pinv = match a.self_adjoint_eigen(faer::Side::Lower) {
                    Ok(e) => {
                        let (s, u) = (e.S(), e.U());
                        let top = (0..k).map(|i| s[i].abs()).fold(0.0, f64::max);
                        Mat::from_fn(k, k, |i, j| {
                            (0..k)
                                .filter(|&t| s[t] > 1e-12 * top)
                                .map(|t| u[(i, t)] * u[(j, t)] / s[t])
                                .sum()
                        })
                    }
                    Err(_) => Mat::identity(k, k),
                };
                for (i, &qi) in idx.iter().enumerate() {
                    for (j, &qj) in idx.iter().enumerate().take(i + 1) {
                        out[packed(qi) + qj] = pinv[(i, j)];
                    }
                }
            });
        BlockJacobi { per, m, inv }
    }

    /// `z = M⁻¹ r`, every column.
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        match (self.per, self.m) {
            (6, 6) => self.apply_k::<6, 6>(r, z),
            (3, 6) => self.apply_k::<3, 6>(r, z),
            (3, 3) => self.apply_k::<3, 3>(r, z),
            (2, 3) => self.apply_k::<2, 3>(r, z),
            (p, m) => unreachable!(
                "particle blocks are 2, 3 or 6 unknowns on 3 or 6 strain columns, not {p} on {m}"
            ),
        }
    }

    /// [`Self::apply`] with the block size `P` and the column count `M` known to the compiler:
    /// each block is unpacked into a full `P × P` array and multiplied into the row with the
    /// columns as SIMD lanes. The generic loop with its branch on the triangle took 25 ms an
    /// iteration at 128 000 frictional spheres, a quarter of the CG's time.
    fn apply_k<const P: usize, const M: usize>(&self, r: &[f64], z: &mut [f64]) {
        z.par_chunks_mut(P * M)
            .zip(r.par_chunks(P * M))
            .zip(self.inv.par_chunks(packed(P)))
            .with_min_len(256)
            .for_each(|((zp, rp), inv)| {
                let mut a = [[0.0; P]; P];
                for q in 0..P {
                    for s in 0..=q {
                        a[q][s] = inv[packed(q) + s];
                        a[s][q] = inv[packed(q) + s];
                    }
                }
                let rows: [[f64; M]; P] =
                    std::array::from_fn(|s| std::array::from_fn(|b| rp[s * M + b]));
                for q in 0..P {
                    let mut acc = [0.0; M];
                    for s in 0..P {
                        for b in 0..M {
                            acc[b] += a[q][s] * rows[s][b];
                        }
                    }
                    zp[q * M..(q + 1) * M].copy_from_slice(&acc);
                }
            });
    }
}
