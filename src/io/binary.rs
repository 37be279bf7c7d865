//! LAMMPS binary dumps (`dump custom ... file.bin`), read frame by frame with the frames'
//! offsets remembered, so that skipping a frame or going to the last one seeks instead of
//! reading its numbers.
//!
//! The layout is LAMMPS's (`tools/binary2txt.cpp`, `src/reader_native.cpp`), native byte order
//! and the default integer sizes (`bigint` 64 bits). Revision 2 (LAMMPS 2021 and later) starts
//! every frame with int64 `-len(magic)`, the magic string (`DUMPCUSTOM`, ...), int32 endian
//! word 1 and int32 revision; then, as in the older layout without them: int64 timestep, int64
//! atom count, int32 triclinic flag, 6 × int32 boundary codes, 6 doubles of (bounding) box and
//! 3 tilts if triclinic, int32 values per atom; revision 2 adds the units (int32 length +
//! text), a time flag byte (+ a double) and the column names (int32 length + text). Then
//! int32 chunk count and per chunk (one per MPI rank) int32 `n` and `n` doubles, row by row.

use super::boxbounds::{BoxBounds, BoxShape};
use super::frame::{FrameHeader, RawFrame, Section};
use super::source::{FrameSource, SourceOptions};
use crate::cell::{Boundary, Dim};
use crate::error::{Error, ParseErrorKind, Result};
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// A byte source the binary reader can seek in (a file, or bytes in memory).
pub trait ReadSeek: Read + Seek + Send {}
impl<T: Read + Seek + Send> ReadSeek for T {}

/// Longest magic string, units or column list accepted (a guard against garbage lengths).
const MAX_TEXT: usize = 1 << 16;

/// Whether `head` starts like a revision-2 binary dump: a small negative int64 and `DUMP`.
pub fn has_magic(head: &[u8]) -> bool {
    if head.len() < 12 {
        return false;
    }
    let mut w = [0u8; 8];
    w.copy_from_slice(&head[..8]);
    let len = i64::from_ne_bytes(w);
    (-64..0).contains(&len) && head[8..12] == *b"DUMP"
}

/// The reader of one binary dump.
pub struct BinaryReader {
    src: Box<dyn ReadSeek>,
    path: PathBuf,
    len: u64,
    pos: u64,
    columns: Option<Vec<String>>,
    /// Offsets of the frames seen so far.
    starts: Vec<u64>,
}

/// A frame's header as stored.
struct Head {
    timestep: u64,
    time: Option<f64>,
    units: Option<String>,
    natoms: usize,
    size_one: usize,
    bounds: BoxBounds,
    columns: Vec<String>,
}

impl BinaryReader {
    /// Open a binary dump file.
    pub fn open(path: &Path, opts: &SourceOptions) -> Result<BinaryReader> {
        let file = std::fs::File::open(path).map_err(|source| Error::Io {
            file: path.to_path_buf(),
            source,
        })?;
        BinaryReader::new(Box::new(BufReader::new(file)), path, opts)
    }

    /// Read a binary dump from any seekable source; `name` stands for it in messages.
    pub fn new(
        mut src: Box<dyn ReadSeek>,
        name: &Path,
        opts: &SourceOptions,
    ) -> Result<BinaryReader> {
        let len = src.seek(SeekFrom::End(0)).map_err(|source| Error::Io {
            file: name.to_path_buf(),
            source,
        })?;
        src.seek(SeekFrom::Start(0)).map_err(|source| Error::Io {
            file: name.to_path_buf(),
            source,
        })?;
        Ok(BinaryReader {
            src,
            path: name.to_path_buf(),
            len,
            pos: 0,
            columns: opts.columns.clone(),
            starts: Vec::new(),
        })
    }

    fn err(&self, kind: ParseErrorKind) -> Error {
        Error::Parse {
            file: self.path.clone(),
            line: 0,
            kind,
        }
    }

    fn truncated(&self, what: &str) -> Error {
        self.err(ParseErrorKind::Truncated {
            expected: format!(
                "{what} at byte {} of a binary dump of {} bytes (frame {})",
                self.pos,
                self.len,
                self.starts.len()
            ),
        })
    }

    fn bytes<const N: usize>(&mut self, what: &str) -> Result<[u8; N]> {
        let mut b = [0u8; N];
        if self.len.saturating_sub(self.pos) < N as u64 {
            return Err(self.truncated(what));
        }
        self.src.read_exact(&mut b).map_err(|e| match e.kind() {
            std::io::ErrorKind::UnexpectedEof => self.truncated(what),
            _ => Error::Io {
                file: self.path.clone(),
                source: e,
            },
        })?;
        self.pos += N as u64;
        Ok(b)
    }

    fn i32(&mut self, what: &str) -> Result<i32> {
        Ok(i32::from_ne_bytes(self.bytes::<4>(what)?))
    }

    fn i64(&mut self, what: &str) -> Result<i64> {
        Ok(i64::from_ne_bytes(self.bytes::<8>(what)?))
    }

    fn f64(&mut self, what: &str) -> Result<f64> {
        Ok(f64::from_ne_bytes(self.bytes::<8>(what)?))
    }

    /// A count that must be in `0..=max`.
    fn count(&self, v: i64, what: &str, max: u64) -> Result<usize> {
        if v < 0 || v as u64 > max {
            return Err(self.err(ParseErrorKind::OutOfRange {
                column: what.into(),
                why: format!(
                    "{v} at byte {} is not a count this file can hold (0 to {max})",
                    self.pos
                ),
            }));
        }
        Ok(v as usize)
    }

    fn text(&mut self, what: &str) -> Result<String> {
        let n = self.i32(what)?;
        let n = self.count(i64::from(n), what, MAX_TEXT as u64)?;
        if self.len.saturating_sub(self.pos) < n as u64 {
            return Err(self.truncated(what));
        }
        let mut b = vec![0u8; n];
        self.src.read_exact(&mut b).map_err(|source| Error::Io {
            file: self.path.clone(),
            source,
        })?;
        self.pos += n as u64;
        String::from_utf8(b).map_err(|_| {
            self.err(ParseErrorKind::Other(format!(
                "the {what} of frame {} is not text: not a LAMMPS binary dump?",
                self.starts.len()
            )))
        })
    }

    /// Read the magic, endian word and revision of a revision-2 frame, given its first int64.
    fn read_magic(&mut self, neg_len: i64) -> Result<i32> {
        // i64::MIN has no negation: it is not a length either.
        let n = self.count(
            neg_len.checked_neg().unwrap_or(i64::MAX),
            "magic string length",
            64,
        )?;
        let mut m = vec![0u8; n];
        if self.len.saturating_sub(self.pos) < n as u64 {
            return Err(self.truncated("the magic string"));
        }
        self.src.read_exact(&mut m).map_err(|source| Error::Io {
            file: self.path.clone(),
            source,
        })?;
        self.pos += n as u64;
        if !m.starts_with(b"DUMP") {
            return Err(self.err(ParseErrorKind::Other(format!(
                "frame {}: magic string `{}` is not a LAMMPS dump's (`DUMPCUSTOM`, `DUMPATOM`, ...)",
                self.starts.len(),
                String::from_utf8_lossy(&m)
            ))));
        }
        let endian = self.i32("the endian flag")?;
        if endian != 1 {
            return Err(self.err(ParseErrorKind::WrongEndian { found: endian }));
        }
        let revision = self.i32("the format revision")?;
        if !(1..=2).contains(&revision) {
            return Err(self.err(ParseErrorKind::OutOfRange {
                column: "format revision".into(),
                why: format!("{revision}: granmod reads revisions 1 and 2"),
            }));
        }
        Ok(revision)
    }

    /// Read a frame header; `None` at a clean end of the file.
    fn read_head(&mut self) -> Result<Option<Head>> {
        if self.pos >= self.len {
            return Ok(None);
        }
        self.starts.push(self.pos);
        let first = self.i64("the timestep or magic string")?;
        let (revision, timestep) = if first < 0 {
            let rev = self.read_magic(first)?;
            (rev, self.i64("the timestep")?)
        } else {
            (0, first)
        };
        let timestep = self.count(timestep, "TIMESTEP", i64::MAX as u64)? as u64;
        let natoms = self.i64("the number of atoms")?;
        // (A count larger than the file can hold is found, as truncation, at its chunks.)
        let natoms = self.count(natoms, "NUMBER OF ATOMS", 1 << 40)?;
        let triclinic = self.i32("the triclinic flag")?;
        let bounds = self.read_box(triclinic != 0)?;
        let size_one = self.i32("the number of values per atom")?;
        let size_one = self.count(i64::from(size_one), "values per atom", 4096)?;
        if size_one == 0 {
            return Err(self.err(ParseErrorKind::OutOfRange {
                column: "values per atom".into(),
                why: "0".into(),
            }));
        }
        let (mut units, mut time) = (None, None);
        let mut columns = None;
        if revision > 1 {
            let u = self.text("units")?;
            units = (!u.is_empty()).then_some(u);
            let flag = self.bytes::<1>("the time flag")?;
            if flag[0] != 0 {
                time = Some(self.f64("the time")?);
            }
            columns = Some(self.text("column names")?);
        }
        let columns = self.columns_of(columns, size_one)?;
        Ok(Some(Head {
            timestep,
            time,
            units,
            natoms,
            size_one,
            bounds,
            columns,
        }))
    }

    fn read_box(&mut self, triclinic: bool) -> Result<BoxBounds> {
        let mut boundary = [[Boundary::Periodic; 2]; 3];
        for axis in boundary.iter_mut() {
            for end in axis.iter_mut() {
                *end = match self.i32("the boundary flags")? {
                    0 => Boundary::Periodic,
                    1 => Boundary::Fixed,
                    2 => Boundary::Shrink,
                    3 => Boundary::ShrinkMin,
                    b => {
                        return Err(self.err(ParseErrorKind::OutOfRange {
                            column: "boundary flag".into(),
                            why: format!("{b} is not 0 (p), 1 (f), 2 (s) or 3 (m)"),
                        }));
                    }
                };
            }
        }
        let mut v = [0.0; 9];
        let nv = if triclinic { 9 } else { 6 };
        for x in v.iter_mut().take(nv) {
            *x = self.f64("the box bounds")?;
            if !x.is_finite() {
                return Err(self.err(ParseErrorKind::NonFinite {
                    column: "BOX BOUNDS".into(),
                }));
            }
        }
        let (lo, hi) = ([v[0], v[2], v[4]], [v[1], v[3], v[5]]);
        let shape = if triclinic {
            BoxShape::Triclinic {
                lo_bound: lo,
                hi_bound: hi,
                tilt: [v[6], v[7], v[8]],
            }
        } else {
            BoxShape::Orthogonal { lo, hi }
        };
        let b = BoxBounds {
            shape,
            boundary,
            flags_given: true,
        };
        let cell = b.to_cell(Dim::Three).map_err(|k| self.err(k))?;
        if (0..3).any(|k| !(cell.edges[k][k] > 0.0)) {
            return Err(self.err(ParseErrorKind::DegenerateBox {
                why: "an edge has zero or negative length (hi <= lo)".into(),
            }));
        }
        Ok(b)
    }

    fn columns_of(&self, stored: Option<String>, size_one: usize) -> Result<Vec<String>> {
        let (cols, from): (Vec<String>, _) = match (stored, &self.columns) {
            (Some(s), _) => (
                s.split_whitespace().map(str::to_string).collect(),
                "the file",
            ),
            (None, Some(c)) => (c.clone(), "--columns"),
            (None, None) => {
                return Err(self.err(ParseErrorKind::MissingColumn {
                    needed: format!(
                        "the names of the {size_one} columns: this binary dump is of the layout before LAMMPS 2021, which does not store them; name them with --columns, e.g. --columns id,type,x,y,z,radius"
                    ),
                }));
            }
        };
        if cols.len() != size_one {
            return Err(self.err(ParseErrorKind::Other(format!(
                "{} column names (from {from}: `{}`) for {size_one} values per atom",
                cols.len(),
                cols.join(" ")
            ))));
        }
        Ok(cols)
    }

    /// Read (`out` is `Some`) or seek past the chunks of a frame.
    fn chunks(&mut self, h: &Head, mut out: Option<&mut Vec<f64>>) -> Result<()> {
        let nchunk = self.i32("the number of per-rank chunks")?;
        let nchunk = self.count(i64::from(nchunk), "chunk count", 1 << 24)?;
        let want = h.natoms as u64 * h.size_one as u64;
        let mut total = 0u64;
        for _ in 0..nchunk {
            let n = self.i32("a chunk's length")?;
            let n = self.count(i64::from(n), "chunk length", want - total.min(want))? as u64;
            total += n;
            if self.len.saturating_sub(self.pos) < 8 * n {
                return Err(self.truncated(&format!("a chunk of {n} values")));
            }
            match out.as_deref_mut() {
                Some(v) => {
                    let mut b = vec![0u8; 8 * n as usize];
                    self.src.read_exact(&mut b).map_err(|source| Error::Io {
                        file: self.path.clone(),
                        source,
                    })?;
                    v.extend(b.chunks_exact(8).map(|c| {
                        let mut w = [0u8; 8];
                        w.copy_from_slice(c);
                        f64::from_ne_bytes(w)
                    }));
                }
                None => {
                    self.src
                        .seek(SeekFrom::Current(8 * n as i64))
                        .map_err(|source| Error::Io {
                            file: self.path.clone(),
                            source,
                        })?;
                }
            }
            self.pos += 8 * n;
        }
        if total != want {
            return Err(self.err(ParseErrorKind::CountMismatch {
                declared: h.natoms,
                found: (total / h.size_one as u64) as usize,
            }));
        }
        Ok(())
    }

    fn frame(&self, h: Head, data: Vec<f64>) -> Result<RawFrame> {
        if let Some(k) = data.iter().position(|v| !v.is_finite()) {
            return Err(Error::Parse {
                file: self.path.clone(),
                line: k / h.size_one + 1,
                kind: ParseErrorKind::NonFinite {
                    column: h.columns[k % h.size_one].clone(),
                },
            });
        }
        Ok(RawFrame {
            header: FrameHeader {
                timestep: h.timestep,
                time: h.time,
                units: h.units,
                section: Section::Atoms,
                count: h.natoms,
                bounds: Some(h.bounds),
                columns: h.columns,
                first_line: 0,
                data_line: 1,
                row_digits: None,
            },
            data,
        })
    }

    fn seek_to(&mut self, pos: u64) -> Result<()> {
        self.src
            .seek(SeekFrom::Start(pos))
            .map_err(|source| Error::Io {
                file: self.path.clone(),
                source,
            })?;
        self.pos = pos;
        Ok(())
    }
}

impl FrameSource for BinaryReader {
    fn path(&self) -> &Path {
        &self.path
    }

    fn next_raw(&mut self) -> Result<Option<RawFrame>> {
        let Some(h) = self.read_head()? else {
            return Ok(None);
        };
        let room = (self.len.saturating_sub(self.pos) / 8) as usize;
        let mut data = Vec::with_capacity((h.natoms * h.size_one).min(room));
        self.chunks(&h, Some(&mut data))?;
        self.frame(h, data).map(Some)
    }

    fn skip(&mut self) -> Result<bool> {
        let Some(h) = self.read_head()? else {
            return Ok(false);
        };
        self.chunks(&h, None)?;
        Ok(true)
    }

    fn read_last(&mut self) -> Result<Option<(usize, RawFrame)>> {
        while self.skip()? {}
        let Some(&start) = self.starts.last() else {
            return Ok(None);
        };
        let k = self.starts.len() - 1;
        self.starts.truncate(k);
        self.seek_to(start)?;
        Ok(self.next_raw()?.map(|f| (k, f)))
    }
}
