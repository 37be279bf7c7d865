//! Fabric tensors: the global fabric `F = (1/V) Σ_c l⊗l` and `A = F⁻¹` (eqns 10, 31), and the
//! local fabric of each particle `F^a = (1/(2V^a)) Σ_{c∈a} l⊗l` with `A^a` (eqn 16), under a
//! named policy for particles whose local fabric is singular or ill-conditioned.

use super::FrameView;
use crate::cell::Dim;
use crate::error::{Error, Result};
use nalgebra::{Matrix2, Matrix3, SymmetricEigen};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A second-order tensor as a plain array (row-major), `[[0.0; 3]; 3]`-padded in 2D.
pub type Mat3 = [[f64; 3]; 3];

/// What to do with a particle whose local fabric cannot be inverted reliably: one with fewer
/// than `d` contacts, or with contacts that (nearly) lie in a plane (on a line in 2D), i.e.
/// whose fabric has a condition number above [`LocalPolicy::condition_limit`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum LocalPolicy {
    /// Pseudo-inverse (the default): each eigen-direction of `F^a` enters `A^a` with the
    /// filtered weight `λ / (λ² + μ²)`, `μ = λ_max / condition_limit`: `1/λ` for directions
    /// well above `μ`, zero for null ones, continuous in between (no jump when a fabric
    /// crosses the limit). `A^a l` is then the least-norm best fit of the particle's own
    /// contacts; a particle with one contact sees it with `A^a l = 2V^a l / |l|²`.
    #[default]
    PseudoInverse,
    /// Leave the particle out: its contacts count only from their other end, and in the
    /// paper's piece-wise form its local volume is taken out of `V` (the strain is the average
    /// over the regions that entered).
    Exclude,
    /// Invert `F^a + λ (tr F^a / d) I` instead, for the singular and ill-conditioned fabrics
    /// only (regular ones are inverted as they are).
    Regularize(f64),
}

impl std::str::FromStr for LocalPolicy {
    type Err = Error;
    /// `pinv`, `exclude` or `regularize:LAMBDA` with `LAMBDA > 0`.
    fn from_str(s: &str) -> Result<LocalPolicy> {
        match s {
            "pinv" | "pseudo-inverse" => Ok(LocalPolicy::PseudoInverse),
            "exclude" => Ok(LocalPolicy::Exclude),
            _ => match s.strip_prefix("regularize:").map(str::parse::<f64>) {
                Some(Ok(l)) if l > 0.0 && l.is_finite() => Ok(LocalPolicy::Regularize(l)),
                _ => Err(Error::Invalid(format!(
                    "local fabric policy `{s}`: expected pinv, exclude or regularize:LAMBDA with LAMBDA > 0"
                ))),
            },
        }
    }
}

impl std::fmt::Display for LocalPolicy {
    /// The form [`FromStr`](std::str::FromStr) reads.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LocalPolicy::PseudoInverse => f.write_str("pinv"),
            LocalPolicy::Exclude => f.write_str("exclude"),
            LocalPolicy::Regularize(l) => write!(f, "regularize:{l:e}"),
        }
    }
}

impl LocalPolicy {
    /// Fabrics with a condition number (largest over smallest eigenvalue) above this count as
    /// singular.
    pub fn condition_limit() -> f64 {
        1e8
    }
}

/// Why a local fabric needed the policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum LocalStatus {
    /// Invertible and well conditioned.
    Regular,
    /// No contacts at all (a rattler): contributes nothing under any policy.
    NoContacts,
    /// Rank below `d` (fewer than `d` contacts, or collinear / coplanar ones).
    Singular,
    /// Full rank but condition number above the limit.
    IllConditioned,
    /// A component is not finite (a non-finite branch vector or a zero local volume): left
    /// out under every policy, and reported.
    NonFinite,
}

/// A fabric and its inverse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fabric {
    /// `F`.
    pub f: Mat3,
    /// `A = F⁻¹` (pseudo-inverse where singular).
    pub a: Mat3,
    /// Eigenvalues of `F`, ascending (the `d` in-plane ones in 2D).
    pub eigenvalues: [f64; 3],
    /// Largest over smallest eigenvalue (infinite if singular).
    pub condition: f64,
    /// What the inversion found.
    pub status: LocalStatus,
    /// `‖A G A - Σ w² γ v⊗v‖ / ‖A‖` (max norms) for the matrix `G` actually inverted (`F`, or
    /// `F + λ…I` under [`LocalPolicy::Regularize`]) with eigenpairs `(γ, v)` and the weights
    /// `w` that `A = Σ w v⊗v` gives them: for an exact inverse the Penrose identity
    /// `A G A = A`; zero up to rounding when the eigen-decomposition is right, of the order of
    /// `condition × 1e-16` when rounding hurts.
    pub residual: f64,
}

/// Condition numbers and residuals over the local fabrics that enter an estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct ConditionStats {
    /// Fabrics counted (included, with contacts).
    pub count: usize,
    /// Median condition number (infinite ones, of singular fabrics, count as largest).
    pub median: f64,
    /// Largest finite condition number.
    pub max_finite: f64,
    /// Largest condition number among the regular fabrics (those inverted as they are).
    pub max_regular: f64,
    /// Largest inversion residual (see [`Fabric::residual`]).
    pub max_residual: f64,
}

impl ConditionStats {
    /// The statistics of the fabrics for which `include` holds.
    pub fn of(fabrics: &[Fabric], included: &[bool]) -> ConditionStats {
        let used = || {
            fabrics
                .iter()
                .zip(included)
                .filter(|(f, inc)| **inc && f.status != LocalStatus::NoContacts)
                .map(|(f, _)| f)
        };
        ConditionStats::from_conditions(
            used().map(|f| f.condition).collect(),
            used()
                .filter(|f| f.status == LocalStatus::Regular)
                .map(|f| f.condition)
                .fold(0.0, f64::max),
            used().map(|f| f.residual).fold(0.0, f64::max),
        )
    }

    /// The statistics from the condition numbers of the fabrics used (any order), the largest
    /// among the regular ones and the largest residual.
    pub fn from_conditions(mut c: Vec<f64>, max_regular: f64, max_residual: f64) -> ConditionStats {
        // The median is the element a sort would put at `len / 2`: a selection finds it in
        // linear time (the sort of 10^6 conditions was a serial pass of every analysis).
        let mid = c.len() / 2;
        let median = if c.is_empty() {
            0.0
        } else {
            *c.select_nth_unstable_by(mid, f64::total_cmp).1
        };
        ConditionStats {
            count: c.len(),
            median,
            max_finite: c
                .par_iter()
                .copied()
                .filter(|x| x.is_finite())
                .reduce(|| 0.0, f64::max),
            max_regular,
            max_residual,
        }
    }
}

/// `‖A G A - E‖_max / ‖A‖_max` in the leading `d × d` block, `E` what `A G A` should be
/// (`A` itself for an exact inverse or pseudo-inverse).
/// `g` and `a` are zero outside that block (see [`super::sym3::mul`]).
#[inline(always)]
pub(super) fn penrose_residual(d: usize, g: &Mat3, a: &Mat3, expected: &Mat3) -> f64 {
    let mul = super::sym3::mul;
    let aga = mul(&mul(a, g), a);
    let mut num = 0.0f64;
    let mut den = 0.0f64;
    for i in 0..d {
        for j in 0..d {
            num = num.max((aga[i][j] - expected[i][j]).abs());
            den = den.max(a[i][j].abs());
        }
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// The local fabrics of every particle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LocalFabrics {
    /// Per particle.
    pub fabrics: Vec<Fabric>,
    /// The policy applied.
    pub policy: LocalPolicy,
    /// Whether each particle takes part (false for excluded ones and for those with no contacts).
    pub included: Vec<bool>,
    /// Counts by status: regular, no contacts, singular, ill-conditioned.
    pub counts: LocalCounts,
    /// Condition numbers and residuals of the fabrics that enter the estimate.
    pub conditions: ConditionStats,
    /// The volume the strain is averaged over: `V` less the local volumes of the particles
    /// the policy excluded (see [`used_volume`]).
    pub volume: f64,
}

/// How many local fabrics fell in each class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub struct LocalCounts {
    /// Regular.
    pub regular: usize,
    /// No contacts.
    pub no_contacts: usize,
    /// Singular.
    pub singular: usize,
    /// Ill-conditioned.
    pub ill_conditioned: usize,
    /// Not finite.
    pub non_finite: usize,
}

impl LocalCounts {
    /// Count one fabric of class `status`.
    pub fn add(&mut self, status: LocalStatus) {
        match status {
            LocalStatus::Regular => self.regular += 1,
            LocalStatus::NoContacts => self.no_contacts += 1,
            LocalStatus::Singular => self.singular += 1,
            LocalStatus::IllConditioned => self.ill_conditioned += 1,
            LocalStatus::NonFinite => self.non_finite += 1,
        }
    }

    /// The counts of two sets of fabrics together.
    pub fn merged(self, o: LocalCounts) -> LocalCounts {
        LocalCounts {
            regular: self.regular + o.regular,
            no_contacts: self.no_contacts + o.no_contacts,
            singular: self.singular + o.singular,
            ill_conditioned: self.ill_conditioned + o.ill_conditioned,
            non_finite: self.non_finite + o.non_finite,
        }
    }
}

impl LocalPolicy {
    /// Whether a fabric of class `status` enters the estimate under this policy.
    pub fn includes(&self, status: LocalStatus) -> bool {
        match status {
            LocalStatus::Regular => true,
            LocalStatus::NoContacts | LocalStatus::NonFinite => false,
            LocalStatus::Singular | LocalStatus::IllConditioned => *self != LocalPolicy::Exclude,
        }
    }

    /// Whether a fabric of class `status` is left out by this policy (not for want of
    /// contacts): its region's volume is then taken out of `V` (see [`LocalFabrics::volume`]).
    pub fn excludes(&self, status: LocalStatus) -> bool {
        *self == LocalPolicy::Exclude
            && matches!(status, LocalStatus::Singular | LocalStatus::IllConditioned)
    }
}

/// The volume the piece-wise strain is averaged over: `V` less the regions the policy left
/// out, which would otherwise count as unstrained and bias the estimate stiff. `V` itself if
/// nothing would be left.
pub fn used_volume(total: f64, excluded: f64) -> f64 {
    let v = total - excluded;
    if v > 0.0 { v } else { total }
}

#[inline(always)]
pub(crate) fn outer_sum(dim: Dim, l: impl IntoIterator<Item = [f64; 3]>, scale: f64) -> Mat3 {
    let d = dim.n();
    let mut f = [[0.0; 3]; 3];
    for v in l {
        for i in 0..d {
            for j in 0..d {
                f[i][j] += v[i] * v[j];
            }
        }
    }
    for row in f.iter_mut() {
        for x in row.iter_mut() {
            *x *= scale;
        }
    }
    f
}

/// The `d` eigenpairs of the leading `d × d` block of `f`, ascending, vectors padded to 3D.
/// In 2D the block is decomposed on its own: a padded 3 × 3 has an extra exact zero whose
/// eigenvector can mix with the in-plane null direction of a singular fabric.
fn eigenpairs(dim: Dim, f: &Mat3) -> [(f64, [f64; 3]); 3] {
    let mut all = [(0.0, [0.0; 3]); 3];
    match dim {
        Dim::Three => {
            let eig = SymmetricEigen::new(Matrix3::from_fn(|i, j| f[i][j]));
            for (k, p) in all.iter_mut().enumerate() {
                let v = eig.eigenvectors.column(k);
                *p = (eig.eigenvalues[k], [v[0], v[1], v[2]]);
            }
        }
        Dim::Two => {
            let eig = SymmetricEigen::new(Matrix2::from_fn(|i, j| f[i][j]));
            for (k, p) in all.iter_mut().take(2).enumerate() {
                let v = eig.eigenvectors.column(k);
                *p = (eig.eigenvalues[k], [v[0], v[1], 0.0]);
            }
        }
    }
    all[..dim.n()].sort_by(|a, b| a.0.total_cmp(&b.0));
    all
}

/// The weight `1/λ` of an eigen-direction in the inverse, as the policy and the fabric's class
/// set it. Under [`LocalPolicy::PseudoInverse`] it is the filter `λ / (λ² + μ²)` with
/// `μ = top / condition_limit` for every fabric: equal to `1/λ` to `(λ/μ)⁻²` for well
/// conditioned directions, zero for null ones, and continuous in between, so that a fabric
/// crossing the limit does not make the estimate jump.
fn inverse_weight(lam: f64, mu: f64, shift: f64, policy: LocalPolicy) -> f64 {
    match policy {
        LocalPolicy::PseudoInverse if lam > 0.0 => lam / (lam * lam + mu * mu),
        LocalPolicy::PseudoInverse => 0.0,
        _ if lam + shift > 0.0 => 1.0 / (lam + shift),
        _ => 0.0,
    }
}

/// Invert a symmetric fabric under `policy`.
pub fn invert(dim: Dim, f: Mat3, policy: LocalPolicy) -> Fabric {
    let d = dim.n();
    let trace: f64 = (0..d).map(|i| f[i][i]).sum();
    let finite = f.iter().flatten().all(|x| x.is_finite());
    if trace == 0.0 || !finite {
        return Fabric {
            f,
            a: [[0.0; 3]; 3],
            eigenvalues: [0.0; 3],
            condition: f64::INFINITY,
            status: if finite {
                LocalStatus::NoContacts
            } else {
                LocalStatus::NonFinite
            },
            residual: 0.0,
        };
    }
    let all = eigenpairs(dim, &f);
    let pairs = &all[..d];
    let top = pairs.iter().map(|p| p.0).fold(0.0, f64::max);
    let low = pairs[0].0;
    let condition = if low > 0.0 { top / low } else { f64::INFINITY };
    let mu = top / LocalPolicy::condition_limit();
    let rank = pairs.iter().filter(|p| p.0 > mu * 1e-8).count();
    let status = if rank < d {
        LocalStatus::Singular
    } else if condition > LocalPolicy::condition_limit() {
        LocalStatus::IllConditioned
    } else {
        LocalStatus::Regular
    };
    // Only the fabrics the policy is for are shifted; regular ones are inverted as they are.
    let shift = match policy {
        LocalPolicy::Regularize(lambda) if status != LocalStatus::Regular => {
            lambda * trace / d as f64
        }
        _ => 0.0,
    };
    // `a = Σ w v⊗v` over the eigenpairs of `g = F + shift I`; the Penrose-type check below
    // compares `a g a` with `Σ w² (λ + shift) v⊗v`, which is `a` itself wherever `w` is the
    // exact inverse `1/(λ + shift)`, and stays at rounding level for the filtered weights.
    let mut a = [[0.0; 3]; 3];
    let mut aga = [[0.0; 3]; 3];
    let mut g = f;
    for i in 0..d {
        g[i][i] += shift;
    }
    for (lam, v) in pairs {
        let w = inverse_weight(*lam, mu, shift, policy);
        let w2g = w * w * (lam + shift);
        for i in 0..d {
            for j in 0..d {
                a[i][j] += v[i] * v[j] * w;
                aga[i][j] += v[i] * v[j] * w2g;
            }
        }
    }
    let mut ev = [0.0; 3];
    for (k, p) in pairs.iter().enumerate() {
        ev[k] = p.0;
    }
    let residual = penrose_residual(d, &g, &a, &aga);
    Fabric {
        f,
        a,
        eigenvalues: ev,
        condition,
        status,
        residual,
    }
}

/// [`invert`] for the fabrics whose eigenvalues and eigenvectors are not kept (the streamed
/// piece-wise sum): clearly regular fabrics are inverted in closed form (`super::regular`),
/// the others as by [`invert`]. `A` is the same to rounding (about the condition number times
/// 1e-16); the condition number is the closed form's: to rounding where the eigenvalues are
/// separated, to about 1e-8 times itself (at most 1e-4 relative below the closed form's limit)
/// where the smallest two (nearly) coincide (see [`super::sym3::eigenvalues`]).
pub fn invert_fast(dim: Dim, f: Mat3, policy: LocalPolicy) -> Fabric {
    let d = dim.n();
    let trace: f64 = (0..d).map(|i| f[i][i]).sum();
    let finite = f.iter().flatten().all(|x| x.is_finite());
    if trace != 0.0
        && finite
        && let Some(fab) = super::regular::invert_regular(dim, f, policy)
    {
        return fab;
    }
    invert(dim, f, policy)
}

/// The global fabric `F = (1/V) Σ_c l⊗l` and its inverse. An error if the contacts do not
/// span the space (no best-fit estimate exists then).
pub fn global(net: &FrameView) -> Result<Fabric> {
    // On every core in fixed chunks (`crate::chunked`): a serial loop's sum within a chunk.
    let d = net.dim.n();
    let sum = crate::chunked::reduce(
        net.contacts,
        || [[0.0; 3]; 3],
        |mut f, c| {
            for i in 0..d {
                for j in 0..d {
                    f[i][j] += c.l[i] * c.l[j];
                }
            }
            f
        },
        |mut a, b| {
            for (x, y) in a.iter_mut().flatten().zip(b.iter().flatten()) {
                *x += y;
            }
            a
        },
    );
    let scale = 1.0 / net.volume;
    let fab = invert(
        net.dim,
        sum.map(|row| row.map(|x| x * scale)),
        LocalPolicy::PseudoInverse,
    );
    match fab.status {
        LocalStatus::NoContacts => Err(Error::Invalid(
            "the packing has no contacts: the fabric is zero".into(),
        )),
        LocalStatus::Singular => Err(Error::Invalid(format!(
            "the contact normals do not span the space (fabric eigenvalues {:?}): the best-fit estimate does not exist",
            &fab.eigenvalues[..net.dim.n()]
        ))),
        _ => Ok(fab),
    }
}

/// The local fabric of every particle, eqn 16.
pub fn local(net: &FrameView, policy: LocalPolicy) -> LocalFabrics {
    let incidence = super::incidence::Incidence::new(net.n_particles, net.contacts);
    let fabrics: Vec<Fabric> = (0..net.n_particles)
        .into_par_iter()
        .map_init(Vec::new, |l, a| {
            let scale = 1.0 / (2.0 * net.local_volume[a]);
            l.clear();
            incidence.for_each(a, net.contacts, |k| l.push(net.contacts[k].l));
            invert(
                net.dim,
                outer_sum(net.dim, l.iter().copied(), scale),
                policy,
            )
        })
        .collect();
    let mut counts = LocalCounts::default();
    let mut excluded = 0.0;
    let included: Vec<bool> = fabrics
        .iter()
        .zip(net.local_volume)
        .map(|(f, v)| {
            counts.add(f.status);
            if policy.excludes(f.status) {
                excluded += v;
            }
            policy.includes(f.status)
        })
        .collect();
    let conditions = ConditionStats::of(&fabrics, &included);
    LocalFabrics {
        fabrics,
        policy,
        included,
        counts,
        conditions,
        volume: used_volume(net.volume, excluded),
    }
}

/// `A · v`.
pub fn apply(a: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}
