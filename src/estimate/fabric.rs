//! Fabric tensors: the global fabric `F = (1/V) Σ_c l⊗l` and `A = F⁻¹` (eqns 10, 31), and the
//! local fabric of each particle `F^a = (1/(2V^a)) Σ_{c∈a} l⊗l` with `A^a` (eqn 16), under a
//! named policy for particles whose local fabric is singular or ill-conditioned.

use super::Network;
use crate::cell::Dim;
use crate::error::{Error, Result};
use nalgebra::{Matrix3, SymmetricEigen};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A second-order tensor as a plain array (row-major), `[[0.0; 3]; 3]`-padded in 2D.
pub type Mat3 = [[f64; 3]; 3];

/// What to do with a particle whose local fabric cannot be inverted reliably: one with fewer
/// than `d` contacts, or with contacts that (nearly) lie in a plane (on a line in 2D), i.e.
/// whose fabric has a condition number above [`LocalPolicy::condition_limit`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum LocalPolicy {
    /// Pseudo-inverse (the default): the eigen-directions of `F^a` below the condition limit
    /// are dropped, so `A^a l` is the least-norm best fit of the particle's own contacts. A
    /// particle with one contact then sees it with `A^a l = 2V^a l / |l|²`.
    #[default]
    PseudoInverse,
    /// Leave the particle out: its contacts count only from their other end.
    Exclude,
    /// Invert `F^a + λ (tr F^a / d) I` instead.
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
    /// `‖A G A - A‖ / ‖A‖` (max norms) for the matrix `G` actually inverted (`F`, or `F + λ…I`
    /// under [`LocalPolicy::Regularize`]): a Penrose identity, which an inverse and a
    /// pseudo-inverse (directions dropped) both satisfy; zero up to rounding when the inversion
    /// is right, of the order of `condition × 1e-16` when rounding hurts.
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
        c.sort_by(f64::total_cmp);
        ConditionStats {
            count: c.len(),
            median: c.get(c.len() / 2).copied().unwrap_or(0.0),
            max_finite: c
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .fold(0.0, f64::max),
            max_regular,
            max_residual,
        }
    }
}

/// `‖A G A - A‖_max / ‖A‖_max` in the leading `d × d` block.
fn penrose_residual(d: usize, g: &Mat3, a: &Mat3) -> f64 {
    let mul = |x: &Mat3, y: &Mat3| {
        let mut z = [[0.0; 3]; 3];
        for i in 0..d {
            for j in 0..d {
                z[i][j] = (0..d).map(|k| x[i][k] * y[k][j]).sum();
            }
        }
        z
    };
    let aga = mul(&mul(a, g), a);
    let mut num = 0.0f64;
    let mut den = 0.0f64;
    for i in 0..d {
        for j in 0..d {
            num = num.max((aga[i][j] - a[i][j]).abs());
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
}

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

/// Invert a symmetric fabric under `policy`.
pub fn invert(dim: Dim, f: Mat3, policy: LocalPolicy) -> Fabric {
    let d = dim.n();
    let m = Matrix3::from_fn(|i, j| if i < d && j < d { f[i][j] } else { 0.0 });
    let trace: f64 = (0..d).map(|i| f[i][i]).sum();
    if trace == 0.0 || !trace.is_finite() {
        return Fabric {
            f,
            a: [[0.0; 3]; 3],
            eigenvalues: [0.0; 3],
            condition: f64::INFINITY,
            status: LocalStatus::NoContacts,
            residual: 0.0,
        };
    }
    let eig = SymmetricEigen::new(m);
    // The d in-plane eigenpairs: in 2D the padded zero row adds an exact zero eigenvalue whose
    // vector is e_z; drop it.
    // A fixed array, not a Vec: this runs once per particle.
    let mut all = [(0.0, [0.0; 3]); 3];
    let mut n = 0;
    for k in 0..3 {
        let v = eig.eigenvectors.column(k);
        if d == 3 || v[2].abs() < 0.5 {
            all[n] = (eig.eigenvalues[k], [v[0], v[1], v[2]]);
            n += 1;
        }
    }
    all[..n].sort_by(|a, b| a.0.total_cmp(&b.0));
    let pairs = &all[..n.min(d)];
    let top = pairs.iter().map(|p| p.0).fold(0.0, f64::max);
    let low = pairs.first().map_or(0.0, |p| p.0);
    let condition = if low > 0.0 { top / low } else { f64::INFINITY };
    let cutoff = top / LocalPolicy::condition_limit();
    let rank = pairs.iter().filter(|p| p.0 > cutoff * 1e-8).count();
    let status = if rank < d {
        LocalStatus::Singular
    } else if condition > LocalPolicy::condition_limit() {
        LocalStatus::IllConditioned
    } else {
        LocalStatus::Regular
    };
    let shift = match policy {
        LocalPolicy::Regularize(lambda) => lambda * trace / d as f64,
        _ => 0.0,
    };
    let mut a = [[0.0; 3]; 3];
    for (lam, v) in pairs {
        let lam = lam + shift;
        if status != LocalStatus::Regular && shift == 0.0 && lam <= cutoff {
            continue;
        }
        for i in 0..d {
            for j in 0..d {
                a[i][j] += v[i] * v[j] / lam;
            }
        }
    }
    let mut ev = [0.0; 3];
    for (k, p) in pairs.iter().enumerate() {
        ev[k] = p.0;
    }
    // The matrix inverted: the fabric, shifted under regularization.
    let mut g = [[0.0; 3]; 3];
    for i in 0..d {
        for j in 0..d {
            g[i][j] = f[i][j] + if i == j { shift } else { 0.0 };
        }
    }
    let residual = penrose_residual(d, &g, &a);
    Fabric {
        f,
        a,
        eigenvalues: ev,
        condition,
        status,
        residual,
    }
}

/// The global fabric `F = (1/V) Σ_c l⊗l` and its inverse. An error if the contacts do not
/// span the space (no best-fit estimate exists then).
pub fn global(net: &Network) -> Result<Fabric> {
    let fab = invert(
        net.dim,
        outer_sum(net.dim, net.contacts.iter().map(|c| c.l), 1.0 / net.volume),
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

/// For each particle, the indices of its contacts (CSR layout: `offsets[a]..offsets[a+1]`).
pub fn incidence(
    n_particles: usize,
    contacts: &[crate::contact::Contact],
) -> (Vec<usize>, Vec<usize>) {
    let mut count = vec![0usize; n_particles + 1];
    for c in contacts {
        count[c.a + 1] += 1;
        count[c.b + 1] += 1;
    }
    for i in 0..n_particles {
        count[i + 1] += count[i];
    }
    let mut fill = count.clone();
    let mut idx = vec![0usize; count[n_particles]];
    for (k, c) in contacts.iter().enumerate() {
        idx[fill[c.a]] = k;
        fill[c.a] += 1;
        idx[fill[c.b]] = k;
        fill[c.b] += 1;
    }
    (count, idx)
}

/// The local fabric of every particle, eqn 16.
pub fn local(net: &Network, policy: LocalPolicy) -> LocalFabrics {
    let (offsets, idx) = incidence(net.n_particles, net.contacts);
    let fabrics: Vec<Fabric> = (0..net.n_particles)
        .into_par_iter()
        .map(|a| {
            let scale = 1.0 / (2.0 * net.local_volume[a]);
            let l = idx[offsets[a]..offsets[a + 1]]
                .iter()
                .map(|&k| net.contacts[k].l);
            invert(net.dim, outer_sum(net.dim, l, scale), policy)
        })
        .collect();
    let mut counts = LocalCounts::default();
    let included: Vec<bool> = fabrics
        .iter()
        .map(|f| {
            match f.status {
                LocalStatus::Regular => counts.regular += 1,
                LocalStatus::NoContacts => counts.no_contacts += 1,
                LocalStatus::Singular => counts.singular += 1,
                LocalStatus::IllConditioned => counts.ill_conditioned += 1,
            }
            match f.status {
                LocalStatus::Regular => true,
                LocalStatus::NoContacts => false,
                _ => policy != LocalPolicy::Exclude,
            }
        })
        .collect();
    let conditions = ConditionStats::of(&fabrics, &included);
    LocalFabrics {
        fabrics,
        policy,
        included,
        counts,
        conditions,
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
