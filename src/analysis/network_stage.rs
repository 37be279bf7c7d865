//! The network stage: the exact response of the contact network, set up as the plan's
//! [`NetworkPlan`] says (rotations, prestress, affine walls, solver), with notes on floppy
//! directions, residuals and conditioning.

use super::{PreparedFrame, Record};
use crate::error::Result;
use crate::estimate::network::{NetworkOptions, NetworkReport, network_prestressed};
use crate::estimate::{Estimate, EstimateKind};
use crate::packing::Packing;
use crate::plan::{NetworkPlan, Plan, Stage};

/// What the network stage leaves for the result.
pub(super) struct NetworkOutcome {
    /// The network row.
    pub estimate: Estimate,
    /// What the solve did.
    pub report: NetworkReport,
    /// Fluctuating translations per basis strain.
    pub fluctuations: Vec<Vec<[f64; 3]>>,
}

/// Solve for the network response.
pub(super) fn run(
    plan: &Plan,
    np: &NetworkPlan,
    packing: &Packing,
    frame: &PreparedFrame,
    rec: &mut Record,
) -> Result<NetworkOutcome> {
    let boundary = if np.walls {
        boundary_particles(packing)
    } else {
        vec![false; packing.len()]
    };
    rec.work.wall_particles = boundary.iter().filter(|b| **b).count();
    let prestress = if np.prestress {
        Some(crate::prestress::prestress_input(
            &plan.config.law,
            &frame.contacts,
            &frame.kn,
            frame.forces.as_deref(),
            plan.config.effects.moment_arms,
            &mut rec.notes,
        )?)
    } else {
        None
    };
    rec.work.prestress_terms = prestress.as_ref().map_or(0, |p| p.normal.len());
    let view = prestress.as_ref().map(|p| p.view());
    let opts = NetworkOptions {
        rotations: np.rotations,
        solver: np.solver,
    };
    let net = frame.view();
    let r = network_prestressed(&net, &packing.radii, &boundary, &opts, view.as_ref())?;
    rec.notes
        .extend(crate::prestress::prestress_notes(&r.report, &packing.ids));
    rec.work.network_dofs = r.report.dof_total;
    rec.work.network_dof_per_particle = r.report.dof_per_particle;
    note_floppy(&r.stiffness, &r.voigt, net.dim, rec);
    note_solve(&r.report, rec);
    let estimate =
        Estimate::from_stiffness(EstimateKind::Network, r.stiffness.to_tensor4(), r.stiffness);
    rec.done(Stage::Network);
    Ok(NetworkOutcome {
        estimate,
        report: r.report,
        fluctuations: r.fluctuations,
    })
}

fn note_floppy(
    stiffness: &crate::tensor::SymTensor4,
    voigt: &crate::tensor::SymTensor4,
    dim: crate::Dim,
    rec: &mut Record,
) {
    let top = voigt.eigenvalues().last().copied().unwrap_or(0.0);
    let floppy = stiffness
        .eigenvalues()
        .iter()
        .filter(|e| e.abs() < 1e-9 * top)
        .count();
    if floppy > 0 {
        rec.note(format!(
            "network: {floppy} of the {} strain directions meet no stiffness (below 1e-9 of Voigt): the contact network is floppy against them, and the moduli that depend on them are zero to rounding",
            crate::tensor::sym_dim(dim)
        ));
    }
}

fn note_solve(report: &NetworkReport, rec: &mut Record) {
    if report.shift > 0.0 {
        rec.note(format!("network: {}", report.solver));
    }
    let worst = report.residuals.iter().copied().fold(0.0, f64::max);
    if worst > 1e-6 {
        rec.note(format!(
            "network: the largest true relative residual is {worst:.3e}"
        ));
    }
    match report.condition {
        // With floppy modes the shifted matrix is ill-conditioned by design and the note on
        // the solver says so; the residuals then tell how well refinement did.
        Some(k) if k > 1e12 && report.shift == 0.0 => rec.note(format!(
            "network: the factored stiffness matrix is ill-conditioned (estimated condition number {k:.3e}): the fluctuations carry relative errors up to about {:.0e}, the residuals above say how far the solve is from K x = b",
            k * f64::EPSILON
        )),
        _ => {}
    }
}

/// Particles touching a face of the box along a non-periodic in-plane axis (centre within its
/// radius of the face): in the network response they move with the mean strain (an affine
/// wall).
pub fn boundary_particles(p: &Packing) -> Vec<bool> {
    let periodic = p.cell.periodic();
    let d = p.dim().n();
    let Some(g) = crate::cell::CellGeometry::new(&p.cell) else {
        return vec![false; p.len()];
    };
    let widths = p.cell.widths();
    p.positions
        .iter()
        .zip(&p.radii)
        .map(|(x, r)| {
            let s = g.to_fractional(*x);
            // A particle resting on a face touches it to rounding: allow 1e-9 of its radius.
            let reach = r * (1.0 + 1e-9);
            (0..d).any(|k| {
                !periodic[k] && (s[k] * widths[k] <= reach || (1.0 - s[k]) * widths[k] <= reach)
            })
        })
        .collect()
}
