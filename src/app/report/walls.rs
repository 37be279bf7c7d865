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
            let over: Vec<String> = m
                .axes
                .iter()
                .map(|a| {
                    format!(
                        "{} walls: A = {:.6e}, gap H = {:.6e}",
                        a.axis, a.area, a.gap
                    )
                })
                .collect();
            let _ = writeln!(s, "network (walls as bodies), {}:", over.join("; "));
            for c in &m.moduli {
                let name = c.component.to_string();
                let _ = writeln!(s, "  {name:<8} {:>14.6e}   {}", c.value, c.measure);
            }
        }
        None => s.push_str("network (walls as bodies): no wall moduli for these walls\n"),
    }
    if let Some(r) = &w.rest {
        let each: Vec<String> = r
            .traction
            .iter()
            .map(|(a, t)| {
                format!(
                    "sigma_{a}{a} = {:.6e} from the wall traction, {:.6e} from the full virial (pairs and walls)",
                    t[a.index()],
                    r.virial[a.index()][a.index()]
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "rest stress: {}; largest relative difference {:.2e} ({})",
            each.join("; "),
            r.normal_difference,
            if r.engine_pair_forces {
                "the engine's pair forces, the law's normal wall forces"
            } else {
                "the law's normal forces only: a contact dump with force columns adds the tangential pair forces"
            }
        );
    }
    let r = &w.report;
    let _ = writeln!(
        s,
        "network: {} DOFs ({} per particle), {} empty rows removed, {} fixed, {} solved; {} wall springs ({} on the moving walls), {} load cases; {}; residual {:.2e}{}",
        r.dof_total,
        r.dof_per_particle,
        r.dof_empty,
        r.dof_fixed,
        r.dof_solved,
        r.wall_springs,
        r.moving_springs,
        r.loads,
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
