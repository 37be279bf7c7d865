//! Random particle groups (Sec. 7.1 of the paper) and the estimates from a set of groups alone
//! (Sec. 5.4): a group is a centre particle with `N^a` equal neighbours touching it, at random
//! non-overlapping positions, isotropic in orientation. A set of groups stands for a packing
//! without building one: each group is one particle's local region, of volume
//! `V^a = v^a (1 + e)` from a given void ratio `e`.
//!
//! How the groups are drawn (equal radii `r`, neighbour centres at `2r u_k` with unit `u_k`;
//! two neighbours do not overlap iff `u_j · u_k <= 1/2`, i.e. they are at least 60° apart):
//! - 2D, exactly uniform over the allowed configurations: the `N^a` angular gaps are
//!   `60° + x_k` with the excesses `x_k` uniform on the simplex `Σ x_k = 360° - 60° N^a`
//!   (a flat Dirichlet, from sorted uniforms), turned by a uniform random angle. `N^a = 6`
//!   leaves no excess: every group is a regular hexagon, the paper's single configuration.
//! - 3D, by hard-cap Monte Carlo: `N^a` vertices of a randomly rotated icosahedron (any two
//!   are 63.4° apart or more, so the start is allowed), then sweeps of symmetric random moves
//!   on the sphere, a move refused if it brings two neighbours closer than 60°. The chain's
//!   stationary law is uniform over the allowed configurations and, since the start is
//!   uniformly rotated, every state is isotropic in law. Random sequential addition would be
//!   simpler, but near the kissing number it jams before placing all `N^a` neighbours (whole
//!   groups would have to be redrawn), and its law is not the uniform one.
//!
//! Each group has its own ChaCha8 stream (seed, stream = group index): a set is the same
//! for any thread count, and a larger set extends a smaller one with the same seed.
//!
//! The estimates reuse the packing code: [`GroupSet::contacts`] lists every group's contacts
//! as a [`FrameView`] (centres and neighbours as particles), and [`GroupSet::estimates`] calls
//! the Voigt, best-fit and piece-wise assembly on it with only the centres' regions fitted.

use crate::analysis::PreparedFrame;
use crate::cell::Dim;
use crate::contact::Contact;
use crate::error::{Error, Result};
use crate::estimate::best_fit::best_fit;
use crate::estimate::fabric::{self, LocalCounts, LocalPolicy};
use crate::estimate::piecewise::{PiecewiseForm, piecewise};
use crate::estimate::voigt::voigt;
use crate::estimate::{Estimate, FrameView};
use crate::vec3::dot;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use std::borrow::Cow;
use std::f64::consts::{PI, TAU};

/// How a set of random groups is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroupOptions {
    /// 2D (disks) or 3D (spheres).
    pub dim: Dim,
    /// Neighbours per group, `N^a`: `d` to 6 in 2D, `d` to 12 in 3D (fewer than `d` never span
    /// the space).
    pub neighbours: usize,
    /// Particle radius `r`.
    pub radius: f64,
    /// Void ratio `e` of the packing the groups stand for: `V^a = v^a (1 + e)`.
    pub void_ratio: f64,
    /// Monte Carlo sweeps per 3D group (each sweep tries one move of every neighbour); the
    /// first half adapts the step size, the second half keeps it fixed.
    pub sweeps: usize,
    /// Seed.
    pub seed: u64,
}

impl GroupOptions {
    /// Options with the default number of sweeps.
    pub fn new(dim: Dim, neighbours: usize, radius: f64, void_ratio: f64, seed: u64) -> Self {
        GroupOptions {
            dim,
            neighbours,
            radius,
            void_ratio,
            sweeps: DEFAULT_SWEEPS,
            seed,
        }
    }
}

/// Sweeps per 3D group by default. The chains forget their icosahedral start slowly only near
/// the kissing limit: with `N^a = 10` the piece-wise over best-fit `E` of 800 groups (at
/// `Ks/Kn = 0.1`) moved from 0.975 (100 sweeps) to 0.986 (400) and 0.990 (1600 and 6400,
/// spread 3e-4 between seeds); every other `N^a` settles within 100 sweeps
/// (`examples/group_mixing.rs`).
pub const DEFAULT_SWEEPS: usize = 2000;

/// The most neighbours of equal size that can touch a particle: 6 disks, 12 spheres.
pub fn kissing_number(dim: Dim) -> usize {
    match dim {
        Dim::Two => 6,
        Dim::Three => 12,
    }
}

/// A set of random groups.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupSet {
    /// 2D or 3D.
    pub dim: Dim,
    /// Particle radius.
    pub radius: f64,
    /// Void ratio.
    pub void_ratio: f64,
    /// For each group, the unit vectors from the centre to its neighbours.
    pub groups: Vec<Vec<[f64; 3]>>,
}

/// The estimates from a set of groups, for one contact stiffness.
#[derive(Debug, Clone)]
pub struct GroupEstimates {
    /// Voigt (eqn 26) of the packing the groups stand for.
    pub voigt: Estimate,
    /// Best fit (eqn 30), from the fabric of all groups together.
    pub best_fit: Estimate,
    /// Piece-wise (eqn 32), each group fitted with its own fabric.
    pub piecewise: Estimate,
    /// Local fabric classes of the centres (regular, singular, ill-conditioned).
    pub centres: LocalCounts,
}

/// Draw `n_groups` random groups.
pub fn random_groups(opts: &GroupOptions, n_groups: usize) -> Result<GroupSet> {
    let max = kissing_number(opts.dim);
    let min = opts.dim.n();
    if opts.neighbours < min || opts.neighbours > max {
        return Err(Error::Invalid(format!(
            "{} neighbours per group: expected {} to {max} in {}D (at most {max} equal particles touch one)",
            opts.neighbours,
            min,
            opts.dim.n()
        )));
    }
    if !(opts.radius > 0.0) || !opts.radius.is_finite() {
        return Err(Error::Invalid(format!(
            "group radius {}: expected a positive finite number",
            opts.radius
        )));
    }
    if !(opts.void_ratio > 0.0) || !opts.void_ratio.is_finite() {
        return Err(Error::Invalid(format!(
            "void ratio {}: expected a positive finite number",
            opts.void_ratio
        )));
    }
    if n_groups == 0 {
        return Err(Error::Invalid("0 groups: expected at least one".into()));
    }
    // One key per (dim, N^a) so that the sets for different N^a are independent.
    let key = opts.seed ^ ((opts.dim.n() as u64) << 56) ^ ((opts.neighbours as u64) << 48);
    let groups = (0..n_groups)
        .into_par_iter()
        .map(|g| {
            let mut rng = ChaCha8Rng::seed_from_u64(key);
            rng.set_stream(g as u64);
            match opts.dim {
                Dim::Two => disk_group(&mut rng, opts.neighbours),
                Dim::Three => sphere_group(&mut rng, opts.neighbours, opts.sweeps),
            }
        })
        .collect();
    Ok(GroupSet {
        dim: opts.dim,
        radius: opts.radius,
        void_ratio: opts.void_ratio,
        groups,
    })
}

/// 2D: gaps of 60° plus a flat-Dirichlet share of the free angle, from a uniform start.
fn disk_group(rng: &mut ChaCha8Rng, n: usize) -> Vec<[f64; 3]> {
    let free = TAU - n as f64 * PI / 3.0;
    let mut cuts: Vec<f64> = (0..n - 1).map(|_| rng.random::<f64>()).collect();
    cuts.sort_by(f64::total_cmp);
    let mut theta = rng.random::<f64>() * TAU;
    let mut prev = 0.0;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        out.push([theta.cos(), theta.sin(), 0.0]);
        let cut = if k + 1 < n { cuts[k] } else { 1.0 };
        theta += PI / 3.0 + free * (cut - prev);
        prev = cut;
    }
    out
}

/// The 12 vertices of an icosahedron, unit length.
fn icosahedron() -> [[f64; 3]; 12] {
    let p = (1.0 + 5f64.sqrt()) / 2.0;
    let k = 1.0 / (1.0 + p * p).sqrt();
    let mut v = [[0.0; 3]; 12];
    let mut i = 0;
    for s in [-1.0, 1.0] {
        for t in [-1.0, 1.0] {
            // Cyclic permutations of (0, ±1, ±φ).
            v[i] = [0.0, s * k, t * p * k];
            v[i + 1] = [s * k, t * p * k, 0.0];
            v[i + 2] = [t * p * k, 0.0, s * k];
            i += 3;
        }
    }
    v
}

fn normalize(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

fn gaussian3(rng: &mut ChaCha8Rng) -> [f64; 3] {
    [
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
    ]
}

/// A uniformly random rotation, as the matrix of a normalized Gaussian quaternion.
fn random_rotation(rng: &mut ChaCha8Rng) -> [[f64; 3]; 3] {
    let g = gaussian3(rng);
    let w: f64 = rng.sample(StandardNormal);
    let n = (w * w + dot(g, g)).sqrt();
    let (w, x, y, z) = (w / n, g[0] / n, g[1] / n, g[2] / n);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// Neighbours at least 60° apart: `u_j · u_k <= 1/2` (equal spheres touching the centre).
const MAX_DOT: f64 = 0.5;

/// 3D: hard-cap Monte Carlo from a rotated icosahedral subset.
fn sphere_group(rng: &mut ChaCha8Rng, n: usize, sweeps: usize) -> Vec<[f64; 3]> {
    let rot = random_rotation(rng);
    let mut ico = icosahedron().to_vec();
    // A uniform random subset of n vertices (partial Fisher-Yates).
    for k in 0..n {
        let j = rng.random_range(k..ico.len());
        ico.swap(k, j);
    }
    let mut u: Vec<[f64; 3]> = ico[..n]
        .iter()
        .map(|v| [dot(rot[0], *v), dot(rot[1], *v), dot(rot[2], *v)])
        .collect();
    let mut step = 0.5;
    let adapt = sweeps / 2;
    for sweep in 0..sweeps {
        let mut accepted = 0;
        for k in 0..n {
            let g = gaussian3(rng);
            let trial = normalize([
                u[k][0] + step * g[0],
                u[k][1] + step * g[1],
                u[k][2] + step * g[2],
            ]);
            if (0..n).all(|j| j == k || dot(trial, u[j]) <= MAX_DOT) {
                u[k] = trial;
                accepted += 1;
            }
        }
        // Aim at about 40 % acceptance while adapting; then keep the step fixed.
        if sweep < adapt {
            let rate = accepted as f64 / n as f64;
            step = (step * if rate > 0.4 { 1.1 } else { 0.9 }).clamp(1e-3, 2.0);
        }
    }
    u
}

impl GroupSet {
    /// Neighbours of every group (they are drawn with the same `N^a`).
    pub fn neighbours(&self) -> usize {
        self.groups.first().map_or(0, Vec::len)
    }

    /// The solid volume of one particle, `v^a` (area `π r²` in 2D).
    pub fn solid_volume(&self) -> f64 {
        let r = self.radius;
        match self.dim {
            Dim::Two => PI * r * r,
            Dim::Three => 4.0 / 3.0 * PI * r * r * r,
        }
    }

    /// The local volume of each group, `V^a = v^a (1 + e)` (eqn 14).
    pub fn local_volume(&self) -> f64 {
        self.solid_volume() * (1.0 + self.void_ratio)
    }

    /// The volume of the packing the groups stand for, `V = Σ V^a` (eqn 15).
    pub fn volume(&self) -> f64 {
        self.groups.len() as f64 * self.local_volume()
    }

    /// The contacts of the packing the groups stand for: `Σ N^a / 2` (eqn 18).
    pub fn packing_contacts(&self) -> f64 {
        self.groups.iter().map(Vec::len).sum::<usize>() as f64 / 2.0
    }

    /// Every group's contacts as one list: group `g` has its centre at particle
    /// `g (N^a + 1)` and its neighbours after it; `l = 2r u`.
    pub fn contacts(&self) -> Vec<Contact> {
        let mut out = Vec::with_capacity(self.groups.iter().map(Vec::len).sum());
        let mut first = 0;
        for g in &self.groups {
            for (k, u) in g.iter().enumerate() {
                let l = 2.0 * self.radius;
                out.push(Contact::new(
                    first,
                    first + 1 + k,
                    [l * u[0], l * u[1], l * u[2]],
                    0.0,
                    [0; 3],
                ));
            }
            first += g.len() + 1;
        }
        out
    }

    /// Which particles of [`GroupSet::contacts`] are centres.
    pub fn centres(&self) -> Vec<bool> {
        self.groups
            .iter()
            .flat_map(|g| std::iter::once(true).chain(std::iter::repeat_n(false, g.len())))
            .collect()
    }

    /// The estimates for contact stiffnesses `kn`, `ks` (the same at every contact).
    ///
    /// The list holds each contact of the packing the groups stand for once from each end
    /// (eqn 18): the piece-wise sum (eqn 32) is over particles and their contacts, so it takes
    /// the list with `V = Σ V^a` and only the centres' regions fitted (eqn 16 with the
    /// centres' `V^a`); the pair sums (eqns 26, 10 and 30), which count each packing contact
    /// once, take the same list with volume `2V`.
    pub fn estimates(&self, kn: f64, ks: f64, policy: LocalPolicy) -> Result<GroupEstimates> {
        if !(kn > 0.0) || !(ks >= 0.0) || !kn.is_finite() || !ks.is_finite() {
            return Err(Error::Invalid(format!(
                "contact stiffness kn = {kn}, ks = {ks}: expected kn > 0 and ks >= 0, finite"
            )));
        }
        let contacts = self.contacts();
        let m = contacts.len();
        let centres = self.centres();
        let frame = PreparedFrame::from_parts(
            self.dim,
            self.volume(),
            vec![self.local_volume(); centres.len()],
            Cow::Owned(contacts),
            vec![kn; m],
            vec![ks; m],
        );
        let net = frame.view();
        let pairs = FrameView {
            volume: 2.0 * self.volume(),
            ..net
        };
        let mut local = fabric::local(&net, policy);
        let mut counts = LocalCounts::default();
        for (a, inc) in local.included.iter_mut().enumerate() {
            if !centres[a] {
                // A neighbour's region is another group's centre: fitted there, not here.
                *inc = false;
                continue;
            }
            counts.add(local.fabrics[a].status);
        }
        local.counts = counts;
        Ok(GroupEstimates {
            voigt: voigt(&pairs),
            best_fit: best_fit(&pairs, &fabric::global(&pairs)?),
            piecewise: piecewise(&net, &local, PiecewiseForm::Paper),
            centres: counts,
        })
    }
}
