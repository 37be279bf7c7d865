//! Contact detection: every pair with `|x_b - x_a| <= r_a + r_b + tol`, through the right
//! periodic image, found with a cell list where the radii are alike and with kiddo kd-trees
//! where they are not.
//!
//! How it stays fast and exact:
//! - Periodic cells (orthogonal or triclinic, any tilt, even cells thinner than a particle)
//!   are handled with explicit ghost images: every particle image within a halo of the primary
//!   cell (tested in fractional coordinates, so triclinic cells need nothing special) joins the
//!   tree. A particle may then touch several images of another, or an image of itself; each is
//!   a contact of its own.
//! - Polydisperse packings are split into radius classes (factors of two); a particle searches
//!   each class of equal or smaller radii with the radius `r_a + r_max(class) + tol`, so a large
//!   particle never scans a ball twice its size full of small ones, and the search stays
//!   near-linear for size ratios of 1:20 and beyond.
//! - The output is sorted by `(a, b, image)` whatever the thread count.

use super::grid::Grid;
use crate::cell::{CellGeometry, Dim};
use crate::error::{Error, Result};
use crate::packing::Packing;
use crate::vec3::norm;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rayon::prelude::*;
use serde::Serialize;

/// The most particles a packing can have for its contacts to be held: a contact keeps its
/// two particle indices in 32 bits ([`Contact::a`]), which makes it 56 bytes instead of 64.
/// At two contacts a particle that is 16 bytes a particle, and every pass over the contacts
/// reads an eighth less. Every way of making contacts checks the count first
/// ([`check_particle_count`]).
pub const MAX_PARTICLES: usize = u32::MAX as usize;

/// An error unless a packing of `n` particles can have contacts ([`MAX_PARTICLES`]).
pub fn check_particle_count(n: usize) -> Result<()> {
    if n > MAX_PARTICLES {
        return Err(Error::Invalid(format!(
            "{n} particles: contacts index particles in 32 bits, so at most {MAX_PARTICLES} are supported"
        )));
    }
    Ok(())
}

/// One contact between particles `a < b` (or `a == b` through a periodic image).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Contact {
    /// Index of the first particle in the packing (see [`Contact::a`]).
    a: u32,
    /// Index of the second particle.
    b: u32,
    /// Branch vector from the centre of `a` to the centre of (the image of) `b`.
    pub l: [f64; 3],
    /// `r_a + r_b - |l|` (negative for pairs inside the tolerance but not touching).
    pub overlap: f64,
    /// Image of `b` relative to the wrapped position of `a`: `l = x_b + h·image - x_a` with
    /// both positions folded into the primary cell.
    pub image: [i32; 3],
}

impl Contact {
    /// The contact between particles `a` and `b` with branch vector `l`, overlap `overlap`
    /// and periodic image `image`. The indices must be below [`MAX_PARTICLES`] (the packing
    /// having been checked by [`check_particle_count`]).
    #[inline]
    pub fn new(a: usize, b: usize, l: [f64; 3], overlap: f64, image: [i32; 3]) -> Contact {
        debug_assert!(a <= MAX_PARTICLES && b <= MAX_PARTICLES);
        Contact {
            a: a as u32,
            b: b as u32,
            l,
            overlap,
            image,
        }
    }

    /// Index of the first particle in the packing.
    #[inline(always)]
    pub fn a(&self) -> usize {
        self.a as usize
    }

    /// Index of the second particle.
    #[inline(always)]
    pub fn b(&self) -> usize {
        self.b as usize
    }

    /// Both indices as the contact holds them, for lists of 32-bit indices.
    #[inline(always)]
    pub fn ends(&self) -> [u32; 2] {
        [self.a, self.b]
    }

    /// `|l|`.
    pub fn length(&self) -> f64 {
        norm(self.l)
    }

    /// The unit normal `l / |l|`. Computed, not stored: at 2 contacts a particle the 24 bytes
    /// it would take are 12 % of a large run's memory, and every estimate reads `l` anyway.
    pub fn n(&self) -> [f64; 3] {
        let len = norm(self.l);
        [self.l[0] / len, self.l[1] / len, self.l[2] / len]
    }
}

/// The contacts of a packing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Contacts {
    /// Number of particles of the packing.
    pub n_particles: usize,
    /// 2D or 3D.
    pub dim: Dim,
    /// Contacts sorted by `(a, b, image)` (from a search), or in the order of the list they
    /// were built from ([`from_list`]).
    pub list: Vec<Contact>,
    /// Pairs whose centres coincide (`|l| = 0`): no normal exists, so they are left out of
    /// `list` and reported here.
    pub coincident: Vec<(usize, usize)>,
    /// The tolerance used.
    pub tolerance: f64,
    /// Candidate pairs the search examined (tree hits, before the exact distance test): the
    /// work done, which stays a small multiple of the contacts for any size ratio.
    pub candidates: usize,
    /// For contacts built from a list ([`from_list`]): the list entry each contact came from.
    pub source: Option<Vec<usize>>,
    /// Periodic images (ghost points) the search put into its trees: zero for a packing
    /// without periodic axes, and for contacts from a list.
    pub ghosts: usize,
    /// Search structures built: kd-trees (one per radius class) or one cell grid (packings
    /// of a single radius class); zero for contacts from a list.
    pub trees: usize,
    /// The engine's force on each contact (aligned with `list`), when the contacts come from
    /// a contact dump with force columns: its normal part is the prestress.
    pub forces: Option<Vec<[f64; 3]>>,
}

impl Contacts {
    /// Contacts given as a list (synthetic sets, random groups): no search, no source list.
    pub fn from_contacts(dim: Dim, n_particles: usize, list: Vec<Contact>) -> Contacts {
        Contacts {
            n_particles,
            dim,
            candidates: list.len(),
            list,
            coincident: Vec::new(),
            tolerance: 0.0,
            source: None,
            ghosts: 0,
            trees: 0,
            forces: None,
        }
    }

    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }
}

/// Options for [`detect`].
#[derive(Debug, Clone, Copy, Default)]
pub struct DetectOptions {
    /// Pairs with `|l| <= r_a + r_b + tolerance` are contacts (length units; default 0).
    pub tolerance: f64,
}

/// A point in a search tree: a particle or one of its periodic images.
#[derive(Debug, Clone, Copy)]
pub(super) struct Site {
    /// The particle.
    pub particle: u32,
    /// Its image.
    pub image: [i32; 3],
}

/// The tree of one radius class, with ghosts.
struct ClassTree {
    tree: Option<ImmutableKdTree<f64, 3>>,
    sites: Vec<Site>,
    r_max: f64,
}

/// The radius class of `r` for the smallest radius `r_min`: `floor(log2(r / r_min))`, at
/// most 64 (0 where that is not a number).
fn class_of(r: f64, r_min: f64) -> usize {
    ((r / r_min).log2().floor().max(0.0) as usize).min(64)
}

/// Radius classes: particle `i` is in class `floor(log2(r_i / r_min))`.
fn radius_classes(radii: &[f64]) -> Vec<Vec<usize>> {
    let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
    let mut classes: Vec<Vec<usize>> = Vec::new();
    for (i, r) in radii.iter().enumerate() {
        let c = class_of(*r, r_min);
        if classes.len() <= c {
            classes.resize(c + 1, Vec::new());
        }
        classes[c].push(i);
    }
    classes.retain(|c| !c.is_empty());
    classes
}

/// Whether [`radius_classes`] would make exactly one class, without listing the members: the
/// class grows with the radius, so it is the largest radius's class that decides.
fn one_radius_class(radii: &[f64]) -> bool {
    if radii.is_empty() {
        return false;
    }
    let (r_min, r_max) = crate::chunked::reduce(
        radii,
        || (f64::INFINITY, f64::NEG_INFINITY),
        |(lo, hi), &r| (lo.min(r), hi.max(r)),
        |a, b| (a.0.min(b.0), a.1.max(b.1)),
    );
    class_of(r_max, r_min) == 0
}

/// Image offsets `-m..=m` per axis that can bring a point within `halo` of the primary cell.
fn image_range(geom: &CellGeometry, widths: [f64; 3], halo: f64) -> [i32; 3] {
    let p = geom.periodic();
    let mut m = [0i32; 3];
    for k in 0..3 {
        if p[k] {
            m[k] = (halo / widths[k]).ceil() as i32 + 1;
        }
    }
    m
}

/// Particles searched per parallel task (see [`detect`]).
const BLOCK: usize = 4096;

/// What a search of one block of particles found: contacts, coincident pairs, candidates.
type Found = (Vec<Contact>, Vec<(usize, usize)>, usize);

/// The geometry every search reads: positions folded into the primary cell, relative to the
/// cell origin, and the image shifts.
pub(super) struct Folded<'a> {
    cell: &'a crate::cell::Cell,
    dim: Dim,
    /// Positions folded into the primary cell, relative to its origin.
    pub wrapped: Vec<[f64; 3]>,
    /// Radii.
    pub radii: &'a [f64],
    /// The contact tolerance.
    pub tol: f64,
}

impl Folded<'_> {
    fn shift(&self, im: [i32; 3]) -> [f64; 3] {
        let mut s = self.cell.image_shift(im);
        if self.dim == Dim::Two {
            s[2] = 0.0;
        }
        s
    }

    /// Test particle `i` against `site` at `xj` (the site's position, `wrapped[j]` plus its
    /// image shift) and record a contact or a coincident pair. `own_class`: the site is in
    /// `i`'s radius class, where each pair is kept from its lower index only.
    #[inline]
    fn consider(
        &self,
        i: usize,
        site: Site,
        xj: [f64; 3],
        rj: f64,
        own_class: bool,
        found: &mut Found,
    ) {
        let j = site.particle as usize;
        // Each pair once: within a class keep i < j (or a positive self-image); across
        // classes the search runs from the larger class only.
        if own_class && (j < i || (j == i && site.image <= [0, 0, 0])) {
            return;
        }
        let xi = self.wrapped[i];
        let mut l = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
        let len = norm(l);
        let reach = self.radii[i] + rj;
        if len > reach + self.tol {
            return;
        }
        let (mut a, mut b, mut image) = (i, j, site.image);
        if j < i {
            // Orient from the lower index.
            (a, b) = (j, i);
            l = [-l[0], -l[1], -l[2]];
            image = [-image[0], -image[1], -image[2]];
        }
        if len == 0.0 {
            found.1.push((a, b));
            return;
        }
        found.0.push(Contact::new(a, b, l, reach - len, image));
    }
}

/// Every image of the particles `members` (the primary one first) that lies within `halo` of
/// the primary cell, as points and sites. The points are `wrapped[i] + shift(image)`, the very
/// expression [`Folded::consider`] is given, so branch vectors do not depend on the search.
fn class_sites(
    f: &Folded,
    geom: &CellGeometry,
    frac: &[[f64; 3]],
    members: &[usize],
    halo: f64,
) -> (Vec<[f64; 3]>, Vec<Site>) {
    let widths = f.cell.widths();
    let m = image_range(geom, widths, halo);
    let parts: Vec<(Vec<[f64; 3]>, Vec<Site>)> = members
        .par_chunks(BLOCK)
        .map(|chunk| {
            let mut pts = Vec::with_capacity(chunk.len());
            let mut sites = Vec::with_capacity(chunk.len());
            // Per axis, the offsets that keep the image within the halo (the test is
            // separable): a product of short lists instead of (2m + 1)³ tests a particle.
            let mut axes: [Vec<i32>; 3] = Default::default();
            for &i in chunk {
                for k in 0..3 {
                    axes[k].clear();
                    axes[k].extend((-m[k]..=m[k]).filter(|&o| {
                        let s = frac[i][k] + f64::from(o);
                        o == 0 || (s >= -halo / widths[k] && s <= 1.0 + halo / widths[k])
                    }));
                }
                let w = f.wrapped[i];
                for &ix in &axes[0] {
                    for &iy in &axes[1] {
                        for &iz in &axes[2] {
                            let im = [ix, iy, iz];
                            let d = f.shift(im);
                            pts.push([w[0] + d[0], w[1] + d[1], w[2] + d[2]]);
                            sites.push(Site {
                                particle: i as u32,
                                image: im,
                            });
                        }
                    }
                }
            }
            (pts, sites)
        })
        .collect();
    let total = parts.iter().map(|p| p.0.len()).sum();
    let mut pts = Vec::with_capacity(total);
    let mut sites = Vec::with_capacity(total);
    for (p, s) in parts {
        pts.extend_from_slice(&p);
        sites.extend_from_slice(&s);
    }
    (pts, sites)
}

/// Which neighbour search [`detect_with`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Search {
    /// The cell list where the radii lie within a factor of two (one radius class), the
    /// kd-trees otherwise: what [`detect`] does.
    #[default]
    Auto,
    /// A cell list sized by the largest particles, whatever the radii (slow for wide size
    /// distributions: each cell then holds many small particles).
    Grid,
    /// One kiddo kd-tree per radius class.
    KdTrees,
}

/// Find every contact of `packing`.
///
/// Packings whose radii lie within a factor of two (one radius class) are searched with a
/// cell list (`contact::grid`), which is several times faster than kd-trees there; wider size
/// distributions keep one kd-tree per radius class. Both test the same pairs with the same
/// arithmetic, so they find the same contacts with the same branch vectors (see
/// [`detect_with`] to choose).
pub fn detect(packing: &Packing, opts: &DetectOptions) -> Result<Contacts> {
    detect_with(packing, opts, Search::Auto)
}

/// [`detect`] with the neighbour search named: every choice finds the same contacts; only
/// the time, [`Contacts::trees`] and [`Contacts::candidates`] differ.
pub fn detect_with(packing: &Packing, opts: &DetectOptions, search: Search) -> Result<Contacts> {
    check_particle_count(packing.len())?;
    let tol = opts.tolerance;
    if !(tol.is_finite()) {
        return Err(Error::Invalid(format!(
            "contact tolerance {tol} is not finite"
        )));
    }
    let n = packing.len();
    if n >= u32::MAX as usize {
        return Err(Error::Invalid(format!(
            "{n} particles: at most {} are supported",
            u32::MAX - 1
        )));
    }
    let cell = &packing.cell;
    let geom = CellGeometry::new(cell).ok_or_else(|| Error::Invalid("degenerate cell".into()))?;
    let dim = packing.dim();
    // Fold every particle into the primary cell; work in the plane in 2D. Work relative to
    // the cell origin: far from the origin (coordinates of 1e6 with radii of 1e-3) adding an
    // image shift to an absolute coordinate would round the branch vector to the
    // coordinate's ulp; relative to the origin the subtraction is exact (Sterbenz) and the
    // shifts keep the branch vectors to the coordinates' own precision. One pass gives the
    // fractional positions (of the folded point) too.
    let o = cell.origin;
    let (mut wrapped, mut frac) = (Vec::new(), Vec::new());
    packing
        .positions
        .par_iter()
        .map(|x| {
            let mut w = geom.wrap(*x).0;
            if dim == Dim::Two {
                w[2] = 0.0;
            }
            let mut r = [w[0] - o[0], w[1] - o[1], w[2] - o[2]];
            if dim == Dim::Two {
                r[2] = 0.0;
            }
            (r, geom.to_fractional(w))
        })
        .unzip_into_vecs(&mut wrapped, &mut frac);
    let f = Folded {
        cell,
        dim,
        wrapped,
        radii: &packing.radii,
        tol,
    };
    // The grid needs no class lists: the classes are only made for the kd-trees.
    let grid = match search {
        Search::Auto if one_radius_class(f.radii) => search_grid(&f, &geom, frac),
        Search::Grid => search_grid(&f, &geom, frac),
        _ => Err(frac),
    };
    let sorted = grid.is_ok();
    let (found, sites, trees) = match grid {
        Ok(g) => g,
        Err(frac) => search_trees(&f, &geom, frac, radius_classes(f.radii))?,
    };
    Ok(gather(packing, &f, found, sites - n, trees, sorted))
}

/// The one-class search: a cell list over the particles and their ghosts, searched by
/// `grid_search` (the list comes out sorted, as one block). Where no grid can be built
/// (positions that are not finite) the fractional positions come back for the kd-trees to
/// take over.
fn search_grid(
    f: &Folded,
    geom: &CellGeometry,
    frac: Vec<[f64; 3]>,
) -> std::result::Result<(Vec<Found>, usize, usize), Vec<[f64; 3]>> {
    let n = f.wrapped.len();
    let r_max = f.radii.iter().copied().fold(0.0, f64::max);
    let q = 2.0 * r_max + f.tol;
    let members: Vec<usize> = (0..n).collect();
    let (pts, sites) = class_sites(f, geom, &frac, &members, q.max(0.0));
    drop(members);
    let count = sites.len();
    // A negative reach finds nothing; a zero one only coincident points.
    let Some(grid) = Grid::new(pts, q.max(f64::MIN_POSITIVE)) else {
        return Err(frac);
    };
    drop(frac);
    let mut grid = grid;
    let sorted: Vec<Site> = grid.order.par_iter().map(|&s| sites[s as usize]).collect();
    drop(sites);
    grid.order = Vec::new();
    // The radii in the grid's order too: the search then reads memory in runs only.
    let sorted_r: Vec<f64> = sorted
        .par_iter()
        .map(|s| f.radii[s.particle as usize])
        .collect();
    let found = super::grid_search::search(f, grid, &sorted, sorted_r, r_max);
    Ok((
        vec![(found.list, found.coincident, found.candidates)],
        count,
        1,
    ))
}

/// The search over radius classes: one kd-tree per class with the ghosts a search from any
/// class can reach; each particle searches its own class and every smaller one.
fn search_trees(
    f: &Folded,
    geom: &CellGeometry,
    frac: Vec<[f64; 3]>,
    classes: Vec<Vec<usize>>,
) -> Result<(Vec<Found>, usize, usize)> {
    let n = f.wrapped.len();
    let radii = f.radii;
    let r_max_all = radii.iter().copied().fold(0.0, f64::max);
    let trees: Vec<ClassTree> = classes
        .par_iter()
        .map(|members| {
            let r_max = members.iter().map(|&i| radii[i]).fold(0.0, f64::max);
            let halo = (r_max_all + r_max + f.tol).max(0.0);
            let (pts, sites) = class_sites(f, geom, &frac, members, halo);
            let tree = ImmutableKdTree::<f64, 3>::new_from_slice(&pts).ok();
            ClassTree { tree, sites, r_max }
        })
        .collect();
    if trees
        .iter()
        .any(|t| t.tree.is_none() && !t.sites.is_empty())
    {
        return Err(Error::Invalid("the kd-tree could not be built".into()));
    }
    // At most 65 classes (see `radius_classes`): a byte each.
    let mut class_of = vec![0u8; n];
    for (k, members) in classes.iter().enumerate() {
        for &i in members {
            class_of[i] = k as u8;
        }
    }
    // Only the search is left: free what built the trees (8 + 24 bytes per particle).
    drop(classes);
    drop(frac);
    // Search in blocks of particles: one contact vector per block, not per particle (a
    // vector per particle held four contacts of capacity for about two found, and dominated
    // the peak memory).
    let found: Vec<Found> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|blk| {
            let mut found: Found = (Vec::new(), Vec::new(), 0);
            for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                let xi = f.wrapped[i];
                for (k, t) in trees.iter().enumerate().take(usize::from(class_of[i]) + 1) {
                    let Some(tree) = &t.tree else { continue };
                    let q = radii[i] + t.r_max + f.tol;
                    if q < 0.0 {
                        continue;
                    }
                    let hits = tree
                        .query(&xi)
                        .within::<SquaredEuclidean<f64>>(q * q)
                        .unsorted()
                        .execute();
                    found.2 += hits.len();
                    let own_class = k == usize::from(class_of[i]);
                    for h in hits {
                        let site = t.sites[h.item as usize];
                        let d = f.shift(site.image);
                        let w = f.wrapped[site.particle as usize];
                        let xj = [w[0] + d[0], w[1] + d[1], w[2] + d[2]];
                        let rj = radii[site.particle as usize];
                        f.consider(i, site, xj, rj, own_class, &mut found);
                    }
                }
            }
            found.0.shrink_to_fit();
            found
        })
        .collect();
    let sites = trees.iter().map(|t| t.sites.len()).sum::<usize>();
    let built = trees.iter().filter(|t| t.tree.is_some()).count();
    Ok((found, sites, built))
}

/// The blocks' findings as one contact list sorted by `(a, b, image)`; `sorted`: the blocks
/// come in that order already.
fn gather(
    packing: &Packing,
    f: &Folded,
    mut found: Vec<Found>,
    ghosts: usize,
    trees: usize,
    sorted: bool,
) -> Contacts {
    let mut list: Vec<Contact> = if found.len() == 1 {
        // One block (the grid's whole list) is taken as it is.
        std::mem::take(&mut found[0].0)
    } else {
        Vec::with_capacity(found.iter().map(|f| f.0.len()).sum())
    };
    let mut coincident = Vec::new();
    let mut candidates = 0;
    // Each block is freed as soon as it is copied: the blocks are large enough to live in
    // their own pages, so the copy does not hold the contacts twice.
    for (c, s, e) in found {
        list.extend_from_slice(&c);
        drop(c);
        coincident.extend(s);
        candidates += e;
    }
    if !sorted {
        list.par_sort_unstable_by(|x, y| (x.a, x.b, x.image).cmp(&(y.a, y.b, y.image)));
    }
    coincident.sort_unstable();
    Contacts {
        n_particles: packing.len(),
        dim: packing.dim(),
        list,
        coincident,
        tolerance: f.tol,
        candidates,
        source: None,
        ghosts,
        trees,
        forces: None,
    }
}

/// Build contacts from a given list of index pairs (an engine's `dump local`), with branch
/// vectors by minimum image. Pairs whose minimum image is ambiguous (a cell thinner than two
/// contact distances) get the image nearest in distance. The contacts keep the list's order
/// (less coincident pairs); `source` says which entry each came from, so that per-entry data
/// such as the engine's forces stay aligned.
pub fn from_list(packing: &Packing, pairs: &[(usize, usize)]) -> Result<Contacts> {
    check_particle_count(packing.len())?;
    let geom =
        CellGeometry::new(&packing.cell).ok_or_else(|| Error::Invalid("degenerate cell".into()))?;
    let wrapped = packing.wrapped();
    let mut list = Vec::with_capacity(pairs.len());
    let mut source = Vec::with_capacity(pairs.len());
    let mut coincident = Vec::new();
    let h_inv = packing
        .cell
        .h_inv()
        .ok_or_else(|| Error::Invalid("degenerate cell".into()))?;
    for (entry, &(p, q)) in pairs.iter().enumerate() {
        let (a, b) = if p <= q { (p, q) } else { (q, p) };
        if a >= packing.len() || b >= packing.len() {
            return Err(Error::Invalid(format!(
                "contact ({a}, {b}) names a particle beyond {}",
                packing.len()
            )));
        }
        let mut d = [0.0; 3];
        for k in 0..3 {
            d[k] = wrapped[b][k] - wrapped[a][k];
        }
        if packing.dim() == Dim::Two {
            d[2] = 0.0;
        }
        let l = geom.minimum_image(d);
        // The image that was applied, recovered in fractional units.
        let s = h_inv * nalgebra::Vector3::from([l[0] - d[0], l[1] - d[1], l[2] - d[2]]);
        let image = [
            s[0].round() as i32,
            s[1].round() as i32,
            s[2].round() as i32,
        ];
        let len = norm(l);
        if len == 0.0 {
            coincident.push((a, b));
            continue;
        }
        list.push(Contact::new(
            a,
            b,
            l,
            packing.radii[a] + packing.radii[b] - len,
            image,
        ));
        source.push(entry);
    }
    Ok(Contacts {
        n_particles: packing.len(),
        dim: packing.dim(),
        list,
        coincident,
        tolerance: 0.0,
        candidates: pairs.len(),
        source: Some(source),
        ghosts: 0,
        trees: 0,
        forces: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A contact is 56 bytes (two 32-bit indices), the indices come back as they went in up
    /// to the largest supported, and a packing with one particle more is refused with the
    /// count named.
    #[test]
    fn contacts_index_particles_in_32_bits() {
        assert_eq!(std::mem::size_of::<Contact>(), 56);
        let top = MAX_PARTICLES - 1;
        let c = Contact::new(7, top, [1.0, 0.0, 0.0], 0.0, [0; 3]);
        assert_eq!((c.a(), c.b()), (7, top));
        assert!(check_particle_count(MAX_PARTICLES).is_ok());
        let e = check_particle_count(MAX_PARTICLES + 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains(&(MAX_PARTICLES + 1).to_string()), "{e}");
    }

    /// The shortcut that picks the grid agrees with the class lists it stands for, on sets
    /// within and across a factor of two, with zero, infinite and missing radii.
    #[test]
    fn one_radius_class_is_what_the_class_lists_say() {
        let nan = f64::NAN;
        let sets: [&[f64]; 10] = [
            &[0.5; 7],
            &[0.5, 0.6, 0.99],
            &[0.5, 0.6, 1.0],
            &[0.5, 1.0 - 1e-15],
            &[0.0, 0.5],
            &[0.0, 0.0],
            &[0.5, f64::INFINITY],
            &[nan, 0.5, 0.7],
            &[nan, nan],
            &[1e-3, 0.7, 1e3],
        ];
        for r in sets {
            assert_eq!(one_radius_class(r), radius_classes(r).len() == 1, "{r:?}");
        }
        assert!(!one_radius_class(&[]));
        // Many particles: the chunked reduction spans several chunks.
        let many: Vec<f64> = (0..200_000)
            .map(|i| 1.0 + (i % 97) as f64 / 100.0)
            .collect();
        assert!(one_radius_class(&many));
        let mut wide = many.clone();
        wide[150_000] = 2.0;
        assert!(!one_radius_class(&wide));
        assert_eq!(radius_classes(&wide).len(), 2);
    }
}
