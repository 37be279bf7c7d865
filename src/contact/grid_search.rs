//! The one-class contact search over a cell list ([`super::grid::Grid`]), written for the
//! memory and branch behaviour of 10^6-particle packings.
//!
//! Each particle keeps the pairs it forms with higher indices (and its positive self-images),
//! so particles taken in index order yield the list in `(a, b, image)` order once each
//! particle's few are sorted: no sort of the whole list. Dumps list the particles in the
//! engine's memory order, which LAMMPS keeps spatially sorted, so consecutive queries read
//! neighbouring cells.
//!
//! How it is kept cheap:
//! - The candidates within the search radius of a particle are gathered first (indices into
//!   the grid's points), then tested exactly, the lower indices rejected there. A branch-free
//!   gathering (every point written, the count advanced by the test) was tried: it ran twice
//!   the instructions of this loop (callgrind, 128 000 spheres) for the branches it saved.
//! - The blocks record a contact as two 32-bit indices (the particle and the grid point), 8
//!   bytes instead of the 64 of a [`Contact`], and the list is written once, on every core,
//!   from those records: the blocks no longer hold the contacts a second time in fresh pages
//!   that were copied serially into the list and unmapped.
//!
//! The contacts are those of the exact test of `detect::Folded::consider`, with the same
//! arithmetic (the branch vector from the grid point, the same sum of radii), so the list is
//! the same bit for bit.

use super::detect::{Contact, Folded, Site};
use super::grid::Grid;
use crate::vec3::norm;
use rayon::prelude::*;

/// Particles searched per parallel task.
const BLOCK: usize = 4096;

/// What one block of particles found: each contact as (particle, grid point), coincident
/// pairs, and the candidates within the search radius.
struct BlockFound {
    records: Vec<(u32, u32)>,
    coincident: Vec<(usize, usize)>,
    candidates: usize,
}

/// What the whole search found.
pub(super) struct GridFound {
    /// Contacts sorted by `(a, b, image)`.
    pub list: Vec<Contact>,
    /// Coincident pairs, in the order found.
    pub coincident: Vec<(usize, usize)>,
    /// Candidates within the search radius (before the exact test).
    pub candidates: usize,
}

/// Search every particle of `f` against `grid`, whose points are the particles and their
/// ghosts, `sites` and `radii` in the grid's order; `r_max` the largest radius. The grid is
/// taken so that its cells are freed before the list is written (the run's peak memory).
pub(super) fn search(
    f: &Folded,
    mut grid: Grid,
    sites: &[Site],
    radii: &[f64],
    r_max: f64,
) -> GridFound {
    let n = f.wrapped.len();
    let blocks: Vec<BlockFound> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|blk| {
            let mut out = BlockFound {
                records: Vec::with_capacity(3 * BLOCK),
                coincident: Vec::new(),
                candidates: 0,
            };
            let mut buf: Vec<u32> = Vec::new();
            for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                query(f, &grid, sites, radii, r_max, i, &mut buf, &mut out);
            }
            out
        })
        .collect();
    let points = std::mem::take(&mut grid.points);
    drop(grid);
    let candidates = blocks.iter().map(|b| b.candidates).sum();
    let mut records = Vec::with_capacity(blocks.iter().map(|b| b.records.len()).sum());
    let mut coincident = Vec::new();
    for b in blocks {
        records.extend_from_slice(&b.records);
        coincident.extend(b.coincident);
    }
    let list = records
        .par_iter()
        .map(|&(i, s)| {
            let (i, s) = (i as usize, s as usize);
            let p = points[s];
            let xi = f.wrapped[i];
            let l = [p[0] - xi[0], p[1] - xi[1], p[2] - xi[2]];
            let len = norm(l);
            let reach = f.radii[i] + radii[s];
            Contact {
                a: i,
                b: sites[s].particle as usize,
                l,
                overlap: reach - len,
                image: sites[s].image,
            }
        })
        .collect();
    GridFound {
        list,
        coincident,
        candidates,
    }
}

/// The contacts of particle `i` with higher indices (and its positive self-images), added to
/// `out` sorted by `(b, image)`; `buf` is scratch space.
#[allow(clippy::too_many_arguments)]
#[inline]
fn query(
    f: &Folded,
    grid: &Grid,
    sites: &[Site],
    radii: &[f64],
    r_max: f64,
    i: usize,
    buf: &mut Vec<u32>,
    out: &mut BlockFound,
) {
    let xi = f.wrapped[i];
    let reach = f.radii[i] + r_max + f.tol;
    if reach < 0.0 {
        return;
    }
    // The squared test with a margin for its rounding; the exact test decides.
    let r2 = reach * reach * (1.0 + 1e-12);
    let me = i as u32;
    buf.clear();
    for run in grid.near(&xi) {
        for (t, p) in grid.points[run.clone()].iter().enumerate() {
            let d = [p[0] - xi[0], p[1] - xi[1], p[2] - xi[2]];
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= r2 {
                buf.push((run.start + t) as u32);
            }
        }
    }
    out.candidates += buf.len();
    let first = out.records.len();
    for &s in buf.iter() {
        let s = s as usize;
        let site = sites[s];
        // Each pair once, from its lower index (a self-image from its positive side).
        if site.particle < me || (site.particle == me && site.image <= [0, 0, 0]) {
            continue;
        }
        let p = grid.points[s];
        let l = [p[0] - xi[0], p[1] - xi[1], p[2] - xi[2]];
        let len = norm(l);
        if len > f.radii[i] + radii[s] + f.tol {
            continue;
        }
        if len == 0.0 {
            out.coincident.push((i, site.particle as usize));
            continue;
        }
        out.records.push((me, s as u32));
    }
    out.records[first..].sort_unstable_by_key(|&(_, s)| {
        let site = sites[s as usize];
        (site.particle, site.image)
    });
}
