//! Sphere–wall contacts: for every particle and every wall plane, the contact point, the
//! normal and the overlap, from parry3d's contact query between a ball and a half-space (the
//! wall's solid side), the same query a triangle-mesh wall would answer. (The tests check the
//! query against the plane's distance by hand and against the engine's wall forces.)

use super::Plane;
use crate::error::{Error, Result};
use crate::packing::Packing;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, HalfSpace};
use serde::Serialize;

/// One sphere touching one wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WallContact {
    /// The particle's index in the packing.
    pub particle: usize,
    /// The wall's index in the wall list.
    pub wall: usize,
    /// Unit normal from the wall towards the particle's centre (the wall's inward normal).
    pub normal: [f64; 3],
    /// `R - (distance of the centre from the plane)`, positive when touching.
    pub overlap: f64,
    /// The contact point on the plane (the point nearest the centre).
    pub point: [f64; 3],
    /// The moment arm of the tangential force: the particle's radius, as LAMMPS's
    /// `fix wall/gran` takes it.
    pub arm: f64,
}

/// The contacts of the particles with the walls: every sphere whose overlap with a wall is
/// above `-tolerance` (a negative tolerance is an error; 0 keeps the touching ones).
pub fn wall_contacts(
    packing: &Packing,
    walls: &[Plane],
    tolerance: f64,
) -> Result<Vec<WallContact>> {
    if !(tolerance >= 0.0 && tolerance.is_finite()) {
        return Err(Error::Invalid(format!(
            "wall contact tolerance {tolerance}: expected a finite non-negative number"
        )));
    }
    let mut out = Vec::new();
    for (w, plane) in walls.iter().enumerate() {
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
            let found = query::contact(&at, &half, &centre, &ball, tolerance).map_err(|_| {
                Error::Invalid("parry3d has no ball/half-space contact query".into())
            })?;
            if let Some(c) = found {
                out.push(WallContact {
                    particle: i,
                    wall: w,
                    normal: plane.normal,
                    overlap: -c.dist,
                    point: [c.point1.x, c.point1.y, c.point1.z],
                    arm: *r,
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::{Cell, Dim};
    use crate::wall::plane::{WallLaw, WallSource};

    fn plane(z: f64, nz: f64) -> Plane {
        Plane {
            point: [0.0, 0.0, z],
            normal: [0.0, 0.0, nz],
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
