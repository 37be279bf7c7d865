//! The VTK XML formats (`.vtu`, `.vtp`, `.vtr`) with ASCII data arrays, as LIGGGHTS writes
//! them by default: the `Points`, `PointData`, `CellData` and rectilinear `Coordinates` of
//! every `Piece`. Binary and appended arrays are refused with a message saying so.

use super::vtk::{DataArray, VtkData};
use crate::error::{Error, ParseErrorKind, Result};
use roxmltree::{Document, Node};
use std::path::Path;

fn err(path: &Path, line: usize, kind: ParseErrorKind) -> Error {
    Error::Parse {
        file: path.to_path_buf(),
        line,
        kind,
    }
}

fn line_of(doc: &Document, n: Node) -> usize {
    doc.text_pos_at(n.range().start).row as usize
}

/// Parse a VTK XML file.
pub fn parse(bytes: &[u8], path: &Path) -> Result<VtkData> {
    let text = std::str::from_utf8(bytes).map_err(|_| err(path, 0, ParseErrorKind::NotText))?;
    let doc = Document::parse(text).map_err(|e| {
        err(
            path,
            e.pos().row as usize,
            ParseErrorKind::Other(format!("not well-formed XML: {e}")),
        )
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "VTKFile" {
        return Err(err(
            path,
            line_of(&doc, root),
            ParseErrorKind::UnexpectedItem {
                expected: "a `<VTKFile>` root element".into(),
                found: root.tag_name().name().to_string(),
            },
        ));
    }
    let mut out = VtkData::default();
    for piece in root.descendants().filter(|n| n.has_tag_name("Piece")) {
        read_piece(&doc, piece, path, &mut out)?;
    }
    Ok(out)
}

fn read_piece(doc: &Document, piece: Node, path: &Path, out: &mut VtkData) -> Result<()> {
    let ncells: usize = [
        "NumberOfCells",
        "NumberOfVerts",
        "NumberOfLines",
        "NumberOfPolys",
    ]
    .iter()
    .filter_map(|a| piece.attribute(*a).and_then(|v| v.parse::<usize>().ok()))
    .sum();
    out.ncells += ncells;
    for child in piece.children().filter(Node::is_element) {
        match child.tag_name().name() {
            "Points" => {
                for a in child.children().filter(|n| n.has_tag_name("DataArray")) {
                    let (arr, single) = read_array(doc, a, path)?;
                    if arr.ncomp != 3 {
                        return Err(err(
                            path,
                            line_of(doc, a),
                            ParseErrorKind::Other(format!(
                                "`<Points>` with {} components per point, not 3",
                                arr.ncomp
                            )),
                        ));
                    }
                    out.single_precision |= single;
                    out.points
                        .extend(arr.values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
                }
            }
            "PointData" | "CellData" => {
                let on_points = child.has_tag_name("PointData");
                for a in child.children().filter(|n| n.has_tag_name("DataArray")) {
                    let (arr, _) = read_array(doc, a, path)?;
                    let list = if on_points {
                        &mut out.point_data
                    } else {
                        &mut out.cell_data
                    };
                    match list.iter_mut().find(|x| x.name == arr.name) {
                        Some(x) => x.values.extend(arr.values),
                        None => list.push(arr),
                    }
                }
            }
            "Coordinates" => {
                let mut c: [Vec<f64>; 3] = Default::default();
                let arrays = child.children().filter(|n| n.has_tag_name("DataArray"));
                for (k, a) in arrays.take(3).enumerate() {
                    c[k] = read_array(doc, a, path)?.0.values;
                }
                out.coordinates = Some(c);
            }
            _ => {}
        }
    }
    Ok(())
}

/// One ASCII `<DataArray>`, and whether it is single precision.
fn read_array(doc: &Document, a: Node, path: &Path) -> Result<(DataArray, bool)> {
    let line = line_of(doc, a);
    let format = a.attribute("format").unwrap_or("ascii");
    if format != "ascii" {
        return Err(err(
            path,
            line,
            ParseErrorKind::Other(format!(
                "a `{format}` VTK data array: granmod reads ASCII arrays (LIGGGHTS's default; `dump_modify ID binary no`)"
            )),
        ));
    }
    let name = a.attribute("Name").unwrap_or("").to_string();
    let ncomp = match a.attribute("NumberOfComponents") {
        None => 1,
        Some(v) => v.parse::<usize>().ok().filter(|n| *n > 0).ok_or_else(|| {
            err(
                path,
                line,
                ParseErrorKind::NotANumber {
                    column: "NumberOfComponents".into(),
                    token: super::frame::shorten(v),
                },
            )
        })?,
    };
    let single = a.attribute("type") == Some("Float32");
    // Only the array's own text: VTK puts `<InformationKey>` children inside some arrays.
    let mut values = Vec::new();
    for t in a.children().filter(Node::is_text) {
        for tok in t.text().unwrap_or("").split_ascii_whitespace() {
            let v: f64 = tok.parse().map_err(|_| {
                err(
                    path,
                    line_of(doc, t),
                    ParseErrorKind::NotANumber {
                        column: name.clone(),
                        token: super::frame::shorten(tok),
                    },
                )
            })?;
            values.push(v);
        }
    }
    if values.len() % ncomp != 0 {
        return Err(err(
            path,
            line,
            ParseErrorKind::ColumnCount {
                expected: ncomp,
                found: values.len() % ncomp,
            },
        ));
    }
    Ok((
        DataArray {
            name,
            ncomp,
            values,
        },
        single,
    ))
}
