//! The global system from the contact elements: the diagonal (to find the rows that carry no
//! stiffness), the fixed rows (affine boundary particles, the translation gauge), the map from
//! particle unknowns to solved unknowns, the sparse `K_ff`, the right-hand sides `K_fe` and
//! the affine `K_ee`.

use super::super::FrameView;
use super::element::{ContactElement, Layout, contact_element};
use crate::error::{Error, Result};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Mat, Par};
use rayon::prelude::*;

/// The assembled system of a network solve.
pub(super) struct Assembly {
    /// `K_ff` on the solved unknowns, both triangles.
    pub kff: SparseColMat<usize, f64>,
    /// The triplets `kff` was built from, in assembly order.
    pub trip: Vec<Triplet<usize, usize, f64>>,
    /// The right-hand sides: the rows of `K_fe` of the solved unknowns, `nfree × m`.
    pub rhs: Mat<f64>,
    /// With prestress: the stress rows `∂(Vσ)/∂q` of the solved unknowns, transposed
    /// (`nfree × m`); without, they are `rhs`.
    pub lhs: Option<Mat<f64>>,
    /// `K_ee`, `m × m`.
    pub kee: Mat<f64>,
    /// The diagonal of the full stiffness, per particle unknown.
    pub diag: Vec<f64>,
    /// Solved index per particle unknown, `usize::MAX` if removed or fixed.
    pub map: Vec<usize>,
    /// Number of solved unknowns.
    pub nfree: usize,
    /// Rows removed because they carry no stiffness.
    pub dof_empty: usize,
    /// Rows fixed (boundary and gauge) that carry stiffness.
    pub dof_fixed: usize,
    /// Particles held affine.
    pub boundary_particles: usize,
    /// The particle whose translations fix the gauge, if one was pinned.
    pub gauge: Option<usize>,
    /// Nonzeros of the lower triangle and diagonal of `kff`.
    pub lower_nnz: usize,
}

/// Which particle unknowns are solved for.
pub(super) struct FreeDofs {
    /// Solved index per particle unknown, `usize::MAX` if removed or fixed.
    pub map: Vec<usize>,
    /// Number of solved unknowns.
    pub nfree: usize,
    /// Rows removed because they carry no stiffness.
    pub dof_empty: usize,
    /// Rows fixed (boundary and gauge) that carry stiffness.
    pub dof_fixed: usize,
    /// Particles held affine.
    pub boundary_particles: usize,
    /// The particle whose translations fix the gauge, if one was pinned.
    pub gauge: Option<usize>,
}

/// Builds the elements of every contact (in parallel) and assembles them.
pub(super) fn assemble(
    net: &FrameView,
    radii: &[f64],
    boundary: &[bool],
    lay: &Layout,
    basis: &[[[f64; 3]; 3]],
    prestress: Option<&super::Prestress>,
) -> Result<Assembly> {
    let elems: Vec<ContactElement> = (0..net.contacts.len())
        .into_par_iter()
        .map(|c| contact_element(net, c, radii, lay, basis, prestress))
        .collect();
    let ndof = net.n_particles * lay.per;
    let (diag, kfe, kee) = accumulate_dense(net, lay, &elems, ndof);
    let free = free_dofs(&diag, boundary, lay, net.n_particles, true);
    let trip = sparse_triplets(net, lay, &elems, &free.map);
    let kff = SparseColMat::<usize, f64>::try_new_from_triplets(free.nfree, free.nfree, &trip)
        .map_err(|e| Error::Invalid(format!("network stiffness assembly failed: {e:?}")))?;
    // The right-hand sides: the rows of K_fe of the unknowns.
    let mut rhs = Mat::<f64>::zeros(free.nfree, lay.m);
    for g in 0..ndof {
        if free.map[g] != usize::MAX {
            for b in 0..lay.m {
                rhs[(free.map[g], b)] = kfe[(g, b)];
            }
        }
    }
    let lower_nnz = trip.iter().filter(|t| t.row >= t.col).count();
    let lhs = stress_rows(net, lay, &elems, &free.map, free.nfree);
    Ok(Assembly {
        kff,
        trip,
        rhs,
        lhs,
        kee,
        diag,
        map: free.map,
        nfree: free.nfree,
        dof_empty: free.dof_empty,
        dof_fixed: free.dof_fixed,
        boundary_particles: free.boundary_particles,
        gauge: free.gauge,
        lower_nnz,
    })
}

/// Global unknown of local index `q` of contact `c`.
fn gdof(net: &FrameView, per: usize, c: usize, q: usize) -> usize {
    let k = &net.contacts[c];
    let p = if q < per { k.a() } else { k.b() };
    p * per + q % per
}

/// The diagonal, `K_fe` (dense, `ndof × m`) and `K_ee`.
fn accumulate_dense(
    net: &FrameView,
    lay: &Layout,
    elems: &[ContactElement],
    ndof: usize,
) -> (Vec<f64>, Mat<f64>, Mat<f64>) {
    let (m, nloc) = (lay.m, lay.nloc());
    let mut diag = vec![0.0; ndof];
    let mut kfe = Mat::<f64>::zeros(ndof, m);
    let mut kee = Mat::<f64>::zeros(m, m);
    for (c, e) in elems.iter().enumerate() {
        for p in 0..nloc {
            let gp = gdof(net, lay.per, c, p);
            match &e.spring_diagonal {
                Some(sd) => diag[gp] += sd[p],
                None => {
                    for q in 0..nloc {
                        if gdof(net, lay.per, c, q) == gp {
                            diag[gp] += e.ke[p * nloc + q];
                        }
                    }
                }
            }
            for b in 0..m {
                kfe[(gp, b)] += e.kfe[p * m + b];
            }
        }
        for a in 0..m {
            for b in 0..m {
                kee[(a, b)] += e.kee[a * m + b];
            }
        }
    }
    (diag, kfe, kee)
}

/// Fixed rows: boundary particles (all their unknowns), and, with `gauge`, one particle's
/// translations as the gauge when no particle is held; empty rows: those whose diagonal is
/// negligible.
pub(super) fn free_dofs(
    diag: &[f64],
    boundary: &[bool],
    lay: &Layout,
    n: usize,
    gauge: bool,
) -> FreeDofs {
    let (d, per) = (lay.d, lay.per);
    let ndof = diag.len();
    let scale_diag = diag.iter().copied().fold(0.0, f64::max);
    let mut fixed = vec![false; ndof];
    let mut boundary_particles = 0;
    for (p, b) in boundary.iter().enumerate() {
        if *b {
            boundary_particles += 1;
            for q in 0..per {
                fixed[p * per + q] = true;
            }
        }
    }
    let empty: Vec<bool> = diag.iter().map(|v| *v <= 1e-14 * scale_diag).collect();
    let pin = gauge;
    let mut gauge = None;
    if pin && boundary_particles == 0 {
        // Pin the translations of the best-connected particle.
        if let Some(p) = (0..n).max_by(|&a, &b| diag[a * per].total_cmp(&diag[b * per]))
            && !empty[p * per]
        {
            gauge = Some(p);
            for q in 0..d {
                fixed[p * per + q] = true;
            }
        }
    }
    let mut map = vec![usize::MAX; ndof];
    let mut nfree = 0;
    for i in 0..ndof {
        if !empty[i] && !fixed[i] {
            map[i] = nfree;
            nfree += 1;
        }
    }
    FreeDofs {
        map,
        nfree,
        dof_empty: empty.iter().filter(|e| **e).count(),
        dof_fixed: (0..ndof).filter(|&i| fixed[i] && !empty[i]).count(),
        boundary_particles,
        gauge,
    }
}

/// The nonzero triplets of `K_ff` on the solved unknowns, both triangles.
fn sparse_triplets(
    net: &FrameView,
    lay: &Layout,
    elems: &[ContactElement],
    map: &[usize],
) -> Vec<Triplet<usize, usize, f64>> {
    let nloc = lay.nloc();
    let mut trip = Vec::with_capacity(elems.len() * nloc * nloc);
    for (c, e) in elems.iter().enumerate() {
        for p in 0..nloc {
            let gp = map[gdof(net, lay.per, c, p)];
            if gp == usize::MAX {
                continue;
            }
            for q in 0..nloc {
                let gq = map[gdof(net, lay.per, c, q)];
                if gq == usize::MAX {
                    continue;
                }
                let v = e.ke[p * nloc + q];
                if v != 0.0 {
                    trip.push(Triplet::new(gp, gq, v));
                }
            }
        }
    }
    trip
}

/// The stress rows of the solved unknowns (transposed, `nfree × m`), when the elements carry
/// their own (prestress makes them differ from `K_fe`).
fn stress_rows(
    net: &FrameView,
    lay: &Layout,
    elems: &[ContactElement],
    map: &[usize],
    nfree: usize,
) -> Option<Mat<f64>> {
    if elems.iter().all(|e| e.stress_q.is_none()) {
        return None;
    }
    let (m, nloc) = (lay.m, lay.nloc());
    let mut lhs = Mat::<f64>::zeros(nfree, m);
    for (c, e) in elems.iter().enumerate() {
        let Some(sq) = &e.stress_q else { continue };
        for q in 0..nloc {
            let g = map[gdof(net, lay.per, c, q)];
            if g != usize::MAX {
                for a in 0..m {
                    lhs[(g, a)] += sq[a * nloc + q];
                }
            }
        }
    }
    Some(lhs)
}

impl Assembly {
    /// `K_ff y` for every column of `y`.
    pub fn product(&self, y: &Mat<f64>) -> Mat<f64> {
        let mut out = Mat::<f64>::zeros(self.nfree, y.ncols());
        faer::sparse::linalg::matmul::sparse_dense_matmul(
            out.as_mut(),
            Accum::Replace,
            self.kff.as_ref(),
            y.as_ref(),
            1.0,
            Par::Seq,
        );
        out
    }

    /// `(K_ff + μ diag(K)) x` for one column `x`.
    pub fn apply_shifted(&self, x: &Mat<f64>, mu: f64) -> Mat<f64> {
        let mut out = self.product(x);
        if mu > 0.0 {
            for g in 0..self.map.len() {
                if self.map[g] != usize::MAX {
                    out[(self.map[g], 0)] += mu * self.diag[g] * x[(self.map[g], 0)];
                }
            }
        }
        out
    }
}
