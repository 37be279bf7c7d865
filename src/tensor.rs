//! Fourth-order tensors of the elastic estimates.
//!
//! Two representations, for two jobs:
//! - [`Tensor4`]: all `d⁴` components (81 in 3D, 16 in 2D) in a faer `d² × d²` matrix with row
//!   `d*i + j` and column `d*k + l`, so that `vec(σ) = C · vec(ε)`. This is the tensor as the
//!   paper's sums define it, without symmetrization, and what the JSON report writes out.
//! - [`SymTensor4`]: the minor- and major-symmetric part as a `6 × 6` (`3 × 3` in 2D) symmetric
//!   matrix in an orthonormal basis of symmetric second-order tensors that separates the
//!   volumetric direction from the deviatoric ones (a rotated Mandel basis). Moduli, inversion
//!   and positivity are computed here: in this basis the bulk and shear parts never cancel
//!   against each other, so `G` of a best-fit estimate at `Ks/Kn = 1e-12` keeps its relative
//!   accuracy instead of drowning in the rounding error of `B`.

use crate::cell::Dim;
use faer::{Accum, Mat, Par, Side};
use serde::Serialize;

/// The dimension of the space of symmetric second-order tensors: 6 in 3D, 3 in 2D.
pub fn sym_dim(dim: Dim) -> usize {
    match dim {
        Dim::Three => 6,
        Dim::Two => 3,
    }
}

/// Coordinates of `sym(a ⊗ b)` in the volumetric-deviatoric orthonormal basis.
///
/// 3D basis (in Mandel coordinates `11, 22, 33, √2·23, √2·13, √2·12`):
/// `(1,1,1,0,0,0)/√3`, `(1,-1,0,0,0,0)/√2`, `(1,1,-2,0,0,0)/√6`, then the three shear
/// directions. 2D: `(1,1,0)/√2`, `(1,-1,0)/√2`, `(0,0,1)`. The volumetric coordinate is
/// computed as the dot product `a·b`, so that it is exactly small when `a ⟂ b`.
#[inline]
pub fn vd_coords(dim: Dim, a: [f64; 3], b: [f64; 3], out: &mut [f64]) {
    let s2 = std::f64::consts::SQRT_2;
    match dim {
        Dim::Three => {
            let (p, q, r) = (a[0] * b[0], a[1] * b[1], a[2] * b[2]);
            out[0] = (p + q + r) / 3f64.sqrt();
            out[1] = (p - q) / s2;
            out[2] = (p + q - 2.0 * r) / 6f64.sqrt();
            out[3] = (a[1] * b[2] + a[2] * b[1]) / s2;
            out[4] = (a[0] * b[2] + a[2] * b[0]) / s2;
            out[5] = (a[0] * b[1] + a[1] * b[0]) / s2;
        }
        Dim::Two => {
            let (p, q) = (a[0] * b[0], a[1] * b[1]);
            out[0] = (p + q) / s2;
            out[1] = (p - q) / s2;
            out[2] = (a[0] * b[1] + a[1] * b[0]) / s2;
        }
    }
}

/// The basis change `Q` with `mandel = Q · vd` (columns are the basis tensors in Mandel
/// coordinates).
fn q_matrix(dim: Dim) -> Mat<f64> {
    let m = sym_dim(dim);
    let mut q = Mat::zeros(m, m);
    let s2 = std::f64::consts::SQRT_2;
    match dim {
        Dim::Three => {
            let s3 = 3f64.sqrt();
            let s6 = 6f64.sqrt();
            for i in 0..3 {
                q[(i, 0)] = 1.0 / s3;
            }
            q[(0, 1)] = 1.0 / s2;
            q[(1, 1)] = -1.0 / s2;
            q[(0, 2)] = 1.0 / s6;
            q[(1, 2)] = 1.0 / s6;
            q[(2, 2)] = -2.0 / s6;
            for i in 3..6 {
                q[(i, i)] = 1.0;
            }
        }
        Dim::Two => {
            q[(0, 0)] = 1.0 / s2;
            q[(1, 0)] = 1.0 / s2;
            q[(0, 1)] = 1.0 / s2;
            q[(1, 1)] = -1.0 / s2;
            q[(2, 2)] = 1.0;
        }
    }
    q
}

/// Mandel index pairs: `(i, j, weight)` per Mandel coordinate.
fn mandel_pairs(dim: Dim) -> Vec<(usize, usize, f64)> {
    let s2 = std::f64::consts::SQRT_2;
    match dim {
        Dim::Three => vec![
            (0, 0, 1.0),
            (1, 1, 1.0),
            (2, 2, 1.0),
            (1, 2, s2),
            (0, 2, s2),
            (0, 1, s2),
        ],
        Dim::Two => vec![(0, 0, 1.0), (1, 1, 1.0), (0, 1, s2)],
    }
}

/// A fourth-order tensor with all its components.
#[derive(Debug, Clone, PartialEq)]
pub struct Tensor4 {
    /// 2D or 3D.
    pub dim: Dim,
    /// `d² × d²`: entry `(d*i + j, d*k + l)` is `T_ijkl`.
    pub m: Mat<f64>,
}

/// How far a tensor is from each symmetry, relative to its norm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SymmetryDefects {
    /// `‖T_ijkl - T_jikl‖ / ‖T‖`.
    pub minor_ij: f64,
    /// `‖T_ijkl - T_ijlk‖ / ‖T‖`.
    pub minor_kl: f64,
    /// `‖T_ijkl - T_klij‖ / ‖T‖`.
    pub major: f64,
}

impl Tensor4 {
    /// The zero tensor.
    pub fn zeros(dim: Dim) -> Tensor4 {
        let d = dim.n();
        Tensor4 {
            dim,
            m: Mat::zeros(d * d, d * d),
        }
    }

    /// `T_ijkl`.
    pub fn get(&self, i: usize, j: usize, k: usize, l: usize) -> f64 {
        let d = self.dim.n();
        self.m[(d * i + j, d * k + l)]
    }

    /// Build from a function of the four indices.
    pub fn from_fn(dim: Dim, f: impl Fn(usize, usize, usize, usize) -> f64) -> Tensor4 {
        let d = dim.n();
        Tensor4 {
            dim,
            m: Mat::from_fn(d * d, d * d, |r, c| f(r / d, r % d, c / d, c % d)),
        }
    }

    /// The components in row-major order of `(i, j, k, l)`.
    pub fn components(&self) -> Vec<f64> {
        let d = self.dim.n();
        let mut v = Vec::with_capacity(d * d * d * d);
        for r in 0..d * d {
            for c in 0..d * d {
                v.push(self.m[(r, c)]);
            }
        }
        v
    }

    /// Frobenius norm over all components.
    pub fn norm(&self) -> f64 {
        self.m.norm_l2()
    }

    /// `T` with each component permuted by `p(i,j,k,l)`.
    fn permuted(
        &self,
        p: impl Fn(usize, usize, usize, usize) -> (usize, usize, usize, usize),
    ) -> Tensor4 {
        Tensor4::from_fn(self.dim, |i, j, k, l| {
            let (a, b, c, d) = p(i, j, k, l);
            self.get(a, b, c, d)
        })
    }

    /// The part symmetric in `(ij)` and in `(kl)`.
    pub fn minor_symmetrized(&self) -> Tensor4 {
        Tensor4::from_fn(self.dim, |i, j, k, l| {
            0.25 * (self.get(i, j, k, l)
                + self.get(j, i, k, l)
                + self.get(i, j, l, k)
                + self.get(j, i, l, k))
        })
    }

    /// The part symmetric under `(ij) ↔ (kl)`.
    pub fn major_symmetrized(&self) -> Tensor4 {
        Tensor4::from_fn(self.dim, |i, j, k, l| {
            0.5 * (self.get(i, j, k, l) + self.get(k, l, i, j))
        })
    }

    /// The size of each symmetry defect.
    pub fn symmetry_defects(&self) -> SymmetryDefects {
        let n = self.norm();
        let rel = |t: Tensor4| {
            if n > 0.0 {
                (&self.m - &t.m).norm_l2() / n
            } else {
                0.0
            }
        };
        SymmetryDefects {
            minor_ij: rel(self.permuted(|i, j, k, l| (j, i, k, l))),
            minor_kl: rel(self.permuted(|i, j, k, l| (i, j, l, k))),
            major: rel(self.permuted(|i, j, k, l| (k, l, i, j))),
        }
    }

    /// `T'_ijkl = R_ia R_jb R_kc R_ld T_abcd`.
    pub fn rotated(&self, r: [[f64; 3]; 3]) -> Tensor4 {
        let d = self.dim.n();
        // Kronecker product R ⊗ R acts on vec indices: T' = (R⊗R) T (R⊗R)^T.
        let rr = Mat::from_fn(d * d, d * d, |p, q| r[p / d][q / d] * r[p % d][q % d]);
        let mut tmp = Mat::zeros(d * d, d * d);
        faer::linalg::matmul::matmul(&mut tmp, Accum::Replace, &rr, &self.m, 1.0, Par::Seq);
        let mut out = Mat::zeros(d * d, d * d);
        faer::linalg::matmul::matmul(
            &mut out,
            Accum::Replace,
            &tmp,
            rr.transpose(),
            1.0,
            Par::Seq,
        );
        Tensor4 {
            dim: self.dim,
            m: out,
        }
    }

    /// The Mandel matrix of the minor-symmetrized tensor (`6 × 6`, `3 × 3` in 2D).
    pub fn mandel(&self) -> Mat<f64> {
        let s = self.minor_symmetrized();
        let pairs = mandel_pairs(self.dim);
        Mat::from_fn(pairs.len(), pairs.len(), |p, q| {
            let (i, j, wp) = pairs[p];
            let (k, l, wq) = pairs[q];
            wp * wq * s.get(i, j, k, l)
        })
    }

    /// The symmetric part (minor and major) as a [`SymTensor4`].
    pub fn sym(&self) -> SymTensor4 {
        let m = self.mandel();
        let q = q_matrix(self.dim);
        let vd = q.transpose() * &m * &q;
        SymTensor4::new(self.dim, vd)
    }
}

/// Isotropic moduli: the projection of a stiffness onto isotropic tensors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Isotropic {
    /// Bulk modulus `B` (`p = B tr ε`; 2D: `p = σ_kk/2`).
    pub bulk: f64,
    /// Shear modulus `G`.
    pub shear: f64,
    /// Young's modulus `E` (3D law, or the 2D law for disks).
    pub youngs: f64,
    /// Poisson ratio `ν`.
    pub poisson: f64,
}

impl Isotropic {
    /// `E` and `ν` from `B` and `G` by the law of the dimension. Zero moduli give `E = 0`
    /// and the limit values of `ν` rather than NaN.
    pub fn from_bulk_shear(dim: Dim, bulk: f64, shear: f64) -> Isotropic {
        let (youngs, poisson) = match dim {
            Dim::Three => {
                let den = 3.0 * bulk + shear;
                if den == 0.0 {
                    (0.0, 0.0)
                } else {
                    (
                        9.0 * bulk * shear / den,
                        (3.0 * bulk - 2.0 * shear) / (2.0 * den),
                    )
                }
            }
            Dim::Two => {
                let den = bulk + shear;
                if den == 0.0 {
                    (0.0, 0.0)
                } else {
                    (4.0 * bulk * shear / den, (bulk - shear) / den)
                }
            }
        };
        Isotropic {
            bulk,
            shear,
            youngs,
            poisson,
        }
    }
}

/// What an inversion did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InversionReport {
    /// Condition number of the diagonally scaled matrix (largest over smallest kept
    /// eigenvalue).
    pub condition: f64,
    /// Directions dropped as singular (pseudo-inverse).
    pub dropped: usize,
    /// Directions of infinite compliance taken in the limit (`ks = 0` contacts).
    pub infinite: usize,
    /// `‖X M X - X‖ / ‖X‖` (max norms) of the diagonally scaled matrix `M` and its computed
    /// (pseudo-)inverse `X`: zero up to rounding when the inversion is right.
    pub residual: f64,
}

/// A minor- and major-symmetric fourth-order tensor in the volumetric-deviatoric basis.
#[derive(Debug, Clone, PartialEq)]
pub struct SymTensor4 {
    /// 2D or 3D.
    pub dim: Dim,
    /// Symmetric `6 × 6` (`3 × 3`) matrix; index 0 is the volumetric direction.
    pub vd: Mat<f64>,
}

/// The eigenvalue of a sum of unit directions `Σ û ûᵀ` at or below which an eigen-direction
/// counts as outside their span (finite compliance). Null directions sit at rounding level
/// (about `1e-16` per term); two unit terms at an angle `θ` span a second direction with
/// eigenvalue `1 - cos θ ≈ θ²/2`, so this cutoff resolves terms more than about `1.4e-5` rad
/// apart, whatever the scale of the vectors the terms were built from.
pub const NULL_SPACE_CUTOFF: f64 = 1e-10;

/// Eigenvalues below this fraction of the largest are treated as zero in inversions.
pub const PSEUDO_INVERSE_CUTOFF: f64 = 1e-13;

impl SymTensor4 {
    /// Wrap a matrix, symmetrizing away rounding.
    pub fn new(dim: Dim, vd: Mat<f64>) -> SymTensor4 {
        let m = vd.nrows();
        let vd = Mat::from_fn(m, m, |i, j| 0.5 * (vd[(i, j)] + vd[(j, i)]));
        SymTensor4 { dim, vd }
    }

    /// The zero tensor.
    pub fn zeros(dim: Dim) -> SymTensor4 {
        let m = sym_dim(dim);
        SymTensor4 {
            dim,
            vd: Mat::zeros(m, m),
        }
    }

    /// Add `w · u uᵀ` for a coordinate vector `u` (see [`vd_coords`]).
    #[inline]
    pub fn add_rank1(&mut self, w: f64, u: &[f64]) {
        let m = self.vd.nrows();
        for i in 0..m {
            let wi = w * u[i];
            for j in 0..m {
                self.vd[(i, j)] += wi * u[j];
            }
        }
    }

    /// The Mandel matrix (Cartesian symmetric basis).
    pub fn mandel(&self) -> Mat<f64> {
        let q = q_matrix(self.dim);
        &q * &self.vd * q.transpose()
    }

    /// All components, symmetric.
    pub fn to_tensor4(&self) -> Tensor4 {
        let m = self.mandel();
        let pairs = mandel_pairs(self.dim);
        let index = |i: usize, j: usize| {
            pairs
                .iter()
                .position(|&(a, b, _)| (a, b) == (i.min(j), i.max(j)))
                .unwrap_or(0)
        };
        Tensor4::from_fn(self.dim, |i, j, k, l| {
            let (p, q) = (index(i, j), index(k, l));
            m[(p, q)] / (pairs[p].2 * pairs[q].2)
        })
    }

    /// Isotropic projection: `B` and `G` read off the volumetric entry and the trace of the
    /// deviatoric block, then `E`, `ν`.
    pub fn isotropic(&self) -> Isotropic {
        let m = self.vd.nrows();
        let dev: f64 = (1..m).map(|i| self.vd[(i, i)]).sum();
        let (bulk, shear) = match self.dim {
            // vd_00 = C_iikk/3 = 3B; tr(dev) = 5·2G.
            Dim::Three => (self.vd[(0, 0)] / 3.0, dev / 10.0),
            // vd_00 = C_iikk/2 = 2B; tr(dev) = 2·2G.
            Dim::Two => (self.vd[(0, 0)] / 2.0, dev / 4.0),
        };
        Isotropic::from_bulk_shear(self.dim, bulk, shear)
    }

    /// The isotropic tensor with the same `B` and `G`.
    pub fn isotropic_part(&self) -> SymTensor4 {
        let iso = self.isotropic();
        let m = sym_dim(self.dim);
        let (vol, dev) = match self.dim {
            Dim::Three => (3.0 * iso.bulk, 2.0 * iso.shear),
            Dim::Two => (2.0 * iso.bulk, 2.0 * iso.shear),
        };
        let mut vd = Mat::zeros(m, m);
        vd[(0, 0)] = vol;
        for i in 1..m {
            vd[(i, i)] = dev;
        }
        SymTensor4 { dim: self.dim, vd }
    }

    /// `‖T - iso(T)‖ / ‖T‖` (Frobenius norm in the orthonormal basis): 0 for an isotropic
    /// tensor.
    pub fn anisotropy(&self) -> f64 {
        let n = self.vd.norm_l2();
        if n == 0.0 {
            return 0.0;
        }
        (&self.vd - &self.isotropic_part().vd).norm_l2() / n
    }

    /// Eigenvalues, ascending.
    pub fn eigenvalues(&self) -> Vec<f64> {
        let mut v = self
            .vd
            .self_adjoint_eigenvalues(Side::Lower)
            .unwrap_or_else(|_| vec![f64::NAN; self.vd.nrows()]);
        v.sort_by(f64::total_cmp);
        v
    }

    /// The inverse on the space of symmetric tensors (a stiffness from a flexibility or back),
    /// with a pseudo-inverse for singular directions. The matrix is first scaled by its
    /// diagonal so that volumetric and deviatoric scales that differ by many decades invert
    /// with full relative accuracy.
    pub fn inverse(&self) -> (SymTensor4, InversionReport) {
        self.limit_inverse(None)
    }

    /// The limit of `(self + t·inf)⁻¹` as `t → ∞`: `Z (Zᵀ self Z)⁺ Zᵀ` over the null space `Z`
    /// of `inf`. This is the stiffness of a flexibility some of whose contacts have infinite
    /// compliance (`ks = 0`). `inf` should be a sum of unit directions `û ûᵀ` (as the
    /// assembly writes it): a direction counts as infinite when its eigenvalue is above
    /// [`NULL_SPACE_CUTOFF`], an absolute level that means the same for every term scale.
    pub fn limit_inverse(&self, inf: Option<&SymTensor4>) -> (SymTensor4, InversionReport) {
        let m = self.vd.nrows();
        // Basis Z of the directions in which the compliance is finite.
        let (z, infinite) = match inf {
            Some(t) if t.vd.norm_l2() > 0.0 => {
                let eig = t.vd.self_adjoint_eigen(Side::Lower);
                match eig {
                    Ok(e) => {
                        let vals: Vec<f64> = (0..m).map(|i| e.S()[i]).collect();
                        let keep: Vec<usize> =
                            (0..m).filter(|&i| vals[i] <= NULL_SPACE_CUTOFF).collect();
                        let u = e.U();
                        (
                            Mat::from_fn(m, keep.len(), |r, c| u[(r, keep[c])]),
                            m - keep.len(),
                        )
                    }
                    Err(_) => (Mat::identity(m, m), 0),
                }
            }
            _ => (Mat::identity(m, m), 0),
        };
        let k = z.ncols();
        let reduced = z.transpose() * &self.vd * &z;
        // Diagonal scaling.
        let d: Vec<f64> = (0..k)
            .map(|i| {
                let v = reduced[(i, i)];
                if v > 0.0 { 1.0 / v.sqrt() } else { 1.0 }
            })
            .collect();
        let scaled = Mat::from_fn(k, k, |i, j| d[i] * reduced[(i, j)] * d[j]);
        let mut inv = Mat::<f64>::zeros(k, k);
        let mut dropped = 0;
        let mut condition = f64::INFINITY;
        if k > 0 {
            if let Ok(e) = scaled.self_adjoint_eigen(Side::Lower) {
                let vals: Vec<f64> = (0..k).map(|i| e.S()[i]).collect();
                let top = vals.iter().copied().fold(0.0, |a: f64, b| a.max(b.abs()));
                let u = e.U();
                let mut smallest = f64::INFINITY;
                for (c, &lam) in vals.iter().enumerate() {
                    if top == 0.0 || lam.abs() <= PSEUDO_INVERSE_CUTOFF * top || !lam.is_finite() {
                        dropped += 1;
                        continue;
                    }
                    smallest = smallest.min(lam.abs());
                    for i in 0..k {
                        for j in 0..k {
                            inv[(i, j)] += u[(i, c)] * u[(j, c)] / lam;
                        }
                    }
                }
                condition = if smallest.is_finite() {
                    top / smallest
                } else {
                    f64::INFINITY
                };
            } else {
                dropped = k;
            }
        }
        let residual = {
            let xmx = &inv * &scaled * &inv;
            let top = (0..k)
                .flat_map(|i| (0..k).map(move |j| (i, j)))
                .map(|(i, j)| inv[(i, j)].abs())
                .fold(0.0, f64::max);
            let err = (0..k)
                .flat_map(|i| (0..k).map(move |j| (i, j)))
                .map(|(i, j)| (xmx[(i, j)] - inv[(i, j)]).abs())
                .fold(0.0, f64::max);
            if top > 0.0 { err / top } else { 0.0 }
        };
        let unscaled = Mat::from_fn(k, k, |i, j| d[i] * inv[(i, j)] * d[j]);
        let full = &z * &unscaled * z.transpose();
        (
            SymTensor4::new(self.dim, full),
            InversionReport {
                condition,
                dropped,
                infinite,
                residual,
            },
        )
    }

    /// `self - other`.
    pub fn minus(&self, other: &SymTensor4) -> SymTensor4 {
        SymTensor4 {
            dim: self.dim,
            vd: &self.vd - &other.vd,
        }
    }

    /// Scale every component.
    pub fn scaled(&self, s: f64) -> SymTensor4 {
        SymTensor4 {
            dim: self.dim,
            vd: Mat::from_fn(self.vd.nrows(), self.vd.ncols(), |i, j| s * self.vd[(i, j)]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iso3(b: f64, g: f64) -> Tensor4 {
        let d = |i: usize, j: usize| f64::from(u8::from(i == j));
        Tensor4::from_fn(Dim::Three, |i, j, k, l| {
            (b - 2.0 * g / 3.0) * d(i, j) * d(k, l) + g * (d(i, k) * d(j, l) + d(i, l) * d(j, k))
        })
    }

    #[test]
    fn isotropic_tensor_gives_back_its_moduli() {
        let t = iso3(5.0, 2.0);
        let iso = t.sym().isotropic();
        assert!((iso.bulk - 5.0).abs() < 1e-14);
        assert!((iso.shear - 2.0).abs() < 1e-14);
        assert!((iso.youngs - 9.0 * 5.0 * 2.0 / 17.0).abs() < 1e-13);
        assert!(t.sym().anisotropy() < 1e-15);
    }

    #[test]
    fn inverse_of_isotropic_is_isotropic_compliance() {
        let t = iso3(5.0, 2.0).sym();
        let (inv, rep) = t.inverse();
        assert_eq!(rep.dropped, 0);
        // Compliance: vol entry 1/(3B), dev entries 1/(2G).
        assert!((inv.vd[(0, 0)] - 1.0 / 15.0).abs() < 1e-15);
        assert!((inv.vd[(3, 3)] - 0.25).abs() < 1e-15);
        let back = inv.inverse().0;
        assert!((&back.vd - &t.vd).norm_l2() < 1e-13);
    }

    #[test]
    fn round_trip_through_components() {
        let t = iso3(3.0, 1.0).sym();
        let back = t.to_tensor4().sym();
        assert!((&back.vd - &t.vd).norm_l2() < 1e-14);
        assert!(t.to_tensor4().symmetry_defects().major < 1e-15);
    }
}
