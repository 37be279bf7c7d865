//! The legacy VTK format (`# vtk DataFile Version 2.0` to `5.1`), ASCII only: the sections
//! LIGGGHTS writes (`POINTS`, cell blocks with or without the 5.x `OFFSETS`/`CONNECTIVITY`,
//! `POINT_DATA` / `CELL_DATA` with `FIELD`, `SCALARS`, `VECTORS`, and the rectilinear
//! `X_COORDINATES`... of the bounding-box files). Errors name the line.

use super::frame::shorten;
use super::vtk::{DataArray, VtkData};
use crate::error::{Error, ParseErrorKind, Result};
use std::path::Path;

/// A cursor over the whitespace-separated tokens of the file, with line numbers.
struct Tokens<'a> {
    lines: Vec<&'a str>,
    line: usize,
    col: usize,
    path: &'a Path,
}

impl<'a> Tokens<'a> {
    fn err(&self, kind: ParseErrorKind) -> Error {
        Error::Parse {
            file: self.path.to_path_buf(),
            line: (self.line + 1).min(self.lines.len()),
            kind,
        }
    }

    /// The next token, or `None` at the end of the file.
    fn token(&mut self) -> Option<&'a str> {
        while self.line < self.lines.len() {
            let rest = &self.lines[self.line][self.col..];
            let trimmed = rest.trim_start();
            if trimmed.is_empty() {
                self.line += 1;
                self.col = 0;
                continue;
            }
            let start = self.col + (rest.len() - trimmed.len());
            let len = trimmed
                .find(|c: char| c.is_ascii_whitespace())
                .unwrap_or(trimmed.len());
            self.col = start + len;
            return Some(&self.lines[self.line][start..start + len]);
        }
        None
    }

    fn want(&mut self, what: &str) -> Result<&'a str> {
        self.token().ok_or_else(|| {
            self.err(ParseErrorKind::Truncated {
                expected: what.into(),
            })
        })
    }

    fn count(&mut self, what: &str) -> Result<usize> {
        let t = self.want(what)?;
        t.parse().map_err(|_| {
            self.err(ParseErrorKind::NotANumber {
                column: what.into(),
                token: shorten(t),
            })
        })
    }

    fn numbers(&mut self, n: Option<usize>, what: &str) -> Result<Vec<f64>> {
        // A count whose product overflows cannot be met by the text that follows.
        let n = n.ok_or_else(|| {
            self.err(ParseErrorKind::Other(format!(
                "the number of values of {what} is too large"
            )))
        })?;
        let mut v = Vec::with_capacity(n.min(1 << 24));
        for _ in 0..n {
            let t = self.want(&format!("{n} values of {what}"))?;
            let x: f64 = t.parse().map_err(|_| {
                self.err(ParseErrorKind::NotANumber {
                    column: what.into(),
                    token: shorten(t),
                })
            })?;
            v.push(x);
        }
        Ok(v)
    }

    /// Skip the rest of the current line and lines up to the next empty one (`METADATA`).
    fn skip_block(&mut self) {
        self.line += 1;
        self.col = 0;
        while self.line < self.lines.len() && !self.lines[self.line].trim().is_empty() {
            self.line += 1;
        }
    }
}

/// Parse a legacy VTK file.
pub fn parse(bytes: &[u8], path: &Path) -> Result<VtkData> {
    let text = std::str::from_utf8(bytes).map_err(|_| Error::Parse {
        file: path.to_path_buf(),
        line: 0,
        kind: ParseErrorKind::Other(
            "binary legacy VTK is not read: write ASCII (`dump_modify ID binary no`, LIGGGHTS's default)"
                .into(),
        ),
    })?;
    let lines: Vec<&str> = text.lines().collect();
    let mut t = Tokens {
        lines,
        line: 0,
        col: 0,
        path,
    };
    let format = t.lines.get(2).map(|l| l.trim()).unwrap_or("");
    if format != "ASCII" {
        t.line = 2;
        return Err(t.err(ParseErrorKind::UnexpectedItem {
            expected: "`ASCII` on the third line (binary legacy VTK is not read: `dump_modify ID binary no`)".into(),
            found: shorten(format),
        }));
    }
    t.line = 3;
    let mut out = VtkData::default();
    let mut target_points = true;
    while let Some(key) = t.token() {
        section(&mut t, key, &mut out, &mut target_points)?;
    }
    Ok(out)
}

/// Read one keyword's section.
fn section(t: &mut Tokens, key: &str, out: &mut VtkData, on_points: &mut bool) -> Result<()> {
    match key {
        "DATASET" => {
            t.want("the dataset type")?;
        }
        "POINTS" => {
            let n = t.count("the number of points")?;
            let ty = t.want("the points' data type")?;
            out.single_precision = ty == "float";
            let v = t.numbers(n.checked_mul(3), "POINTS")?;
            out.points = v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        }
        "VERTICES" | "LINES" | "POLYGONS" | "TRIANGLE_STRIPS" | "CELLS" => {
            let n = t.count("the number of cells")?;
            let size = t.count("the size of the cell list")?;
            out.ncells = cells(t, n, size)?;
        }
        "CELL_TYPES" => {
            let n = t.count("the number of cell types")?;
            t.numbers(Some(n), "CELL_TYPES")?;
        }
        "POINT_DATA" | "CELL_DATA" => {
            *on_points = key == "POINT_DATA";
            t.count("the number of tuples")?;
        }
        "FIELD" => {
            t.want("the field's name")?;
            let k = t.count("the number of arrays")?;
            for _ in 0..k {
                let name = t.want("an array name")?.to_string();
                let ncomp = t.count("the number of components")?;
                let ntup = t.count("the number of tuples")?;
                t.want("the array's data type")?;
                let values = t.numbers(ncomp.checked_mul(ntup), &name)?;
                push(out, *on_points, name, ncomp, values);
            }
        }
        "SCALARS" => {
            let name = t.want("the scalars' name")?.to_string();
            t.want("the scalars' data type")?;
            let mut ncomp = 1;
            let mut next = t.want("LOOKUP_TABLE")?;
            if next != "LOOKUP_TABLE" {
                ncomp = next.parse().unwrap_or(1);
                next = t.want("LOOKUP_TABLE")?;
            }
            if next != "LOOKUP_TABLE" {
                return Err(t.err(ParseErrorKind::UnexpectedItem {
                    expected: "LOOKUP_TABLE".into(),
                    found: shorten(next),
                }));
            }
            t.want("the lookup table's name")?;
            let n = tuples(out, *on_points);
            let values = t.numbers(n.checked_mul(ncomp), &name)?;
            push(out, *on_points, name, ncomp, values);
        }
        "VECTORS" | "NORMALS" | "TENSORS" => {
            let name = t.want("the array's name")?.to_string();
            t.want("the array's data type")?;
            let ncomp = if key == "TENSORS" { 9 } else { 3 };
            let n = tuples(out, *on_points);
            let values = t.numbers(n.checked_mul(ncomp), &name)?;
            push(out, *on_points, name, ncomp, values);
        }
        "DIMENSIONS" => {
            t.numbers(Some(3), "DIMENSIONS")?;
        }
        "X_COORDINATES" | "Y_COORDINATES" | "Z_COORDINATES" => {
            let n = t.count("the number of coordinates")?;
            t.want("the coordinates' data type")?;
            let v = t.numbers(Some(n), key)?;
            let c = out.coordinates.get_or_insert_with(Default::default);
            c[usize::from(key.as_bytes()[0] - b'X')] = v;
        }
        "METADATA" => t.skip_block(),
        other => {
            return Err(t.err(ParseErrorKind::UnexpectedItem {
                expected: "a legacy VTK section (POINTS, VERTICES, LINES, CELLS, POINT_DATA, CELL_DATA, FIELD, SCALARS, VECTORS, ...)".into(),
                found: shorten(other),
            }));
        }
    }
    Ok(())
}

/// Read a cell block (5.x `OFFSETS` + `CONNECTIVITY`, or the older flat list); the cell count.
fn cells(t: &mut Tokens, n: usize, size: usize) -> Result<usize> {
    let save = (t.line, t.col);
    if t.token() == Some("OFFSETS") {
        t.want("the offsets' data type")?;
        t.numbers(Some(n), "OFFSETS")?;
        let c = t.want("CONNECTIVITY")?;
        if c != "CONNECTIVITY" {
            return Err(t.err(ParseErrorKind::UnexpectedItem {
                expected: "CONNECTIVITY".into(),
                found: shorten(c),
            }));
        }
        t.want("the connectivity's data type")?;
        t.numbers(Some(size), "CONNECTIVITY")?;
        Ok(n.saturating_sub(1))
    } else {
        (t.line, t.col) = save;
        t.numbers(Some(size), "the cell list")?;
        Ok(n)
    }
}

fn tuples(out: &VtkData, on_points: bool) -> usize {
    if on_points {
        out.points.len()
    } else {
        out.ncells
    }
}

fn push(out: &mut VtkData, on_points: bool, name: String, ncomp: usize, values: Vec<f64>) {
    let a = DataArray {
        name,
        ncomp,
        values,
    };
    if on_points {
        out.point_data.push(a);
    } else {
        out.cell_data.push(a);
    }
}
