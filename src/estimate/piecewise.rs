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
use super::best_fit::{flexibility_terms, flexibility_terms_apart, split_terms, split_weights};
use super::fabric::{self, ConditionStats, LocalCounts, LocalFabrics, LocalPolicy, LocalStatus};
use super::incidence::incidence;
use super::regular::{FabricBatch, LANES};
use super::{Estimate, EstimateKind, FrameView};
use crate::chunked;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::sync::atomic::{AtomicU8, AtomicU64, Ordering};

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
    let (offsets, idx) = incidence(net.n_particles, net.contacts);
    // Per particle: its class and, for the fabrics that enter, the bit pattern of its
    // condition number (non-negative floats order as integers; UNUSED marks the rest), so
    // that counts, the median and the excluded volume are summed in particle order after the
    // parallel loop (8 + 1 bytes a particle).
    const UNUSED: u64 = u64::MAX;
    let worst = AtomicU64::new(0f64.to_bits());
    let max_residual = AtomicU64::new(0f64.to_bits());
    let conditions: Vec<AtomicU64> = (0..net.n_particles)
        .into_par_iter()
        .map(|_| AtomicU64::new(UNUSED))
        .collect();
    let classes: Vec<AtomicU8> = (0..net.n_particles)
        .into_par_iter()
        .map(|_| AtomicU8::new(0))
        .collect();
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
            let end = particles.end;
            for start in particles.step_by(LANES) {
                batch.load(net, &offsets, &idx, start..(start + LANES).min(end));
                batch.fabrics.invert(net.dim, policy);
                for (lane, a) in batch.particles.clone().enumerate() {
                    let fab = batch.fabrics.regular(lane).unwrap_or_else(|| {
                        fabric::invert(net.dim, batch.fabrics.fabric(lane), policy)
                    });
                    classes[a].store(status_code(fab.status), Ordering::Relaxed);
                    if fab.status == LocalStatus::Regular {
                        raise(&worst, fab.condition);
                    }
                    if policy.includes(fab.status) {
                        conditions[a].store(fab.condition.to_bits(), Ordering::Relaxed);
                        raise(&max_residual, fab.residual);
                        acc.item(|acc| batch.add_terms(net, lane, &fab.a, acc));
                    }
                }
            }
        },
    );
    // In particle order, in fixed chunks on every core (`crate::chunked`).
    let (counts, excluded) = chunked::reduce_indices(
        net.n_particles,
        || (LocalCounts::default(), 0.0),
        |(mut counts, excluded), a| {
            let status = STATUSES[usize::from(classes[a].load(Ordering::Relaxed))];
            counts.add(status);
            let v = net.local_volume[a];
            (
                counts,
                if policy.excludes(status) {
                    excluded + v
                } else {
                    excluded
                },
            )
        },
        |x, y| (x.0.merged(y.0), x.1 + y.1),
    );
    drop(classes);
    let sums = sums.scaled(1.0 / fabric::used_volume(net.volume, excluded));
    (
        Estimate::from_flexibility(EstimateKind::Piecewise, sums),
        LocalSummary {
            counts,
            conditions: ConditionStats::from_conditions(
                conditions
                    .into_par_iter()
                    .map(AtomicU64::into_inner)
                    .filter(|&b| b != UNUSED)
                    .map(f64::from_bits)
                    .collect(),
                f64::from_bits(worst.load(Ordering::Relaxed)),
                f64::from_bits(max_residual.load(Ordering::Relaxed)),
            ),
        },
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

    /// Load the particles `particles` (at most [`LANES`]) from the incidence `offsets`, `idx`;
    /// each fabric is `F^a = (1/(2V^a)) Σ_{c∈a} l⊗l` (eqn 16).
    fn load(&mut self, net: &FrameView, offsets: &[usize], idx: &[u32], particles: Range<usize>) {
        self.ends.clear();
        for (lane, a) in particles.clone().enumerate() {
            self.starts[lane] = self.ends.len();
            self.ends
                .extend(idx[offsets[a]..offsets[a + 1]].iter().map(|&c| {
                    let k = c as usize;
                    let l = net.contacts[k].l;
                    End {
                        l,
                        weights: split_weights(net.kn[k], net.ks[k], l, 0.5),
                        c,
                    }
                }));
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

/// Raise the running maximum `max` (the bits of a non-negative float) to `x`. The maximum
/// rarely changes, so it is read first: an unconditional `fetch_max` is a locked
/// read-modify-write on a line that every core then keeps taking from the others.
fn raise(max: &AtomicU64, x: f64) {
    let bits = x.to_bits();
    if bits > max.load(Ordering::Relaxed) {
        max.fetch_max(bits, Ordering::Relaxed);
    }
}

/// The classes in the order of [`status_code`].
const STATUSES: [LocalStatus; 5] = [
    LocalStatus::Regular,
    LocalStatus::NoContacts,
    LocalStatus::Singular,
    LocalStatus::IllConditioned,
    LocalStatus::NonFinite,
];

fn status_code(s: LocalStatus) -> u8 {
    match s {
        LocalStatus::Regular => 0,
        LocalStatus::NoContacts => 1,
        LocalStatus::Singular => 2,
        LocalStatus::IllConditioned => 3,
        LocalStatus::NonFinite => 4,
    }
}
