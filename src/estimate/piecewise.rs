//! The piece-wise best-fit flexibility, eqn 32 (the paper prints it garbled; the form here is
//! re-derived in `shared/paper/NOTES.md`): each particle's region is fitted on its own,
//! `ε^a = (1/(2V^a)) Σ_{c∈a} Δ ⊗ A^a l`, the overall strain is the volume average (eqn 21),
//! and the mean contact force seen from `a` is `σ A^a l` (eqn 22), so
//! `H_ijkl = (1/(2V)) Σ_a Σ_{c∈a} S_ik (A^a l)_j (A^a l)_l`.
//!
//! The energy-consistent variant uses one fabric per contact, `Ā = (A^a + A^b)/2`:
//! `H = (1/V) Σ_c S_ik (Ā l)_j (Ā l)_l`. With equal local fabrics both equal eqn 30.

use super::assemble::{Acc, Layout, assemble};
use super::best_fit::flexibility_terms;
use super::fabric::{self, ConditionStats, LocalCounts, LocalFabrics, LocalPolicy, LocalStatus};
use super::{Estimate, EstimateKind, Network};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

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
pub fn piecewise(net: &Network, local: &LocalFabrics, form: PiecewiseForm) -> Estimate {
    let fab = &local.fabrics;
    let inc = &local.included;
    let sums = assemble(
        net.dim,
        Layout::Flexibility,
        net.contacts.len(),
        1.0 / net.volume,
        |c, out: &mut Acc| {
            let k = &net.contacts[c];
            match form {
                PiecewiseForm::Paper => {
                    for p in [k.a, k.b] {
                        if inc[p] {
                            flexibility_terms(net, c, &fab[p].a, 0.5, out);
                        }
                    }
                }
                PiecewiseForm::EnergyConsistent => {
                    let (a, b) = (&fab[k.a].a, &fab[k.b].a);
                    let (ia, ib) = (inc[k.a], inc[k.b]);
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
pub fn piecewise_streamed(net: &Network, policy: LocalPolicy) -> (Estimate, LocalSummary) {
    let (offsets, idx) = fabric::incidence(net.n_particles, net.contacts);
    let classes: [AtomicUsize; 4] = Default::default();
    // The bit patterns of non-negative floats order as integers; UNUSED marks the particles
    // whose fabric does not enter (8 bytes a particle, for the median).
    const UNUSED: u64 = u64::MAX;
    let worst = AtomicU64::new(0f64.to_bits());
    let max_residual = AtomicU64::new(0f64.to_bits());
    let conditions: Vec<AtomicU64> = (0..net.n_particles)
        .map(|_| AtomicU64::new(UNUSED))
        .collect();
    let sums = assemble(
        net.dim,
        Layout::Flexibility,
        net.n_particles,
        1.0 / net.volume,
        |a, acc: &mut Acc| {
            let mine = &idx[offsets[a]..offsets[a + 1]];
            let f = fabric::outer_sum(
                net.dim,
                mine.iter().map(|&c| net.contacts[c].l),
                1.0 / (2.0 * net.local_volume[a]),
            );
            let fab = fabric::invert(net.dim, f, policy);
            let class = match fab.status {
                LocalStatus::Regular => 0,
                LocalStatus::NoContacts => 1,
                LocalStatus::Singular => 2,
                LocalStatus::IllConditioned => 3,
            };
            classes[class].fetch_add(1, Ordering::Relaxed);
            let included = match fab.status {
                LocalStatus::Regular => {
                    worst.fetch_max(fab.condition.to_bits(), Ordering::Relaxed);
                    true
                }
                LocalStatus::NoContacts => false,
                _ => policy != LocalPolicy::Exclude,
            };
            if included {
                conditions[a].store(fab.condition.to_bits(), Ordering::Relaxed);
                max_residual.fetch_max(fab.residual.to_bits(), Ordering::Relaxed);
                for &c in mine {
                    flexibility_terms(net, c, &fab.a, 0.5, acc);
                }
            }
        },
    );
    let [regular, no_contacts, singular, ill_conditioned] =
        classes.map(|c| c.load(Ordering::Relaxed));
    (
        Estimate::from_flexibility(EstimateKind::Piecewise, sums),
        LocalSummary {
            counts: LocalCounts {
                regular,
                no_contacts,
                singular,
                ill_conditioned,
            },
            conditions: ConditionStats::from_conditions(
                conditions
                    .into_iter()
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
