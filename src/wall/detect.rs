//! Sphere–wall contacts: for every particle and every wall, the contact point, the normal,
//! the overlap and how the normal turns when the sphere moves. Planes through parry3d's
//! contact query between a ball and a half-space (the wall's solid side), meshes through
//! parry3d's `TriMesh` and its BVH ([`super::mesh`]), cylinders in closed form
//! ([`super::cylinder`]). (The tests check the queries against the geometry by hand and
//! against the engines' wall forces.)

use super::mesh::Feature;
use super::{Shape, Wall};
use crate::error::{Error, Result};
use crate::packing::Packing;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, HalfSpace};
use serde::Serialize;

/// How the normal of a wall contact turns with the sphere's centre `x`:
/// `∂n/∂x = rate (I - n⊗n - a⊗a)` (`a` the axis it turns about, if any). A plane or a
/// mesh face has none; on a mesh edge or vertex the normal pivots about the contact point
/// (`rate = 1/d`, `d` the centre's distance from it; about the edge); inside a cylinder it
/// pivots about the axis (`rate = -1/ρ`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Turn {
    /// The rate.
    pub rate: f64,
    /// The unit axis the normal cannot turn about, if any.
    pub axis: Option<[f64; 3]>,
}

impl Turn {
    /// The symmetric `3 × 3` matrix `rate (I - n⊗n - a⊗a)`.
    pub fn matrix(&self, n: [f64; 3]) -> [[f64; 3]; 3] {
        let a = self.axis.unwrap_or([0.0; 3]);
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let id = if i == j { 1.0 } else { 0.0 };
                self.rate * (id - n[i] * n[j] - a[i] * a[j])
            })
        })
    }
}

/// One sphere touching one wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WallContact {
    /// The particle's index in the packing.
    pub particle: usize,
    /// The wall's index in the wall list.
    pub wall: usize,
    /// Unit normal from the wall towards the particle's centre (a plane's inward normal).
    pub normal: [f64; 3],
    /// `R - (distance of the centre from the contact point)`, positive when touching.
    pub overlap: f64,
    /// The contact point on the wall (the point nearest the centre).
    pub point: [f64; 3],
    /// The moment arm of the tangential force: the particle's radius, as LAMMPS's
    /// `fix wall/gran` takes it.
    pub arm: f64,
    /// How the normal turns when the sphere moves (none on planes and mesh faces).
    pub turn: Option<Turn>,
}

/// The contacts of the particles with the walls: every sphere whose overlap with a wall is
/// above `-tolerance` (a negative tolerance is an error; 0 keeps the touching ones).
pub fn wall_contacts(
    packing: &Packing,
    walls: &[Wall],
    tolerance: f64,
) -> Result<Vec<WallContact>> {
    if !(tolerance >= 0.0 && tolerance.is_finite()) {
        return Err(Error::Invalid(format!(
            "wall contact tolerance {tolerance}: expected a finite non-negative number"
        )));
    }
    let mut out = Vec::new();
    for (w, wall) in walls.iter().enumerate() {
        match &wall.shape {
            Shape::Plane => plane_contacts(packing, w, wall, tolerance, &mut out)?,
            Shape::Mesh(mesh) => {
                let shifts = image_shifts(packing);
                for (i, (x, r)) in packing.positions.iter().zip(&packing.radii).enumerate() {
                    for h in mesh.contacts_with_images(*x, *r, tolerance, &shifts)? {
                        let turn = match h.feature {
                            Feature::Face => None,
                            Feature::Edge(e) => Some(Turn {
                                rate: 1.0 / h.distance,
                                axis: Some(e),
                            }),
                            Feature::Vertex => Some(Turn {
                                rate: 1.0 / h.distance,
                                axis: None,
                            }),
                        };
                        out.push(WallContact {
                            particle: i,
                            wall: w,
                            normal: h.normal,
                            overlap: r - h.distance,
                            point: h.point,
                            arm: *r,
                            turn,
                        });
                    }
                }
            }
            Shape::Cylinder { axis, radius } => {
                for (i, (x, r)) in packing.positions.iter().zip(&packing.radii).enumerate() {
                    if let Some((point, normal, rho)) = super::cylinder::inside_contact(
                        *x, *r, wall.point, *axis, *radius, tolerance,
                    ) {
                        out.push(WallContact {
                            particle: i,
                            wall: w,
                            normal,
                            overlap: r - (radius - rho),
                            point,
                            arm: *r,
                            turn: Some(Turn {
                                rate: -1.0 / rho,
                                axis: Some(*axis),
                            }),
                        });
                    }
                }
            }
        }
    }
    Ok(out)
}

/// The shifts of a mesh's periodic images: every combination of -1, 0, +1 cell edges along
/// the cell's periodic axes (the zero shift first). A mesh in a cell periodic along its plane
/// (a floor in `p p f`) is then seen across the periodic faces.
fn image_shifts(packing: &Packing) -> Vec<[f64; 3]> {
    let cell = &packing.cell;
    let periodic = cell.periodic();
    let mut out = vec![[0.0; 3]];
    for k in 0..cell.dim.n() {
        if !periodic[k] {
            continue;
        }
        let edge = cell.edges[k];
        let mut more = Vec::with_capacity(out.len() * 2);
        for s in &out {
            for m in [-1.0, 1.0] {
                more.push([0, 1, 2].map(|c| s[c] + m * edge[c]));
            }
        }
        out.extend(more);
    }
    out
}

fn plane_contacts(
    packing: &Packing,
    w: usize,
    plane: &Wall,
    tolerance: f64,
    out: &mut Vec<WallContact>,
) -> Result<()> {
    let half = HalfSpace::new(Vector::new(
        plane.normal[0],
        plane.normal[1],
        plane.normal[2],
    ));
    let at = Pose::translation(plane.point[0], plane.point[1], plane.point[2]);
    for (i, (x, r)) in packing.positions.iter().zip(&packing.radii).enumerate() {
        // Cheap reject first: the query is exact but needs no call for far particles.
        if plane.distance(*x) - r > tolerance {
            continue;
        }
        let ball = Ball::new(*r);
        let centre = Pose::translation(x[0], x[1], x[2]);
        // Half-space first: parry3d-f64 0.31.1 answers (ball, half-space) with the pose of
        // the half-space relative to the ball where the pose of the ball relative to the
        // half-space belongs (contact_support_map_halfspace does not invert pos12), which
        // mirrors the ball through the plane's origin.
        let found = query::contact(&at, &half, &centre, &ball, tolerance)
            .map_err(|_| Error::Invalid("parry3d has no ball/half-space contact query".into()))?;
        if let Some(c) = found {
            out.push(WallContact {
                particle: i,
                wall: w,
                normal: plane.normal,
                overlap: -c.dist,
                point: [c.point1.x, c.point1.y, c.point1.z],
                arm: *r,
                turn: None,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::{Cell, Dim};
    use crate::wall::plane::{WallLaw, WallSource};

    fn plane(z: f64, nz: f64) -> Wall {
        Wall {
            point: [0.0, 0.0, z],
            normal: [0.0, 0.0, nz],
            shape: Shape::Plane,
            law: WallLaw::Pair,
            source: WallSource::Scene { index: 0 },
            moves: false,
        }
    }

    #[test]
    fn ball_on_a_plane_has_the_overlap_of_its_height() {
        let cell = Cell::orthogonal([0.0; 3], [4.0; 3], [true, true, false], Dim::Three);
        let p = Packing::new(
            cell,
            vec![[1.0, 2.0, 0.499], [2.0, 2.0, 2.0], [3.0, 1.0, 3.6]],
            vec![0.5, 0.5, 0.4],
        );
        let walls = [plane(0.0, 1.0), plane(4.0, -1.0)];
        let c = wall_contacts(&p, &walls, 0.0).unwrap();
        assert_eq!(c.len(), 2, "{c:?}");
        assert_eq!((c[0].particle, c[0].wall), (0, 0));
        assert!((c[0].overlap - 0.001).abs() < 1e-12);
        assert!((c[0].point[2]).abs() < 1e-12 && (c[0].point[0] - 1.0).abs() < 1e-12);
        // The third ball touches the top wall at exactly zero overlap (to rounding).
        assert_eq!((c[1].particle, c[1].wall), (2, 1));
        assert!(c[1].overlap.abs() < 1e-12);
        assert!((c[1].point[2] - 4.0).abs() < 1e-12);
        assert!(wall_contacts(&p, &walls, -1.0).is_err());
    }
}
