//! The Voigt stiffness, eqn 26: `C_ijkl = (1/V) Σ_c l_i K_jk l_l` with
//! `K = kn n⊗n + ks (I - n⊗n)`. Every particle moves with the mean displacement field, so
//! this is an upper bound on the stiffness of the network.

use super::assemble::{Layout, Term, assemble};
use super::{Estimate, Network, tangents};

/// The Voigt estimate.
pub fn voigt(net: &Network) -> Estimate {
    let sums = assemble(
        net.dim,
        Layout::Stiffness,
        net.contacts.len(),
        1.0 / net.volume,
        |c, out| {
            let k = &net.contacts[c];
            out.push(Term {
                w: net.kn[c],
                p: k.l,
                q: k.n,
                infinite: false,
            });
            let (t1, t2) = tangents(net.dim, k.n);
            for t in std::iter::once(t1).chain(t2) {
                out.push(Term {
                    w: net.ks[c],
                    p: k.l,
                    q: t,
                    infinite: false,
                });
            }
        },
    );
    Estimate::from_stiffness("voigt", sums.raw, sums.sym)
}
