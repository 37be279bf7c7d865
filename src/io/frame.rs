//! One frame of a LAMMPS-style text dump, as written: the header items (`TIMESTEP`,
//! `NUMBER OF ATOMS` or `NUMBER OF ENTRIES`, `BOX BOUNDS`, optional `UNITS` and `TIME`) and the
//! table of numbers under `ITEM: ATOMS ...` or `ITEM: ENTRIES ...`, parsed in parallel chunks.
//!
//! Nothing here knows what the columns mean; [`crate::io::dump`] and [`crate::io::local`] do.

use super::boxbounds::BoxBounds;
use super::lines::LineReader;
use crate::error::{ParseErrorKind, Result};

/// Which kind of table a frame holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    /// `ITEM: ATOMS`: one line per particle (`dump atom`, `dump custom`).
    Atoms,
    /// `ITEM: ENTRIES`: one line per local entry, e.g. a contact (`dump local`).
    Entries,
}

/// The header of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameHeader {
    /// `ITEM: TIMESTEP`.
    pub timestep: u64,
    /// `ITEM: TIME`, where present.
    pub time: Option<f64>,
    /// `ITEM: UNITS`, where present.
    pub units: Option<String>,
    /// Atoms or entries.
    pub section: Section,
    /// The declared number of rows.
    pub count: usize,
    /// `ITEM: BOX BOUNDS`, where present (always for atoms).
    pub bounds: Option<BoxBounds>,
    /// Column names from the `ITEM: ATOMS` / `ITEM: ENTRIES` line.
    pub columns: Vec<String>,
    /// Line number of `ITEM: TIMESTEP`.
    pub first_line: usize,
    /// Line number of the first data row.
    pub data_line: usize,
    /// The most significant digits of any number on the first data row (a dump written with
    /// the default `%g` has at most 6), where the frame has rows.
    pub row_digits: Option<usize>,
}

/// Significant digits of a number as written (`1.25e-3` has 3; `0.000120` has 3).
pub fn significant_digits(tok: &str) -> usize {
    let mantissa = tok.split(['e', 'E']).next().unwrap_or("");
    let digits: String = mantissa.chars().filter(|c| c.is_ascii_digit()).collect();
    let trimmed = digits.trim_start_matches('0');
    // Trailing zeros after a decimal point are significant; of an integer they are ambiguous.
    if trimmed.is_empty() { 1 } else { trimmed.len() }
}

/// A parsed frame: its header and its numbers, row-major (`count × columns`).
#[derive(Debug, Clone, PartialEq)]
pub struct RawFrame {
    /// The header.
    pub header: FrameHeader,
    /// `header.count * header.columns.len()` values, row by row.
    pub data: Vec<f64>,
}

impl RawFrame {
    /// The index of the first column named `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.columns.iter().position(|c| c == name)
    }

    /// The value in row `row`, column `col`.
    pub fn at(&self, row: usize, col: usize) -> f64 {
        self.data[row * self.header.columns.len() + col]
    }

    /// A whole column as a vector.
    pub fn column_values(&self, col: usize) -> Vec<f64> {
        let nc = self.header.columns.len();
        self.data.iter().skip(col).step_by(nc).copied().collect()
    }
}

fn parse_num<T: std::str::FromStr>(r: &LineReader, line: Option<&str>, what: &str) -> Result<T> {
    let line = line.ok_or_else(|| {
        r.error_at(
            r.line_number() + 1,
            ParseErrorKind::Truncated {
                expected: what.to_string(),
            },
        )
    })?;
    let tok = line.trim();
    tok.parse::<T>().map_err(|_| {
        r.error(ParseErrorKind::NotANumber {
            column: what.to_string(),
            token: shorten(tok),
        })
    })
}

/// A token shortened for an error message.
pub(crate) fn shorten(s: &str) -> String {
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.to_string()
    }
}

/// The items a frame header may hold, as named after `ITEM:`.
enum Item<'a> {
    /// `UNITS`: one line, the unit style.
    Units,
    /// `TIME`: one number.
    Time,
    /// `TIMESTEP`: one integer.
    Timestep,
    /// `NUMBER OF ATOMS` or `NUMBER OF ENTRIES`, or what else followed `NUMBER OF`.
    Count(std::result::Result<Section, &'a str>),
    /// `BOX BOUNDS` and its flags.
    Bounds(&'a str),
    /// `ATOMS` or `ENTRIES` and the column names: the last item of a header.
    Table(Section, &'a str),
}

impl<'a> Item<'a> {
    /// The item named by `item` (the text after `ITEM:`, trimmed); `None` for an unknown one.
    fn named(item: &'a str) -> Option<Item<'a>> {
        Some(match item {
            "UNITS" => Item::Units,
            "TIME" => Item::Time,
            "TIMESTEP" => Item::Timestep,
            _ => {
                if let Some(what) = item.strip_prefix("NUMBER OF ") {
                    Item::Count(match what.trim() {
                        "ATOMS" => Ok(Section::Atoms),
                        "ENTRIES" => Ok(Section::Entries),
                        other => Err(other),
                    })
                } else if let Some(rest) = item.strip_prefix("BOX BOUNDS") {
                    Item::Bounds(rest.trim())
                } else if let Some(rest) = item.strip_prefix("ATOMS") {
                    Item::Table(Section::Atoms, rest)
                } else if let Some(rest) = item.strip_prefix("ENTRIES") {
                    Item::Table(Section::Entries, rest)
                } else {
                    return None;
                }
            }
        })
    }
}

/// The header items read so far, until the table's item completes them.
#[derive(Default)]
struct PartialHeader {
    timestep: Option<u64>,
    time: Option<f64>,
    units: Option<String>,
    count: Option<(Section, usize)>,
    bounds: Option<BoxBounds>,
    first_line: usize,
}

impl PartialHeader {
    /// Whether no item that starts a frame has been read (a clean end of file here).
    fn is_empty(&self) -> bool {
        self.timestep.is_none() && self.units.is_none() && self.time.is_none()
    }

    /// Read the value of `item` (its `ITEM:` line `line` just read); the header once the
    /// item is the table's.
    fn read(&mut self, r: &mut LineReader, item: Item, line: &str) -> Result<Option<FrameHeader>> {
        let at = r.line_number();
        match item {
            Item::Units => {
                let l = r.next_line()?.ok_or_else(|| {
                    r.error(ParseErrorKind::Truncated {
                        expected: "the units".into(),
                    })
                })?;
                self.units = Some(l.trim().to_string());
            }
            Item::Time => {
                let l = r.next_line()?;
                self.time = Some(parse_num::<f64>(r, l.as_deref(), "TIME")?);
            }
            Item::Timestep => {
                self.first_line = at;
                self.timestep = Some(read_timestep(r)?);
            }
            Item::Count(Ok(section)) => self.count = Some((section, read_count(r, section)?)),
            Item::Count(Err(other)) => {
                return Err(r.error(ParseErrorKind::UnexpectedItem {
                    expected: "`NUMBER OF ATOMS` or `NUMBER OF ENTRIES`".into(),
                    found: format!("NUMBER OF {other}"),
                }));
            }
            Item::Bounds(flags) => self.bounds = Some(BoxBounds::read(r, flags)?),
            Item::Table(section, columns) => {
                return self.table(r, section, columns, line).map(Some);
            }
        }
        Ok(None)
    }

    /// The whole header, from the table's item (`line`, naming `columns`), once the items a
    /// table needs before it have been read.
    fn table(
        &mut self,
        r: &LineReader,
        section: Section,
        columns: &str,
        line: &str,
    ) -> Result<FrameHeader> {
        let missing = |expected: String| {
            r.error(ParseErrorKind::UnexpectedItem {
                expected,
                found: shorten(line),
            })
        };
        let Some(timestep) = self.timestep else {
            return Err(missing("`ITEM: TIMESTEP` before the table".into()));
        };
        let Some((declared, count)) = self.count else {
            return Err(missing(
                "`ITEM: NUMBER OF ATOMS` (or ENTRIES) before the table".into(),
            ));
        };
        if declared != section {
            return Err(missing(
                format!("a table matching `NUMBER OF {declared:?}`").to_uppercase(),
            ));
        }
        if section == Section::Atoms && self.bounds.is_none() {
            return Err(missing("`ITEM: BOX BOUNDS` before `ITEM: ATOMS`".into()));
        }
        let columns: Vec<String> = columns.split_whitespace().map(str::to_string).collect();
        if columns.is_empty() {
            return Err(r.error(ParseErrorKind::MissingColumn {
                needed: "column names after `ITEM: ATOMS` / `ITEM: ENTRIES`".into(),
            }));
        }
        Ok(FrameHeader {
            timestep,
            time: self.time,
            units: self.units.take(),
            section,
            count,
            bounds: self.bounds.take(),
            columns,
            first_line: self.first_line,
            data_line: r.line_number() + 1,
            row_digits: None,
        })
    }
}

/// The value of `ITEM: TIMESTEP`. LAMMPS writes a bigint; some tools write it as a float.
fn read_timestep(r: &mut LineReader) -> Result<u64> {
    let l = r.next_line()?;
    let t: f64 = parse_num(r, l.as_deref(), "TIMESTEP")?;
    if !(t.is_finite() && t >= 0.0 && t.fract() == 0.0) {
        return Err(r.error(ParseErrorKind::OutOfRange {
            column: "TIMESTEP".into(),
            why: format!("{t} is not a non-negative integer"),
        }));
    }
    Ok(t as u64)
}

/// The value of `ITEM: NUMBER OF ATOMS` (or `ENTRIES`, as `section` says).
fn read_count(r: &mut LineReader, section: Section) -> Result<usize> {
    let what = match section {
        Section::Atoms => "NUMBER OF ATOMS",
        Section::Entries => "NUMBER OF ENTRIES",
    };
    let l = r.next_line()?;
    let n: i64 = parse_num(r, l.as_deref(), what)?;
    if n < 0 {
        return Err(r.error(ParseErrorKind::OutOfRange {
            column: what.into(),
            why: format!("{n} is negative"),
        }));
    }
    Ok(n as usize)
}

/// Read the next frame header, leaving the reader at the first data line.
///
/// `previous_count` is the row count of the frame just read, if any, so that a stray data
/// line after its table is reported as surplus data rather than as an unknown item. Returns
/// `None` at a clean end of file.
pub fn read_header(
    r: &mut LineReader,
    previous_count: Option<usize>,
) -> Result<Option<FrameHeader>> {
    let mut partial = PartialHeader::default();
    loop {
        let Some(line) = r.next_line()? else {
            if partial.is_empty() {
                return Ok(None);
            }
            return Err(r
                .error_at(
                    r.line_number() + 1,
                    ParseErrorKind::Truncated {
                        expected: "the rest of the frame header and its `ITEM: ATOMS` table".into(),
                    },
                )
                .in_frame(None, partial.timestep));
        };
        if line.trim().is_empty() {
            continue;
        }
        let Some(item) = line.trim_start().strip_prefix("ITEM:") else {
            let kind = match (previous_count, partial.timestep.is_none()) {
                (Some(n), true) => ParseErrorKind::CountMismatch {
                    declared: n,
                    found: n + 1,
                },
                _ => ParseErrorKind::UnexpectedItem {
                    expected: "an `ITEM:` line".into(),
                    found: shorten(&line),
                },
            };
            return Err(r.error(kind));
        };
        let Some(item) = Item::named(item.trim()) else {
            return Err(r.error(ParseErrorKind::UnexpectedItem {
                expected: "one of TIMESTEP, NUMBER OF ATOMS/ENTRIES, BOX BOUNDS, ATOMS, ENTRIES, UNITS, TIME".into(),
                found: shorten(&line),
            }));
        };
        if let Some(header) = partial.read(r, item, &line)? {
            return Ok(Some(header));
        }
    }
}

/// Read the raw data lines of a frame into `block` (cleared first). Errors name the frame's
/// timestep.
pub fn read_block(r: &mut LineReader, header: &FrameHeader, block: &mut Vec<u8>) -> Result<()> {
    read_block_lines(r, header, block).map_err(|e| e.in_frame(None, Some(header.timestep)))
}

fn read_block_lines(r: &mut LineReader, header: &FrameHeader, block: &mut Vec<u8>) -> Result<()> {
    block.clear();
    read_lines(r, header, 0, header.count, block)
}

/// Append the next `want` data lines of the frame to `out`, `before` of its lines having been
/// read already; an error (without the frame) if the frame ends first.
pub(super) fn read_lines(
    r: &mut LineReader,
    header: &FrameHeader,
    before: usize,
    want: usize,
    out: &mut Vec<u8>,
) -> Result<()> {
    let (got, hit_item) = r.read_block(want, out)?;
    if got < want {
        let found = before + got;
        let kind = if hit_item {
            ParseErrorKind::CountMismatch {
                declared: header.count,
                found,
            }
        } else {
            ParseErrorKind::Truncated {
                expected: format!(
                    "{} data lines from line {}, found {found}",
                    header.count, header.data_line
                ),
            }
        };
        return Err(r.error_at(r.line_number() + usize::from(!hit_item), kind));
    }
    Ok(())
}

/// Parse a data block into row-major numbers, on every core (see `super::split`). Errors
/// carry the line number in the file and the frame's timestep.
pub fn parse_block(r: &LineReader, header: &FrameHeader, block: &[u8]) -> Result<Vec<f64>> {
    parse_block_rows(r, header, block).map_err(|e| e.in_frame(None, Some(header.timestep)))
}

fn parse_block_rows(r: &LineReader, header: &FrameHeader, block: &[u8]) -> Result<Vec<f64>> {
    if header.columns.is_empty() {
        return Err(r.error_at(
            header.data_line.saturating_sub(1),
            ParseErrorKind::MissingColumn {
                needed: "column names after `ITEM: ATOMS` / `ITEM: ENTRIES`".into(),
            },
        ));
    }
    super::split::parse_table(block, &header.columns)
        .map_err(|(k, kind)| r.error_at(header.data_line + k, kind))
}

/// Read and parse the next whole frame, or `None` at the end of the file.
pub fn read_frame(
    r: &mut LineReader,
    previous_count: Option<usize>,
    block: &mut Vec<u8>,
) -> Result<Option<RawFrame>> {
    let Some(header) = read_header(r, previous_count)? else {
        return Ok(None);
    };
    let (data, digits) = super::streamed::read_and_parse(r, &header, block)??;
    let mut header = header;
    header.row_digits = digits;
    Ok(Some(RawFrame { header, data }))
}

/// The most significant digits among the non-integer numbers of the first row of a block: the
/// precision the dump was written with (short values such as a radius of 0.5 say nothing).
pub fn first_row_digits(block: &[u8]) -> Option<usize> {
    let end = block
        .iter()
        .position(|b| *b == b'\n')
        .unwrap_or(block.len());
    let line = std::str::from_utf8(&block[..end]).ok()?;
    line.split_whitespace()
        .filter(|t| t.contains(['.', 'e', 'E']))
        .map(significant_digits)
        .max()
}
