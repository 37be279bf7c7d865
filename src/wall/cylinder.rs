//! Cylinder walls: a packing inside a circular cylinder of radius `Rc` around an axis. A
//! sphere of radius `R` whose centre is at distance `ρ` from the axis touches it where
//! `R > Rc - ρ`, at the point of the cylinder nearest the centre, with the normal from that
//! point towards the axis (LAMMPS's `fix wall/gran ... zcylinder`).

use crate::vec3::{dot, norm};

/// The contact of a sphere with the inside of a cylinder: `(point, normal, ρ)` with `ρ` the
/// centre's distance from the axis, when the overlap `R - (Rc - ρ)` is above `-tolerance`.
/// A centre on the axis has no normal and touches only a cylinder thinner than the sphere:
/// `None` there.
pub fn inside_contact(
    x: [f64; 3],
    r: f64,
    point: [f64; 3],
    axis: [f64; 3],
    radius: f64,
    tolerance: f64,
) -> Option<([f64; 3], [f64; 3], f64)> {
    let d = [0, 1, 2].map(|k| x[k] - point[k]);
    let along = dot(d, axis);
    let radial = [0, 1, 2].map(|k| d[k] - along * axis[k]);
    let rho = norm(radial);
    if r - (radius - rho) < -tolerance || !(rho > 1e-12 * radius) {
        return None;
    }
    let out = radial.map(|v| v / rho);
    let contact = [0, 1, 2].map(|k| x[k] + (radius - rho) * out[k]);
    Some((contact, out.map(|v| -v), rho))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sphere_near_the_side_touches_it_with_the_normal_towards_the_axis() {
        // Axis along z through (1, 1, 0); Rc = 2; a sphere of R = 0.5 at ρ = 1.6 (overlap 0.1).
        let x = [1.0 + 1.6 * 0.6, 1.0 + 1.6 * 0.8, 7.0];
        let (p, n, rho) =
            inside_contact(x, 0.5, [1.0, 1.0, 0.0], [0.0, 0.0, 1.0], 2.0, 0.0).expect("touching");
        assert!((rho - 1.6).abs() < 1e-12);
        assert!((n[0] + 0.6).abs() < 1e-12 && (n[1] + 0.8).abs() < 1e-12 && n[2] == 0.0);
        assert!((p[0] - (1.0 + 2.0 * 0.6)).abs() < 1e-12 && (p[2] - 7.0).abs() < 1e-12);
        assert!(
            inside_contact(
                [1.5, 1.0, 0.0],
                0.5,
                [1.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                2.0,
                0.0
            )
            .is_none()
        );
    }
}
