//! Checks that the walls and the particles agree: a wall no particle touches (a gap between
//! the outermost particles and the wall: the box is taller than the wall gap), particles
//! beyond a wall, and a periodic axis forced on a box whose own flags close it.

use super::{Shape, Wall, WallContact};
use crate::cell::{Boundary, Cell};
use crate::error::{Error, Result};
use crate::packing::Packing;

const AXES: [char; 3] = ['x', 'y', 'z'];

/// Warnings on the walls of a packing, with the numbers.
pub fn notes(packing: &Packing, walls: &[Wall], contacts: &[WallContact]) -> Vec<String> {
    let mut out = Vec::new();
    let mean_r = packing.radii.iter().sum::<f64>() / packing.radii.len().max(1) as f64;
    for (w, plane) in walls.iter().enumerate() {
        let touching = contacts.iter().filter(|c| c.wall == w).count();
        // Surface gaps: the distance of each sphere's surface from the plane.
        let mut nearest = f64::INFINITY;
        let mut beyond = 0;
        let mut deepest = 0.0f64;
        for (x, r) in packing.positions.iter().zip(&packing.radii) {
            let d = surface_distance(plane, *x);
            nearest = nearest.min(d - r);
            if d < 0.0 {
                beyond += 1;
                deepest = deepest.max(-d);
            }
        }
        if beyond > 0 {
            out.push(format!(
                "wall {} ({}): {beyond} particle centres lie beyond it (the deepest {deepest:.6e} outside): the wall is not where the engine's was",
                w + 1,
                plane.describe()
            ));
        } else if touching == 0 {
            out.push(format!(
                "wall {} ({}): no particle touches it; the nearest sphere surface is {nearest:.6e} away ({:.3} mean radii): a box taller than the wall gap? the wall carries nothing and the moduli it measures are zero",
                w + 1,
                plane.describe(),
                nearest / mean_r
            ));
        }
    }
    out
}

/// The distance of a centre from a wall's surface, negative beyond it: a plane's signed
/// distance, a cylinder's radius less the distance from its axis, a mesh's (unsigned)
/// distance.
fn surface_distance(wall: &Wall, x: [f64; 3]) -> f64 {
    match &wall.shape {
        Shape::Plane => wall.distance(x),
        Shape::Mesh(m) => m.distance(x),
        Shape::Cylinder { axis, radius } => {
            let d = [0, 1, 2].map(|k| x[k] - wall.point[k]);
            let along = crate::vec3::dot(d, *axis);
            let radial = [0, 1, 2].map(|k| d[k] - along * axis[k]);
            radius - crate::vec3::norm(radial)
        }
    }
}

/// An error when the configuration makes periodic an axis the box's own flags close
/// (`f`, `s`, `m`), unless confirmed: contacts across it would join the two walls' layers.
pub fn forced_periodic(cell: &Cell, periodic: [bool; 3], confirmed: bool) -> Result<()> {
    for k in 0..cell.dim.n() {
        let own = cell.boundary[k].iter().all(|b| *b == Boundary::Periodic);
        if periodic[k] && !own && !confirmed {
            return Err(Error::Invalid(format!(
                "the periodic axes make {} periodic, but the box's own {} boundary is '{}{}': contacts across it would join the particles on its two faces; pass --force-periodic (scene: [policies] force_periodic = true) if that is meant",
                AXES[k],
                AXES[k],
                cell.boundary[k][0].as_char(),
                cell.boundary[k][1].as_char()
            )));
        }
    }
    Ok(())
}
