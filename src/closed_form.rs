//! The closed forms of the paper for isotropic packings of equal particles, eqns 42-45
//! (correct as printed; see `shared/paper/NOTES.md`). `N` is the number of contacts, `V` the
//! volume (area), `r` the particle radius, `Kn`, `Ks` the contact stiffnesses.

use crate::cell::Dim;
use crate::chunked;
use crate::tensor::Isotropic;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};

/// The inputs of a closed form.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClosedFormInput {
    /// Contacts.
    pub n_contacts: f64,
    /// Volume (area in 2D).
    pub volume: f64,
    /// Normal stiffness.
    pub kn: f64,
    /// Tangential stiffness.
    pub ks: f64,
    /// Radius.
    pub r: f64,
}

fn from_e_nu(e: f64, nu: f64, bulk: f64) -> Isotropic {
    // G = E / (2(1+ν)) by the 3D law and by the 2D law alike.
    let shear = if e == 0.0 {
        0.0
    } else {
        e / (2.0 * (1.0 + nu))
    };
    Isotropic {
        bulk,
        shear,
        youngs: e,
        poisson: nu,
    }
}

/// Voigt, eqns 42 (spheres) and 43 (disks).
pub fn voigt(dim: Dim, x: ClosedFormInput) -> Isotropic {
    let ClosedFormInput {
        n_contacts: n,
        volume: v,
        kn,
        ks,
        r,
    } = x;
    match dim {
        Dim::Three => from_e_nu(
            4.0 * n * r * r * kn * (2.0 * kn + 3.0 * ks) / (3.0 * v * (4.0 * kn + ks)),
            (kn - ks) / (4.0 * kn + ks),
            4.0 * n * r * r * kn / (9.0 * v),
        ),
        Dim::Two => from_e_nu(
            4.0 * n * r * r * kn * (kn + ks) / (v * (3.0 * kn + ks)),
            (kn - ks) / (3.0 * kn + ks),
            n * r * r * kn / v,
        ),
    }
}

/// Best fit, eqns 44 (spheres) and 45 (disks).
pub fn best_fit(dim: Dim, x: ClosedFormInput) -> Isotropic {
    let ClosedFormInput {
        n_contacts: n,
        volume: v,
        kn,
        ks,
        r,
    } = x;
    match dim {
        Dim::Three => from_e_nu(
            20.0 * n * r * r * kn * ks / (3.0 * v * (2.0 * kn + 3.0 * ks)),
            (kn - ks) / (2.0 * kn + 3.0 * ks),
            4.0 * n * r * r * kn / (9.0 * v),
        ),
        Dim::Two => from_e_nu(
            8.0 * n * r * r * kn * ks / (v * (kn + 3.0 * ks)),
            (kn - ks) / (kn + 3.0 * ks),
            n * r * r * kn / v,
        ),
    }
}

/// The closed form `form` names.
pub fn evaluate(form: crate::estimate::ClosedForm, dim: Dim, x: ClosedFormInput) -> Isotropic {
    match form {
        crate::estimate::ClosedForm::Voigt => voigt(dim, x),
        crate::estimate::ClosedForm::BestFit => best_fit(dim, x),
    }
}

/// The per-contact statistics of the contact set one estimate used: what its closed form is
/// evaluated with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactSetStats {
    /// Contacts in the set.
    pub n_contacts: usize,
    /// Mean `kn` over the set.
    pub kn_mean: f64,
    /// Mean `ks` over the set.
    pub ks_mean: f64,
    /// Whether `kn` and `ks` are each the same on every contact of the set (the closed forms
    /// assume so; otherwise they are evaluated at the means).
    pub uniform: bool,
    /// Mean radius of the particles that touch a contact of the set.
    pub nominal_radius: f64,
    /// Mean `|l|/2` over the set.
    pub mean_half_branch: f64,
    /// `sqrt(mean(|l|²/4))` over the set.
    pub rms_half_branch: f64,
}

impl ContactSetStats {
    /// The statistics of `contacts` with stiffnesses `kn`, `ks` (aligned) and particle radii
    /// `radii`; `None` for an empty set, where no closed form is defined.
    pub fn of(
        contacts: &[crate::contact::Contact],
        kn: &[f64],
        ks: &[f64],
        radii: &[f64],
    ) -> Option<ContactSetStats> {
        if contacts.is_empty() {
            return None;
        }
        let n = contacts.len() as f64;
        // Every pass runs on all cores in fixed chunks (`crate::chunked`): the same bits for
        // any thread count, and a serial loop's bits for sets within one chunk.
        let touched: Vec<AtomicBool> = (0..radii.len())
            .into_par_iter()
            .map(|_| AtomicBool::new(false))
            .collect();
        contacts.par_iter().for_each(|c| {
            touched[c.a()].store(true, Ordering::Relaxed);
            touched[c.b()].store(true, Ordering::Relaxed);
        });
        let (r_sum, r_n) = chunked::reduce_indices(
            radii.len(),
            || (0.0, 0usize),
            |(s, k), i| {
                if touched[i].load(Ordering::Relaxed) {
                    (s + radii[i], k + 1)
                } else {
                    (s, k)
                }
            },
            |a, b| (a.0 + b.0, a.1 + b.1),
        );
        // Each contact's length once: its half and its squared quarter, summed apart.
        let (half, quarter) = chunked::reduce(
            contacts,
            || (0.0, 0.0),
            |(h, q), c| {
                let len = c.length();
                (h + len / 2.0, q + len.powi(2) / 4.0)
            },
            |a, b| (a.0 + b.0, a.1 + b.1),
        );
        Some(ContactSetStats {
            n_contacts: contacts.len(),
            kn_mean: chunked::sum_by(kn, |x| *x) / n,
            ks_mean: chunked::sum_by(ks, |x| *x) / n,
            uniform: crate::estimate::uniform_stiffness(kn, ks).is_some(),
            nominal_radius: r_sum / r_n as f64,
            mean_half_branch: half / n,
            rms_half_branch: (quarter / n).sqrt(),
        })
    }

    /// The input of a closed form with radius `r`, for volume `volume`.
    pub fn input(&self, volume: f64, r: f64) -> ClosedFormInput {
        ClosedFormInput {
            n_contacts: self.n_contacts as f64,
            volume,
            kn: self.kn_mean,
            ks: self.ks_mean,
            r,
        }
    }
}
