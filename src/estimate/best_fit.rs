//! The best-fit flexibility, eqn 30: `H_ijkl = (1/V) Σ_c S_ik g_j g_l` with `g = A l` and the
//! contact flexibility `S = hn n⊗n + hs (I - n⊗n)`, `hn = 1/kn`, `hs = 1/ks`. The mean
//! displacement field is the least-squares fit of the particle displacements, which gives a
//! lower bound in the paper's sense.

use super::assemble::{self, Acc, Layout, assemble, split_ok};
use super::fabric::{Fabric, Mat3, apply};
use super::{Estimate, EstimateKind, FrameView, dot, tangents};

/// Add the flexibility terms of one contact seen through the fabric inverse `a`, with weight
/// factor `share` (1 for a whole contact, 1/2 for one end of it): `S ⊗ g ⊗ g` with
/// `S = hn n⊗n + hs (I - n⊗n)`, as one rank-one and one frame term when `hn` and `hs` are
/// close ([`split_ok`]), else as a normal and `d - 1` tangential terms
/// ([`flexibility_terms_apart`]). The rank-one term `w (n⊗g)(n⊗g)ᵀ` is summed as
/// `(w / l·l) (l⊗g)(l⊗g)ᵀ`: no square root and no division of the vector (they were a
/// quarter of these terms' time at 10^6 spheres). The common case is inlined into the loops
/// over contacts and its divisions are independent of each other (`1/l·l` beside `share/kn`
/// and `share/ks`), so that consecutive contacts overlap: waiting on the chain
/// `share/kn → hn - hs → / l·l` had held a quarter of this function's samples at 10^6 spheres.
#[inline(always)]
pub(crate) fn flexibility_terms(net: &FrameView, c: usize, a: &Mat3, share: f64, acc: &mut Acc) {
    let k = &net.contacts[c];
    let (kn, ks) = (net.kn[c], net.ks[c]);
    if !split_ok(kn, ks) {
        flexibility_terms_apart(net, c, a, share, acc);
        return;
    }
    // `split_ok` tested here rather than through `split_weights`' `Option`: with the `Option`
    // the best-fit loop ran 28-29 ms at 10^6 spheres, against 25-26 ms.
    split_terms(a, k.l, weights(kn, ks, k.l, share), acc);
}

/// The weights `((hn - hs) / l·l, hs)` of a contact's split terms (see
/// [`flexibility_terms`]), `hn = share / kn`, `hs = share / ks`; `None` where the contact's
/// terms are written out ([`split_ok`] fails). A function of the contact alone, so that a
/// caller that sees a contact many times can compute it once.
#[inline(always)]
pub(crate) fn split_weights(kn: f64, ks: f64, l: [f64; 3], share: f64) -> Option<(f64, f64)> {
    split_ok(kn, ks).then(|| weights(kn, ks, l, share))
}

/// [`split_weights`] for a contact that passes [`split_ok`].
#[inline(always)]
fn weights(kn: f64, ks: f64, l: [f64; 3], share: f64) -> (f64, f64) {
    SplitCompliance::of(kn, ks, share).weights(l)
}

/// The part of [`split_weights`] that depends on the stiffness alone, `(hn - hs, hs)`: for
/// contacts that all have the same `kn` and `ks`, computed once, so that each contact's
/// weights are one division (the same operations in the same order, so the same bits).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SplitCompliance {
    /// `hn - hs`.
    difference: f64,
    /// `hs`.
    hs: f64,
}

impl SplitCompliance {
    /// The compliances of a contact that passes [`split_ok`], with weight factor `share`.
    #[inline(always)]
    fn of(kn: f64, ks: f64, share: f64) -> SplitCompliance {
        let (hn, hs) = (share / kn, share / ks);
        SplitCompliance {
            difference: hn - hs,
            hs,
        }
    }

    /// The compliances of `(kn, ks)`, or `None` where [`split_ok`] fails.
    pub(crate) fn new(kn: f64, ks: f64, share: f64) -> Option<SplitCompliance> {
        split_ok(kn, ks).then(|| SplitCompliance::of(kn, ks, share))
    }

    /// The weights of a contact with branch vector `l` (as [`split_weights`] gives them).
    #[inline(always)]
    pub(crate) fn weights(&self, l: [f64; 3]) -> (f64, f64) {
        (self.difference * (1.0 / dot(l, l)), self.hs)
    }
}

/// The split terms of a contact with branch vector `l` seen through `a`, with the weights of
/// [`split_weights`].
#[inline(always)]
pub(crate) fn split_terms(a: &Mat3, l: [f64; 3], (outer, frame): (f64, f64), acc: &mut Acc) {
    let g = apply(a, l);
    acc.outer(outer, l, g);
    acc.frame(frame, g);
}

/// [`flexibility_terms`] for a contact whose normal and tangential compliances are far apart
/// or not both finite: the normal and tangential terms written out. An infinite compliance
/// (`kn = 0` or `ks = 0`) goes to the infinite part with unit weight.
#[inline(never)]
pub(crate) fn flexibility_terms_apart(
    net: &FrameView,
    c: usize,
    a: &Mat3,
    share: f64,
    acc: &mut Acc,
) {
    let k = &net.contacts[c];
    let g = apply(a, k.l);
    let (kn, ks) = (net.kn[c], net.ks[c]);
    const F: Layout = Layout::Flexibility;
    let n = k.n();
    // A contact without normal stiffness transmits nothing in the normal direction: infinite
    // normal compliance, like ks = 0 tangentially.
    if kn == 0.0 {
        acc.rank_one_infinite(n, g);
    } else {
        acc.rank_one(F, share / kn, n, g);
    }
    let (t1, t2) = tangents(net.dim, n);
    for t in std::iter::once(t1).chain(t2) {
        if ks == 0.0 {
            acc.rank_one_infinite(t, g);
        } else {
            acc.rank_one(F, share / ks, t, g);
        }
    }
}

/// The best-fit estimate from the global fabric.
pub fn best_fit(net: &FrameView, fabric: &Fabric) -> Estimate {
    // With one stiffness for all contacts (a linear law) the compliances are computed once.
    let uniform = net
        .uniform_stiffness()
        .and_then(|(kn, ks)| SplitCompliance::new(kn, ks, 1.0));
    Estimate::from_flexibility(EstimateKind::BestFit, sums(net, fabric, uniform))
}

/// The best-fit sums, with the compliances `uniform` of every contact where they are all
/// the same, else from each contact's stiffness: the same sums either way, bit for bit.
fn sums(net: &FrameView, fabric: &Fabric, uniform: Option<SplitCompliance>) -> assemble::Sums {
    fn sum(net: &FrameView, terms: impl Fn(usize, &mut Acc) + Sync) -> assemble::Sums {
        let n = net.contacts.len();
        assemble(net.dim, Layout::Flexibility, n, 1.0 / net.volume, terms)
    }
    match uniform {
        Some(s) => sum(net, |c, out| {
            let l = net.contacts[c].l;
            split_terms(&fabric.a, l, s.weights(l), out)
        }),
        None => sum(net, |c, out| flexibility_terms(net, c, &fabric.a, 1.0, out)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::tests::random_network;

    /// A linear law's best fit, summed with the compliances computed once, is the sum from
    /// each contact's own stiffness, bit for bit; and `uniform_stiffness` finds the law.
    #[test]
    fn one_stiffness_for_all_contacts_gives_the_same_sums() {
        for (kn, ks) in [(1e5, 2.857e4), (3.0, 3.0), (1.0, 40.0)] {
            let net = random_network(500, 2_000, kn, ks, 11);
            let view = net.view();
            assert_eq!(view.uniform_stiffness(), Some((kn, ks)));
            let fabric = crate::estimate::fabric::global(&view).unwrap();
            let uniform = SplitCompliance::new(kn, ks, 1.0);
            assert_eq!(uniform.is_some(), split_ok(kn, ks));
            let once = sums(&view, &fabric, uniform);
            let each = sums(&view, &fabric, None);
            assert_eq!(once.bits(), each.bits(), "kn {kn}, ks {ks}");
        }
    }

    /// The weights are those of the earlier releases' formula, operation for operation (the
    /// fixtures' results are unchanged bit for bit only so).
    #[test]
    fn the_weights_keep_their_order_of_operations() {
        let mut rng = crate::test_rng::Lcg::new(9);
        for _ in 0..1000 {
            let (kn, ks, share) = (1.0 + 1e5 * rng.unit(), 1.0 + 1e5 * rng.unit(), 0.5);
            let l = [0; 3].map(|_| rng.unit() - 0.5);
            let (hn, hs) = (share / kn, share / ks);
            let want = ((hn - hs) * (1.0 / dot(l, l)), hs);
            let got = SplitCompliance::of(kn, ks, share).weights(l);
            assert_eq!(
                (got.0.to_bits(), got.1.to_bits()),
                (want.0.to_bits(), want.1.to_bits())
            );
        }
    }
}
