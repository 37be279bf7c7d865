//! The network stage with walls as bodies: the planes, their contacts, the checks, the
//! walled solve and the moduli and rest stresses it reports.

use super::springs::{wall_normal_force, wall_stiffness};
use super::stress::{traction, virial};
use super::{Shape, Wall, WallContact, WallModuli, build_walls, wall_contacts};
use crate::analysis::PreparedFrame;
use crate::error::Result;
use crate::estimate::network::walled::{WallSpring, WalledReport, walled_response};
use crate::packing::Packing;
use crate::plan::{NetworkPlan, Plan};
use serde::Serialize;

/// What the walled network stage found and computed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallAnalysis {
    /// The walls.
    pub walls: Vec<Wall>,
    /// Touching particles per wall.
    pub contacts_per_wall: Vec<usize>,
    /// The moduli the walls impose (absent when the walls are not two parallel planes normal
    /// to an axis with the other two periodic).
    pub moduli: Option<WallModuli>,
    /// The stress at rest, two ways.
    pub rest: Option<RestStress>,
    /// What the solve did.
    pub report: WalledReport,
}

/// The stress at rest from the moving wall's traction and from the full virial (the law's
/// normal forces on the walls; the engine's pair forces where the contact dump had them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RestStress {
    /// `σ_ik` (`i` = x, y, z; `k` the walls' axis) from the moving wall's traction.
    pub traction: [f64; 3],
    /// The full virial `(1/V)[Σ_pairs f⊗l + Σ_walls f⊗(x_c - x_p)]`.
    pub virial: [[f64; 3]; 3],
    /// `|σ_kk(traction) - σ_kk(virial)| / |σ_kk(traction)|`.
    pub normal_difference: f64,
    /// Whether the pair forces are the engine's (a contact dump with forces); otherwise the
    /// law's normal forces, and the virial lacks the tangential pair forces.
    pub engine_pair_forces: bool,
}

/// Wall contacts per particle when the plan has walls as bodies (for the rattler
/// criterion); `None` otherwise, or when the walls cannot be built (the stage reports why).
pub fn wall_counts(plan: &Plan, packing: &Packing) -> Option<Vec<u32>> {
    plan.network.as_ref()?.bodies?;
    let walls = build_walls(packing, plan.periodic, &plan.config.walls).ok()?;
    let contacts = wall_contacts(packing, &walls, 0.0).ok()?;
    let mut counts = vec![0u32; packing.len()];
    for c in &contacts {
        counts[c.particle] += 1;
    }
    Some(counts)
}

/// The geometry of a wall probe: the moving wall, its axis, the gap and the area.
struct Probe {
    axis: usize,
    upper: bool,
    gap: f64,
    area: f64,
    /// Inside a cylinder along the axis (the area is its cross-section): only the
    /// oedometric modulus means anything there.
    confined: bool,
}

/// Run the walled network stage on one frame.
pub fn run(
    plan: &Plan,
    np: &NetworkPlan,
    packing: &Packing,
    frame: &PreparedFrame,
    notes: &mut Vec<String>,
) -> Result<WallAnalysis> {
    let walls = build_walls(packing, plan.periodic, &plan.config.walls)?;
    let contacts = wall_contacts(packing, &walls, 0.0)?;
    notes.extend(super::checks::notes(packing, &walls, &contacts));
    let law = &plan.config.law;
    let mut springs = Vec::with_capacity(contacts.len());
    let mut normal_forces = Vec::with_capacity(contacts.len());
    for c in &contacts {
        let plane = &walls[c.wall];
        let (kn, kt) = wall_stiffness(law, plane, c, packing, plan.tangential)?;
        let f = wall_normal_force(law, plane, kn, c.overlap);
        normal_forces.push(f);
        if kn > 0.0 {
            // The normal force turns with the normal on edges, vertices and cylinders.
            let geometric = c
                .turn
                .filter(|_| np.prestress)
                .map(|t| t.matrix(c.normal).map(|row| row.map(|v| -f * v)));
            springs.push(WallSpring {
                particle: c.particle,
                normal: c.normal,
                kn,
                kt,
                moving: plane.moves,
                geometric,
            });
        }
    }
    let prestress = if np.prestress {
        Some(crate::prestress::prestress_input(
            law,
            &frame.contacts,
            &frame.kn,
            frame.forces.as_deref(),
            plan.config.effects.moment_arms,
            notes,
        )?)
    } else {
        None
    };
    let view = prestress.as_ref().map(|p| p.view());
    let resp = walled_response(
        &frame.view(),
        &packing.radii,
        &springs,
        np.rotations,
        view.as_ref(),
        &packing.positions,
    )?;
    let probe = probe_geometry(packing, &walls, notes);
    let moduli = probe.as_ref().map(|p| {
        let mut m =
            WallModuli::from_response(&resp, p.axis, p.upper, p.area, p.gap, p.area * p.gap);
        if p.confined {
            m.confine();
        }
        m
    });
    let rest = probe
        .as_ref()
        .map(|p| rest_stress(law, packing, frame, &walls, &contacts, &normal_forces, p));
    let mut contacts_per_wall = vec![0; walls.len()];
    for c in &contacts {
        contacts_per_wall[c.wall] += 1;
    }
    notes.push(
        "walls as bodies: Voigt, best fit and piece-wise are the paper's periodic estimates and ignore the walls; the network row gives the moduli the walls impose".into(),
    );
    Ok(WallAnalysis {
        walls,
        contacts_per_wall,
        moduli,
        rest,
        report: resp.report,
    })
}

/// The moving wall, its axis, the gap to the parallel wall facing it and the area of the
/// periodic cell along it (or of the cylinder around the axis that holds the sample);
/// `None` (with a note) when the walls do not make such a probe.
fn probe_geometry(packing: &Packing, walls: &[Wall], notes: &mut Vec<String>) -> Option<Probe> {
    let moving = walls.iter().find(|w| w.moves)?;
    let Some(axis) = moving.axis() else {
        notes.push(
            "walls as bodies: the moving wall is not normal to an axis; no wall moduli".into(),
        );
        return None;
    };
    let facing = walls.iter().find(|w| {
        w.axis() == Some(axis) && w.normal[axis] * moving.normal[axis] < 0.0 && w.flat()
    })?;
    if !moving.flat() {
        notes.push("walls as bodies: the moving wall is not flat; no wall moduli".into());
        return None;
    }
    let gap = moving.distance(facing.point);
    let periodic = packing.cell.periodic();
    let widths = packing.cell.widths();
    let others: Vec<usize> = (0..3).filter(|k| *k != axis).collect();
    let sleeve = walls.iter().find_map(|w| match w.shape {
        Shape::Cylinder { axis: a, radius } if (a[axis].abs() - 1.0).abs() < 1e-12 => Some(radius),
        _ => None,
    });
    if let (Some(rc), true) = (sleeve, gap > 0.0) {
        return Some(Probe {
            axis,
            upper: moving.normal[axis] < 0.0,
            gap,
            area: std::f64::consts::PI * rc * rc,
            confined: true,
        });
    }
    if !others.iter().all(|k| periodic[*k]) || !(gap > 0.0) {
        notes.push(format!(
            "walls as bodies: the axes along the walls are not both periodic (or the gap {gap} is not positive); no wall moduli"
        ));
        return None;
    }
    Some(Probe {
        axis,
        upper: moving.normal[axis] < 0.0,
        gap,
        area: widths[others[0]] * widths[others[1]],
        confined: false,
    })
}

/// The rest stress from the moving wall's traction and from the full virial.
fn rest_stress(
    law: &crate::contact::ContactLaw,
    packing: &Packing,
    frame: &PreparedFrame,
    walls: &[Wall],
    contacts: &[WallContact],
    normal_forces: &[f64],
    p: &Probe,
) -> RestStress {
    let wall_forces: Vec<[f64; 3]> = contacts
        .iter()
        .zip(normal_forces)
        .map(|(c, f)| c.normal.map(|n| n * f))
        .collect();
    let moving: Vec<[f64; 3]> = contacts
        .iter()
        .zip(&wall_forces)
        .filter(|(c, _)| walls[c.wall].moves)
        .map(|(_, f)| *f)
        .collect();
    let s = if p.upper { 1.0 } else { -1.0 };
    let t = traction(&moving, p.area).map(|v| s * v);
    let pair_forces: Vec<[f64; 3]> = match &frame.forces {
        Some(f) => f.clone(),
        None => frame
            .contacts
            .iter()
            .zip(&frame.kn)
            .map(|(c, kn)| {
                let f = law.normal_force(*kn, c.overlap);
                c.n().map(|n| n * f)
            })
            .collect(),
    };
    let v = virial(
        &frame.contacts,
        &pair_forces,
        contacts,
        &wall_forces,
        &packing.positions,
        p.area * p.gap,
    );
    let k = p.axis;
    RestStress {
        traction: t,
        virial: v,
        normal_difference: if t[k] != 0.0 {
            (t[k] - v[k][k]).abs() / t[k].abs()
        } else {
            0.0
        },
        engine_pair_forces: frame.forces.is_some(),
    }
}
