//! The comparisons beside the estimates: the paper's closed forms (eqns 42-45) for this
//! packing's own `N`, `V`, `kn`, `ks` and radius, over the contacts the estimates used, and how
//! far below Voigt each estimate lies.

use super::{ClosedFormComparison, PreparedFrame, Radii, Record};
use crate::closed_form::{self, ClosedFormInput};
use crate::estimate::{Estimate, EstimateKind};
use crate::packing::{Packing, Stats};
use crate::plan::{Plan, Stage};

/// The radii over the used contacts, and the closed forms beside each of the paper's
/// estimates. With no contact the closed forms are not defined: none is given, and a note says
/// why.
pub(super) fn closed_forms(
    plan: &Plan,
    packing: &Packing,
    frame: &PreparedFrame,
    estimates: &[Estimate],
    rec: &mut Record,
) -> (Radii, Vec<(EstimateKind, ClosedFormComparison)>) {
    let radii = radii(packing, frame);
    if !plan.runs(Stage::ClosedForms) {
        return (radii, Vec::new());
    }
    let n_c = frame.contacts.len() as f64;
    if n_c == 0.0 {
        rec.note("closed forms not defined: no contact is left for the estimates".into());
        rec.done(Stage::ClosedForms);
        return (radii, Vec::new());
    }
    let (kn, ks) = (Stats::of(&frame.kn), Stats::of(&frame.ks));
    if !(kn.min == kn.max && ks.min == ks.max) {
        rec.note("the contact stiffness varies between contacts: the closed forms are evaluated at the mean kn and ks".into());
    }
    let mut out = Vec::new();
    for e in estimates {
        let Some(form) = e.kind.closed_form() else {
            continue;
        };
        let eval = |r: f64| {
            let x = ClosedFormInput {
                n_contacts: n_c,
                volume: frame.volumes.total,
                kn: kn.mean,
                ks: ks.mean,
                r,
            };
            closed_form::evaluate(form, frame.dim, x)
        };
        let rms = eval(radii.rms_half_branch);
        let dev = |a: f64, b: f64| if b != 0.0 { (a - b) / b } else { 0.0 };
        out.push((
            e.kind,
            ClosedFormComparison {
                form,
                nominal_radius: eval(radii.nominal),
                mean_half_branch: eval(radii.mean_half_branch),
                rms_half_branch: rms,
                deviation_youngs: dev(e.moduli.youngs, rms.youngs),
                deviation_poisson: e.moduli.poisson - rms.poisson,
                deviation_bulk: dev(e.moduli.bulk, rms.bulk),
            },
        ));
    }
    rec.done(Stage::ClosedForms);
    (radii, out)
}

/// The mean particle radius, and the mean and rms half branch lengths of the used contacts
/// (zero without contacts).
fn radii(packing: &Packing, frame: &PreparedFrame) -> Radii {
    let c = &frame.contacts;
    let n_c = c.len() as f64;
    let mean = |f: &dyn Fn(f64) -> f64| {
        if n_c > 0.0 {
            c.iter().map(|c| f(c.length())).sum::<f64>() / n_c
        } else {
            0.0
        }
    };
    Radii {
        nominal: packing.radius_stats().mean,
        mean_half_branch: mean(&|l| l / 2.0),
        rms_half_branch: mean(&|l| l * l / 4.0).sqrt(),
    }
}

/// For each estimate other than Voigt, the smallest eigenvalue of `C_voigt - C_estimate` over
/// the largest of `C_voigt`.
pub(super) fn below_voigt(estimates: &[Estimate]) -> Vec<(EstimateKind, f64)> {
    let Some(v) = estimates.iter().find(|e| e.kind == EstimateKind::Voigt) else {
        return Vec::new();
    };
    let top = v.stiffness.eigenvalues().last().copied().unwrap_or(0.0);
    estimates
        .iter()
        .filter(|e| e.kind != EstimateKind::Voigt)
        .map(|e| {
            let low = v
                .stiffness
                .minus(&e.stiffness)
                .eigenvalues()
                .first()
                .copied()
                .unwrap_or(0.0);
            (e.kind, if top > 0.0 { low / top } else { 0.0 })
        })
        .collect()
}
