//! The network stage with walls as bodies: the planes, their contacts, the checks, the
//! walled solve and the moduli and rest stresses it reports.

use super::moduli::{Axis, LoadCase, WalledAxis, load_cases};
use super::springs::{wall_normal_force, wall_stiffness};
use super::stress::{traction, virial};
use super::{Shape, Wall, WallContact, WallModuli, build_walls, wall_contacts};
use crate::analysis::PreparedFrame;
use crate::error::Result;
use crate::estimate::network::walled::{WallLoad, WallSpring, WalledReport, walled_response};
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
    /// The moduli the walls impose (absent when the walls are not pairs of parallel planes
    /// normal to axes, each other axis periodic or walled, or inside a cylinder).
    pub moduli: Option<WallModuli>,
    /// The stress at rest, two ways.
    pub rest: Option<RestStress>,
    /// What the solve did.
    pub report: WalledReport,
}

/// The stress at rest from the moving walls' tractions and from the full virial (the law's
/// normal forces on the walls; the engine's pair forces where the contact dump had them).
/// With side walls (a triaxial cell) the two differ by the side walls' friction moments
/// `(1/V) Σ f_k x_k`, which the traction of one wall does not see.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RestStress {
    /// Per walled axis `k` (the probe's order), `σ_ik` (`i` = x, y, z) from its moving wall's
    /// traction.
    pub traction: Vec<(Axis, [f64; 3])>,
    /// The full virial `(1/V)[Σ_pairs f⊗l + Σ_walls f⊗(x_c - x_p)]`.
    pub virial: [[f64; 3]; 3],
    /// The largest `|σ_kk(traction) - σ_kk(virial)| / |σ_kk(traction)|` over the walled axes.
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

/// The geometry of a wall probe: the walled axes, their load cases and the volume.
struct Probe {
    axes: Vec<WalledAxis>,
    loads: Vec<LoadCase>,
    volume: f64,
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
    let (springs, normal_forces) = springs_of(plan, np, packing, &walls, &contacts)?;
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
    let probe = probe_geometry(packing, &walls, notes);
    let loads = wall_loads(probe.as_ref(), &walls);
    let resp = walled_response(
        &frame.view(),
        &packing.radii,
        &springs,
        &loads,
        np.rotations,
        view.as_ref(),
        &packing.positions,
    )?;
    let moduli = probe
        .as_ref()
        .map(|p| WallModuli::from_response(&resp, &p.axes, &p.loads, p.volume));
    let rest = probe
        .as_ref()
        .map(|p| rest_stress(law, packing, frame, &contacts, &normal_forces, p));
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

/// The springs of the wall contacts that have normal stiffness, and every wall contact's
/// normal force (the rest stress reads them all).
fn springs_of(
    plan: &Plan,
    np: &NetworkPlan,
    packing: &Packing,
    walls: &[Wall],
    contacts: &[WallContact],
) -> Result<(Vec<WallSpring>, Vec<f64>)> {
    let law = &plan.config.law;
    let mut springs = Vec::with_capacity(contacts.len());
    let mut normal_forces = Vec::with_capacity(contacts.len());
    for c in contacts {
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
                wall: c.wall,
                geometric,
            });
        }
    }
    Ok((springs, normal_forces))
}

/// The load cases of the solve: the probe's, or without a probe (no moduli) the moving
/// walls' unit displacements, for the solve's report.
fn wall_loads(probe: Option<&Probe>, walls: &[Wall]) -> Vec<WallLoad> {
    match probe {
        Some(p) => p
            .loads
            .iter()
            .map(|l| WallLoad {
                wall: p.axes[l.walled].wall,
                displacement: unit(l.direction.index()),
            })
            .collect(),
        None => (0..walls.len())
            .filter(|w| walls[*w].moves)
            .flat_map(|w| {
                (0..3).map(move |j| WallLoad {
                    wall: w,
                    displacement: unit(j),
                })
            })
            .collect(),
    }
}

fn unit(j: usize) -> [f64; 3] {
    let mut d = [0.0; 3];
    d[j] = 1.0;
    d
}

/// A moving wall normal to an axis, with the gap to the flat parallel wall facing it: the
/// axis, the wall, whether it is the upper one and the gap (`None`: no such pair).
fn wall_pair(walls: &[Wall], w: usize, notes: &mut Vec<String>) -> Option<(Axis, bool, f64)> {
    let moving = &walls[w];
    let Some(axis) = moving.axis() else {
        notes.push(format!(
            "walls as bodies: the moving wall {} is not normal to an axis; no wall moduli",
            w + 1
        ));
        return None;
    };
    if !moving.flat() {
        notes.push(format!(
            "walls as bodies: the moving wall {} is not flat; no wall moduli",
            w + 1
        ));
        return None;
    }
    let facing = walls.iter().find(|f| {
        f.axis() == Some(axis) && f.normal[axis] * moving.normal[axis] < 0.0 && f.flat()
    })?;
    let gap = moving.distance(facing.point);
    if !(gap > 0.0) {
        notes.push(format!(
            "walls as bodies: the gap {gap} of the walls normal to {} is not positive; no wall moduli",
            Axis::from_index(axis)?
        ));
        return None;
    }
    Some((Axis::from_index(axis)?, moving.normal[axis] < 0.0, gap))
}

/// The walled axes (each moving wall normal to an axis with a flat wall facing it), their
/// areas (the extents along the other two axes: the gap where walled, the periodic cell's
/// width where periodic; or the section of a cylinder around the axis that holds the
/// sample), and the load cases; `None` (with a note) when the walls do not make such a
/// probe.
fn probe_geometry(packing: &Packing, walls: &[Wall], notes: &mut Vec<String>) -> Option<Probe> {
    let mut pairs: Vec<(Axis, usize, bool, f64)> = Vec::new();
    for w in (0..walls.len()).filter(|w| walls[*w].moves) {
        let (axis, upper, gap) = wall_pair(walls, w, notes)?;
        if pairs.iter().any(|(a, ..)| *a == axis) {
            notes.push(format!(
                "walls as bodies: two moving walls normal to {axis}; no wall moduli"
            ));
            return None;
        }
        pairs.push((axis, w, upper, gap));
    }
    if pairs.is_empty() {
        return None;
    }
    let periodic = packing.cell.periodic();
    let widths = packing.cell.widths();
    let extent = |k: Axis| {
        if periodic[k.index()] {
            Some(widths[k.index()])
        } else {
            pairs.iter().find(|p| p.0 == k).map(|p| p.3)
        }
    };
    let mut axes = Vec::with_capacity(pairs.len());
    for &(axis, wall, upper, gap) in &pairs {
        let sleeve = walls.iter().find_map(|w| match w.shape {
            Shape::Cylinder { axis: a, radius } if (a[axis.index()].abs() - 1.0).abs() < 1e-12 => {
                Some(radius)
            }
            _ => None,
        });
        let others: Vec<Axis> = Axis::ALL.into_iter().filter(|k| *k != axis).collect();
        let area = match (sleeve, extent(others[0]), extent(others[1])) {
            (Some(rc), ..) => std::f64::consts::PI * rc * rc,
            (None, Some(a), Some(b)) => a * b,
            _ => {
                notes.push(format!(
                    "walls as bodies: the axes along the walls normal to {axis} are neither periodic nor walled; no wall moduli"
                ));
                return None;
            }
        };
        axes.push(WalledAxis {
            axis,
            wall,
            upper,
            gap,
            area,
            confined: sleeve.is_some(),
        });
    }
    let volume = axes[0].area * axes[0].gap;
    Some(Probe {
        loads: load_cases(&axes, periodic),
        axes,
        volume,
    })
}

/// The rest stress from the moving walls' tractions and from the full virial.
fn rest_stress(
    law: &crate::contact::ContactLaw,
    packing: &Packing,
    frame: &PreparedFrame,
    contacts: &[WallContact],
    normal_forces: &[f64],
    p: &Probe,
) -> RestStress {
    let wall_forces: Vec<[f64; 3]> = contacts
        .iter()
        .zip(normal_forces)
        .map(|(c, f)| c.normal.map(|n| n * f))
        .collect();
    let tractions: Vec<(Axis, [f64; 3])> = p
        .axes
        .iter()
        .map(|a| {
            let on: Vec<[f64; 3]> = contacts
                .iter()
                .zip(&wall_forces)
                .filter(|(c, _)| c.wall == a.wall)
                .map(|(_, f)| *f)
                .collect();
            let s = if a.upper { 1.0 } else { -1.0 };
            (a.axis, traction(&on, a.area).map(|v| s * v))
        })
        .collect();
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
        p.volume,
    );
    let normal_difference = tractions
        .iter()
        .map(|(a, t)| {
            let k = a.index();
            if t[k] != 0.0 {
                (t[k] - v[k][k]).abs() / t[k].abs()
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max);
    RestStress {
        traction: tractions,
        virial: v,
        normal_difference,
        engine_pair_forces: frame.forces.is_some(),
    }
}
