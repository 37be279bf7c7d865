//! Notes on the estimates: what each inversion did to stay finite (infinite compliances,
//! dropped directions, residuals, conditioning), in sentences for the report.

use super::RESIDUAL_WARNING;
use crate::cell::Dim;
use crate::estimate::Estimate;

/// One note per delicate step of each estimate's inversion.
pub(super) fn on_estimates(estimates: &[Estimate], dim: Dim, notes: &mut Vec<String>) {
    let d = dim.n();
    for e in estimates {
        if e.infinite_compliance_contacts > 0 {
            notes.push(format!(
                "{}: {} contacts have zero stiffness in some direction (infinite compliance); the stiffness is the limit, over the {} directions of finite compliance",
                e.kind,
                e.infinite_compliance_contacts,
                e.inversion.map_or(0, |r| d * (d + 1) / 2 - r.infinite)
            ));
        }
        let Some(r) = e.inversion else { continue };
        if r.dropped > 0 {
            notes.push(format!(
                "{}: {} singular directions dropped in the inversion (pseudo-inverse)",
                e.kind, r.dropped
            ));
        }
        if r.residual > RESIDUAL_WARNING {
            notes.push(format!(
                "{}: the inversion has a relative residual of {:.3e} (above {RESIDUAL_WARNING:.0e})",
                e.kind, r.residual
            ));
        }
        if r.dropped + r.infinite == crate::tensor::sym_dim(dim) {
            notes.push(format!(
                "{}: every direction was dropped or of infinite compliance: the stiffness is zero",
                e.kind
            ));
        } else if r.condition > 1e12 && r.condition.is_finite() {
            notes.push(format!(
                "{}: the flexibility is ill-conditioned (scaled condition number {:.3e})",
                e.kind, r.condition
            ));
        }
    }
}
