//! The paper's kinematic and static relations, for users who apply them to DEM data directly:
//! the average strain from contact displacements (best fit, eqn 9; piece-wise, eqn 21) and the
//! mean-field contact forces under a given stress (eqns 13 and 22).

use super::FrameView;
use super::fabric::{LocalFabrics, Mat3, apply};

/// Best-fit average displacement gradient (eqn 9): `ε_ij = (1/V) Σ_c Δ_i (A l)_j`, with `Δ`
/// the displacement of `b` relative to `a` at each contact. Its symmetric part is the strain.
pub fn average_strain(net: &FrameView, a: &Mat3, delta: &[[f64; 3]]) -> Mat3 {
    let mut e = [[0.0; 3]; 3];
    for (c, dl) in net.contacts.iter().zip(delta) {
        let g = apply(a, c.l);
        for i in 0..3 {
            for j in 0..3 {
                e[i][j] += dl[i] * g[j];
            }
        }
    }
    scale(e, 1.0 / net.volume)
}

/// Piece-wise average displacement gradient (eqn 21): the volume average of the particles'
/// own best fits, `ε = (1/(2V)) Σ_a Σ_{c∈a} Δ ⊗ A^a l` (excluded particles left out).
pub fn average_strain_piecewise(net: &FrameView, local: &LocalFabrics, delta: &[[f64; 3]]) -> Mat3 {
    let mut e = [[0.0; 3]; 3];
    for (c, dl) in net.contacts.iter().zip(delta) {
        for p in [c.a(), c.b()] {
            if !local.included[p] {
                continue;
            }
            // Seen from b, both Δ and l change sign: the product does not.
            let g = apply(&local.fabrics[p].a, c.l);
            for i in 0..3 {
                for j in 0..3 {
                    e[i][j] += 0.5 * dl[i] * g[j];
                }
            }
        }
    }
    scale(e, 1.0 / net.volume)
}

/// Mean-field contact forces for a stress (eqn 13): `f = σ · A · l`, the force `b` exerts on
/// `a` in the tension-positive sense.
pub fn mean_field_forces(net: &FrameView, a: &Mat3, sigma: &Mat3) -> Vec<[f64; 3]> {
    net.contacts
        .iter()
        .map(|c| apply(sigma, apply(a, c.l)))
        .collect()
}

/// Mean-field contact forces seen from each end's own region (eqn 22): `(σ A^a l, σ A^b l)`.
pub fn mean_field_forces_local(
    net: &FrameView,
    local: &LocalFabrics,
    sigma: &Mat3,
) -> Vec<([f64; 3], [f64; 3])> {
    net.contacts
        .iter()
        .map(|c| {
            (
                apply(sigma, apply(&local.fabrics[c.a()].a, c.l)),
                apply(sigma, apply(&local.fabrics[c.b()].a, c.l)),
            )
        })
        .collect()
}

fn scale(mut m: Mat3, s: f64) -> Mat3 {
    for row in m.iter_mut() {
        for x in row.iter_mut() {
            *x *= s;
        }
    }
    m
}
