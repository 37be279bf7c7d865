//! The rows of a parsed particle table turned into a packing's arrays, checked value by value,
//! on every core: the rows are converted in parallel chunks, and duplicate ids are found with
//! a table indexed by id where the ids are dense (LAMMPS numbers atoms 1..N), a hash map
//! where they are not. The error reported is the one a row-by-row pass meets first: the
//! earliest row, and within a row the checks in the order id, duplicate id, type, position,
//! radius, image.

use super::frame::RawFrame;
use crate::cell::{Cell, CellGeometry, Dim};
use crate::error::{Error, ParseErrorKind};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::Path;

/// Where each quantity is in a row, and how to read it.
pub(crate) struct Columns<'a> {
    pub coords: [usize; 2],
    pub z: Option<usize>,
    pub scaled: bool,
    pub radius: Option<(usize, f64)>,
    pub default_radius: f64,
    pub id: Option<usize>,
    pub kind: Option<usize>,
    pub images: Option<[Option<usize>; 3]>,
    pub dim: Dim,
    pub geom: &'a CellGeometry,
    pub cell: &'a Cell,
    pub bounds: &'a super::boxbounds::BoxBounds,
    pub rotation: Option<[[f64; 3]; 3]>,
}

/// The arrays of a packing, one entry per row.
pub(crate) struct Rows {
    pub ids: Vec<u64>,
    pub types: Vec<u32>,
    pub positions: Vec<[f64; 3]>,
    pub radii: Vec<f64>,
    pub images: Option<Vec<[i32; 3]>>,
}

/// One row's id, type, position and radius.
type RowValues = (u64, u32, [f64; 3], f64);

/// A row's first failed check: the row, whether it failed at its id (which comes before the
/// duplicate check), and the error.
type RowError = (usize, bool, Error);

/// Rows per parallel task.
const CHUNK: usize = 1 << 14;

/// Convert and check every row of `raw`.
pub(crate) fn convert(raw: &RawFrame, c: &Columns, file: &Path) -> Result<Rows, Error> {
    let n = raw.header.count;
    let mut out = Rows {
        ids: vec![0; n],
        types: vec![0; n],
        positions: vec![[0.0; 3]; n],
        radii: vec![0.0; n],
        images: None,
    };
    let err = |row: usize, kind| Error::Parse {
        file: file.to_path_buf(),
        line: raw.header.data_line + row,
        kind,
    };
    let first = out
        .ids
        .par_chunks_mut(CHUNK)
        .zip(out.types.par_chunks_mut(CHUNK))
        .zip(out.positions.par_chunks_mut(CHUNK))
        .zip(out.radii.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(k, (((ids, types), pos), radii))| {
            for r in 0..ids.len() {
                let row = k * CHUNK + r;
                let v = row_values(raw, c, row)
                    .map_err(|(at_id, kind)| (row, at_id, err(row, kind)))?;
                (ids[r], types[r], pos[r], radii[r]) = v;
            }
            Ok(())
        })
        .find_first(|r: &Result<(), RowError>| r.is_err())
        .and_then(Result::err);
    let mut first = first;
    if let Some(cols) = c.images {
        let mut im = vec![[0i32; 3]; n];
        let bad = im
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(k, chunk)| {
                for (r, slot) in chunk.iter_mut().enumerate() {
                    let row = k * CHUNK + r;
                    *slot =
                        row_image(raw, cols, row).map_err(|kind| (row, false, err(row, kind)))?;
                }
                Ok(())
            })
            .find_first(|r: &Result<(), RowError>| r.is_err())
            .and_then(Result::err);
        // At one row the image check comes last.
        if let Some(b) = bad
            && first.as_ref().is_none_or(|f| b.0 < f.0)
        {
            first = Some(b);
        }
        out.images = Some(im);
    }
    // Ids before the first failed row are all valid; so is that row's, unless the id failed.
    let limit = first
        .as_ref()
        .map_or(n, |f| if f.1 { f.0 } else { f.0 + 1 });
    if let Some((row, first_row)) = first_duplicate(&out.ids[..limit]) {
        return Err(err(
            row,
            ParseErrorKind::DuplicateId {
                id: out.ids[row],
                first_line: raw.header.data_line + first_row,
            },
        ));
    }
    match first {
        Some((_, _, e)) => Err(e),
        None => Ok(out),
    }
}

/// An id, type, position and radius of one row, or the failed check (and whether it was the
/// id's).
fn row_values(raw: &RawFrame, c: &Columns, i: usize) -> Result<RowValues, (bool, ParseErrorKind)> {
    let id = match c.id {
        Some(col) => {
            let v =
                integer(raw.at(i, col), "id", 9.007_199_254_740_992e15).map_err(|k| (true, k))?;
            if v < 0.0 {
                return Err((true, negative("id", v)));
            }
            v as u64
        }
        None => i as u64 + 1,
    };
    let late = |k| (false, k);
    let t = match c.kind {
        Some(col) => {
            let v = integer(raw.at(i, col), "type", u32::MAX as f64).map_err(late)?;
            if v < 0.0 {
                return Err(late(negative("type", v)));
            }
            v as u32
        }
        None => 1,
    };
    let [cx, cy] = c.coords;
    let mut x = [
        raw.at(i, cx),
        raw.at(i, cy),
        c.z.map_or(0.0, |col| raw.at(i, col)),
    ];
    if c.scaled {
        x = c.geom.to_cartesian(x);
    } else if let Some(r) = &c.rotation {
        x = c.bounds.to_restricted(r, x);
    }
    // Non-periodic axes: the particle must be inside the box (with room for %g rounding).
    let s = c.geom.to_fractional(x);
    let periodic = c.geom.periodic();
    for k in 0..c.dim.n() {
        if !periodic[k] && !(-1e-6..=1.0 + 1e-6).contains(&s[k]) {
            let lo = c.cell.origin[k];
            let hi = lo + c.cell.edges[k][k];
            return Err(late(ParseErrorKind::OutsideBox {
                id,
                axis: ['x', 'y', 'z'][k],
                value: x[k],
                lo,
                hi,
            }));
        }
    }
    let r = match c.radius {
        Some((col, scale)) => raw.at(i, col) * scale,
        None => c.default_radius,
    };
    if !(r > 0.0) {
        return Err(late(ParseErrorKind::NonPositiveRadius { id, radius: r }));
    }
    Ok((id, t, x, r))
}

fn row_image(
    raw: &RawFrame,
    cols: [Option<usize>; 3],
    i: usize,
) -> Result<[i32; 3], ParseErrorKind> {
    let mut im = [0i32; 3];
    for (k, col) in cols.iter().enumerate() {
        if let Some(col) = col {
            im[k] = integer(raw.at(i, *col), ["ix", "iy", "iz"][k], i32::MAX as f64)? as i32;
        }
    }
    Ok(im)
}

fn integer(v: f64, name: &str, max: f64) -> Result<f64, ParseErrorKind> {
    if v.fract() != 0.0 || v.abs() > max {
        Err(ParseErrorKind::OutOfRange {
            column: name.into(),
            why: format!("{v} is not an integer in range"),
        })
    } else {
        Ok(v)
    }
}

fn negative(name: &str, v: f64) -> ParseErrorKind {
    ParseErrorKind::OutOfRange {
        column: name.into(),
        why: format!("{v} is negative"),
    }
}

/// The first row whose id an earlier row has, with that earlier row.
fn first_duplicate(ids: &[u64]) -> Option<(usize, usize)> {
    let (lo, hi) = ids
        .par_iter()
        .fold(|| (u64::MAX, 0), |(a, b), &x| (a.min(x), b.max(x)))
        .reduce(|| (u64::MAX, 0), |(a, b), (c, d)| (a.min(c), b.max(d)));
    if ids.is_empty() {
        return None;
    }
    let span = hi - lo;
    if span < 4 * ids.len() as u64 + 64 && ids.len() < u32::MAX as usize {
        // Dense ids: a table of first rows, 4 bytes an id.
        let mut seen = vec![u32::MAX; span as usize + 1];
        for (row, &id) in ids.iter().enumerate() {
            let slot = &mut seen[(id - lo) as usize];
            if *slot != u32::MAX {
                return Some((row, *slot as usize));
            }
            *slot = row as u32;
        }
        return None;
    }
    // A fast hasher (the default SipHash took 5% of a 10^6-sphere run).
    let mut seen: HashMap<u64, usize, foldhash::fast::FixedState> =
        HashMap::with_capacity_and_hasher(ids.len(), foldhash::fast::FixedState::default());
    for (row, &id) in ids.iter().enumerate() {
        if let Some(first) = seen.insert(id, row) {
            return Some((row, first));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::first_duplicate;

    #[test]
    fn duplicates_dense_and_sparse() {
        assert_eq!(first_duplicate(&[3, 1, 2, 5, 1, 3]), Some((4, 1)));
        assert_eq!(first_duplicate(&[3, 1, 2]), None);
        assert_eq!(first_duplicate(&[]), None);
        let sparse = [7, 1 << 40, 9, 1 << 50, 1 << 40];
        assert_eq!(first_duplicate(&sparse), Some((4, 1)));
        assert_eq!(first_duplicate(&sparse[..4]), None);
    }
}
