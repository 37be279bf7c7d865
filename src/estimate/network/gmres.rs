//! Restarted GMRES, right-preconditioned, for all strain columns in lockstep: the solve of a
//! non-symmetric stiffness `K` with the factor of its symmetric part as the preconditioner.
//! Plain refinement `x += P(b - K x)` contracts only by the spectral radius of
//! `I - K P`, which the few nearly singular modes of `K_s` keep close to one (60 steps on the
//! LIGGGHTS Hertz fixture); GMRES removes those few eigenvalues in about as many iterations
//! and then converges at the rate of the rest. Each iteration is one block solve with the
//! preconditioner and one block product with `K`, shared by the columns still running, so the
//! factor is read once per iteration whatever the number of columns.

use faer::Mat;

/// Krylov vectors kept per column before a restart.
const RESTART: usize = 40;
/// Restart cycles at most.
const CYCLES: usize = 10;
/// A cycle must cut the worst residual below this share of the previous one.
const STAGNATION: f64 = 0.1;

/// One column's Arnoldi process.
struct Column {
    /// Orthonormal basis `v_0 … v_j` (each `n` long).
    v: Vec<Vec<f64>>,
    /// Preconditioned directions `z_j = P v_j`.
    z: Vec<Vec<f64>>,
    /// Hessenberg columns after the Givens rotations (upper triangular part).
    r: Vec<Vec<f64>>,
    /// Givens rotations `(c, s)`.
    rot: Vec<(f64, f64)>,
    /// Rotated right-hand side `β e_1`.
    g: Vec<f64>,
    /// Whether this column's residual is below the target in this cycle.
    done: bool,
}

/// Solves `K x = b` for every column of `b` to the relative residual `tol`, with `apply(Y)` =
/// `K Y` and `precondition(Y)` ≈ `K⁻¹ Y` (both on blocks of columns), from `x0`. Returns the
/// solution and the iterations used, or the worst relative residual reached when a column
/// does not converge.
pub(super) fn gmres(
    b: &Mat<f64>,
    x0: Mat<f64>,
    tol: f64,
    apply: impl Fn(&Mat<f64>) -> Mat<f64>,
    precondition: impl Fn(&Mat<f64>) -> Mat<f64>,
) -> Result<(Mat<f64>, usize), f64> {
    let (n, m) = (b.nrows(), b.ncols());
    let norms: Vec<f64> = (0..m).map(|c| b.col(c).norm_l2()).collect();
    let mut x = x0;
    let mut iterations = 0;
    let mut previous = f64::INFINITY;
    for _ in 0..CYCLES {
        let r0 = b - apply(&x);
        let worst = worst_relative(&r0, &norms);
        if worst > STAGNATION * previous {
            // A cycle that gained less than a factor of ten will not reach the target in the
            // cycles left at a useful price: say so, so that the caller takes another solver.
            return Err(worst);
        }
        previous = worst;
        let mut cols: Vec<Column> = (0..m).map(|c| start(r0.col(c), norms[c] * tol)).collect();
        if cols.iter().all(|c| c.done) {
            return Ok((x, iterations));
        }
        for _ in 0..RESTART {
            let active: Vec<usize> = (0..m).filter(|&c| !cols[c].done).collect();
            if active.is_empty() {
                break;
            }
            let last = Mat::from_fn(n, active.len(), |i, k| {
                let col = &cols[active[k]];
                col.v[col.v.len() - 1][i]
            });
            let z = precondition(&last);
            let w = apply(&z);
            for (k, &c) in active.iter().enumerate() {
                let zk: Vec<f64> = z.col(k).iter().copied().collect();
                let wk: Vec<f64> = w.col(k).iter().copied().collect();
                arnoldi_step(&mut cols[c], zk, wk, norms[c] * tol);
            }
            iterations += 1;
        }
        for (c, col) in cols.iter().enumerate() {
            let y = back_substitute(col);
            for (yj, zj) in y.iter().zip(&col.z) {
                for (xi, zi) in x.col_mut(c).iter_mut().zip(zj) {
                    *xi += yj * zi;
                }
            }
        }
        if !x.col_iter().all(|c| c.iter().all(|v| v.is_finite())) {
            return Err(f64::INFINITY);
        }
    }
    let worst = worst_relative(&(b - apply(&x)), &norms);
    if worst <= tol {
        Ok((x, iterations))
    } else {
        Err(worst)
    }
}

/// The largest relative residual over the columns (a NaN counts as infinite: `f64::max`
/// would drop it).
fn worst_relative(r: &Mat<f64>, norms: &[f64]) -> f64 {
    (0..r.ncols())
        .map(|c| r.col(c).norm_l2() / norms[c].max(f64::MIN_POSITIVE))
        .map(|w| if w.is_nan() { f64::INFINITY } else { w })
        .fold(0.0, f64::max)
}

/// A column's process started from its residual `r0` (done when it is below `target`).
fn start(r0: faer::ColRef<'_, f64>, target: f64) -> Column {
    let beta = r0.norm_l2();
    // Also true for a NaN residual, which no iteration can mend.
    let done = !(beta > target);
    let v0 = if done {
        vec![0.0; r0.nrows()]
    } else {
        r0.iter().map(|v| v / beta).collect()
    };
    Column {
        v: vec![v0],
        z: Vec::new(),
        r: Vec::new(),
        rot: Vec::new(),
        g: vec![beta],
        done,
    }
}

/// One Arnoldi step of a column: `w = K P v_j` orthogonalised against the basis (modified
/// Gram–Schmidt, twice for the loss of orthogonality near convergence), the new Hessenberg
/// column rotated, the residual estimate `|g_{j+1}|` compared with `target`.
fn arnoldi_step(col: &mut Column, z: Vec<f64>, mut w: Vec<f64>, target: f64) {
    let j = col.v.len() - 1;
    let mut h = vec![0.0; j + 2];
    for _ in 0..2 {
        for (i, vi) in col.v.iter().enumerate() {
            let d: f64 = vi.iter().zip(&w).map(|(a, b)| a * b).sum();
            h[i] += d;
            for (wk, vk) in w.iter_mut().zip(vi) {
                *wk -= d * vk;
            }
        }
    }
    let hn = w.iter().map(|v| v * v).sum::<f64>().sqrt();
    h[j + 1] = hn;
    for (i, &(c, s)) in col.rot.iter().enumerate() {
        let (a, b) = (h[i], h[i + 1]);
        h[i] = c * a + s * b;
        h[i + 1] = -s * a + c * b;
    }
    let (a, b) = (h[j], h[j + 1]);
    let rho = a.hypot(b);
    let (c, s) = if rho > 0.0 {
        (a / rho, b / rho)
    } else {
        (1.0, 0.0)
    };
    h[j] = rho;
    h[j + 1] = 0.0;
    col.rot.push((c, s));
    let gj = col.g[j];
    col.g[j] = c * gj;
    col.g.push(-s * gj);
    h.truncate(j + 1);
    col.r.push(h);
    col.z.push(z);
    let residual = col.g[j + 1].abs();
    if residual <= target || hn == 0.0 || !residual.is_finite() {
        col.done = true;
    } else {
        col.v.push(w.iter().map(|v| v / hn).collect());
    }
}

/// The coefficients `y` of the update `Σ y_j z_j`: `R y = g` by back substitution.
fn back_substitute(col: &Column) -> Vec<f64> {
    let k = col.r.len();
    let mut y = vec![0.0; k];
    for i in (0..k).rev() {
        let mut s = col.g[i];
        for (j, yj) in y.iter().enumerate().take(k).skip(i + 1) {
            s -= col.r[j][i] * yj;
        }
        y[i] = if col.r[i][i] != 0.0 {
            s / col.r[i][i]
        } else {
            0.0
        };
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_non_symmetric_system_with_a_rough_preconditioner() {
        // A = S + N: S symmetric diagonally dominant, N a skew and a lower part; the
        // preconditioner is the inverse diagonal of S only.
        let n = 60;
        let a = Mat::from_fn(n, n, |i, j| {
            let d = i.abs_diff(j);
            match d {
                0 => 4.0 + (i % 5) as f64,
                1 => -1.0 + if i > j { 0.3 } else { -0.3 },
                7 if i > j => 0.2,
                _ => 0.0,
            }
        });
        let b = Mat::from_fn(n, 3, |i, c| ((i * 13 + c * 5) % 9) as f64 - 4.0);
        let apply = |y: &Mat<f64>| &a * y;
        let pre = |y: &Mat<f64>| Mat::from_fn(y.nrows(), y.ncols(), |i, c| y[(i, c)] / a[(i, i)]);
        let (x, it) = gmres(&b, Mat::zeros(n, 3), 1e-13, apply, pre).expect("converges");
        // A preconditioner that is no help at all (the identity) on the same system still
        // converges, in more iterations.
        let (_, plain) =
            gmres(&b, Mat::zeros(n, 3), 1e-13, apply, |y| y.clone()).expect("converges");
        assert!(plain >= it, "{plain} vs {it}");
        let r = &a * &x - &b;
        for c in 0..3 {
            assert!(
                r.col(c).norm_l2() <= 1e-12 * b.col(c).norm_l2(),
                "column {c}"
            );
        }
        assert!(it > 0 && it <= RESTART * CYCLES);
    }
}
