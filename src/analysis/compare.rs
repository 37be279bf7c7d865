//! The comparisons beside the estimates: the paper's closed forms (eqns 42-45) for this
//! packing's own `N`, `V`, `kn`, `ks` and radius, over the contacts the estimates used, and how
//! far below Voigt each estimate lies.

use super::{ClosedFormComparison, PreparedFrame, Radii, Record};
use crate::closed_form::{self, ContactSetStats};
use crate::estimate::{Estimate, EstimateKind};
use crate::packing::Packing;
use crate::plan::{Plan, Stage};

/// The radii over the used contacts, and the closed forms beside each of the paper's
/// estimates, each evaluated on the contact set that estimate used (its `N`, mean `kn`, `ks`
/// and radii). An estimate that used no contact has no closed form, and a note says why.
/// `known`: the statistics of the frame's contacts, when the caller has them already.
pub(super) fn closed_forms(
    plan: &Plan,
    packing: &Packing,
    frame: &PreparedFrame,
    known: Option<Option<ContactSetStats>>,
    estimates: &[Estimate],
    rec: &mut Record,
) -> (Radii, Vec<(EstimateKind, ClosedFormComparison)>) {
    let stats = known.unwrap_or_else(|| {
        ContactSetStats::of(&frame.contacts, &frame.kn, &frame.ks, &packing.radii)
    });
    let radii = stats.map_or(
        Radii {
            nominal: packing.radius_stats().mean,
            mean_half_branch: 0.0,
            rms_half_branch: 0.0,
        },
        |st| Radii {
            nominal: st.nominal_radius,
            mean_half_branch: st.mean_half_branch,
            rms_half_branch: st.rms_half_branch,
        },
    );
    if !plan.runs(Stage::ClosedForms) {
        return (radii, Vec::new());
    }
    let mut out = Vec::new();
    let mut nonuniform = false;
    for e in estimates {
        let Some(form) = e.kind.closed_form() else {
            continue;
        };
        let Some(st) = e.contacts.and_then(|u| u.stats) else {
            rec.note(format!(
                "{}: no closed form: the estimate used no contacts (eqns 42-45 need N > 0)",
                e.kind
            ));
            continue;
        };
        nonuniform |= !st.uniform;
        let eval =
            |r: f64| closed_form::evaluate(form, frame.dim, st.input(frame.volumes.total, r));
        let rms = eval(st.rms_half_branch);
        let dev = |a: f64, b: f64| if b != 0.0 { (a - b) / b } else { 0.0 };
        out.push((
            e.kind,
            ClosedFormComparison {
                form,
                nominal_radius: eval(st.nominal_radius),
                mean_half_branch: eval(st.mean_half_branch),
                rms_half_branch: rms,
                contacts: st,
                deviation_youngs: dev(e.moduli.youngs, rms.youngs),
                deviation_poisson: e.moduli.poisson - rms.poisson,
                deviation_bulk: dev(e.moduli.bulk, rms.bulk),
            },
        ));
    }
    if nonuniform {
        rec.note("the contact stiffness varies between contacts: the closed forms are evaluated at the mean kn and ks of the contacts each estimate used".into());
    }
    rec.done(Stage::ClosedForms);
    (radii, out)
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
