//! The network held between rigid walls: every particle translates and rotates, the pair
//! contacts are the elements of `super::element`, and each sphere–wall contact is a spring
//! (`kn`, `kt`, moment arm `R`) from the sphere's contact point to a rigid plane. Each load
//! case moves one wall rigidly by a given displacement (the others stay); the response gives
//! every wall's force change, and from it the moduli the walls impose (see
//! [`crate::wall::moduli`]): as many load cases as the wall set has (one normal per pair of
//! walls, one per periodic direction along them).
//!
//! At a wall contact with inward normal `n` (from the wall to the centre) the contact point
//! sits at `-R n` from the centre, so its displacement is `u + n × φ` with the arc-length
//! spin `φ = R θ`, and the spring stretches by `Δ = u + n × φ - d` for a wall displaced by
//! `d`. Its energy `½ Δ·K Δ`, `K = kn n⊗n + kt (I - n⊗n)`, gives the `6 × 6` block `Gᵀ K G`
//! and the load `Gᵀ K d`. A flat wall (a plane, a mesh face) adds no geometric (prestress)
//! stiffness: its normal does not turn when the sphere moves, and the force passes through
//! the centre. Where the normal turns with the centre (a mesh edge or vertex, a cylinder:
//! `∂n/∂x = T`, see [`crate::wall::Turn`]) the normal force `f_n n` changes with the
//! centre's displacement relative to the wall by `f_n T (u - d)`, so the translational block
//! gains `-f_n T` (and the load `-f_n T d`) when prestress is on: a spring's `geometric`.

use super::super::FrameView;
use super::Prestress;
use super::assembly::{Assembly, free_dofs};
use super::element::{Layout, contact_element};
use crate::error::{Error, Result};
use faer::Mat;

mod gauge;
use faer::sparse::{SparseColMat, Triplet};
use serde::Serialize;

/// One wall spring as the solve takes it.
#[derive(Debug, Clone, Copy)]
pub struct WallSpring {
    /// The particle.
    pub particle: usize,
    /// Unit normal from the wall to the centre.
    pub normal: [f64; 3],
    /// Normal stiffness.
    pub kn: f64,
    /// Tangential stiffness.
    pub kt: f64,
    /// The spring's wall (its index in the wall list).
    pub wall: usize,
    /// The geometric stiffness `-f_n T` of a contact whose normal turns (prestress on),
    /// acting on the centre's displacement relative to the wall.
    pub geometric: Option<[[f64; 3]; 3]>,
}

impl WallSpring {
    /// The `3 × 3` stiffness of the spring against the centre's translation relative to the
    /// wall: `kn n⊗n + kt (I - n⊗n)` plus the geometric part.
    pub fn translation_block(&self) -> [[f64; 3]; 3] {
        let mut k = wall_matrix(self);
        if let Some(g) = &self.geometric {
            for i in 0..3 {
                for j in 0..3 {
                    k[i][j] += g[i][j];
                }
            }
        }
        k
    }
}

/// One load case: wall `wall` moved rigidly by `displacement`, the other walls held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLoad {
    /// The wall that moves (its index in the wall list).
    pub wall: usize,
    /// Its displacement.
    pub displacement: [f64; 3],
}

impl WallLoad {
    /// Wall `wall` moved by a unit along x, y and z: three loads.
    pub fn unit_axes(wall: usize) -> Vec<WallLoad> {
        (0..3)
            .map(|j| {
                let mut displacement = [0.0; 3];
                displacement[j] = 1.0;
                WallLoad { wall, displacement }
            })
            .collect()
    }
}

/// What the walled solve hands back.
#[derive(Debug, Clone)]
pub struct WalledResponse {
    /// The force change of every wall on the particles per load: `force[l][w][i]` = `ΔF_i`
    /// of wall `w` for load `l` (walls without springs: zero).
    pub force: Vec<Vec<[f64; 3]>>,
    /// The change of the pair contacts' force sum `Σ f ⊗ l` per load (`pair_virial[l][i][k]`).
    pub pair_virial: Vec<[[f64; 3]; 3]>,
    /// What the solve did.
    pub report: WalledReport,
}

/// What the walled solve did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WalledReport {
    /// Unknowns per particle.
    pub dof_per_particle: usize,
    /// Unknowns before reduction.
    pub dof_total: usize,
    /// Rows removed because they carry no stiffness.
    pub dof_empty: usize,
    /// Unknowns pinned as the gauge: one per rigid motion no spring resists (frictionless
    /// walls only).
    pub dof_fixed: usize,
    /// Unknowns solved for.
    pub dof_solved: usize,
    /// Wall springs assembled.
    pub wall_springs: usize,
    /// Wall springs on the walls the loads move.
    pub moving_springs: usize,
    /// Load cases solved.
    pub loads: usize,
    /// The solver's description.
    pub solver: String,
    /// Diagonal shift of the direct solver, if any.
    pub shift: f64,
    /// True relative residuals per load.
    pub residuals: Vec<f64>,
    /// Whether the pair elements carry the prestress terms.
    pub prestress: bool,
}

/// The `3 × 6` (or `3 × 3` without rotations) kinematic block `[I | N]`, `N φ = n × φ`.
fn wall_kinematics(n: [f64; 3], rot: bool) -> Vec<[f64; 3]> {
    // Columns of G: e_x, e_y, e_z for u; n × e_j for φ.
    let mut cols = vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    if rot {
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = 1.0;
            cols.push(crate::vec3::cross(n, e));
        }
    }
    cols
}

/// The wall spring `kn n⊗n + kt (I - n⊗n)`.
fn wall_matrix(s: &WallSpring) -> [[f64; 3]; 3] {
    let mut k = [[0.0; 3]; 3];
    for (i, row) in k.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            let p = s.normal[i] * s.normal[j];
            *v = s.kn * p + s.kt * (f64::from(u8::from(i == j)) - p);
        }
    }
    k
}

fn mat_vec(k: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|j| k[i][j] * v[j]).sum())
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    crate::vec3::dot(a, b)
}

/// The entries `(row, column, value)` on particle unknowns, the diagonal, and the pair
/// elements (kept for their stress rows).
type Blocks = (
    Vec<(usize, usize, f64)>,
    Vec<f64>,
    Vec<super::element::ContactElement>,
);

/// The element blocks: pair elements from [`contact_element`], wall springs from
/// [`wall_kinematics`]; returns the triplets on particle unknowns and the diagonal.
fn elements(
    net: &FrameView,
    radii: &[f64],
    lay: &Layout,
    springs: &[WallSpring],
    prestress: Option<&Prestress>,
) -> Blocks {
    let basis = super::element::basis_tensors(net.dim);
    let per = lay.per;
    let nloc = lay.nloc();
    let mut diag = vec![0.0; net.n_particles * per];
    let mut trip = Vec::new();
    let elems: Vec<_> = (0..net.contacts.len())
        .map(|c| contact_element(net, c, radii, lay, &basis, prestress))
        .collect();
    for (c, e) in elems.iter().enumerate() {
        let k = &net.contacts[c];
        let g = |q: usize| {
            if q < per {
                k.a() * per + q
            } else {
                k.b() * per + q - per
            }
        };
        for p in 0..nloc {
            match &e.spring_diagonal {
                Some(sd) => diag[g(p)] += sd[p],
                None => {
                    for q in 0..nloc {
                        if g(q) == g(p) {
                            diag[g(p)] += e.ke[p * nloc + q];
                        }
                    }
                }
            }
            for q in 0..nloc {
                let v = e.ke[p * nloc + q];
                if v != 0.0 {
                    trip.push((g(p), g(q), v));
                }
            }
        }
    }
    for s in springs {
        let cols = wall_kinematics(s.normal, lay.r == 3);
        let km = wall_matrix(s);
        let geo = s.geometric.unwrap_or([[0.0; 3]; 3]);
        for (p, cp) in cols.iter().enumerate() {
            let kc = mat_vec(&km, *cp);
            for (q, cq) in cols.iter().enumerate() {
                let g = if p < 3 && q < 3 { geo[q][p] } else { 0.0 };
                let v = dot3(*cq, kc) + g;
                if q == p {
                    diag[s.particle * per + p] += v;
                }
                if v != 0.0 {
                    trip.push((s.particle * per + p, s.particle * per + q, v));
                }
            }
        }
    }
    (trip, diag, elems)
}

/// The exact response of a walled network to the `loads` (rigid displacements of one wall
/// each). `springs` are the wall contacts; the pair contacts come from `net` (periodic along
/// the walls' planes, not across them). Needs 3D and at least one load.
#[allow(clippy::too_many_arguments)]
pub fn walled_response(
    net: &FrameView,
    radii: &[f64],
    springs: &[WallSpring],
    loads: &[WallLoad],
    rotations: bool,
    prestress: Option<&Prestress>,
    positions: &[[f64; 3]],
) -> Result<WalledResponse> {
    if loads.is_empty() {
        return Err(Error::Invalid(
            "walls as bodies: no load case (no wall moves)".into(),
        ));
    }
    if net.dim != crate::cell::Dim::Three {
        return Err(Error::Invalid(
            "walls as bodies are implemented for 3D packings only".into(),
        ));
    }
    let tangential = net.ks.iter().any(|k| *k > 0.0) || springs.iter().any(|s| s.kt > 0.0);
    let lay = Layout::new(net.dim, rotations && tangential);
    let per = lay.per;
    let (raw, diag, elems) = elements(net, radii, &lay, springs, prestress);
    let unknowns = Unknowns::of(net, &raw, &diag, &lay, positions, radii)?;
    let rhs = load_columns(springs, loads, &lay, &unknowns.map, unknowns.nfree);
    let asm = unknowns.assembly(raw, diag, rhs, per)?;
    let nfree = asm.nfree;
    let symmetric = !prestress.is_some_and(|p| p.non_symmetric());
    let nl = loads.len();
    let solved = super::direct::solve_assembly(&asm, nl, symmetric, prestress.is_some())?;
    let residuals = super::true_residuals(&asm, &solved.x, nl);
    let q = |g: usize, col: usize| {
        let m = asm.map[g];
        if m == usize::MAX {
            0.0
        } else {
            solved.x[(m, col)]
        }
    };
    let force = wall_force(springs, loads, &lay, &q);
    let pair_virial = pair_virial(net, nl, &lay, &elems, &q);
    let loaded = |s: &&WallSpring| loads.iter().any(|l| l.wall == s.wall);
    Ok(WalledResponse {
        force,
        pair_virial,
        report: WalledReport {
            dof_per_particle: per,
            dof_total: net.n_particles * per,
            dof_empty: asm.dof_empty,
            dof_fixed: asm.dof_fixed,
            dof_solved: nfree,
            wall_springs: springs.len(),
            moving_springs: springs.iter().filter(loaded).count(),
            loads: nl,
            solver: solved.solver,
            shift: solved.shift,
            residuals,
            prestress: prestress.is_some(),
        },
    })
}

/// The unknowns a walled network solves for: each particle's degrees of freedom that carry
/// stiffness, less one pin per rigid motion no spring resists (frictionless walls: the gauge).
struct Unknowns {
    /// Each degree of freedom's unknown, `usize::MAX` for those not solved for.
    map: Vec<usize>,
    nfree: usize,
    /// The pinned degrees of freedom.
    pins: Vec<usize>,
    dof_empty: usize,
}

impl Unknowns {
    fn of(
        net: &FrameView,
        raw: &[(usize, usize, f64)],
        diag: &[f64],
        lay: &Layout,
        positions: &[[f64; 3]],
        radii: &[f64],
    ) -> Result<Unknowns> {
        let n = net.n_particles;
        let free = free_dofs(diag, &vec![false; n], lay, n, false);
        let empty: Vec<bool> = free.map.iter().map(|m| *m == usize::MAX).collect();
        let pins = gauge::rigid_pins(raw, diag, &empty, lay, positions, radii);
        let mut map = free.map;
        for &g in &pins {
            map[g] = usize::MAX;
        }
        let mut nfree = 0;
        for m in map.iter_mut().filter(|m| **m != usize::MAX) {
            *m = nfree;
            nfree += 1;
        }
        if nfree == 0 {
            return Err(Error::Invalid(
                "walls as bodies: no particle carries stiffness (no contacts)".into(),
            ));
        }
        Ok(Unknowns {
            map,
            nfree,
            pins,
            dof_empty: free.dof_empty,
        })
    }

    /// The assembled system on these unknowns, from the triplets `raw` over all degrees of
    /// freedom, with load columns `rhs`.
    fn assembly(
        self,
        raw: Vec<(usize, usize, f64)>,
        diag: Vec<f64>,
        rhs: Mat<f64>,
        per: usize,
    ) -> Result<Assembly> {
        let map = self.map;
        let trip: Vec<Triplet<usize, usize, f64>> = raw
            .iter()
            .filter(|(i, j, _)| map[*i] != usize::MAX && map[*j] != usize::MAX)
            .map(|(i, j, v)| Triplet::new(map[*i], map[*j], *v))
            .collect();
        let kff = SparseColMat::<usize, f64>::try_new_from_triplets(self.nfree, self.nfree, &trip)
            .map_err(|e| Error::Invalid(format!("walled stiffness assembly failed: {e:?}")))?;
        let lower_nnz = trip.iter().filter(|t| t.row >= t.col).count();
        Ok(Assembly {
            kff,
            trip,
            rhs,
            lhs: None,
            kee: Mat::zeros(3, 3),
            diag,
            map,
            nfree: self.nfree,
            dof_empty: self.dof_empty,
            dof_fixed: self.pins.len(),
            boundary_particles: 0,
            gauge: self.pins.first().map(|g| g / per),
            lower_nnz,
        })
    }
}

/// The loads `Gᵀ K d` of each load's wall's springs for its displacement `d`.
fn load_columns(
    springs: &[WallSpring],
    loads: &[WallLoad],
    lay: &Layout,
    map: &[usize],
    nfree: usize,
) -> Mat<f64> {
    let mut rhs = Mat::<f64>::zeros(nfree, loads.len());
    for (j, load) in loads.iter().enumerate() {
        let d = load.displacement;
        for s in springs.iter().filter(|s| s.wall == load.wall) {
            let cols = wall_kinematics(s.normal, lay.r == 3);
            let km = wall_matrix(s);
            let kd = mat_vec(&km, d);
            let gd = s.geometric.map_or([0.0; 3], |g| mat_vec(&g, d));
            for (p, cp) in cols.iter().enumerate() {
                let g = map[s.particle * lay.per + p];
                if g != usize::MAX {
                    rhs[(g, j)] += dot3(*cp, kd) + if p < 3 { gd[p] } else { 0.0 };
                }
            }
        }
    }
    rhs
}

/// `ΔF = -Σ K (G q - d)` over each wall's springs, per load (`d` the wall's displacement in
/// that load: zero but for the loaded wall).
fn wall_force(
    springs: &[WallSpring],
    loads: &[WallLoad],
    lay: &Layout,
    q: &impl Fn(usize, usize) -> f64,
) -> Vec<Vec<[f64; 3]>> {
    let nw = springs.iter().map(|s| s.wall + 1).max().unwrap_or(0);
    let mut out = vec![vec![[0.0; 3]; nw]; loads.len()];
    for s in springs {
        let cols = wall_kinematics(s.normal, lay.r == 3);
        let km = wall_matrix(s);
        for (j, (per_wall, load)) in out.iter_mut().zip(loads).enumerate() {
            let f = &mut per_wall[s.wall];
            let d = if load.wall == s.wall {
                load.displacement
            } else {
                [0.0; 3]
            };
            let mut delta = d.map(|v| -v);
            for (p, cp) in cols.iter().enumerate() {
                let v = q(s.particle * lay.per + p, j);
                for i in 0..3 {
                    delta[i] += cp[i] * v;
                }
            }
            let kd = mat_vec(&km, delta);
            // The geometric part acts on the centre's translation relative to the wall.
            let rel = [0, 1, 2].map(|i| q(s.particle * lay.per + i, j) - d[i]);
            let gd = s.geometric.map_or([0.0; 3], |g| mat_vec(&g, rel));
            for i in 0..3 {
                f[i] -= kd[i] + gd[i];
            }
        }
    }
    out
}

/// The change of the pair force sum from the elements' stress rows (`kfeᵀ` without
/// prestress), back in Cartesian components through the orthonormal strain basis.
fn pair_virial(
    net: &FrameView,
    nl: usize,
    lay: &Layout,
    elems: &[super::element::ContactElement],
    q: &impl Fn(usize, usize) -> f64,
) -> Vec<[[f64; 3]; 3]> {
    let basis = super::element::basis_tensors(net.dim);
    let (m, per, nloc) = (lay.m, lay.per, lay.nloc());
    let mut out = vec![[[0.0; 3]; 3]; nl];
    for (j, o) in out.iter_mut().enumerate() {
        let mut coef = vec![0.0; m];
        for (c, e) in elems.iter().enumerate() {
            let k = &net.contacts[c];
            for p in 0..nloc {
                let g = if p < per {
                    k.a() * per + p
                } else {
                    k.b() * per + p - per
                };
                let v = q(g, j);
                if v == 0.0 {
                    continue;
                }
                for (b, cb) in coef.iter_mut().enumerate() {
                    *cb += match &e.stress_q {
                        Some(sq) => sq[b * nloc + p],
                        None => e.kfe[p * m + b],
                    } * v;
                }
            }
        }
        for (b, t) in basis.iter().enumerate() {
            for i in 0..3 {
                for l in 0..3 {
                    o[i][l] += coef[b] * t[i][l];
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `R(θ) v` by Rodrigues' formula: a finite rotation, independent of the linearised
    /// `θ × v` the element is built on.
    fn rotate(theta: [f64; 3], v: [f64; 3]) -> [f64; 3] {
        let a = crate::vec3::norm(theta);
        if a == 0.0 {
            return v;
        }
        let k = theta.map(|t| t / a);
        let kv = crate::vec3::cross(k, v);
        let kd = dot3(k, v);
        [0, 1, 2].map(|i| v[i] * a.cos() + kv[i] * a.sin() + k[i] * kd * (1.0 - a.cos()))
    }

    /// The spring's energy for a sphere moved by `u` and turned by `θ = φ / R` against a
    /// wall moved by `d`: the contact point's displacement from the finite motion.
    fn energy(s: &WallSpring, radius: f64, q: &[f64; 6], d: [f64; 3]) -> f64 {
        let arm = s.normal.map(|n| -radius * n);
        let theta = [q[3], q[4], q[5]].map(|p| p / radius);
        let moved = rotate(theta, arm);
        let delta = [0, 1, 2].map(|i| q[i] + moved[i] - arm[i] - d[i]);
        0.5 * dot3(delta, mat_vec(&wall_matrix(s), delta))
    }

    #[test]
    fn wall_spring_block_and_load_are_the_energy_s_derivatives() {
        let n = {
            let v = [0.3, -0.5, 0.81];
            let l = crate::vec3::norm(v);
            v.map(|x| x / l)
        };
        let s = WallSpring {
            particle: 0,
            normal: n,
            kn: 1e5,
            kt: 2.9e4,
            wall: 0,
            geometric: None,
        };
        let radius = 0.7;
        let cols = wall_kinematics(n, true);
        let km = wall_matrix(&s);
        let h = 1e-4;
        let zero = [0.0; 6];
        for p in 0..6 {
            for q in 0..6 {
                // Central second difference of the energy at rest.
                let e = |a: f64, b: f64| {
                    let mut x = zero;
                    x[p] += a;
                    x[q] += b;
                    energy(&s, radius, &x, [0.0; 3])
                };
                let fd = (e(h, h) - e(h, -h) - e(-h, h) + e(-h, -h)) / (4.0 * h * h);
                let block = dot3(cols[q], mat_vec(&km, cols[p]));
                assert!(
                    (fd - block).abs() <= 1e-6 * s.kn,
                    "K[{p}][{q}]: finite difference {fd}, element {block}"
                );
            }
            // The load: -∂²E/∂q∂d for each wall direction.
            for j in 0..3 {
                let e = |a: f64, b: f64| {
                    let mut x = zero;
                    x[p] += a;
                    let mut d = [0.0; 3];
                    d[j] += b;
                    energy(&s, radius, &x, d)
                };
                let fd = -(e(h, h) - e(h, -h) - e(-h, h) + e(-h, -h)) / (4.0 * h * h);
                let mut d = [0.0; 3];
                d[j] = 1.0;
                let load = dot3(cols[p], mat_vec(&km, d));
                assert!(
                    (fd - load).abs() <= 1e-6 * s.kn,
                    "load {p} {j}: {fd} vs {load}"
                );
            }
        }
    }
}
