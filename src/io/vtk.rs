//! LIGGGHTS VTK dumps: `dump custom/vtk` particles (legacy `.vtk` polydata, XML `.vtu` /
//! `.vtp`) with the box from the `NAME_boundingBox.vtk` (`.vtr` for XML) file LIGGGHTS writes
//! beside them, and `dump local/gran/vtk` contact lists (one line cell per contact with the
//! contact's arrays as cell data).
//!
//! Both are ASCII in LIGGGHTS's default (`dump_modify ... binary no`); binary and compressed
//! VTK data are refused with a message saying so. LIGGGHTS writes the points in single
//! precision, so every packing read from VTK carries a warning about what that does to
//! overlaps. VTK records no timestep and no boundary flags: the timestep is 0 unless a `*` file
//! set's name gives it, and the box is periodic unless `--box` says otherwise (both warned).

use super::boxbounds::{BoxBounds, BoxShape};
use super::frame::{FrameHeader, RawFrame, Section};
use super::source::{DumpFormat, FrameSource, SourceOptions};
use crate::cell::Boundary;
use crate::error::{Error, ParseErrorKind, Result};
use std::path::{Path, PathBuf};

/// One named data array: `ncomp` values per tuple.
#[derive(Debug, Clone, PartialEq)]
pub struct DataArray {
    /// The array's name.
    pub name: String,
    /// Components per tuple.
    pub ncomp: usize,
    /// The values, tuple by tuple.
    pub values: Vec<f64>,
}

/// What granmod takes from a VTK file: the points and the point and cell arrays.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VtkData {
    /// The points.
    pub points: Vec<[f64; 3]>,
    /// Whether the points were stored as 32-bit floats.
    pub single_precision: bool,
    /// Point data.
    pub point_data: Vec<DataArray>,
    /// Cell data.
    pub cell_data: Vec<DataArray>,
    /// The number of cells.
    pub ncells: usize,
    /// Rectilinear coordinates (the bounding-box files): x, y, z.
    pub coordinates: Option<[Vec<f64>; 3]>,
}

/// Read a VTK file, legacy or XML by its first bytes.
pub fn read_vtk(path: &Path) -> Result<VtkData> {
    parse_vtk(&read_bytes(path)?, path)
}

fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| Error::Io {
        file: path.to_path_buf(),
        source,
    })
}

/// Parse the bytes of a VTK file, legacy or XML by its first bytes; `path` names it.
pub fn parse_vtk(bytes: &[u8], path: &Path) -> Result<VtkData> {
    let head = &bytes[..bytes.len().min(64)];
    match super::source::format_of(head, path) {
        DumpFormat::LegacyVtk => super::vtk_legacy::parse(bytes, path),
        DumpFormat::XmlVtk => super::vtk_xml::parse(bytes, path),
        _ => Err(Error::Parse {
            file: path.to_path_buf(),
            line: 1,
            kind: ParseErrorKind::UnexpectedItem {
                expected: "a VTK file (`# vtk DataFile` or `<?xml`)".into(),
                found: super::frame::shorten(&String::from_utf8_lossy(head)),
            },
        }),
    }
}

/// Column names for an array: its name for one component; for three, LAMMPS's convention
/// (`v` gives `vx vy vz`, `force` of a contact list `fx fy fz`); else `NAME[1]`, `NAME[2]`...
fn column_names(a: &DataArray) -> Vec<String> {
    match a.ncomp {
        1 => vec![a.name.clone()],
        3 => {
            let stem = if a.name == "force" {
                "f"
            } else {
                a.name.as_str()
            };
            ["x", "y", "z"]
                .iter()
                .map(|c| format!("{stem}{c}"))
                .collect()
        }
        n => (1..=n).map(|k| format!("{}[{k}]", a.name)).collect(),
    }
}

/// Lay `arrays` (each with `rows` tuples) side by side after `lead` columns of `lead_values`.
fn table(
    rows: usize,
    lead: &[&str],
    lead_values: &dyn Fn(usize, usize) -> f64,
    arrays: &[DataArray],
) -> (Vec<String>, Vec<f64>) {
    let mut columns: Vec<String> = lead.iter().map(|s| s.to_string()).collect();
    for a in arrays {
        columns.extend(column_names(a));
    }
    let mut data = Vec::with_capacity(rows * columns.len());
    for i in 0..rows {
        for k in 0..lead.len() {
            data.push(lead_values(i, k));
        }
        for a in arrays {
            data.extend_from_slice(&a.values[i * a.ncomp..(i + 1) * a.ncomp]);
        }
    }
    (columns, data)
}

fn header(
    columns: Vec<String>,
    count: usize,
    section: Section,
    b: Option<BoxBounds>,
) -> FrameHeader {
    FrameHeader {
        timestep: 0,
        time: None,
        units: None,
        section,
        count,
        bounds: b,
        columns,
        first_line: 0,
        data_line: 1,
        row_digits: None,
    }
}

/// A `dump local/gran/vtk` file as a contact-list frame: one row per line cell, the columns
/// the cell arrays (`id1 id2 fx fy fz delta ...`).
pub fn contacts_frame(path: &Path) -> Result<RawFrame> {
    contacts_frame_from_bytes(&read_bytes(path)?, path)
}

/// [`contacts_frame`] from the bytes of the file; `path` names it.
pub fn contacts_frame_from_bytes(bytes: &[u8], path: &Path) -> Result<RawFrame> {
    let v = parse_vtk(bytes, path)?;
    let arrays: Vec<DataArray> = v
        .cell_data
        .into_iter()
        .filter(|a| a.values.len() == a.ncomp * v.ncells)
        .collect();
    if arrays.is_empty() {
        return Err(Error::Parse {
            file: path.to_path_buf(),
            line: 0,
            kind: ParseErrorKind::MissingColumn {
                needed: "cell data arrays (`id1`, `id2`, ...) as `dump local/gran/vtk` writes"
                    .into(),
            },
        });
    }
    let (columns, data) = table(v.ncells, &[], &|_, _| 0.0, &arrays);
    Ok(RawFrame {
        header: header(columns, v.ncells, Section::Entries, None),
        data,
    })
}

/// The reader of one VTK particle file (a single frame).
pub struct VtkReader {
    path: PathBuf,
    frame: Option<RawFrame>,
    warnings: Vec<String>,
}

impl VtkReader {
    /// Read the particle file `path` and find its box.
    pub fn open(path: &Path, opts: &SourceOptions) -> Result<VtkReader> {
        VtkReader::from_bytes(&read_bytes(path)?, path, opts)
    }

    /// Read a VTK particle file from its bytes; `path` names it (and locates its box file).
    pub fn from_bytes(bytes: &[u8], path: &Path, opts: &SourceOptions) -> Result<VtkReader> {
        let v = parse_vtk(bytes, path)?;
        let n = v.points.len();
        if n == 0 {
            return Err(Error::Parse {
                file: path.to_path_buf(),
                line: 0,
                kind: ParseErrorKind::MissingColumn {
                    needed: "the particle positions (VTK `POINTS`, or `<Points>` in XML): this file has none"
                        .into(),
                },
            });
        }
        let mut warnings = Vec::new();
        if v.single_precision {
            warnings.push(format!(
                "{}: the VTK points are single precision (about 7 significant digits, 6 in legacy ASCII): positions carry errors of about 1e-7 to 1e-6 of a coordinate, so overlaps of that size are lost or invented; give a contact tolerance, or dump full-precision text for analysis",
                path.display()
            ));
        }
        let (bounds, box_note) = find_box(path, opts)?;
        warnings.extend(box_note);
        warnings.push(format!(
            "{}: VTK files record no timestep (taken as 0 unless a `*` file set names it)",
            path.display()
        ));
        let arrays: Vec<DataArray> = v
            .point_data
            .into_iter()
            .filter(|a| {
                a.values.len() == a.ncomp * n && !["x", "y", "z"].contains(&a.name.as_str())
            })
            .collect();
        let pts = &v.points;
        let (columns, data) = table(n, &["x", "y", "z"], &|i, k| pts[i][k], &arrays);
        Ok(VtkReader {
            path: path.to_path_buf(),
            frame: Some(RawFrame {
                header: header(columns, n, Section::Atoms, Some(bounds)),
                data,
            }),
            warnings,
        })
    }
}

/// The box of a VTK particle file: `--box`, else the set's or the sibling `_boundingBox` file.
fn find_box(path: &Path, opts: &SourceOptions) -> Result<(BoxBounds, Option<String>)> {
    if let Some(b) = &opts.bounds {
        return Ok((b.clone(), None));
    }
    let file = opts.box_file.clone().or_else(|| sibling_box(path));
    let Some(file) = file.filter(|f| f.exists()) else {
        return Err(Error::Parse {
            file: path.to_path_buf(),
            line: 0,
            kind: ParseErrorKind::Other(format!(
                "no box: expected the `_boundingBox` file LIGGGHTS writes beside a VTK dump ({}), or give the box with --box \"xlo xhi ylo yhi zlo zhi\"",
                sibling_box(path).map_or("?".into(), |p| p.display().to_string())
            )),
        });
    };
    let v = read_vtk(&file)?;
    let Some([x, y, z]) = v.coordinates.filter(|c| c.iter().all(|a| a.len() >= 2)) else {
        return Err(Error::Parse {
            file: file.clone(),
            line: 0,
            kind: ParseErrorKind::UnknownBoxFormat {
                found: "a bounding-box file without rectilinear X/Y/Z coordinates (a triclinic LIGGGHTS box?): give the box with --box".into(),
            },
        });
    };
    let lo = [x[0], y[0], z[0]];
    let hi = [x[x.len() - 1], y[y.len() - 1], z[z.len() - 1]];
    let b = BoxBounds {
        shape: BoxShape::Orthogonal { lo, hi },
        boundary: [[Boundary::Periodic; 2]; 3],
        flags_given: false,
    };
    b.to_cell(crate::cell::Dim::Three)
        .map_err(|kind| Error::Parse {
            file: file.clone(),
            line: 0,
            kind,
        })?;
    let note = format!(
        "{}: the box comes from {} (written with 6 significant digits) and is taken as periodic on every axis, since VTK records no boundary flags; give --box with flags to say otherwise",
        path.display(),
        file.display()
    );
    Ok((b, Some(note)))
}

/// `DIR/NAME_boundingBox.vtk` for `DIR/NAME.vtk`; `.vtr` for `.vtu` and `.vtp`.
fn sibling_box(path: &Path) -> Option<PathBuf> {
    let stem = path.file_stem()?.to_string_lossy().into_owned();
    let ext = path.extension()?.to_string_lossy().into_owned();
    let ext = if ext == "vtk" { ext } else { "vtr".into() };
    Some(path.with_file_name(format!("{stem}_boundingBox.{ext}")))
}

impl FrameSource for VtkReader {
    fn path(&self) -> &Path {
        &self.path
    }

    fn next_raw(&mut self) -> Result<Option<RawFrame>> {
        Ok(self.frame.take())
    }

    fn skip(&mut self) -> Result<bool> {
        Ok(self.frame.take().is_some())
    }

    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    fn timestep_hint(&mut self, timestep: u64) {
        if let Some(f) = self.frame.as_mut() {
            f.header.timestep = timestep;
        }
        self.warnings.retain(|w| !w.contains("record no timestep"));
    }
}
