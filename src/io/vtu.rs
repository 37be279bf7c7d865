//! A small VTK XML unstructured-grid (`.vtu`) writer for particles: one vertex cell per
//! particle at its centre and one point-data array per quantity, in ASCII, every float in the
//! shortest form that reads back exactly. ParaView, the VTK library and OVITO read it.
//!
//! The file is written beside its final name and renamed into place, so that a failed write
//! never leaves a half-written file under that name.

use crate::error::{Error, Result};
use std::fmt::Write as _;
use std::path::Path;

/// One point-data array: a name and one value per particle (or `ncomp` values per particle).
#[derive(Debug, Clone, Copy)]
pub struct PointArray<'a> {
    /// The array's name as ParaView shows it.
    pub name: &'a str,
    /// Components per particle (1 for a scalar, 3 for a vector).
    pub ncomp: usize,
    /// The values, particle by particle.
    pub values: ArrayValues<'a>,
}

/// The values of a [`PointArray`], typed as VTK stores them.
#[derive(Debug, Clone, Copy)]
pub enum ArrayValues<'a> {
    /// `Float64`.
    F64(&'a [f64]),
    /// `Int64` (particle ids).
    I64(&'a [u64]),
    /// `Int32` (particle types).
    I32(&'a [u32]),
}

impl ArrayValues<'_> {
    fn len(&self) -> usize {
        match self {
            ArrayValues::F64(v) => v.len(),
            ArrayValues::I64(v) => v.len(),
            ArrayValues::I32(v) => v.len(),
        }
    }
}

/// A float as VTK's ASCII reader takes it: exact shortest form; `nan`, `inf`, `-inf`.
fn float(out: &mut String, v: f64) {
    if v.is_nan() {
        out.push_str("nan");
    } else if v.is_infinite() {
        out.push_str(if v > 0.0 { "inf" } else { "-inf" });
    } else {
        let _ = write!(out, "{v:?}");
    }
}

/// Write values, a few to a line.
fn values(out: &mut String, v: ArrayValues) {
    let n = v.len();
    for i in 0..n {
        out.push(if i % 6 == 0 { '\n' } else { ' ' });
        match v {
            ArrayValues::F64(x) => float(out, x[i]),
            ArrayValues::I64(x) => {
                let _ = write!(out, "{}", x[i]);
            }
            ArrayValues::I32(x) => {
                let _ = write!(out, "{}", x[i]);
            }
        }
    }
    out.push('\n');
}

fn data_array(out: &mut String, a: &PointArray) {
    let ty = match a.values {
        ArrayValues::F64(_) => "Float64",
        ArrayValues::I64(_) => "Int64",
        ArrayValues::I32(_) => "Int32",
    };
    let name = escape(a.name);
    let _ = write!(
        out,
        "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{}\" format=\"ascii\">",
        a.ncomp
    );
    values(out, a.values);
    out.push_str("</DataArray>\n");
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The VTU text for `points` with the given point arrays. Arrays whose length is not
/// `ncomp × points` are an error (named in it).
pub fn vtu_text(points: &[[f64; 3]], arrays: &[PointArray], title: &str) -> Result<String> {
    let n = points.len();
    for a in arrays {
        if a.values.len() != a.ncomp * n {
            return Err(Error::Invalid(format!(
                "VTU array `{}` has {} values for {n} points × {} components",
                a.name,
                a.values.len(),
                a.ncomp
            )));
        }
    }
    let mut s = String::with_capacity(64 * n * (arrays.len() + 4));
    let _ = write!(
        s,
        "<?xml version=\"1.0\"?>\n<!-- {} -->\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n<PointData>\n",
        escape(title).replace("--", "- -")
    );
    for a in arrays {
        data_array(&mut s, a);
    }
    s.push_str("</PointData>\n<Points>\n");
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    data_array(
        &mut s,
        &PointArray {
            name: "Points",
            ncomp: 3,
            values: ArrayValues::F64(&flat),
        },
    );
    s.push_str("</Points>\n<Cells>\n");
    let conn: Vec<u64> = (0..n as u64).collect();
    let offsets: Vec<u64> = (1..=n as u64).collect();
    for (name, v) in [("connectivity", &conn), ("offsets", &offsets)] {
        data_array(
            &mut s,
            &PointArray {
                name,
                ncomp: 1,
                values: ArrayValues::I64(v),
            },
        );
    }
    // Cell type 1 is VTK_VERTEX.
    s.push_str("<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">");
    for i in 0..n {
        s.push_str(if i % 30 == 0 { "\n1" } else { " 1" });
    }
    s.push_str("\n</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    Ok(s)
}

/// Write `text` to `path` through a temporary file in the same folder, renamed into place
/// (see [`super::atomic`]).
pub fn write_atomically(path: &Path, text: &str) -> Result<()> {
    super::atomic::write_text(path, text)
}
