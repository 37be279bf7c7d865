//! Particle dumps (`dump atom`, `dump custom`, LIGGGHTS's `dump custom`): the meaning of the
//! columns, the conversion of one frame into a [`Packing`], and a streaming reader that walks a
//! trajectory one frame at a time, so that a file of any size is read in the memory of a frame.

use super::frame::{self, RawFrame, Section};
use super::lines::LineReader;
use super::source::{self, FrameSource, SourceOptions};
use crate::cell::{CellGeometry, Dim};
use crate::error::{Error, ParseErrorKind, Result};
use crate::packing::{Field, Packing};
use std::path::Path;

/// How to read a particle dump.
#[derive(Debug, Clone)]
pub struct ReadOptions {
    /// Force 2D or 3D; `None` detects it (see [`detect_dim`]).
    pub dim: Option<Dim>,
    /// Radius for dumps without a `radius` or `diameter` column (`dump atom`).
    pub default_radius: Option<f64>,
    /// Keep the dump's other columns (velocities, forces, ...) as [`Packing::fields`]; when
    /// nothing will write them back, dropping them saves their memory (8 bytes a value).
    pub keep_other_columns: bool,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            dim: None,
            default_radius: None,
            keep_other_columns: true,
        }
    }
}

/// Which frames of a trajectory to read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameSelection {
    /// Every frame.
    All,
    /// The first frame.
    First,
    /// The last frame (the file is scanned to its end, one frame in memory at a time).
    Last,
    /// The frame with this 0-based index.
    Index(usize),
    /// Every `step`-th frame, starting with frame 0.
    Every(usize),
}

impl std::str::FromStr for FrameSelection {
    type Err = Error;
    /// `all`, `first`, `last`, an index (`7`), or `every:K`.
    fn from_str(s: &str) -> Result<FrameSelection> {
        let bad = || {
            Error::Invalid(format!(
                "frame selection `{s}`: expected all, first, last, an index such as 3, or every:K"
            ))
        };
        Ok(match s {
            "all" => FrameSelection::All,
            "first" => FrameSelection::First,
            "last" => FrameSelection::Last,
            _ => {
                if let Some(k) = s.strip_prefix("every:") {
                    let k: usize = k.parse().map_err(|_| bad())?;
                    if k == 0 {
                        return Err(bad());
                    }
                    FrameSelection::Every(k)
                } else {
                    FrameSelection::Index(s.parse().map_err(|_| bad())?)
                }
            }
        })
    }
}

impl std::fmt::Display for FrameSelection {
    /// The form [`FromStr`](std::str::FromStr) reads.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FrameSelection::All => f.write_str("all"),
            FrameSelection::First => f.write_str("first"),
            FrameSelection::Last => f.write_str("last"),
            FrameSelection::Index(k) => write!(f, "{k}"),
            FrameSelection::Every(k) => write!(f, "every:{k}"),
        }
    }
}

impl FrameSelection {
    /// Whether the selection can name more than one frame.
    pub fn is_series(self) -> bool {
        matches!(self, FrameSelection::All | FrameSelection::Every(_))
    }

    fn wants(self, index: usize) -> bool {
        match self {
            FrameSelection::All => true,
            FrameSelection::First => index == 0,
            FrameSelection::Last => false,
            FrameSelection::Index(k) => index == k,
            FrameSelection::Every(k) => index.is_multiple_of(k),
        }
    }
}

/// Decide 2D or 3D for a frame: 2D when there is no `z`-like column, or when every particle
/// has exactly the same `z` (LAMMPS `dimension 2` writes `z = 0`); 3D otherwise.
pub fn detect_dim(has_z: bool, z: impl Iterator<Item = f64>) -> Dim {
    if !has_z {
        return Dim::Two;
    }
    let mut z = z.peekable();
    let Some(z0) = z.next() else {
        return Dim::Three;
    };
    let mut n = 1;
    for v in z {
        n += 1;
        if v != z0 {
            return Dim::Three;
        }
    }
    if n >= 2 { Dim::Two } else { Dim::Three }
}

/// Coordinate column conventions, in order of preference.
const COORDS: [([&str; 3], bool, bool); 4] = [
    (["x", "y", "z"], false, false),
    (["xu", "yu", "zu"], false, true),
    (["xs", "ys", "zs"], true, false),
    (["xsu", "ysu", "zsu"], true, true),
];

/// Turn a parsed `ITEM: ATOMS` frame into a packing, checking every value a packing needs.
pub fn to_packing(raw: &RawFrame, opts: &ReadOptions, file: &Path) -> Result<Packing> {
    let h = &raw.header;
    let err = |line: usize, kind| Error::Parse {
        file: file.to_path_buf(),
        line,
        kind,
    };
    if h.section != Section::Atoms {
        return Err(err(
            h.first_line,
            ParseErrorKind::UnexpectedItem {
                expected: "a particle dump (`ITEM: ATOMS`)".into(),
                found: "a local dump (`ITEM: ENTRIES`); read it as a contact list".into(),
            },
        ));
    }
    let col_line = h.data_line.saturating_sub(1);
    let named = NamedColumns::find(raw, opts).map_err(|k| err(col_line, k))?;
    let dim = opts.dim.unwrap_or_else(|| {
        let z = named.z.unwrap_or(0);
        detect_dim(named.z.is_some(), (0..h.count).map(|i| raw.at(i, z)))
    });
    let bounds = h.bounds.as_ref().ok_or_else(|| {
        err(
            col_line,
            ParseErrorKind::UnexpectedItem {
                expected: "`ITEM: BOX BOUNDS`".into(),
                found: "none".into(),
            },
        )
    })?;
    let cell = bounds.to_cell(dim).map_err(|k| err(h.first_line, k))?;
    let geom = CellGeometry::new(&cell).ok_or_else(|| {
        err(
            h.first_line,
            ParseErrorKind::DegenerateBox {
                why: "the cell cannot be inverted".into(),
            },
        )
    })?;
    let columns = super::rows::Columns {
        coords: named.coords,
        z: named.z,
        scaled: named.scaled,
        radius: named.radius,
        default_radius: opts.default_radius.unwrap_or(1.0),
        id: named.id,
        kind: named.kind,
        images: named.images,
        dim,
        geom: &geom,
        cell: &cell,
        bounds,
        // A general triclinic box (`abc origin`) is read in LAMMPS's restricted frame.
        rotation: bounds.rotation(),
    };
    let rows = super::rows::convert(raw, &columns, file)?;
    let mut fields = if opts.keep_other_columns {
        named.other_fields(raw)
    } else {
        Vec::new()
    };
    if let Some(r) = &columns.rotation {
        super::boxbounds::rotate_vector_fields(r, &mut fields);
    }
    Ok(Packing {
        warnings: precision_warning(h.row_digits, file).into_iter().collect(),
        timestep: h.timestep,
        cell,
        ids: rows.ids,
        types: rows.types,
        positions: rows.positions,
        radii: rows.radii,
        images: rows.images,
        fields,
    })
}

/// The columns of a particle dump that make the packing, by their names in the header.
struct NamedColumns {
    /// `x` and `y` (or their unwrapped or scaled forms).
    coords: [usize; 2],
    /// `z`, where the dump has it.
    z: Option<usize>,
    /// Whether the coordinates are scaled (fractions of the box edges).
    scaled: bool,
    /// The radius's column and the factor to a radius (1/2 for a `diameter` column).
    radius: Option<(usize, f64)>,
    id: Option<usize>,
    kind: Option<usize>,
    /// `ix iy [iz]`, where the dump has at least the first two.
    images: Option<[Option<usize>; 3]>,
}

impl NamedColumns {
    /// Find the columns in `raw`'s header; the error says which needed one is missing.
    fn find(
        raw: &RawFrame,
        opts: &ReadOptions,
    ) -> std::result::Result<NamedColumns, ParseErrorKind> {
        let col = |name: &str| raw.column(name);
        let Some((coords, z, scaled)) = COORDS.iter().find_map(|(names, scaled, _unwrapped)| {
            Some(([col(names[0])?, col(names[1])?], col(names[2]), *scaled))
        }) else {
            return Err(ParseErrorKind::MissingColumn {
                needed: "coordinates: x y z, xu yu zu, xs ys zs or xsu ysu zsu".into(),
            });
        };
        let radius = match (col("radius"), col("diameter")) {
            (Some(c), _) => Some((c, 1.0)),
            (None, Some(c)) => Some((c, 0.5)),
            (None, None) => None,
        };
        if radius.is_none() && opts.default_radius.is_none() {
            return Err(ParseErrorKind::MissingColumn {
                needed: "radius or diameter (or give a default radius)".into(),
            });
        }
        let images = match (col("ix"), col("iy"), col("iz")) {
            (Some(a), Some(b), c) => Some([Some(a), Some(b), c]),
            _ => None,
        };
        Ok(NamedColumns {
            coords,
            z,
            scaled,
            radius,
            id: col("id"),
            kind: col("type"),
            images,
        })
    }

    /// Whether column `k` is one of these.
    fn uses(&self, k: usize) -> bool {
        let radius = self.radius.map(|(c, _)| c);
        let images = self.images.into_iter().flatten().flatten();
        (self.coords.into_iter().chain(self.z).chain(radius))
            .chain(self.id)
            .chain(self.kind)
            .chain(images)
            .any(|c| c == k)
    }

    /// The dump's other columns (velocities, forces, ...), as fields of the packing.
    fn other_fields(&self, raw: &RawFrame) -> Vec<Field> {
        raw.header
            .columns
            .iter()
            .enumerate()
            .filter(|&(k, _)| !self.uses(k))
            .map(|(k, name)| Field {
                name: name.clone(),
                values: raw.column_values(k),
            })
            .collect()
    }
}

/// The warning for a dump whose rows carry at most `row_digits` significant digits, where
/// that is few enough (8 or fewer) to lose small overlaps.
fn precision_warning(row_digits: Option<usize>, file: &Path) -> Option<String> {
    let d = row_digits.filter(|&d| d <= 8)?;
    Some(format!(
        "{}: the numbers carry at most {d} significant digits (a `%g` dump?): overlaps below about 1e-{d} of a coordinate are lost to rounding; write full precision with `dump_modify ID format float %.16g`, or give a contact tolerance",
        file.display()
    ))
}

/// A streaming reader over the frames of a dump file.
pub struct DumpReader {
    lines: LineReader,
    block: Vec<u8>,
    index: usize,
    previous_count: Option<usize>,
    /// The reader of a format other than text (binary, VTK, a file set), where it is one.
    alt: Option<Box<dyn FrameSource>>,
}

impl DumpReader {
    /// Open a dump in any format granmod reads: text (plain, gzip, zstd), LAMMPS binary,
    /// LIGGGHTS VTK, or a `%` / `*` file set (see [`source::detect`]).
    pub fn open(path: &Path) -> Result<DumpReader> {
        DumpReader::open_with(path, &SourceOptions::default())
    }

    /// [`DumpReader::open`] with what some formats need beyond the file (the columns of an
    /// old binary dump, the box of a VTK file).
    pub fn open_with(path: &Path, opts: &SourceOptions) -> Result<DumpReader> {
        let format = source::detect(path)?;
        if let Some(alt) = source::open(path, format, opts)? {
            return Ok(DumpReader {
                lines: LineReader::new(Box::new(std::io::empty()), path),
                block: Vec::new(),
                index: 0,
                previous_count: None,
                alt: Some(alt),
            });
        }
        Ok(DumpReader {
            lines: LineReader::open(path)?,
            block: Vec::new(),
            index: 0,
            previous_count: None,
            alt: None,
        })
    }

    /// Convert a frame of this reader, with the warnings its format carries.
    fn packing_of(&self, raw: &RawFrame, opts: &ReadOptions) -> Result<Packing> {
        let mut p = to_packing(raw, opts, self.path())?;
        if let Some(alt) = &self.alt {
            p.warnings.extend(alt.warnings());
        }
        Ok(p)
    }

    /// Read a dump from any source, such as bytes in memory; `name` stands for the file in
    /// error messages. Text (plain, gzip, zstd), binary and VTK dumps are told apart as by
    /// [`DumpReader::open`] (binary and VTK sources are read into memory whole).
    pub fn from_reader(
        mut source: impl std::io::BufRead + Send + 'static,
        name: &Path,
    ) -> Result<DumpReader> {
        let io = |source| Error::Io {
            file: name.to_path_buf(),
            source,
        };
        let head = source.fill_buf().map_err(io)?;
        let head = head[..head.len().min(64)].to_vec();
        if !matches!(source::format_of(&head, name), source::DumpFormat::Text) {
            // Binary and VTK readers need the whole file (to seek, to parse XML).
            let mut bytes = Vec::new();
            source.read_to_end(&mut bytes).map_err(io)?;
            if let Some(alt) = source::from_memory(bytes, name)? {
                return Ok(DumpReader {
                    lines: LineReader::new(Box::new(std::io::empty()), name),
                    block: Vec::new(),
                    index: 0,
                    previous_count: None,
                    alt: Some(alt),
                });
            }
        }
        Ok(DumpReader {
            lines: LineReader::new(super::lines::maybe_gz(source, name)?, name),
            block: Vec::new(),
            index: 0,
            previous_count: None,
            alt: None,
        })
    }

    /// The file being read.
    pub fn path(&self) -> &Path {
        match &self.alt {
            Some(a) => a.path(),
            None => self.lines.path(),
        }
    }

    /// The 0-based index the next frame will have.
    pub fn next_index(&self) -> usize {
        self.index
    }

    /// Read and parse the next frame, or `None` at the end.
    pub fn next_raw(&mut self) -> Result<Option<RawFrame>> {
        if let Some(alt) = self.alt.as_mut() {
            let f = alt.next_raw()?;
            self.index += usize::from(f.is_some());
            return Ok(f);
        }
        let f = frame::read_frame(&mut self.lines, self.previous_count, &mut self.block)?;
        if let Some(f) = &f {
            self.previous_count = Some(f.header.count);
            self.index += 1;
        }
        Ok(f)
    }

    /// Skip the next frame without parsing its numbers; `false` at the end.
    pub fn skip(&mut self) -> Result<bool> {
        if let Some(alt) = self.alt.as_mut() {
            let more = alt.skip()?;
            self.index += usize::from(more);
            return Ok(more);
        }
        let Some(h) = frame::read_header(&mut self.lines, self.previous_count)? else {
            return Ok(false);
        };
        frame::read_block(&mut self.lines, &h, &mut self.block)?;
        self.previous_count = Some(h.count);
        self.index += 1;
        Ok(true)
    }

    /// Read the frames that `sel` names, each turned into a packing, one at a time.
    pub fn packings(self, sel: FrameSelection, opts: ReadOptions) -> Packings {
        Packings {
            reader: Some(self),
            sel,
            opts,
        }
    }

    /// The last frame of a text dump. The first frame is read and parsed at once, so a dump of
    /// one frame (the usual form of a large packing) is read once, its parse overlapping its
    /// reading; if more frames follow, that parse is dropped (with any error it met) as soon as
    /// the second header is read, only the newest frame's raw text is kept, and it is parsed
    /// at the end.
    fn read_last(mut self, opts: &ReadOptions) -> Result<(usize, Packing)> {
        let no_frame = |lines: &super::lines::LineReader| {
            lines.error_at(
                0,
                ParseErrorKind::NoSuchFrame {
                    requested: "last".into(),
                    available: 0,
                },
            )
        };
        let Some(first) = frame::read_header(&mut self.lines, self.previous_count)? else {
            return Err(no_frame(&self.lines));
        };
        let mut spare = Vec::new();
        let parsed = super::streamed::read_and_parse(&mut self.lines, &first, &mut spare)?;
        self.previous_count = Some(first.count);
        self.index += 1;
        let Some(second) = frame::read_header(&mut self.lines, self.previous_count)? else {
            let (data, digits) = parsed?;
            let mut header = first;
            header.row_digits = digits;
            let raw = RawFrame { header, data };
            return Ok((self.index - 1, to_packing(&raw, opts, self.lines.path())?));
        };
        // More frames follow: the first one's values are not needed.
        drop(parsed);
        let mut next = Some(second);
        let mut last: Option<(frame::FrameHeader, Vec<u8>)> = None;
        while let Some(h) = next {
            frame::read_block(&mut self.lines, &h, &mut spare)?;
            self.previous_count = Some(h.count);
            self.index += 1;
            let old = last.replace((h, std::mem::take(&mut spare)));
            if let Some((_, buf)) = old {
                spare = buf;
            }
            next = frame::read_header(&mut self.lines, self.previous_count)?;
        }
        drop(spare);
        let Some((mut h, block)) = last else {
            return Err(no_frame(&self.lines));
        };
        h.row_digits = frame::first_row_digits(&block);
        let data = frame::parse_block(&self.lines, &h, &block)?;
        // The text is not needed once parsed: free it before the packing is built.
        drop(block);
        let raw = RawFrame { header: h, data };
        Ok((self.index - 1, to_packing(&raw, opts, self.lines.path())?))
    }

    /// Read the frame that `sel` names (the first one it names for `All` and `Every`).
    pub fn read_one(mut self, sel: FrameSelection, opts: &ReadOptions) -> Result<(usize, Packing)> {
        if sel == FrameSelection::Last
            && let Some(alt) = self.alt.as_mut()
        {
            let Some((k, raw)) = alt.read_last()? else {
                return Err(self.lines.error_at(
                    0,
                    ParseErrorKind::NoSuchFrame {
                        requested: "last".into(),
                        available: 0,
                    },
                ));
            };
            return Ok((k, self.packing_of(&raw, opts)?));
        }
        if sel == FrameSelection::Last {
            return self.read_last(opts);
        }
        let path = self.path().to_path_buf();
        loop {
            let index = self.index;
            if sel.wants(index) {
                let raw = self.next_raw()?;
                self.block = Vec::new(); // the parsed frame's text
                return match raw {
                    Some(raw) => Ok((index, self.packing_of(&raw, opts)?)),
                    None => break,
                };
            }
            if !self.skip()? {
                break;
            }
        }
        Err(Error::Parse {
            file: path,
            line: 0,
            kind: ParseErrorKind::NoSuchFrame {
                requested: format!("{sel:?}").to_lowercase(),
                available: self.index,
            },
        })
    }
}

/// The iterator of [`DumpReader::packings`]: `(frame index, packing)` pairs. It stops after
/// the first error.
pub struct Packings {
    reader: Option<DumpReader>,
    sel: FrameSelection,
    opts: ReadOptions,
}

impl Iterator for Packings {
    type Item = Result<(usize, Packing)>;
    fn next(&mut self) -> Option<Self::Item> {
        let sel = self.sel;
        if matches!(
            sel,
            FrameSelection::Last | FrameSelection::First | FrameSelection::Index(_)
        ) {
            // A single frame: hand over to read_one, which keeps only what it needs.
            return self.reader.take().map(|r| r.read_one(sel, &self.opts));
        }
        let reader = self.reader.as_mut()?;
        let step = loop {
            let index = reader.index;
            if sel.wants(index) {
                break match reader.next_raw() {
                    Ok(Some(raw)) => Some(
                        reader
                            .packing_of(&raw, &self.opts)
                            .map(|p| (index, p))
                            .map_err(|e| e.in_frame(Some(index), Some(raw.header.timestep))),
                    ),
                    Ok(None) => None,
                    Err(e) => Some(Err(e.in_frame(Some(index), None))),
                };
            }
            match reader.skip() {
                Ok(true) => {}
                Ok(false) => break None,
                Err(e) => break Some(Err(e.in_frame(Some(index), None))),
            }
        };
        if !matches!(step, Some(Ok(_))) {
            self.reader = None;
        }
        step
    }
}

/// Read one frame of a dump file into a packing.
pub fn read_packing(path: &Path, sel: FrameSelection, opts: &ReadOptions) -> Result<Packing> {
    DumpReader::open(path)?.read_one(sel, opts).map(|(_, p)| p)
}

/// A text dump is itself a frame source, so that file sets can hold text members.
impl FrameSource for DumpReader {
    fn path(&self) -> &Path {
        DumpReader::path(self)
    }

    fn next_raw(&mut self) -> Result<Option<RawFrame>> {
        DumpReader::next_raw(self)
    }

    fn skip(&mut self) -> Result<bool> {
        DumpReader::skip(self)
    }

    fn warnings(&self) -> Vec<String> {
        self.alt.as_ref().map_or_else(Vec::new, |a| a.warnings())
    }
}
