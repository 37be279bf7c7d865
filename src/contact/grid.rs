//! A cell-list (sorted-grid) neighbour search, the one OVITO and LAMMPS use: the points are
//! bucketed into cubic-ish cells at least one search radius wide and sorted by cell with a
//! counting sort, so that every point within the radius of a query lies in the 3 × 3 × 3 block
//! of cells around it, and each of the nine rows of that block is one contiguous run of the
//! sorted points. Indices are 32-bit.
//!
//! It suits packings of similar radii, where one radius bounds every search: there it touches
//! each point's neighbourhood once, in memory order, which a kd-tree cannot. For wide size
//! distributions the cells would be sized by the largest particles and hold many small ones;
//! [`super::detect`] keeps its kd-trees there.

use rayon::prelude::*;

/// Points sorted by cell, with the cell boundaries.
pub(crate) struct Grid {
    /// Lower corner of the grid.
    lo: [f64; 3],
    /// Cell widths (each at least the search radius).
    width: [f64; 3],
    /// Cells along each axis.
    n: [usize; 3],
    /// `start[c]..start[c + 1]` are the sorted points of cell `c` (x fastest).
    start: Vec<u32>,
    /// The points, in cell order.
    pub points: Vec<[f64; 3]>,
    /// For each sorted point, its index in the input.
    pub order: Vec<u32>,
}

/// At most this many cells per point: a sparse or very flat set of points gets wider cells
/// instead of a grid mostly empty.
const CELLS_PER_POINT: usize = 2;

impl Grid {
    /// Bucket `points` into cells at least `radius` wide (the points are taken, so that they
    /// are held once sorted, not twice). `None` when there are more points than 32-bit
    /// indices can name, or when the radius or the points are not finite.
    pub fn new(points: Vec<[f64; 3]>, radius: f64) -> Option<Grid> {
        if points.len() >= u32::MAX as usize || !(radius.is_finite() && radius > 0.0) {
            return None;
        }
        // A margin over the radius: two coordinates `radius` apart then never land two cells
        // apart through the rounding of `(x - lo) / width`.
        let radius = radius * (1.0 + 1e-9);
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if points.is_empty() {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        if lo.iter().chain(&hi).any(|x| !x.is_finite()) {
            return None;
        }
        let (n, width) = cell_counts(lo, hi, radius, points.len());
        let cells = n[0] * n[1] * n[2];
        let grid = Grid {
            lo,
            width,
            n,
            start: Vec::new(),
            points: Vec::new(),
            order: Vec::new(),
        };
        // Counting sort by cell.
        let keys: Vec<u32> = points.par_iter().map(|p| grid.cell_of(p) as u32).collect();
        let mut start = vec![0u32; cells + 1];
        for &c in &keys {
            start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start[..cells].to_vec();
        let mut order = vec![0u32; points.len()];
        for (i, &c) in keys.iter().enumerate() {
            order[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        drop(keys);
        let sorted = order.par_iter().map(|&i| points[i as usize]).collect();
        drop(points);
        Some(Grid {
            start,
            points: sorted,
            order,
            ..grid
        })
    }

    fn coord(&self, x: f64, k: usize) -> usize {
        // `as` saturates: points outside the grid (and NaN) land in the border cells.
        (((x - self.lo[k]) / self.width[k]) as usize).min(self.n[k] - 1)
    }

    fn cell_of(&self, p: &[f64; 3]) -> usize {
        let [i, j, k] = [0, 1, 2].map(|a| self.coord(p[a], a));
        (k * self.n[1] + j) * self.n[0] + i
    }

    /// The runs of sorted points that hold every point within the grid's radius of `p`: one
    /// range of indices into [`Grid::points`] per row of the 3 × 3 × 3 block around `p`'s cell.
    pub fn near(&self, p: &[f64; 3]) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        let c = [0, 1, 2].map(|a| self.coord(p[a], a));
        let lo = c.map(|x| x.saturating_sub(1));
        let hi = [0, 1, 2].map(|a| (c[a] + 1).min(self.n[a] - 1));
        let rows = hi[1] - lo[1] + 1;
        let count = (hi[2] - lo[2] + 1) * rows;
        (0..count).map(move |r| {
            let (k, j) = (lo[2] + r / rows, lo[1] + r % rows);
            let row = (k * self.n[1] + j) * self.n[0];
            self.start[row + lo[0]] as usize..self.start[row + hi[0] + 1] as usize
        })
    }
}

/// Cells per axis and their widths for points spanning `lo..=hi`: as many cells as fit at
/// `radius` wide, fewer if that would be more than [`CELLS_PER_POINT`] per point.
fn cell_counts(lo: [f64; 3], hi: [f64; 3], radius: f64, points: usize) -> ([usize; 3], [f64; 3]) {
    let budget = (CELLS_PER_POINT * points).max(1) as f64;
    let mut r = radius;
    loop {
        let n = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / r).floor().clamp(1.0, 1e6));
        if n[0] * n[1] * n[2] <= budget {
            let width = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / n[k]).max(r));
            return (n.map(|x| x as usize), width);
        }
        r *= 1.25;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every point within the radius of a query is in one of the runs `near` gives, for
    /// random points in boxes of several shapes (flat, thin, cubic) and radii.
    #[test]
    fn near_covers_every_point_within_the_radius() {
        let mut rng = crate::test_rng::Lcg::new(12345);
        let mut rnd = || rng.unit();
        for (ext, radius) in [
            ([10.0, 10.0, 10.0], 1.0),
            ([50.0, 3.0, 0.0], 0.7),
            ([2.0, 2.0, 2.0], 5.0),
        ] {
            let pts: Vec<[f64; 3]> = (0..600).map(|_| ext.map(|e| e * rnd())).collect();
            let g = Grid::new(pts.clone(), radius).unwrap();
            for q in pts.iter().take(100) {
                let mut found: Vec<u32> = g
                    .near(q)
                    .flatten()
                    .filter(|&s| {
                        let p = g.points[s];
                        (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>() <= radius * radius
                    })
                    .map(|s| g.order[s])
                    .collect();
                found.sort_unstable();
                let want: Vec<u32> = (0..pts.len() as u32)
                    .filter(|&i| {
                        let p = pts[i as usize];
                        (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>() <= radius * radius
                    })
                    .collect();
                assert_eq!(found, want);
            }
        }
    }
}
