//! The stress a walled sample carries at rest, two ways: the traction of one wall (its
//! force on the particles over its area) and the full virial `(1/V) [Σ_pairs f ⊗ l +
//! Σ_walls f ⊗ (x_c - x_p)]` with the wall contacts' arms from the centre to the contact
//! point on the plane. In static equilibrium, with the box's extent across the walls equal
//! to their gap, the two agree: `Σ_p Σ_c f ⊗ x_c` reduces to the wall forces times the
//! wall positions.

use super::WallContact;
use crate::contact::Contact;

/// The traction `σ·m` on the sample's face at a wall, `m` the face's outward normal (minus
/// the wall's inward one): the sum of the wall's forces on the particles over the area.
pub fn traction(forces: &[[f64; 3]], area: f64) -> [f64; 3] {
    let mut t = [0.0; 3];
    for f in forces {
        for i in 0..3 {
            t[i] += f[i] / area;
        }
    }
    t
}

/// The virial stress (tension positive) from the pair forces (`pair_forces[c]` the force on
/// `b` of contact `c`, whose branch vector runs from `a` to `b`) and the wall forces on the
/// particles, over the volume.
pub fn virial(
    pairs: &[Contact],
    pair_forces: &[[f64; 3]],
    walls: &[WallContact],
    wall_forces: &[[f64; 3]],
    positions: &[[f64; 3]],
    volume: f64,
) -> [[f64; 3]; 3] {
    let mut s = [[0.0; 3]; 3];
    for (c, f) in pairs.iter().zip(pair_forces) {
        // Per particle `f ⊗ (x_c - x_p)`: a's share plus b's is `f_a ⊗ l = -f_b ⊗ l`
        // (negative along n for a compressive contact).
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] -= f[i] * c.l[j] / volume;
            }
        }
    }
    for (w, f) in walls.iter().zip(wall_forces) {
        let x = positions[w.particle];
        let arm = [w.point[0] - x[0], w.point[1] - x[1], w.point[2] - x[2]];
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] += f[i] * arm[j] / volume;
            }
        }
    }
    s
}
