//! The incremental stiffness of one contact, term by term, from the engines' own update rules
//! (derived in `docs/incremental_stiffness.md`). The engines (LAMMPS `gran/*/history`, LIGGGHTS
//! `tangential history`) store a tangential spring displacement `s`, add the relative tangential
//! displacement of the contact points every step, project `s` onto the new tangent plane and
//! apply `F_t = -k_t(δ) s`; the normal force is `f_n(δ) n`. Linearised about a static state,
//! the generalised forces of a contact change by `-K dq - K_ε ε`, where `K` is the sum of
//! - the spring term `kn n⊗n + ks (I - n⊗n)` on the relative displacement of the contact
//!   points (always on);
//! - (a) the geometric term of the normal force, `f_n dn = (f_n/|l|)(I - n⊗n) dl`;
//! - (b) the geometric terms of the tangential force: the projection of `s` onto the turning
//!   tangent plane (`dF_t ∋ -n (F_t·dl)/|l|`) and the turning of the torque's lever
//!   (`dτ ∋ -ρ dn × F_t`);
//! - (c) the Hertz history term `-s dk_t = F_t (k_t'/k_t) dδ` (`F_t dδ/(2δ)` for `k_t ∝ √δ`);
//! - (d) the engine's moment arms `ρ` (LIGGGHTS `R - δ/2`, LAMMPS `R`), with their change
//!   `dρ` acting on the existing tangential force.
//!
//! With (b) or (c) on, `K` is not symmetric. Rotational unknowns are arc lengths `φ = R θ`
//! (their generalised forces `τ/R`), so every entry of `K` is a stiffness.

use crate::cell::Dim;
use crate::vec3::{cross, dot};
use serde::{Deserialize, Serialize};

/// Whose contact arms (the lever of the tangential force and of the rotations).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum MomentArms {
    /// `|l|` split in proportion to the radii, `ρ_a = |l| R_a/(R_a + R_b)` (for equal spheres
    /// the same as LIGGGHTS).
    #[default]
    Proportional,
    /// LIGGGHTS `surface_model_default.h`: `ρ = R - δ/2`, changing with the overlap.
    Liggghts,
    /// LAMMPS `gran/*/history`: the full radii, fixed.
    Lammps,
}

impl MomentArms {
    /// The arms `(ρ_a, ρ_b)` and their derivatives with respect to `n·dl` (`= -dδ`).
    pub fn of(self, radii: [f64; 2], len: f64, overlap: f64) -> ([f64; 2], [f64; 2]) {
        let [ra, rb] = radii;
        match self {
            MomentArms::Proportional => {
                let s = ra + rb;
                ([len * ra / s, len * rb / s], [ra / s, rb / s])
            }
            MomentArms::Liggghts => ([ra - overlap / 2.0, rb - overlap / 2.0], [0.5, 0.5]),
            MomentArms::Lammps => ([ra, rb], [0.0, 0.0]),
        }
    }

    /// A short name for reports.
    pub fn describe(self) -> &'static str {
        match self {
            MomentArms::Proportional => "|l| split in proportion to the radii",
            MomentArms::Liggghts => "LIGGGHTS R - δ/2",
            MomentArms::Lammps => "LAMMPS full radii",
        }
    }
}

/// Which terms of the incremental stiffness are assembled (each an effect of a scene).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct IncrementalTerms {
    /// (a) `(f_n/|l|)(I - n⊗n)`: the normal force turning with the branch vector.
    pub normal_geometric: bool,
    /// (b) the stored tangential displacement projected onto the turning tangent plane, and
    /// the turning lever of its torque.
    pub tangential_geometric: bool,
    /// (c) `-s dk_t/dδ dδ`: a Hertz tangential stiffness grows with the overlap.
    pub hertz_history: bool,
    /// (d) the contact arms, with their change acting on the existing tangential force.
    pub arms: MomentArms,
}

impl IncrementalTerms {
    /// Whether any term makes the stiffness non-symmetric.
    pub fn non_symmetric(&self) -> bool {
        self.tangential_geometric || self.hertz_history
    }

    /// Whether any term needs the contact forces.
    pub fn uses_forces(&self) -> bool {
        self.normal_geometric || self.tangential_geometric || self.hertz_history
    }

    /// The terms switched on, for `--explain` and the report.
    pub fn describe(&self) -> String {
        let mut v = Vec::new();
        if self.normal_geometric {
            v.push("(a) normal-force geometric term -(f_n/|l|)(I - n n)".to_string());
        }
        if self.tangential_geometric {
            v.push("(b) tangential-force geometric terms (projection of the stored shear displacement, turning lever)".to_string());
        }
        if self.hertz_history {
            v.push("(c) Hertz history term -s dk_t/dδ".to_string());
        }
        v.push(format!("(d) moment arms: {}", self.arms.describe()));
        v.join("; ")
    }
}

/// The state of one contact that the increment is taken at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// Unit normal from `a` to `b`.
    pub n: [f64; 3],
    /// `|l|`, the distance of the centres.
    pub len: f64,
    /// The overlap `δ = R_a + R_b - |l|`.
    pub overlap: f64,
    /// `R_a`, `R_b`.
    pub radii: [f64; 2],
    /// Tangent normal stiffness `df_n/dδ`.
    pub kn: f64,
    /// Tangential stiffness `k_t`.
    pub ks: f64,
    /// Normal force, compressive positive (a tensile force keeps its sign).
    pub normal_force: f64,
    /// Tangential force on `b` (perpendicular to `n`).
    pub tangential_force: [f64; 3],
    /// `(dk_t/dδ)/k_t`: `1/(2δ)` for Hertz-Mindlin, 0 for linear springs.
    pub ks_log_slope: f64,
}

/// The change of one contact's forces for given increments of the unknowns and of the branch
/// vector's affine part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceIncrement {
    /// Change of the force on `b` (the force on `a` changes by its opposite).
    pub force_b: [f64; 3],
    /// Change of the torque on `a`.
    pub torque_a: [f64; 3],
    /// Change of the torque on `b`.
    pub torque_b: [f64; 3],
    /// The change of the branch vector `dl`.
    pub dl: [f64; 3],
}

fn axpy(y: &mut [f64; 3], a: f64, x: [f64; 3]) {
    for (yk, xk) in y.iter_mut().zip(x) {
        *yk += a * xk;
    }
}

/// The linearised change of a contact's forces and torques (see the module docs): `du`,
/// `dtheta` are the translations and rotation angles of `a` and `b`, `dl_affine` the affine
/// part of the branch vector's change (`ε l`).
pub fn force_increment(
    s: &ContactState,
    terms: &IncrementalTerms,
    du: [[f64; 3]; 2],
    dtheta: [[f64; 3]; 2],
    dl_affine: [f64; 3],
) -> ForceIncrement {
    let n = s.n;
    let mut dl = dl_affine;
    axpy(&mut dl, 1.0, du[1]);
    axpy(&mut dl, -1.0, du[0]);
    let ndl = dot(n, dl);
    let mut pdl = dl;
    axpy(&mut pdl, -ndl, n);
    let (rho, drho) = terms.arms.of(s.radii, s.len, s.overlap);
    // Relative tangential displacement of the contact points (b relative to a).
    let mut dt = pdl;
    let rot = [
        rho[0] * dtheta[0][0] + rho[1] * dtheta[1][0],
        rho[0] * dtheta[0][1] + rho[1] * dtheta[1][1],
        rho[0] * dtheta[0][2] + rho[1] * dtheta[1][2],
    ];
    axpy(&mut dt, -1.0, cross(rot, n));
    let t = s.tangential_force;
    // dT: spring, projection of the stored displacement (b), Hertz history (c).
    let mut dtan = [-s.ks * dt[0], -s.ks * dt[1], -s.ks * dt[2]];
    if terms.tangential_geometric {
        axpy(&mut dtan, -dot(t, dl) / s.len, n);
    }
    if terms.hertz_history {
        axpy(&mut dtan, -s.ks_log_slope * ndl, t);
    }
    let mut force_b = dtan;
    axpy(&mut force_b, -s.kn * ndl, n);
    if terms.normal_geometric {
        axpy(&mut force_b, s.normal_force / s.len, pdl);
    }
    // τ_x = -ρ_x n × T: its change by dT, the turning lever dn × T (b) and dρ (d).
    let ndt = cross(n, dtan);
    let mut lever = [0.0; 3];
    if terms.tangential_geometric {
        lever = cross(pdl, t);
        for v in &mut lever {
            *v /= s.len;
        }
    }
    let nt = cross(n, t);
    let torque: [[f64; 3]; 2] = std::array::from_fn(|x| {
        std::array::from_fn(|k| -rho[x] * (ndt[k] + lever[k]) - drho[x] * ndl * nt[k])
    });
    ForceIncrement {
        force_b,
        torque_a: torque[0],
        torque_b: torque[1],
        dl,
    }
}

/// One contact's element matrices, row-major, over the local unknowns
/// `[u_a, φ_a, u_b, φ_b]` (`d` translations and `r` arc-length rotations per particle).
#[derive(Debug, Clone)]
pub struct Element {
    /// Local unknowns (`2 (d + r)`).
    pub nloc: usize,
    /// `K = -∂g/∂q` (`nloc × nloc`).
    pub k: Vec<f64>,
    /// The diagonal of the spring part alone (no force-dependent term): what the empty-row
    /// test looks at.
    pub spring_diagonal: Vec<f64>,
    /// `K_ε = -∂g/∂ε` (`nloc × m`), one column per basis strain.
    pub k_strain: Vec<f64>,
    /// Stress rows `∂(V σ_a)/∂q` (`m × nloc`).
    pub stress_q: Vec<f64>,
    /// `∂(V σ_a)/∂ε_b` at fixed unknowns (`m × m`).
    pub stress_strain: Vec<f64>,
}

/// Which stress the stress rows belong to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StressRate {
    /// `Σ dF ⊗ l`: the increment of the force sum at fixed branch vectors; with prestress, the
    /// rate of the first Piola-Kirchhoff stress (the energy Hessian for a conservative
    /// network).
    ForceSum,
    /// `Σ (dF ⊗ l + F ⊗ dl)`: the rate of the contact virial `Σ f⊗l` over the reference
    /// volume, the Kirchhoff stress rate at zero spin `J(σ̇ + σ tr ε̇)`.
    Virial,
}

/// The element matrices of one contact: the columns of `K` by unit increments of each local
/// unknown, those of `K_ε` by the basis strains `basis` (Cartesian tensors).
pub fn element(
    dim: Dim,
    rotations: bool,
    s: &ContactState,
    terms: &IncrementalTerms,
    l: [f64; 3],
    basis: &[[[f64; 3]; 3]],
    rate: StressRate,
) -> Element {
    let local = LocalUnknowns::new(dim, rotations, s);
    let (nloc, m) = (local.count(), basis.len());
    let stress = StressRows::new(dim, s, l, basis, rate);
    let spring_only = IncrementalTerms {
        arms: terms.arms,
        ..IncrementalTerms::default()
    };
    let mut k = vec![0.0; nloc * nloc];
    let mut spring_diagonal = vec![0.0; nloc];
    let mut stress_q = vec![0.0; m * nloc];
    for q in 0..nloc {
        let (du, dth) = local.unit(q);
        let inc = force_increment(s, terms, du, dth, [0.0; 3]);
        for (p, g) in local.generalized(&inc).into_iter().enumerate() {
            k[p * nloc + q] = -g;
        }
        let base = force_increment(s, &spring_only, du, dth, [0.0; 3]);
        spring_diagonal[q] = -local.generalized(&base)[q];
        for (a, v) in stress.of(&inc).enumerate() {
            stress_q[a * nloc + q] = v;
        }
    }
    let mut k_strain = vec![0.0; nloc * m];
    let mut stress_strain = vec![0.0; m * m];
    let d = dim.n();
    for (b, e) in basis.iter().enumerate() {
        let mut el = [0.0; 3];
        for (i, v) in el.iter_mut().enumerate().take(d) {
            *v = (0..d).map(|j| e[i][j] * l[j]).sum();
        }
        let inc = force_increment(s, terms, [[0.0; 3]; 2], [[0.0; 3]; 2], el);
        for (p, v) in local.generalized(&inc).into_iter().enumerate() {
            k_strain[p * m + b] = -v;
        }
        for (a, v) in stress.of(&inc).enumerate() {
            stress_strain[a * m + b] = v;
        }
    }
    Element {
        nloc,
        k,
        spring_diagonal,
        k_strain,
        stress_q,
        stress_strain,
    }
}

/// The local unknowns of a contact: for each of its two particles `d` displacements and, with
/// rotations, `r` arc lengths (`R θ`; one in 2D, three in 3D).
struct LocalUnknowns<'a> {
    d: usize,
    r: usize,
    s: &'a ContactState,
}

impl<'a> LocalUnknowns<'a> {
    fn new(dim: Dim, rotations: bool, s: &'a ContactState) -> LocalUnknowns<'a> {
        let r = match (rotations, dim) {
            (false, _) => 0,
            (true, Dim::Three) => 3,
            (true, Dim::Two) => 1,
        };
        LocalUnknowns { d: dim.n(), r, s }
    }

    /// Unknowns per particle.
    fn per(&self) -> usize {
        self.d + self.r
    }

    /// Unknowns of the contact.
    fn count(&self) -> usize {
        2 * self.per()
    }

    /// The displacements and rotations of a unit increment of unknown `q`.
    fn unit(&self, q: usize) -> ([[f64; 3]; 2], [[f64; 3]; 2]) {
        let (x, j) = (q / self.per(), q % self.per());
        let mut du = [[0.0; 3]; 2];
        let mut dth = [[0.0; 3]; 2];
        if j < self.d {
            du[x][j] = 1.0;
        } else {
            // In 2D the one rotation turns about z.
            let comp = if self.d == 2 { 2 } else { j - self.d };
            dth[x][comp] = 1.0 / self.s.radii[x];
        }
        (du, dth)
    }

    /// The generalised forces of a force increment on the unknowns (the torques over the
    /// radii, as the unknowns are arc lengths).
    fn generalized(&self, inc: &ForceIncrement) -> Vec<f64> {
        let (d, per) = (self.d, self.per());
        let mut g = vec![0.0; self.count()];
        for x in 0..2 {
            let sign = if x == 0 { -1.0 } else { 1.0 };
            let tq = if x == 0 { inc.torque_a } else { inc.torque_b };
            for j in 0..d {
                g[x * per + j] = sign * inc.force_b[j];
            }
            for j in 0..self.r {
                let comp = if d == 2 { 2 } else { j };
                g[x * per + d + j] = tq[comp] / self.s.radii[x];
            }
        }
        g
    }
}

/// The stress rows of a contact: the increments of `V σ_a` for each basis strain `a`.
struct StressRows<'a> {
    d: usize,
    l: [f64; 3],
    basis: &'a [[[f64; 3]; 3]],
    rate: StressRate,
    /// The contact force on `b`, which the virial rate carries along `dl`.
    f_b: [f64; 3],
}

impl<'a> StressRows<'a> {
    fn new(
        dim: Dim,
        s: &ContactState,
        l: [f64; 3],
        basis: &'a [[[f64; 3]; 3]],
        rate: StressRate,
    ) -> StressRows<'a> {
        let mut f_b = s.tangential_force;
        axpy(&mut f_b, s.normal_force, s.n);
        StressRows {
            d: dim.n(),
            l,
            basis,
            rate,
            f_b,
        }
    }

    /// The stress increments of a force increment, one per basis strain.
    fn of<'b>(&'b self, inc: &'b ForceIncrement) -> impl Iterator<Item = f64> + 'b {
        self.basis.iter().map(move |e| {
            let mut v = 0.0;
            for i in 0..self.d {
                for j in 0..self.d {
                    let mut t = inc.force_b[i] * self.l[j];
                    if self.rate == StressRate::Virial {
                        t += self.f_b[i] * inc.dl[j];
                    }
                    v -= e[i][j] * t;
                }
            }
            v
        })
    }
}
