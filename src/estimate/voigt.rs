//! The Voigt stiffness, eqn 26: `C_ijkl = (1/V) Σ_c l_i K_jk l_l` with
//! `K = kn n⊗n + ks (I - n⊗n)`. Every particle moves with the mean displacement field, so
//! this is an upper bound on the stiffness of the network.

use super::assemble::{Layout, assemble, split_ok};
use super::{Estimate, EstimateKind, FrameView, dot, tangents};

/// The Voigt estimate. Per contact `l ⊗ K ⊗ l` with `K = (kn - ks) n⊗n + ks I`: one rank-one
/// term and one frame term (three rank-one terms when `kn` and `ks` are far apart).
pub fn voigt(net: &FrameView) -> Estimate {
    let sums = assemble(
        net.dim,
        Layout::Stiffness,
        net.contacts.len(),
        1.0 / net.volume,
        |c, acc| {
            let k = &net.contacts[c];
            let (kn, ks) = (net.kn[c], net.ks[c]);
            // `w (l⊗n)(l⊗n)ᵀ` is `(w / l·l) (l⊗l)(l⊗l)ᵀ`: no square root, no division of
            // the vector.
            let ll = dot(k.l, k.l);
            if ks == 0.0 {
                acc.outer(kn / ll, k.l, k.l);
            } else if split_ok(kn, ks) {
                acc.outer((kn - ks) / ll, k.l, k.l);
                acc.frame(ks, k.l);
            } else {
                let n = k.n();
                acc.rank_one(Layout::Stiffness, kn, k.l, n);
                let (t1, t2) = tangents(net.dim, n);
                for t in std::iter::once(t1).chain(t2) {
                    acc.rank_one(Layout::Stiffness, ks, k.l, t);
                }
            }
        },
    );
    Estimate::from_stiffness(EstimateKind::Voigt, sums.raw, sums.sym)
}
