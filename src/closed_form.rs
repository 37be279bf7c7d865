//! The closed forms of the paper for isotropic packings of equal particles, eqns 42-45
//! (correct as printed; see `shared/paper/NOTES.md`). `N` is the number of contacts, `V` the
//! volume (area), `r` the particle radius, `Kn`, `Ks` the contact stiffnesses.

use crate::cell::Dim;
use crate::tensor::Isotropic;
use serde::Serialize;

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
