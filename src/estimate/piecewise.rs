//! The piece-wise best-fit flexibility, eqn 32 (the paper prints it garbled; the form here is
//! re-derived in `shared/paper/NOTES.md`): each particle's region is fitted on its own,
//! `ε^a = (1/(2V^a)) Σ_{c∈a} Δ ⊗ A^a l`, the overall strain is the volume average (eqn 21),
//! and the mean contact force seen from `a` is `σ A^a l` (eqn 22), so
//! `H_ijkl = (1/(2V)) Σ_a Σ_{c∈a} S_ik (A^a l)_j (A^a l)_l`.
//!
//! `V` is the volume the strain is averaged over: the whole volume, less (in the paper's form)
//! the regions of particles that [`LocalPolicy::Exclude`] leaves out (see
//! [`fabric::used_volume`]). The energy-consistent form keeps `V`: there a contact with an
//! excluded end still counts once, through its other end's fabric.
//!
//! The energy-consistent variant uses one fabric per contact, `Ā = (A^a + A^b)/2`:
//! `H = (1/V) Σ_c S_ik (Ā l)_j (Ā l)_l`. With equal local fabrics both equal eqn 30.

use super::assemble::{Acc, Layout, assemble, assemble_chunks};
use super::best_fit::{
    SplitCompliance, flexibility_terms, flexibility_terms_apart, split_terms, split_weights,
};
use super::fabric::{self, ConditionStats, LocalCounts, LocalFabrics, LocalPolicy, LocalStatus};
use super::incidence::Incidence;
use super::regular::{FabricBatch, LANES};
use super::{Estimate, EstimateKind, FrameView};
use crate::chunked;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, PoisonError};

/// Which piece-wise form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PiecewiseForm {
    /// The paper's form (eqn 32): each contact counted from both ends with its own `A^a`.
    #[default]
    Paper,
    /// One averaged fabric per contact, `(A^a + A^b)/2`.
    EnergyConsistent,
}

/// The piece-wise estimate.
pub fn piecewise(net: &FrameView, local: &LocalFabrics, form: PiecewiseForm) -> Estimate {
    let fab = &local.fabrics;
    let inc = &local.included;
    let sums = assemble(
        net.dim,
        Layout::Flexibility,
        net.contacts.len(),
        1.0 / match form {
            // Paper form: an excluded particle's region has no strain of its own.
            PiecewiseForm::Paper => local.volume,
            // One term per contact: an excluded end takes the other end's fabric, so no
            // region is left out.
            PiecewiseForm::EnergyConsistent => net.volume,
        },
        |c, out: &mut Acc| {
            let k = &net.contacts[c];
            match form {
                PiecewiseForm::Paper => {
                    for p in [k.a(), k.b()] {
                        if inc[p] {
                            flexibility_terms(net, c, &fab[p].a, 0.5, out);
                        }
                    }
                }
                PiecewiseForm::EnergyConsistent => {
                    let (a, b) = (&fab[k.a()].a, &fab[k.b()].a);
                    let (ia, ib) = (inc[k.a()], inc[k.b()]);
                    if !(ia || ib) {
                        return;
                    }
                    // An excluded end leaves the other end's fabric alone.
                    let mut avg = [[0.0; 3]; 3];
                    for i in 0..3 {
                        for j in 0..3 {
                            avg[i][j] = match (ia, ib) {
                                (true, true) => 0.5 * (a[i][j] + b[i][j]),
                                (true, false) => a[i][j],
                                _ => b[i][j],
                            };
                        }
                    }
                    flexibility_terms(net, c, &avg, 1.0, out);
                }
            }
        },
    );
    let name = match form {
        PiecewiseForm::Paper => EstimateKind::Piecewise,
        PiecewiseForm::EnergyConsistent => EstimateKind::PiecewiseEnergy,
    };
    Estimate::from_flexibility(name, sums)
}

/// What [`piecewise_streamed`] saw of the local fabrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalSummary {
    /// Particles by the class of their local fabric.
    pub counts: LocalCounts,
    /// Condition numbers and residuals of the fabrics that entered (as
    /// [`LocalFabrics::conditions`] holds them for stored fabrics).
    pub conditions: ConditionStats,
}

/// The paper's form (eqn 32) without storing the local fabrics: the sum runs over particles,
/// and each particle's fabric is built, inverted and used at once. The same estimate as
/// [`piecewise`] with [`fabric::local`] (to rounding: the terms are added in another order),
/// in the memory of the contact incidence instead of 184 bytes of fabric per particle.
pub fn piecewise_streamed(net: &FrameView, policy: LocalPolicy) -> (Estimate, LocalSummary) {
    // Where every contact has the same stiffness (a linear law), the weights' compliances
    // once for all, and no end reads its contact's stiffness.
    let uniform = net
        .uniform_stiffness()
        .and_then(|(kn, ks)| SplitCompliance::new(kn, ks, 0.5));
    streamed(net, policy, uniform)
}

/// [`piecewise_streamed`] with the compliances `uniform` of every contact where they are all
/// the same, else from each contact's stiffness: the same estimate either way, bit for bit.
fn streamed(
    net: &FrameView,
    policy: LocalPolicy,
    uniform: Option<SplitCompliance>,
) -> (Estimate, LocalSummary) {
    let incidence = Incidence::new(net.n_particles, net.contacts);
    // Where the policy leaves fabrics out, which ones, so that their volume is summed in
    // particle order after the parallel loop (1 byte a particle).
    let left_out: Vec<AtomicBool> = if policy == LocalPolicy::Exclude {
        (0..net.n_particles)
            .into_par_iter()
            .map(|_| AtomicBool::new(false))
            .collect()
    } else {
        Vec::new()
    };
    // The chunks' counts, condition numbers and maxima, merged as the chunks end: counts are
    // integers, and the median and maximum of a set do not depend on its order.
    let tally = Mutex::new(Tally::default());
    // Each chunk of particles in batches: the fabrics of a batch are built, inverted together
    // where they are clearly regular (`FabricBatch`, on vector registers) and one by one
    // where not, and then used in particle order.
    let sums = assemble_chunks(
        net.dim,
        Layout::Flexibility,
        net.n_particles,
        1.0,
        |particles, acc: &mut Acc| {
            let mut batch = Batch::new();
            let mut chunk = Tally::default();
            let end = particles.end;
            for start in particles.step_by(LANES) {
                let particles = start..(start + LANES).min(end);
                match uniform {
                    Some(s) => batch.load(net, &incidence, particles, |_, l| Some(s.weights(l))),
                    None => batch.load(net, &incidence, particles, |k, l| {
                        split_weights(net.kn[k], net.ks[k], l, 0.5)
                    }),
                }
                batch.fabrics.invert(net.dim, policy);
                for (lane, a) in batch.particles.clone().enumerate() {
                    let fab = batch.fabrics.regular(lane).unwrap_or_else(|| {
                        fabric::invert(net.dim, batch.fabrics.fabric(lane), policy)
                    });
                    chunk.counts.add(fab.status);
                    if fab.status == LocalStatus::Regular {
                        chunk.worst = larger(chunk.worst, fab.condition);
                    }
                    if policy.includes(fab.status) {
                        chunk.conditions.push(fab.condition);
                        chunk.max_residual = larger(chunk.max_residual, fab.residual);
                        acc.item(|acc| batch.add_terms(net, lane, &fab.a, acc));
                    } else if policy.excludes(fab.status) {
                        left_out[a].store(true, Ordering::Relaxed);
                    }
                }
            }
            tally
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .merge(chunk);
        },
    );
    let excluded = excluded_volume(net, &left_out);
    drop(left_out);
    let Tally {
        counts,
        conditions,
        worst,
        max_residual,
    } = tally.into_inner().unwrap_or_else(PoisonError::into_inner);
    let sums = sums.scaled(1.0 / fabric::used_volume(net.volume, excluded));
    (
        Estimate::from_flexibility(EstimateKind::Piecewise, sums),
        LocalSummary {
            counts,
            conditions: ConditionStats::from_conditions(conditions, worst, max_residual),
        },
    )
}

/// The classes of a set of local fabrics, the condition numbers of those that enter, the
/// largest condition number of the regular ones and the largest residual of those that enter.
#[derive(Default)]
struct Tally {
    counts: LocalCounts,
    conditions: Vec<f64>,
    worst: f64,
    max_residual: f64,
}

impl Tally {
    fn merge(&mut self, o: Tally) {
        self.counts = self.counts.merged(o.counts);
        self.conditions.extend(o.conditions);
        self.worst = larger(self.worst, o.worst);
        self.max_residual = larger(self.max_residual, o.max_residual);
    }
}

/// The larger of two non-negative floats by their bits (which order them as numbers, and put
/// a NaN above infinity, where `f64::max` would drop it).
fn larger(a: f64, b: f64) -> f64 {
    if b.to_bits() > a.to_bits() { b } else { a }
}

/// The volume of the particles marked in `left_out` (none if it is empty), summed in
/// particle order in fixed chunks on every core (`crate::chunked`).
fn excluded_volume(net: &FrameView, left_out: &[AtomicBool]) -> f64 {
    if left_out.is_empty() {
        return 0.0;
    }
    chunked::reduce_indices(
        net.n_particles,
        || 0.0,
        |excluded, a| {
            if left_out[a].load(Ordering::Relaxed) {
                excluded + net.local_volume[a]
            } else {
                excluded
            }
        },
        |x, y| x + y,
    )
}

/// One end of a contact, as a batch of the streamed sum holds it.
struct End {
    /// The contact's branch vector.
    l: [f64; 3],
    /// The weights of its split terms seen from one end ([`split_weights`] with share 1/2),
    /// or `None` where its terms are written out.
    weights: Option<(f64, f64)>,
    /// The contact.
    c: u32,
}

/// Up to [`LANES`] consecutive particles of the streamed piece-wise sum: their contacts' ends
/// in particle order and their local fabrics. Loading a batch reads every contact it touches
/// (the reads that miss the cache) in one loop whose iterations are independent, and the
/// divisions of each contact's weights are done there too, off the chain of the sums.
struct Batch {
    particles: Range<usize>,
    ends: Vec<End>,
    /// Where each particle's ends start in `ends` (and, last, where they stop).
    starts: [usize; LANES + 1],
    fabrics: FabricBatch,
}

impl Batch {
    fn new() -> Batch {
        Batch {
            particles: 0..0,
            ends: Vec::new(),
            starts: [0; LANES + 1],
            fabrics: FabricBatch::new(),
        }
    }

    /// Load the particles `particles` (at most [`LANES`]) from the incidence, each end with
    /// `weights(contact, l)` (see [`End::weights`]); each fabric is
    /// `F^a = (1/(2V^a)) Σ_{c∈a} l⊗l` (eqn 16). Kept out of line: inlined into the loop of
    /// sums it made that loop slower (93-99 ms against 88-94 ms for the whole estimate).
    #[inline(never)]
    fn load(
        &mut self,
        net: &FrameView,
        incidence: &Incidence,
        particles: Range<usize>,
        weights: impl Fn(usize, [f64; 3]) -> Option<(f64, f64)>,
    ) {
        self.ends.clear();
        for (lane, a) in particles.clone().enumerate() {
            self.starts[lane] = self.ends.len();
            let end = |k: usize| {
                let l = net.contacts[k].l;
                End {
                    l,
                    weights: weights(k, l),
                    c: k as u32,
                }
            };
            if incidence.has_self_images() {
                incidence.for_each(a, net.contacts, |k| self.ends.push(end(k)));
            } else {
                let (listed, run) = incidence.parts(a);
                self.ends.extend(listed.iter().map(|&k| end(k as usize)));
                self.ends.extend(run.map(end));
            }
        }
        self.starts[particles.len()] = self.ends.len();
        for (lane, a) in particles.clone().enumerate() {
            let f = fabric::outer_sum(
                net.dim,
                self.lane_ends(lane).iter().map(|e| e.l),
                1.0 / (2.0 * net.local_volume[a]),
            );
            self.fabrics.set(lane, &f);
        }
        self.particles = particles;
    }

    fn lane_ends(&self, lane: usize) -> &[End] {
        &self.ends[self.starts[lane]..self.starts[lane + 1]]
    }

    /// Add the terms of the particle in lane `lane`, seen through its fabric inverse `a`.
    #[inline(always)]
    fn add_terms(&self, net: &FrameView, lane: usize, a: &fabric::Mat3, acc: &mut Acc) {
        for e in self.lane_ends(lane) {
            match e.weights {
                Some(w) => split_terms(a, e.l, w, acc),
                None => flexibility_terms_apart(net, e.c as usize, a, 0.5, acc),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Contact;
    use crate::estimate::assemble::mat_bits;
    use crate::estimate::tests::random_network;

    /// Every bit of an estimate's tensors.
    fn bits(e: &Estimate) -> Vec<u64> {
        let mut all = mat_bits(&e.raw.m);
        all.extend(mat_bits(&e.stiffness.vd));
        all
    }

    /// The streamed sum is the stored fabrics' sum to rounding, on a list in the searches'
    /// order with self-image contacts (each counted from both of its ends, which are one
    /// particle) and on the same list in another order (the other layout of the incidence).
    #[test]
    fn the_streamed_sum_is_the_stored_one_with_self_images() {
        let mut net = random_network(400, 1_600, 1e5, 3e4, 8);
        for p in (0..400).step_by(7) {
            let l = [1.0, 0.1 * (p % 5) as f64, -0.3];
            net.contacts.push(Contact::new(p, p, l, 0.0, [1, 0, 0]));
            net.kn.push(1e5);
            net.ks.push(3e4);
        }
        net.contacts.sort_by_key(|c| (c.a(), c.b()));
        for shuffle in [false, true] {
            if shuffle {
                net.contacts.reverse();
            }
            let view = net.view();
            let (streamed, _) = piecewise_streamed(&view, LocalPolicy::PseudoInverse);
            let local = fabric::local(&view, LocalPolicy::PseudoInverse);
            let stored = piecewise(&view, &local, PiecewiseForm::Paper);
            let (a, b) = (&streamed.raw.m, &stored.raw.m);
            let scale = (0..81).map(|i| b[(i / 9, i % 9)].abs()).fold(0.0, f64::max);
            for i in 0..81 {
                let (x, y) = (a[(i / 9, i % 9)], b[(i / 9, i % 9)]);
                assert!(
                    (x - y).abs() <= 1e-12 * scale,
                    "shuffled {shuffle}: {x} against {y}"
                );
            }
        }
    }

    /// A linear law's piece-wise estimate, summed with the compliances computed once, is the
    /// one from each contact's own stiffness, bit for bit, with the same classes of fabrics.
    #[test]
    fn one_stiffness_for_all_contacts_gives_the_same_estimate() {
        for (kn, ks) in [(1e5, 2.857e4), (1.0, 40.0)] {
            // 3 contacts a particle on average: singular and ill-conditioned fabrics too.
            let net = random_network(600, 900, kn, ks, 5);
            let view = net.view();
            for policy in [LocalPolicy::PseudoInverse, LocalPolicy::Exclude] {
                let (once, once_summary) = piecewise_streamed(&view, policy);
                let (each, each_summary) = streamed(&view, policy, None);
                assert_eq!(bits(&once), bits(&each), "kn {kn}, ks {ks}, {policy:?}");
                assert_eq!(once_summary.counts, each_summary.counts);
                assert!(once_summary.counts.singular > 0 && once_summary.counts.regular > 0);
            }
        }
    }
}
