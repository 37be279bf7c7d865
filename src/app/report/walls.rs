//! The report's section on walls as bodies: the walls, the moduli they impose (the network
//! row of a walled sample) and the rest stress two ways.

use crate::wall::stage::WallAnalysis;
use std::fmt::Write;

/// The lines of the walls section.
pub fn lines(w: &WallAnalysis) -> String {
    let mut s = String::new();
    for (i, (p, n)) in w.walls.iter().zip(&w.contacts_per_wall).enumerate() {
        let _ = writeln!(
            s,
            "wall {}: {}; {n} touching particles",
            i + 1,
            p.describe()
        );
    }
    match &w.moduli {
        Some(m) => {
            let _ = writeln!(
                s,
                "network (walls as bodies), over A = {:.6e} and gap H = {:.6e}:",
                m.area, m.gap
            );
            for c in &m.moduli {
                let _ = writeln!(s, "  {:<8} {:>14.6e}   {}", c.name, c.value, c.measure);
            }
        }
        None => s.push_str("network (walls as bodies): no wall moduli for these walls\n"),
    }
    if let Some(r) = &w.rest {
        let k = w.moduli.as_ref().map_or(2, |m| m.axis);
        let _ = writeln!(
            s,
            "rest stress: wall traction sigma_{a}{a} = {:.6e}, full virial (pairs and walls) {:.6e}, relative difference {:.2e} ({})",
            r.traction[k],
            r.virial[k][k],
            r.normal_difference,
            if r.engine_pair_forces {
                "the engine's pair forces, the law's normal wall forces"
            } else {
                "the law's normal forces only: a contact dump with force columns adds the tangential pair forces"
            },
            a = ['x', 'y', 'z'][k]
        );
    }
    let r = &w.report;
    let _ = writeln!(
        s,
        "network: {} DOFs ({} per particle), {} empty rows removed, {} fixed, {} solved; {} wall springs ({} on the moving wall); {}; residual {:.2e}{}",
        r.dof_total,
        r.dof_per_particle,
        r.dof_empty,
        r.dof_fixed,
        r.dof_solved,
        r.wall_springs,
        r.moving_springs,
        r.solver,
        r.residuals.iter().copied().fold(0.0, f64::max),
        if r.prestress {
            "; prestress of the pair contacts and of the wall contacts whose normal turns (mesh edges and vertices, cylinders; flat walls add none)"
        } else {
            ""
        }
    );
    s
}
