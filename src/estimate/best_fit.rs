//! The best-fit flexibility, eqn 30: `H_ijkl = (1/V) Σ_c S_ik g_j g_l` with `g = A l` and the
//! contact flexibility `S = hn n⊗n + hs (I - n⊗n)`, `hn = 1/kn`, `hs = 1/ks`. The mean
//! displacement field is the least-squares fit of the particle displacements, which gives a
//! lower bound in the paper's sense.

use super::assemble::{Layout, Term, assemble};
use super::fabric::{Fabric, Mat3, apply};
use super::{Estimate, Network, tangents};

/// Push the flexibility terms of one contact seen through the fabric inverse `a`, with weight
/// factor `share` (1 for a whole contact, 1/2 for one end of it).
pub(crate) fn flexibility_terms(
    net: &Network,
    c: usize,
    a: &Mat3,
    share: f64,
    out: &mut Vec<Term>,
) {
    let k = &net.contacts[c];
    let g = apply(a, k.l);
    // A contact without normal stiffness transmits nothing in the normal direction: infinite
    // normal compliance, like ks = 0 tangentially.
    let (kn, ks) = (net.kn[c], net.ks[c]);
    out.push(Term {
        w: share / kn,
        p: k.n,
        q: g,
        infinite: kn == 0.0,
    });
    let (t1, t2) = tangents(net.dim, k.n);
    for t in std::iter::once(t1).chain(t2) {
        out.push(Term {
            w: share / ks,
            p: t,
            q: g,
            infinite: ks == 0.0,
        });
    }
}

/// The best-fit estimate from the global fabric.
pub fn best_fit(net: &Network, fabric: &Fabric) -> Estimate {
    let sums = assemble(
        net.dim,
        Layout::Flexibility,
        net.contacts.len(),
        1.0 / net.volume,
        |c, out| flexibility_terms(net, c, &fabric.a, 1.0, out),
    );
    Estimate::from_flexibility("best_fit", sums)
}
