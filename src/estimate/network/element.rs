//! The stiffness of one contact as a finite element: the `nloc × nloc` block `Gᵀ K G` on the
//! unknowns of its two particles (`nloc = 2 · per`, 12 in 3D with rotations), its coupling to
//! the imposed strain and its share of the affine (Voigt) stiffness.
//!
//! `Δ = G q + E ε` with `q = [u_a, φ_a, u_b, φ_b]`; the rotational unknowns are arc lengths
//! `φ = r θ`, not angles, so that every unknown is a length and the element is free of the
//! length scale (an angle unknown makes rotational rows s² smaller than translational ones at
//! scale s, and at s = 1e-9 they fell below the empty-row threshold).

use super::super::FrameView;
use super::Prestress;
use super::incremental::{self, ContactState};
use crate::cell::Dim;
use crate::tensor::{sym_dim, vd_coords};

/// The unknowns per particle and the strain components of a network solve.
#[derive(Debug, Clone, Copy)]
pub(super) struct Layout {
    /// Spatial dimension.
    pub d: usize,
    /// Rotational unknowns per particle (3, 1 in 2D, or 0).
    pub r: usize,
    /// Unknowns per particle, `d + r`.
    pub per: usize,
    /// Independent strain components.
    pub m: usize,
}

impl Layout {
    /// The layout of `dim` with or without rotations.
    pub fn new(dim: Dim, rotations: bool) -> Layout {
        let d = dim.n();
        let r = if rotations {
            if d == 3 { 3 } else { 1 }
        } else {
            0
        };
        Layout {
            d,
            r,
            per: d + r,
            m: sym_dim(dim),
        }
    }

    /// Unknowns of one contact element.
    pub fn nloc(&self) -> usize {
        2 * self.per
    }
}

/// One contact's element matrices.
#[derive(Debug, Clone)]
pub(super) struct ContactElement {
    /// `Gᵀ K G`, `nloc × nloc`, row-major.
    pub ke: Vec<f64>,
    /// `Gᵀ K (E l)`, `nloc × m`, row-major.
    pub kfe: Vec<f64>,
    /// `(E l)ᵀ K (E l)`, `m × m`, row-major.
    pub kee: [f64; 36],
    /// With prestress: the stress rows `∂(V σ)/∂q`, `m × nloc` row-major (without it they are
    /// `kfeᵀ`).
    pub stress_q: Option<Vec<f64>>,
    /// With prestress: the diagonal of the spring part alone, `nloc` (the empty-row test looks
    /// at the stiffness before the force-dependent terms).
    pub spring_diagonal: Option<Vec<f64>>,
}

/// The orthonormal basis tensors of symmetric strain, in Cartesian components.
pub(super) fn basis_tensors(dim: Dim) -> Vec<[[f64; 3]; 3]> {
    let m = sym_dim(dim);
    let mut out = Vec::with_capacity(m);
    // vd_coords(sym(a⊗b)) = Qᵀ mandel: read the basis back from unit pairs e_i ⊗ e_j.
    for k in 0..m {
        let mut t = [[0.0; 3]; 3];
        for i in 0..dim.n() {
            for j in 0..dim.n() {
                let mut a = [0.0; 3];
                let mut b = [0.0; 3];
                a[i] = 1.0;
                b[j] = 1.0;
                let mut u = [0.0; 6];
                vd_coords(dim, a, b, &mut u);
                // For i ≠ j, u is the coordinate of sym(e_i⊗e_j) = (E_ij + E_ji)/2.
                t[i][j] = u[k];
            }
        }
        out.push(t);
    }
    out
}

fn cross_matrix(n: [f64; 3]) -> [[f64; 3]; 3] {
    [[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]]
}

/// The element of contact `c`. With `prestress`, the engine's incremental stiffness with the
/// terms it switches on ([`incremental`]); without, the symmetric spring element.
pub(super) fn contact_element(
    net: &FrameView,
    c: usize,
    radii: &[f64],
    lay: &Layout,
    basis: &[[[f64; 3]; 3]],
    prestress: Option<&Prestress>,
) -> ContactElement {
    match prestress {
        Some(p) => prestressed_element(net, c, radii, lay, basis, p),
        None => spring_element(net, c, radii, lay, basis),
    }
}

/// The element with the force-dependent terms of `p` (see [`incremental::element`]).
fn prestressed_element(
    net: &FrameView,
    c: usize,
    radii: &[f64],
    lay: &Layout,
    basis: &[[[f64; 3]; 3]],
    p: &Prestress,
) -> ContactElement {
    let k = &net.contacts[c];
    let n = k.n();
    // The tangential force on b, cleaned of any normal part the engine's rounding left.
    let tangential = p.tangential.map_or([0.0; 3], |t| {
        let t = t[c];
        let tn = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
        [t[0] - tn * n[0], t[1] - tn * n[1], t[2] - tn * n[2]]
    });
    let state = ContactState {
        n,
        len: k.length(),
        overlap: k.overlap,
        radii: [radii[k.a()], radii[k.b()]],
        kn: net.kn[c],
        ks: net.ks[c],
        normal_force: p.normal[c],
        tangential_force: tangential,
        ks_log_slope: if k.overlap > 0.0 {
            0.5 / k.overlap
        } else {
            0.0
        },
    };
    let e = incremental::element(net.dim, lay.r > 0, &state, &p.terms, k.l, basis, p.rate);
    let mut kee = [0.0; 36];
    kee[..e.stress_strain.len()].copy_from_slice(&e.stress_strain);
    ContactElement {
        ke: e.k,
        kfe: e.k_strain,
        kee,
        stress_q: Some(e.stress_q),
        spring_diagonal: Some(e.spring_diagonal),
    }
}

/// The symmetric spring element `Gᵀ K G` and its strain couplings.
fn spring_element(
    net: &FrameView,
    c: usize,
    radii: &[f64],
    lay: &Layout,
    basis: &[[[f64; 3]; 3]],
) -> ContactElement {
    let (d, m, nloc) = (lay.d, lay.m, lay.nloc());
    let k = &net.contacts[c];
    let nn = k.n();
    let kmat = spring_matrix(d, nn, net.kn[c], net.ks[c]);
    // Contact arms: split |l| in proportion to the radii.
    let len = k.length();
    let (ra, rb) = (radii[k.a()], radii[k.b()]);
    let rho_a = len * ra / (ra + rb);
    let rho_b = len * rb / (ra + rb);
    let g = kinematic_matrix(lay, nn, rho_a / ra, rho_b / rb);
    // KG: d × nloc.
    let mut kg = vec![0.0; d * nloc];
    for i in 0..d {
        for q in 0..nloc {
            kg[i * nloc + q] = (0..d).map(|j| kmat[i][j] * g[j * nloc + q]).sum();
        }
    }
    // Element stiffness Gᵀ K G (nloc × nloc).
    let mut ke = vec![0.0; nloc * nloc];
    for p in 0..nloc {
        for q in 0..nloc {
            ke[p * nloc + q] = (0..d).map(|i| g[i * nloc + p] * kg[i * nloc + q]).sum();
        }
    }
    // Δ per basis strain: E_m l.
    let mut el = [[0.0; 3]; 6];
    for (b, e) in basis.iter().enumerate() {
        for i in 0..d {
            el[b][i] = (0..d).map(|j| e[i][j] * k.l[j]).sum();
        }
    }
    // Coupling Gᵀ K (E l): nloc × m, and K_ee contribution (E l)ᵀ K (E l): m × m.
    let mut kfe = vec![0.0; nloc * m];
    for p in 0..nloc {
        for b in 0..m {
            kfe[p * m + b] = (0..d).map(|i| kg[i * nloc + p] * el[b][i]).sum();
        }
    }
    let mut kee = [0.0; 36];
    for a in 0..m {
        for b in 0..m {
            kee[a * m + b] = (0..d)
                .map(|i| el[a][i] * (0..d).map(|j| kmat[i][j] * el[b][j]).sum::<f64>())
                .sum();
        }
    }
    ContactElement {
        ke,
        kfe,
        kee,
        stress_q: None,
        spring_diagonal: None,
    }
}

/// The contact spring `kn n⊗n + ks (I - n⊗n)` (`d × d` used).
fn spring_matrix(d: usize, nn: [f64; 3], kn: f64, ks: f64) -> [[f64; 3]; 3] {
    let mut kmat = [[0.0; 3]; 3];
    for i in 0..d {
        for j in 0..d {
            let p = nn[i] * nn[j];
            kmat[i][j] = kn * p + ks * (f64::from(u8::from(i == j)) - p);
        }
    }
    kmat
}

/// `G`, `d × nloc` row-major: the relative displacement at the contact from the unknowns of
/// its two particles, with `ta = ρ_a / r_a` and `tb = ρ_b / r_b` for the arc-length spins.
fn kinematic_matrix(lay: &Layout, nn: [f64; 3], ta: f64, tb: f64) -> Vec<f64> {
    let (d, per, nloc) = (lay.d, lay.per, lay.nloc());
    let mut g = vec![0.0; d * nloc];
    for i in 0..d {
        g[i * nloc + i] = -1.0;
        g[i * nloc + per + i] = 1.0;
    }
    if lay.r == 3 {
        let cx = cross_matrix(nn);
        for i in 0..3 {
            for j in 0..3 {
                g[i * nloc + d + j] = ta * cx[i][j];
                g[i * nloc + per + d + j] = tb * cx[i][j];
            }
        }
    } else if lay.r == 1 {
        let t = [-nn[1], nn[0]];
        for i in 0..2 {
            g[i * nloc + d] = -ta * t[i];
            g[i * nloc + per + d] = -tb * t[i];
        }
    }
    g
}
