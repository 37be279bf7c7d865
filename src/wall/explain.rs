//! What `--explain` says about walls as bodies: which planes, their law, where they came
//! from, which one moves, and what the network row then reports.

use crate::config::AnalysisConfig;
use crate::plan::WallBodies;

const AXES: [char; 3] = ['x', 'y', 'z'];

/// The clause of the network step for walls as bodies.
pub fn bodies(b: &WallBodies, config: &AnalysisConfig) -> String {
    let why = if b.asked {
        "walls = bodies"
    } else {
        "walls are present"
    };
    let law = format!(
        "the pair law ({}) with the wall as a particle of infinite radius, moment arm R",
        config.law.describe()
    );
    let box_axes: String = (0..3).filter(|&k| b.box_axes[k]).map(|k| AXES[k]).collect();
    let planes = match box_axes.len() {
        1.. if b.declared == 0 => format!(
            "the box's lower and upper faces normal to {box_axes} (its own non-periodic axes), all with {law}; the upper face of each axis moves"
        ),
        _ if b.declared > 0 => {
            let list: Vec<String> = config
                .walls
                .iter()
                .enumerate()
                .map(|(i, w)| {
                    let wl = match w.kn {
                        Some(kn) => format!("its own kn = {kn:e}, kt = {:e}", w.kt.unwrap_or(0.0)),
                        None => law.clone(),
                    };
                    let shape = match (&w.mesh, &w.cylinder) {
                        (Some(m), _) => format!(
                            "triangle mesh {} (parry3d TriMesh and its BVH; faces, edges and vertices)",
                            m.display()
                        ),
                        (None, Some(c)) => format!(
                            "cylinder of radius {} around {:?} along {:?}, the packing inside",
                            c.radius, c.point, c.axis
                        ),
                        (None, None) => format!(
                            "plane through {:?}, normal {:?}",
                            w.point.unwrap_or_default(),
                            w.normal.unwrap_or_default()
                        ),
                    };
                    format!(
                        "wall {} a {shape} (from [[walls]]), {wl}{}",
                        i + 1,
                        if w.moves == Some(true) { ", moves" } else { "" }
                    )
                })
                .collect();
            list.join("; ")
        }
        _ => "the box's non-periodic faces".into(),
    };
    format!(
        "; walls as rigid bodies ({why}): {planes}; every particle translates and rotates, wall contacts are springs (kn, kt, moment arm R) to the walls (with prestress, the normal force turning with the normal on mesh edges, vertices and cylinders); the network row reports the moduli the walls impose (per pair of walls, one moving: the normal modulus and the shears along periodic axes from its traction, the couplings from the traction on the other walls or, along periodic axes, the pair force sum) instead of the periodic tensor"
    )
}
