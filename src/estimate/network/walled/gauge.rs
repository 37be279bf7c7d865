//! The gauge of a walled network: the rigid motions of the whole packing that no spring
//! resists (translations along frictionless planes, the rotation about a frictionless
//! cylinder's axis) make the stiffness singular. Exactly as many unknowns as there are such
//! motions are pinned, each one a motion moves: the load has no part along them, so the
//! solution is the same up to that rigid motion, and no real freedom is taken away (pinning
//! a particle's three translations would also hold it against the walls' own direction).

use super::super::element::Layout;
use faer::{Mat, Side};

/// The unknowns to pin: one per zero-energy rigid motion among the six of the packing
/// (translations, and rotations with the spins `φ = R θ` when the layout has them), found as
/// the null space of the stiffness restricted to them (`raw`: entries on all unknowns;
/// `empty`: unknowns without stiffness, left out of the motions).
pub(super) fn rigid_pins(
    raw: &[(usize, usize, f64)],
    diag: &[f64],
    empty: &[bool],
    lay: &Layout,
    positions: &[[f64; 3]],
    radii: &[f64],
) -> Vec<usize> {
    let (per, ndof) = (lay.per, diag.len());
    let n = ndof / per;
    let modes = candidate_modes(lay, positions, radii, empty, n);
    let k = modes.len();
    // G = Mᵀ K M and B = Mᵀ D M (D the diagonal), both 6 × 6.
    let mut g = Mat::<f64>::zeros(k, k);
    for &(i, j, v) in raw {
        for a in 0..k {
            if modes[a][i] == 0.0 {
                continue;
            }
            for b in 0..k {
                g[(a, b)] += modes[a][i] * v * modes[b][j];
            }
        }
    }
    let b = Mat::<f64>::from_fn(k, k, |x, y| {
        (0..ndof).map(|i| modes[x][i] * diag[i] * modes[y][i]).sum()
    });
    let Ok(l) = b.llt(Side::Lower) else {
        return Vec::new();
    };
    // H = L⁻¹ G L⁻ᵀ: its small eigenvalues are the motions' energies per diagonal energy.
    let li = lower_inverse(l.L());
    let h = &li * &g * li.transpose();
    let hs = Mat::<f64>::from_fn(k, k, |x, y| 0.5 * (h[(x, y)] + h[(y, x)]));
    let Ok(eig) = hs.self_adjoint_eigen(Side::Lower) else {
        return Vec::new();
    };
    let coef = li.transpose() * eig.U();
    let mut zero: Vec<Vec<f64>> = Vec::new();
    for c in 0..k {
        if eig.S()[c].abs() <= 1e-8 {
            zero.push(
                (0..ndof)
                    .map(|i| (0..k).map(|a| modes[a][i] * coef[(a, c)]).sum())
                    .collect(),
            );
        }
    }
    pivots(zero, lay, n)
}

/// The inverse of a small lower-triangular matrix, by forward substitution.
fn lower_inverse(l: faer::MatRef<'_, f64>) -> Mat<f64> {
    let k = l.nrows();
    let mut x = Mat::<f64>::zeros(k, k);
    for c in 0..k {
        for r in c..k {
            let e = if r == c { 1.0 } else { 0.0 };
            let s: f64 = (c..r).map(|m| l[(r, m)] * x[(m, c)]).sum();
            x[(r, c)] = (e - s) / l[(r, r)];
        }
    }
    x
}

/// Unit translations and rotations about the centroid, zero on empty unknowns.
fn candidate_modes(
    lay: &Layout,
    positions: &[[f64; 3]],
    radii: &[f64],
    empty: &[bool],
    n: usize,
) -> Vec<Vec<f64>> {
    let per = lay.per;
    let c: [f64; 3] =
        std::array::from_fn(|k| positions.iter().map(|x| x[k]).sum::<f64>() / n.max(1) as f64);
    let mut out = Vec::with_capacity(6);
    for axis in 0..6 {
        let mut m = vec![0.0; n * per];
        for p in 0..n {
            let r = [0, 1, 2].map(|k| positions[p][k] - c[k]);
            let mut e = [0.0; 3];
            e[axis % 3] = 1.0;
            let (u, spin) = if axis < 3 {
                (e, [0.0; 3])
            } else {
                (crate::vec3::cross(e, r), e.map(|v| v * radii[p]))
            };
            for q in 0..per {
                let v = if q < 3 { u[q] } else { spin[q - 3] };
                if !empty[p * per + q] {
                    m[p * per + q] = v;
                }
            }
        }
        out.push(m);
    }
    out
}

/// One translational unknown per zero mode, by column-pivoted elimination.
fn pivots(mut zero: Vec<Vec<f64>>, lay: &Layout, n: usize) -> Vec<usize> {
    let mut out = Vec::new();
    for a in 0..zero.len() {
        let trans = (0..n).flat_map(|p| (0..3).map(move |q| p * lay.per + q));
        let Some(best) = trans.max_by(|&i, &j| zero[a][i].abs().total_cmp(&zero[a][j].abs()))
        else {
            break;
        };
        let pv = zero[a][best];
        if pv.abs() < 1e-12 {
            continue;
        }
        out.push(best);
        for b in a + 1..zero.len() {
            let f = zero[b][best] / pv;
            let col = zero[a].clone();
            for (x, y) in zero[b].iter_mut().zip(&col) {
                *x -= f * y;
            }
        }
    }
    out
}
