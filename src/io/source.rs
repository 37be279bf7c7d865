//! Where the frames of a particle dump come from: the formats other than LAMMPS text (binary
//! dumps, LIGGGHTS VTK, per-rank `%` and per-frame `*` file sets) behind one trait, and the
//! choice among them by the file's first bytes and its name.
//!
//! Every source hands out [`RawFrame`]s, the same shape the text reader parses into, so that
//! [`crate::io::dump::to_packing`] checks and converts every format the same way. For sources
//! without line numbers (binary, VTK), the `line` of an error about a particle is its 1-based
//! row in the frame.

use super::boxbounds::BoxBounds;
use super::frame::RawFrame;
use crate::error::{Error, Result};
use std::io::Read;
use std::path::{Path, PathBuf};

/// A reader of frames in one of the non-text formats (or a file set of any format).
pub trait FrameSource: Send {
    /// The file (or file pattern) being read, for messages.
    fn path(&self) -> &Path;
    /// Read the next frame, or `None` at the end.
    fn next_raw(&mut self) -> Result<Option<RawFrame>>;
    /// Skip the next frame without converting its numbers; `false` at the end.
    fn skip(&mut self) -> Result<bool>;
    /// The last frame and its 0-based index, reading no more of the others than it must;
    /// `None` when there is no frame. The source is used up afterwards.
    fn read_last(&mut self) -> Result<Option<(usize, RawFrame)>> {
        let mut last = None;
        let mut k = 0;
        while let Some(f) = self.next_raw()? {
            last = Some((k, f));
            k += 1;
        }
        Ok(last)
    }
    /// Warnings that hold for every frame of this source (single-precision points, say).
    fn warnings(&self) -> Vec<String> {
        Vec::new()
    }
    /// The timestep a file set's name gives this file, for formats that record none (VTK).
    fn timestep_hint(&mut self, _timestep: u64) {}
}

/// What a reader needs beyond the file itself for some formats.
#[derive(Debug, Clone, Default)]
pub struct SourceOptions {
    /// Column names of a binary dump from before LAMMPS 2021, whose frames do not name them
    /// (e.g. `id type x y z radius`).
    pub columns: Option<Vec<String>>,
    /// The box, for VTK files (which record none): overrides the `_boundingBox` file.
    pub bounds: Option<BoxBounds>,
    /// The `_boundingBox` file of a VTK dump, where it is not the one beside the file (a file
    /// set names it after its pattern).
    pub box_file: Option<PathBuf>,
}

impl SourceOptions {
    /// From the command-line / scene forms: `columns` as `id,type,x,y,z,radius` (commas or
    /// spaces), `bounds` as `xlo xhi ylo yhi zlo zhi`, optionally `xy xz yz` tilts of the cell
    /// after them, and optionally boundary flags such as `pp pp ff` at the end.
    pub fn from_flags(columns: Option<&str>, bounds: Option<&str>) -> Result<SourceOptions> {
        let columns = columns.map(|c| {
            c.split(|ch: char| ch == ',' || ch.is_ascii_whitespace())
                .filter(|w| !w.is_empty())
                .map(str::to_string)
                .collect::<Vec<_>>()
        });
        if columns.as_ref().is_some_and(|c| c.is_empty()) {
            return Err(Error::Invalid(
                "--columns: expected column names such as id,type,x,y,z,radius".into(),
            ));
        }
        let bounds = bounds.map(parse_box).transpose()?;
        Ok(SourceOptions {
            columns,
            bounds,
            box_file: None,
        })
    }
}

/// Parse the `--box` form of [`SourceOptions::from_flags`].
pub fn parse_box(s: &str) -> Result<BoxBounds> {
    use super::boxbounds::BoxShape;
    use crate::cell::Boundary;
    let bad = |why: &str| {
        Error::Invalid(format!(
            "--box `{s}`: {why}; expected `xlo xhi ylo yhi zlo zhi`, optionally `xy xz yz` after them and boundary flags such as `pp pp ff` at the end"
        ))
    };
    let words: Vec<&str> = s
        .split(|c: char| c == ',' || c.is_ascii_whitespace())
        .filter(|w| !w.is_empty())
        .collect();
    let nums: Vec<f64> = words.iter().map_while(|w| w.parse::<f64>().ok()).collect();
    let flags = &words[nums.len()..];
    if nums.iter().any(|v| !v.is_finite()) {
        return Err(bad("a bound is not finite"));
    }
    let mut boundary = [[Boundary::Periodic; 2]; 3];
    match flags.len() {
        0 => {}
        3 => {
            for (axis, w) in boundary.iter_mut().zip(flags) {
                *axis = Boundary::pair(w)
                    .ok_or_else(|| bad(&format!("`{w}` is not a pair of p, f, s, m")))?;
            }
        }
        _ => return Err(bad("unexpected words after the numbers")),
    }
    let lo = [nums.first(), nums.get(2), nums.get(4)].map(|v| v.copied().unwrap_or(0.0));
    let hi = [nums.get(1), nums.get(3), nums.get(5)].map(|v| v.copied().unwrap_or(0.0));
    let shape = match nums.len() {
        6 => BoxShape::Orthogonal { lo, hi },
        9 => {
            let [xy, xz, yz] = [nums[6], nums[7], nums[8]];
            BoxShape::Triclinic {
                lo_bound: [
                    lo[0] + 0f64.min(xy).min(xz).min(xy + xz),
                    lo[1] + 0f64.min(yz),
                    lo[2],
                ],
                hi_bound: [
                    hi[0] + 0f64.max(xy).max(xz).max(xy + xz),
                    hi[1] + 0f64.max(yz),
                    hi[2],
                ],
                tilt: [xy, xz, yz],
            }
        }
        n => return Err(bad(&format!("{n} numbers, not 6 or 9"))),
    };
    if (0..3).any(|k| !(hi[k] > lo[k])) {
        return Err(bad("an upper bound is not above its lower bound"));
    }
    Ok(BoxBounds {
        shape,
        boundary,
        flags_given: !flags.is_empty(),
    })
}

/// The formats granmod reads particle frames from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DumpFormat {
    /// LAMMPS / LIGGGHTS text dumps, plain, gzip or zstd.
    Text,
    /// LAMMPS binary dumps (`dump custom ... file.bin`).
    Binary,
    /// Legacy VTK (`# vtk DataFile`), as LIGGGHTS `dump custom/vtk` writes to `.vtk`.
    LegacyVtk,
    /// VTK XML (`.vtu`, `.vtp`), as LIGGGHTS `dump custom/vtk` writes to those names.
    XmlVtk,
    /// A name with `%` (one file per MPI rank) or `*` (one file per frame).
    FileSet,
}

/// Decide the format of `path`: a file set when its name has `%` or `*` and no file of that
/// very name exists; otherwise by the first bytes (the VTK headers, the binary dump's magic
/// string) and, for old binary dumps without magic, by the `.bin` ending.
pub fn detect(path: &Path) -> Result<DumpFormat> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let patterned = name.is_some_and(|n| n.contains('%') || n.contains('*'));
    if patterned && !path.exists() {
        return Ok(DumpFormat::FileSet);
    }
    let mut head = [0u8; 64];
    let n = read_head(path, &mut head)?;
    Ok(format_of(&head[..n], path))
}

/// The format of a file from its first bytes (up to 64) and its name.
pub fn format_of(head: &[u8], path: &Path) -> DumpFormat {
    let text = String::from_utf8_lossy(head);
    let trimmed = text.trim_start();
    if trimmed.starts_with("# vtk DataFile") {
        return DumpFormat::LegacyVtk;
    }
    if trimmed.starts_with("<?xml") || trimmed.starts_with("<VTKFile") {
        return DumpFormat::XmlVtk;
    }
    if super::binary::has_magic(head) || path.extension().is_some_and(|e| e == "bin") {
        return DumpFormat::Binary;
    }
    DumpFormat::Text
}

fn read_head(path: &Path, head: &mut [u8]) -> Result<usize> {
    let io = |source| Error::Io {
        file: path.to_path_buf(),
        source,
    };
    let mut f = std::fs::File::open(path).map_err(io)?;
    let mut n = 0;
    while n < head.len() {
        let k = f.read(&mut head[n..]).map_err(io)?;
        if k == 0 {
            break;
        }
        n += k;
    }
    Ok(n)
}

/// Open a non-text source of `format`; `None` for text, which [`crate::io::DumpReader`]
/// reads itself.
pub fn open(
    path: &Path,
    format: DumpFormat,
    opts: &SourceOptions,
) -> Result<Option<Box<dyn FrameSource>>> {
    Ok(match format {
        DumpFormat::Text => None,
        DumpFormat::Binary => Some(Box::new(super::binary::BinaryReader::open(path, opts)?)),
        DumpFormat::LegacyVtk | DumpFormat::XmlVtk => {
            Some(Box::new(super::vtk::VtkReader::open(path, opts)?))
        }
        DumpFormat::FileSet => Some(Box::new(super::fileset::FileSet::open(path, opts)?)),
    })
}

/// Open a non-text source from the whole file in memory (`bytes`), with `name` for messages;
/// `None` for text. File sets are named by patterns and have no in-memory form.
pub fn from_memory(bytes: Vec<u8>, name: &Path) -> Result<Option<Box<dyn FrameSource>>> {
    let opts = SourceOptions::default();
    let head = &bytes[..bytes.len().min(64)];
    Ok(match format_of(head, name) {
        DumpFormat::Binary => Some(Box::new(super::binary::BinaryReader::new(
            Box::new(std::io::Cursor::new(bytes)),
            name,
            &opts,
        )?)),
        DumpFormat::LegacyVtk | DumpFormat::XmlVtk => Some(Box::new(
            super::vtk::VtkReader::from_bytes(&bytes, name, &opts)?,
        )),
        DumpFormat::Text | DumpFormat::FileSet => None,
    })
}
