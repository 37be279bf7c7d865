//! `granmod contacts`: the contact network of one frame — counts, overlaps, coordination
//! histogram, rattlers, void ratio.

use crate::contact::{Contacts, Coordination, RattlerCriterion};
use crate::packing::{Packing, Stats};
use crate::volume::Volumes;
use serde::Serialize;
use std::fmt;

/// The summary of a contact network.
#[derive(Debug, Clone, Serialize)]
pub struct ContactSummary {
    /// Where the contacts came from: `kd-tree` or the contact dump's path.
    pub source: String,
    /// Particles.
    pub particles: usize,
    /// Contacts.
    pub contacts: usize,
    /// Contacts of a particle with its own periodic image (cells thinner than a diameter).
    pub self_image_contacts: usize,
    /// Pairs with coincident centres, left out.
    pub coincident_pairs: usize,
    /// Overlap statistics over the contacts.
    pub overlap: Stats,
    /// Mean overlap over mean diameter.
    pub relative_mean_overlap: f64,
    /// The rattler criterion.
    pub rattler_criterion: RattlerCriterion,
    /// Particles without contacts.
    pub zero_contacts: usize,
    /// Rattlers by the criterion.
    pub rattlers: usize,
    /// Mean coordination `2 N_c / N`.
    pub mean_coordination: f64,
    /// Mean coordination of the non-rattlers.
    pub mean_coordination_without_rattlers: f64,
    /// Particles per contact count.
    pub histogram: Vec<usize>,
    /// The other common criterion, for comparison: `(criterion, rattlers, z without them)`.
    pub alternative: Option<(RattlerCriterion, usize, f64)>,
    /// Assembly volume.
    pub volume: f64,
    /// Void ratio.
    pub void_ratio: f64,
}

impl ContactSummary {
    /// The summary `granmod contacts` prints: coordination and rattlers by the criterion
    /// `rattler_min` names, or (the friction being unknown without a law) by the frictionless
    /// one, `d + 1`, with the frictional one, 2, beside it.
    pub fn compute(
        source: &str,
        p: &Packing,
        c: &Contacts,
        rattler_min: Option<usize>,
    ) -> crate::Result<ContactSummary> {
        let frictionless = RattlerCriterion::Iterative(p.dim().n() + 1);
        let z = Coordination::new(
            c,
            rattler_min.map_or(frictionless, RattlerCriterion::Iterative),
        );
        let v = crate::volume::volumes(p, crate::volume::VolumeMethod::Cell)?;
        let mut summary = ContactSummary::new(source, p, c, &z, &v);
        if rattler_min.is_none() {
            let alt = Coordination::new(c, RattlerCriterion::Iterative(2));
            summary.alternative = Some((alt.criterion, alt.rattlers, alt.mean_without_rattlers));
        }
        Ok(summary)
    }

    /// Summarise.
    pub fn new(
        source: &str,
        p: &Packing,
        c: &Contacts,
        z: &Coordination,
        v: &Volumes,
    ) -> ContactSummary {
        let overlaps: Vec<f64> = c.list.iter().map(|k| k.overlap).collect();
        let overlap = Stats::of(&overlaps);
        ContactSummary {
            source: source.to_string(),
            particles: p.len(),
            contacts: c.len(),
            self_image_contacts: c.list.iter().filter(|k| k.a() == k.b()).count(),
            coincident_pairs: c.coincident.len(),
            overlap,
            relative_mean_overlap: overlap.mean / (2.0 * p.radius_stats().mean),
            rattler_criterion: z.criterion,
            zero_contacts: z.zero_contacts,
            rattlers: z.rattlers,
            mean_coordination: z.mean,
            mean_coordination_without_rattlers: z.mean_without_rattlers,
            histogram: z.histogram.clone(),
            alternative: None,
            volume: v.total,
            void_ratio: v.void_ratio,
        }
    }
}

impl fmt::Display for ContactSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "contacts        {} ({})", self.contacts, self.source)?;
        if self.self_image_contacts > 0 {
            writeln!(
                f,
                "  with own image {} (the cell is thinner than a contact distance)",
                self.self_image_contacts
            )?;
        }
        if self.coincident_pairs > 0 {
            writeln!(
                f,
                "  left out      {} pairs with coincident centres (no normal)",
                self.coincident_pairs
            )?;
        }
        let o = &self.overlap;
        writeln!(
            f,
            "overlap         mean {:.4e} ({:.3e} of a mean diameter), min {:.4e}, max {:.4e}",
            o.mean, self.relative_mean_overlap, o.min, o.max
        )?;
        writeln!(
            f,
            "coordination    z = {:.4} (all {} particles)",
            self.mean_coordination, self.particles
        )?;
        let RattlerCriterion::Iterative(k) = self.rattler_criterion;
        writeln!(
            f,
            "                z = {:.4} without {} rattlers (iteratively removed below {k} contacts; {} have none)",
            self.mean_coordination_without_rattlers, self.rattlers, self.zero_contacts
        )?;
        if let Some((RattlerCriterion::Iterative(k), n, zz)) = self.alternative {
            writeln!(
                f,
                "                z = {zz:.4} without {n} rattlers by the criterion below {k} contacts"
            )?;
        }
        writeln!(f, "histogram       contacts: particles")?;
        for (k, n) in self.histogram.iter().enumerate() {
            if *n > 0 {
                writeln!(f, "  {k:>3}: {n}")?;
            }
        }
        writeln!(
            f,
            "void ratio      e = {:.6} (V = {:.6e})",
            self.void_ratio, self.volume
        )
    }
}
