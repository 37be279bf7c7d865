//! The symmetric part `K_s = (K + Kᵀ)/2` of the assembled stiffness as a lower triangle with
//! every diagonal entry present, and its symbolic analysis, made once per solve: the direct
//! solve factors it (shifted or not) and the mode search factors it at other shifts, all on
//! the same structure. Without the tangential terms of the prestress `K_s` is `K` itself; with
//! them it is the part whose second-order work decides stability, and its factor is the
//! preconditioner of the refinement against the non-symmetric `K`.

use super::assembly::Assembly;
use super::symmetric_factor::{Expect, Symbolic, SymmetricFactor};
use crate::error::{Error, Result};
use faer::sparse::{SparseColMat, Triplet};

/// A pivot below this share of the median diagonal entry counts as zero: well above the
/// rounding of a floppy mode's pivot (about 1e-16 of the largest entries, which exceed the
/// median by the contact count and the stiffness spread), well below the negative eigenvalues
/// of the normal-force term (`f/|l|`, about the overlap over the distance, 1e-6 or more of `kn`
/// on the engines' packings).
const ZERO_PIVOT: f64 = 1e-10;

/// `K_s`, lower triangle, and its analysis.
pub(super) struct SymmetricPart {
    /// The lower triangle (diagonal included, every diagonal entry structurally present).
    pub lower: SparseColMat<usize, f64>,
    /// Its ordering and supernodal structure.
    pub symbolic: Symbolic,
    /// The diagonal of the full stiffness on each solved row (the scale of the shifts
    /// `μ diag(K)`).
    pub row_diag: Vec<f64>,
    /// The median of `row_diag`: the scale of the mode search's shifts and of `zero_pivot`.
    pub median_diag: f64,
    /// The magnitude below which a pivot counts as zero in the inertia: rounding's share of
    /// the median diagonal entry.
    pub zero_pivot: f64,
    /// Where each row's diagonal entry sits among `lower`'s values.
    diag_at: Vec<usize>,
}

impl SymmetricPart {
    /// `K_s` of an assembly.
    pub(super) fn new(asm: &Assembly) -> Result<SymmetricPart> {
        let n = asm.nfree;
        let mut t: Vec<Triplet<usize, usize, f64>> = asm
            .trip
            .iter()
            .map(|e| {
                let v = if e.row == e.col { e.val } else { 0.5 * e.val };
                Triplet::new(e.row.max(e.col), e.row.min(e.col), v)
            })
            .collect();
        // Explicit zeros keep every diagonal entry in the pattern, so that a shifted copy has
        // the same structure as the analysed one.
        t.extend((0..n).map(|i| Triplet::new(i, i, 0.0)));
        let lower = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t)
            .map_err(|e| Error::Invalid(format!("network stiffness assembly failed: {e:?}")))?;
        let symbolic = Symbolic::new(&lower)?;
        let mut row_diag = vec![0.0; n];
        for (g, &i) in asm.map.iter().enumerate() {
            if i != usize::MAX {
                row_diag[i] = asm.diag[g];
            }
        }
        let mut sorted = row_diag.clone();
        sorted.sort_by(f64::total_cmp);
        let median_diag = sorted.get(n / 2).copied().unwrap_or(0.0);
        let zero_pivot = ZERO_PIVOT * median_diag.abs();
        // Rows are sorted within a column, and a lower triangle's first row is the diagonal,
        // which the explicit zeros above made present.
        let diag_at = lower.symbolic().col_ptr()[..n].to_vec();
        Ok(SymmetricPart {
            lower,
            symbolic,
            row_diag,
            median_diag,
            zero_pivot,
            diag_at,
        })
    }

    /// `K_s + diag(add(i))`, same structure.
    pub(super) fn shifted(&self, add: impl Fn(usize) -> f64) -> SparseColMat<usize, f64> {
        let mut a = self.lower.clone();
        let vals = a.val_mut();
        for (i, &k) in self.diag_at.iter().enumerate() {
            vals[k] += add(i);
        }
        a
    }

    /// The factor of `a` (`K_s` or a shifted copy) on this structure: see
    /// [`SymmetricFactor::of`].
    pub(super) fn factor(
        &self,
        a: &SparseColMat<usize, f64>,
        expect: Expect,
    ) -> Result<Option<SymmetricFactor<'_>>> {
        SymmetricFactor::of(&self.symbolic, a, self.zero_pivot, expect)
    }
}
