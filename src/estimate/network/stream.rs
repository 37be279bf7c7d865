//! The contact elements streamed in chunks, for the matrix-free solve: each chunk is built in
//! parallel, then visited in contact order (so sums have the same bits for any number of
//! threads), and dropped. Nothing of size "contacts × element" is ever held.

use super::super::FrameView;
use super::element::{ContactElement, Layout, contact_element};
use faer::Mat;
use rayon::prelude::*;

/// Contacts per chunk: large enough to keep both cores busy, small enough (a few MB of
/// elements) to stay out of the memory budget.
const CHUNK: usize = 8192;

/// What the solve needs of the elements before it starts.
pub(super) struct Setup {
    /// The diagonal of the full stiffness, per particle unknown.
    pub diag: Vec<f64>,
    /// Each particle's diagonal block, `per × per` row-major, particle after particle.
    pub blocks: Vec<f64>,
    /// `K_ee`, `m × m`.
    pub kee: Mat<f64>,
    /// The right-hand sides `K_fe` on every particle unknown, laid out as the operator's vectors.
    pub rhs: Vec<f64>,
}

/// The element inputs that do not change from contact to contact.
pub(super) struct Elements<'a> {
    /// The network.
    pub net: &'a FrameView<'a>,
    /// Particle radii.
    pub radii: &'a [f64],
    /// The unknowns.
    pub lay: Layout,
    /// The strain basis.
    pub basis: &'a [[[f64; 3]; 3]],
    /// The prestress, if any (the matrix-free path takes the normal force's geometric term).
    pub prestress: Option<&'a super::Prestress<'a>>,
}

impl Elements<'_> {
    /// Calls `visit(c, element)` for every contact, in order.
    pub fn for_each(&self, mut visit: impl FnMut(usize, &ContactElement)) {
        let nc = self.net.contacts.len();
        for lo in (0..nc).step_by(CHUNK) {
            let hi = (lo + CHUNK).min(nc);
            let chunk: Vec<ContactElement> = (lo..hi)
                .into_par_iter()
                .map(|c| {
                    contact_element(
                        self.net,
                        c,
                        self.radii,
                        &self.lay,
                        self.basis,
                        self.prestress,
                    )
                })
                .collect();
            for (i, e) in chunk.iter().enumerate() {
                visit(lo + i, e);
            }
        }
    }

    /// The particle of local unknown block `side` (0 or 1) of contact `c`.
    pub fn end(&self, c: usize, side: usize) -> usize {
        let k = &self.net.contacts[c];
        if side == 0 { k.a() } else { k.b() }
    }

    /// The diagonal, the diagonal blocks, `K_ee` and the right-hand sides.
    pub fn setup(&self) -> Setup {
        let (per, m) = (self.lay.per, self.lay.m);
        let nloc = self.lay.nloc();
        let n = self.net.n_particles;
        let mut blocks = vec![0.0; n * per * per];
        let mut kee = Mat::<f64>::zeros(m, m);
        let mut rhs = vec![0.0; n * per * m];
        self.for_each(|c, e| {
            for s1 in 0..2 {
                let p = self.end(c, s1);
                for s2 in 0..2 {
                    if self.end(c, s2) != p {
                        continue;
                    }
                    for q1 in 0..per {
                        for q2 in 0..per {
                            blocks[(p * per + q1) * per + q2] +=
                                e.ke[(s1 * per + q1) * nloc + s2 * per + q2];
                        }
                    }
                }
                for q in 0..per {
                    for b in 0..m {
                        rhs[(p * per + q) * m + b] += e.kfe[(s1 * per + q) * m + b];
                    }
                }
            }
            for a in 0..m {
                for b in 0..m {
                    kee[(a, b)] += e.kee[a * m + b];
                }
            }
        });
        let diag = (0..n * per).map(|g| blocks[g * per + g % per]).collect();
        Setup {
            diag,
            blocks,
            kee,
            rhs,
        }
    }

    /// Subtracts the right-hand sides from `w` on the rows where `free` holds, and returns
    /// `K_feᵀ x` (`m × m`, row-major: entry `(a, b)` is `Σ_g rhs[g][a] x[g][b]` over free rows).
    pub fn subtract_rhs(&self, w: &mut [f64], x: &[f64], free: &[bool]) -> Vec<f64> {
        let (per, m) = (self.lay.per, self.lay.m);
        let mut corr = vec![0.0; m * m];
        self.for_each(|c, e| {
            for s in 0..2 {
                let p = self.end(c, s);
                for q in 0..per {
                    let g = p * per + q;
                    if !free[g] {
                        continue;
                    }
                    for a in 0..m {
                        let v = e.kfe[(s * per + q) * m + a];
                        w[g * m + a] -= v;
                        for b in 0..m {
                            corr[a * m + b] += v * x[g * m + b];
                        }
                    }
                }
            }
        });
        corr
    }
}
