//! A prepared frame: what every estimate reads, built once per frame. The packing's volumes,
//! each contact's stiffness under the law, the coordination and rattlers, and the contacts the
//! estimates use (all of them, or those between non-rattlers when the policy removes
//! rattlers). Estimates, cost tables, random groups, benches and tests all start here; the
//! estimates see it through [`PreparedFrame::view`].

use crate::cell::Dim;
use crate::contact::{Contact, Contacts, Coordination, RattlerCriterion, Stiffness};
use crate::error::Result;
use crate::estimate::FrameView;
use crate::packing::Packing;
use crate::plan::Plan;
use crate::volume::{VolumeMethod, Volumes, volumes};
use std::borrow::Cow;

/// One frame, ready for the estimates.
#[derive(Debug, Clone)]
pub struct PreparedFrame<'a> {
    /// 2D or 3D.
    pub dim: Dim,
    /// Particles of the packing.
    pub n_particles: usize,
    /// `V`, `e`, `V^a`.
    pub volumes: Volumes,
    /// Coordination and rattlers, over every contact.
    pub coordination: Coordination,
    /// The contacts the estimates use: borrowed from the caller unless rattlers are removed
    /// (a copy is 56 bytes a contact, the largest array of a run).
    pub contacts: Cow<'a, [Contact]>,
    /// Normal stiffness of each used contact.
    pub kn: Vec<f64>,
    /// Tangential stiffness of each used contact (zero when the plan leaves tangential
    /// springs out).
    pub ks: Vec<f64>,
    /// The engine's force on each used contact, when the contact dump had force columns.
    pub forces: Option<Vec<[f64; 3]>>,
    /// Contacts (of all, before rattler removal) that got zero normal stiffness.
    pub zero_stiffness: usize,
    /// Contacts left out with the rattlers.
    pub removed_contacts: usize,
}

impl PreparedFrame<'static> {
    /// Like [`PreparedFrame::assemble`], taking the contacts over instead of borrowing them
    /// (no copy: for callers that keep the frame and not the contacts, as benches do).
    pub fn assemble_owned(
        plan: &Plan,
        contacts: Contacts,
        volumes: Volumes,
        stiffness: Stiffness,
        coordination: Coordination,
    ) -> PreparedFrame<'static> {
        let Contacts {
            dim, list, forces, ..
        } = contacts;
        PreparedFrame::build(
            plan,
            dim,
            Cow::Owned(list),
            forces,
            volumes,
            stiffness,
            coordination,
        )
    }

    /// Like [`PreparedFrame::new`], taking the contacts over: for a caller that keeps the
    /// frame and not the contacts, which then exist once (rattlers are removed in place),
    /// where a borrowed list is copied by the rattler removal.
    pub fn new_owned(
        plan: &Plan,
        packing: &Packing,
        contacts: Contacts,
    ) -> Result<PreparedFrame<'static>> {
        let (vols, stiffness, coordination) = stages(plan, packing, &contacts)?;
        Ok(PreparedFrame::assemble_owned(
            plan,
            contacts,
            vols,
            stiffness,
            coordination,
        ))
    }
}

/// The stages a frame is prepared from: volumes, stiffness, coordination.
fn stages(
    plan: &Plan,
    packing: &Packing,
    contacts: &Contacts,
) -> Result<(Volumes, Stiffness, Coordination)> {
    let vols = volumes(packing, plan.config.policies.volume)?;
    let stiffness = stiffness(plan, packing, contacts)?;
    let coordination = coordination(plan, packing, contacts, &stiffness);
    Ok((vols, stiffness, coordination))
}

impl<'a> PreparedFrame<'a> {
    /// Prepare a packing and its contacts as the plan says: volumes by the plan's method,
    /// stiffness by its law, tangential springs only if it keeps them, rattlers removed if its
    /// policy says so.
    pub fn new(
        plan: &Plan,
        packing: &Packing,
        contacts: &'a Contacts,
    ) -> Result<PreparedFrame<'a>> {
        let (vols, stiffness, coordination) = stages(plan, packing, contacts)?;
        Ok(PreparedFrame::assemble(
            plan,
            contacts,
            vols,
            stiffness,
            coordination,
        ))
    }

    /// The frame from its stages' results (the executor times each stage on its own).
    pub fn assemble(
        plan: &Plan,
        contacts: &'a Contacts,
        volumes: Volumes,
        stiffness: Stiffness,
        coordination: Coordination,
    ) -> PreparedFrame<'a> {
        let forces = contacts.forces.clone();
        let list = Cow::Borrowed(contacts.list.as_slice());
        PreparedFrame::build(
            plan,
            contacts.dim,
            list,
            forces,
            volumes,
            stiffness,
            coordination,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        plan: &Plan,
        dim: Dim,
        contacts: Cow<'a, [Contact]>,
        forces: Option<Vec<[f64; 3]>>,
        volumes: Volumes,
        stiffness: Stiffness,
        coordination: Coordination,
    ) -> PreparedFrame<'a> {
        let mut frame = PreparedFrame {
            dim,
            n_particles: coordination.per_particle.len(),
            volumes,
            coordination,
            contacts,
            kn: stiffness.kn,
            ks: stiffness.ks,
            forces,
            zero_stiffness: stiffness.zero_stiffness,
            removed_contacts: 0,
        };
        if plan.config.policies.remove_rattlers {
            frame.remove_rattlers();
        }
        frame
    }

    /// A frame from its parts, for contact sets that do not come from a packing (random
    /// particle groups, synthetic tests): every contact used, no rattler removed.
    pub fn from_parts(
        dim: Dim,
        volume: f64,
        local_volume: Vec<f64>,
        contacts: Cow<'a, [Contact]>,
        kn: Vec<f64>,
        ks: Vec<f64>,
    ) -> PreparedFrame<'a> {
        let n = local_volume.len();
        let list = Contacts::from_contacts(dim, n, contacts.to_vec());
        let solid: f64 = local_volume.iter().sum();
        PreparedFrame {
            dim,
            n_particles: n,
            coordination: Coordination::new(&list, RattlerCriterion::default_for(dim, true)),
            volumes: Volumes {
                method: VolumeMethod::Cell,
                total: volume,
                solid,
                void_ratio: if solid > 0.0 {
                    volume / solid - 1.0
                } else {
                    0.0
                },
                local: local_volume,
            },
            contacts,
            kn,
            ks,
            forces: None,
            zero_stiffness: 0,
            removed_contacts: 0,
        }
    }

    /// Keep the contacts (with their stiffnesses and forces) between non-rattlers.
    fn remove_rattlers(&mut self) {
        let rattler = &self.coordination.rattler;
        let keep: Vec<bool> = self
            .contacts
            .iter()
            .map(|c| !rattler[c.a()] && !rattler[c.b()])
            .collect();
        let pick = |v: &[f64]| -> Vec<f64> {
            v.iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(x, _)| *x)
                .collect()
        };
        self.kn = pick(&self.kn);
        self.ks = pick(&self.ks);
        self.forces = self.forces.as_ref().map(|f| {
            f.iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(x, _)| *x)
                .collect()
        });
        let removed = keep.iter().filter(|k| !**k).count();
        self.removed_contacts = removed;
        if removed == 0 {
            // Nothing to drop: a borrowed list stays borrowed (no copy of every contact).
            return;
        }
        match &mut self.contacts {
            Cow::Owned(list) => {
                let mut k = keep.iter();
                list.retain(|_| k.next().copied().unwrap_or(true));
            }
            Cow::Borrowed(list) => {
                let kept: Vec<Contact> = list
                    .iter()
                    .zip(&keep)
                    .filter(|(_, k)| **k)
                    .map(|(c, _)| *c)
                    .collect();
                self.contacts = Cow::Owned(kept);
            }
        }
    }

    /// The contact network as the estimates read it.
    pub fn view(&self) -> FrameView<'_> {
        FrameView {
            dim: self.dim,
            volume: self.volumes.total,
            n_particles: self.n_particles,
            contacts: &self.contacts,
            kn: &self.kn,
            ks: &self.ks,
            local_volume: &self.volumes.local,
        }
    }
}

/// Each contact's stiffness under the plan's law; `ks = 0` when the plan leaves tangential
/// springs out.
pub(crate) fn stiffness(plan: &Plan, packing: &Packing, contacts: &Contacts) -> Result<Stiffness> {
    let mut s = plan.config.law.stiffness(packing, contacts)?;
    if !plan.config.effects.tangential {
        s.ks.iter_mut().for_each(|k| *k = 0.0);
    }
    Ok(s)
}

/// Coordination and rattlers by the plan's criterion (which follows the friction of the
/// contacts unless the policy names one).
pub(crate) fn coordination(
    plan: &Plan,
    packing: &Packing,
    contacts: &Contacts,
    stiffness: &Stiffness,
) -> Coordination {
    let frictional = stiffness.ks.iter().any(|k| *k > 0.0);
    let criterion = match plan.config.policies.rattler_min {
        Some(k) => RattlerCriterion::Iterative(k),
        None => RattlerCriterion::default_for(packing.dim(), frictional),
    };
    let mut c = Coordination::new(contacts, criterion);
    if let Some(walls) = crate::wall::stage::wall_counts(plan, packing) {
        c.count_walls(contacts, &walls);
    }
    c
}
