//! The one-class contact search over a cell list ([`super::grid::Grid`]), written for the
//! memory and branch behaviour of 10^6-particle packings.
//!
//! Each particle keeps the pairs it forms with higher indices (and its positive self-images),
//! sorted by `(b, image)`, so the particles' records put in index order are the list in
//! `(a, b, image)` order: no sort of the whole list.
//!
//! How it is kept cheap:
//! - The candidates within the search radius of a particle are gathered first (indices into
//!   the grid's points), then tested exactly, the lower indices rejected there. A branch-free
//!   gathering (every point written, the count advanced by the test) was tried: it ran twice
//!   the instructions of this loop (callgrind, 128 000 spheres) for the branches it saved.
//! - The particles are queried in the grid's order, cell after cell, so that consecutive
//!   queries read the same and neighbouring rows of points, whatever order the file gave the
//!   particles in. (On the fixture tiled to 10^6, whose order is LAMMPS's spatial sort within
//!   each tile, the query loop took 204-223 ms of wall time in grid order against 234-265 ms in
//!   index order, single runs on 2 cores, 2026-12-22.)
//! - The blocks record a contact as the 32-bit index of its grid point (4 bytes instead of
//!   the 64 of a [`Contact`]), with each queried particle's count, and the list is written
//!   once, on every core, from those records, each particle's where index order puts them:
//!   the contacts are not held a second time, nor copied serially into the list.
//!
//! The contacts are those of the exact test of `detect::Folded::consider`, with the same
//! arithmetic (the branch vector from the grid point, the same sum of radii), so the list is
//! the same bit for bit.

use super::detect::{Contact, Folded, Site};
use super::grid::Grid;
use crate::vec3::norm;
use rayon::prelude::*;

/// Grid points (particles and ghosts) searched per parallel task.
const BLOCK: usize = 4096;

/// What the queries of one block of grid points found: each contact as its grid point, the
/// particles queried, coincident pairs, and the candidates within the search radius.
struct BlockFound {
    /// The grid point of each contact, particle by particle in the order queried.
    records: Vec<u32>,
    /// The particles queried, in the order queried, each with its count of records.
    queried: Vec<(u32, u32)>,
    coincident: Vec<(usize, usize)>,
    candidates: usize,
}

/// What the whole search found.
pub(super) struct GridFound {
    /// Contacts sorted by `(a, b, image)`.
    pub list: Vec<Contact>,
    /// Coincident pairs, in the grid's order (the caller sorts them).
    pub coincident: Vec<(usize, usize)>,
    /// Candidates within the search radius (before the exact test).
    pub candidates: usize,
}

/// Search every particle of `f` against `grid`, whose points are the particles and their
/// ghosts, `sites` and `radii` in the grid's order; `r_max` the largest radius. The grid and
/// the sorted radii are taken so that they are freed before the list is written (the run's
/// peak memory).
pub(super) fn search(
    f: &Folded,
    mut grid: Grid,
    sites: &[Site],
    radii: Vec<f64>,
    r_max: f64,
) -> GridFound {
    let n = f.wrapped.len();
    let m = sites.len();
    let mut blocks: Vec<BlockFound> = (0..m.div_ceil(BLOCK))
        .into_par_iter()
        .map(|blk| {
            let mut out = BlockFound {
                records: Vec::with_capacity(3 * BLOCK),
                queried: Vec::with_capacity(BLOCK),
                coincident: Vec::new(),
                candidates: 0,
            };
            let mut buf: Vec<u32> = Vec::new();
            for s in blk * BLOCK..((blk + 1) * BLOCK).min(m) {
                if sites[s].image == [0, 0, 0] {
                    let i = sites[s].particle as usize;
                    let before = out.records.len();
                    query(f, &grid, sites, &radii, r_max, i, &mut buf, &mut out);
                    out.queried
                        .push((i as u32, (out.records.len() - before) as u32));
                }
            }
            out
        })
        .collect();
    let points = std::mem::take(&mut grid.points);
    drop(grid);
    drop(radii);
    let candidates = blocks.iter().map(|b| b.candidates).sum();
    let coincident = blocks
        .iter()
        .flat_map(|b| b.coincident.iter().copied())
        .collect();
    let contact = |i: usize, s: usize| {
        let p = points[s];
        let xi = f.wrapped[i];
        let l = [p[0] - xi[0], p[1] - xi[1], p[2] - xi[2]];
        let len = norm(l);
        let b = sites[s].particle as usize;
        // The same sum as the query's, whose sorted radii held `f.radii[b]`.
        let reach = f.radii[i] + f.radii[b];
        Contact::new(i, b, l, reach - len, sites[s].image)
    };
    let list = in_index_order(n, &mut blocks, contact);
    GridFound {
        list,
        coincident,
        candidates,
    }
}

/// Particles whose contacts are written by one parallel task.
const WRITE_CHUNK: usize = 16_384;

/// The contacts `contact(i, s)` of the blocks' records, in particle order (each particle's
/// records as its query sorted them), written once, on every core, straight into the list.
fn in_index_order<C>(n: usize, blocks: &mut [BlockFound], contact: C) -> Vec<Contact>
where
    C: Fn(usize, usize) -> Contact + Sync,
{
    // Where each particle's records are: (block, first record, count).
    let mut span = vec![(0u32, 0u32, 0u32); n];
    for (b, blk) in blocks.iter_mut().enumerate() {
        let mut at = 0u32;
        for &(i, count) in &blk.queried {
            span[i as usize] = (b as u32, at, count);
            at += count;
        }
        blk.queried = Vec::new();
    }
    let blocks = &*blocks;
    let mut pieces = Vec::with_capacity(n.div_ceil(WRITE_CHUNK));
    let mut total = 0;
    for lo in (0..n).step_by(WRITE_CHUNK) {
        let hi = (lo + WRITE_CHUNK).min(n);
        let len: usize = span[lo..hi].iter().map(|s| s.2 as usize).sum();
        pieces.push((lo..hi, len));
        total += len;
    }
    let mut list: Vec<Contact> = Vec::with_capacity(total);
    let mut rest = &mut list.spare_capacity_mut()[..total];
    let mut outs = Vec::with_capacity(pieces.len());
    for (range, len) in pieces {
        let (head, tail) = rest.split_at_mut(len);
        outs.push((range, head));
        rest = tail;
    }
    outs.into_par_iter().for_each(|(range, out)| {
        let mut k = 0;
        for (i, &(b, at, count)) in range.clone().zip(&span[range]) {
            let records = &blocks[b as usize].records[at as usize..(at + count) as usize];
            for &s in records {
                out[k].write(contact(i, s as usize));
                k += 1;
            }
        }
        // The piece was cut to its particles' counts, so every slot is written.
        assert_eq!(k, out.len(), "contact list piece not filled");
    });
    // SAFETY: the first `total` slots were split into the pieces, and every piece was
    // written in full (asserted above) with initialised `Contact`s.
    unsafe { list.set_len(total) };
    list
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
        out.records.push(s as u32);
    }
    out.records[first..].sort_unstable_by_key(|&s| {
        let site = sites[s as usize];
        (site.particle, site.image)
    });
}
