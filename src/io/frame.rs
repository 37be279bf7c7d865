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

/// Read the next frame header, leaving the reader at the first data line.
///
/// `after_data` says whether the previous call ended a data block, so that a stray data line
/// is reported as surplus data rather than as an unknown item. Returns `None` at a clean end
/// of file.
pub fn read_header(
    r: &mut LineReader,
    previous_count: Option<usize>,
) -> Result<Option<FrameHeader>> {
    let mut timestep = None;
    let mut time = None;
    let mut units = None;
    let mut count: Option<(Section, usize)> = None;
    let mut bounds = None;
    let mut first_line = 0;
    loop {
        let Some(line) = r.next_line()? else {
            if timestep.is_none() && units.is_none() && time.is_none() {
                return Ok(None);
            }
            return Err(r
                .error_at(
                    r.line_number() + 1,
                    ParseErrorKind::Truncated {
                        expected: "the rest of the frame header and its `ITEM: ATOMS` table".into(),
                    },
                )
                .in_frame(None, timestep));
        };
        if line.trim().is_empty() {
            continue;
        }
        let Some(item) = line.trim_start().strip_prefix("ITEM:") else {
            let kind = match (previous_count, timestep.is_none()) {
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
        let item = item.trim();
        let at = r.line_number();
        if item == "UNITS" {
            let l = r.next_line()?;
            let l = l.ok_or_else(|| {
                r.error(ParseErrorKind::Truncated {
                    expected: "the units".into(),
                })
            })?;
            units = Some(l.trim().to_string());
        } else if item == "TIME" {
            let l = r.next_line()?;
            time = Some(parse_num::<f64>(r, l.as_deref(), "TIME")?);
        } else if item == "TIMESTEP" {
            first_line = at;
            let l = r.next_line()?;
            // LAMMPS writes a bigint; some tools write it as a float.
            let t: f64 = parse_num(r, l.as_deref(), "TIMESTEP")?;
            if !(t.is_finite() && t >= 0.0 && t.fract() == 0.0) {
                return Err(r.error(ParseErrorKind::OutOfRange {
                    column: "TIMESTEP".into(),
                    why: format!("{t} is not a non-negative integer"),
                }));
            }
            timestep = Some(t as u64);
        } else if let Some(what) = item.strip_prefix("NUMBER OF ") {
            let section = match what.trim() {
                "ATOMS" => Section::Atoms,
                "ENTRIES" => Section::Entries,
                other => {
                    return Err(r.error(ParseErrorKind::UnexpectedItem {
                        expected: "`NUMBER OF ATOMS` or `NUMBER OF ENTRIES`".into(),
                        found: format!("NUMBER OF {other}"),
                    }));
                }
            };
            let l = r.next_line()?;
            let n: i64 = parse_num(r, l.as_deref(), &format!("NUMBER OF {}", what.trim()))?;
            if n < 0 {
                return Err(r.error(ParseErrorKind::OutOfRange {
                    column: format!("NUMBER OF {}", what.trim()),
                    why: format!("{n} is negative"),
                }));
            }
            count = Some((section, n as usize));
        } else if let Some(rest) = item.strip_prefix("BOX BOUNDS") {
            bounds = Some(BoxBounds::read(r, rest.trim())?);
        } else if let Some(rest) = item
            .strip_prefix("ATOMS")
            .or_else(|| item.strip_prefix("ENTRIES"))
        {
            let section = if item.starts_with("ATOMS") {
                Section::Atoms
            } else {
                Section::Entries
            };
            let Some(timestep) = timestep else {
                return Err(r.error(ParseErrorKind::UnexpectedItem {
                    expected: "`ITEM: TIMESTEP` before the table".into(),
                    found: shorten(&line),
                }));
            };
            let Some((declared, count)) = count else {
                return Err(r.error(ParseErrorKind::UnexpectedItem {
                    expected: "`ITEM: NUMBER OF ATOMS` (or ENTRIES) before the table".into(),
                    found: shorten(&line),
                }));
            };
            if declared != section {
                return Err(r.error(ParseErrorKind::UnexpectedItem {
                    expected: format!("a table matching `NUMBER OF {declared:?}`").to_uppercase(),
                    found: shorten(&line),
                }));
            }
            if section == Section::Atoms && bounds.is_none() {
                return Err(r.error(ParseErrorKind::UnexpectedItem {
                    expected: "`ITEM: BOX BOUNDS` before `ITEM: ATOMS`".into(),
                    found: shorten(&line),
                }));
            }
            let columns: Vec<String> = rest.split_whitespace().map(str::to_string).collect();
            if columns.is_empty() {
                return Err(r.error(ParseErrorKind::MissingColumn {
                    needed: "column names after `ITEM: ATOMS` / `ITEM: ENTRIES`".into(),
                }));
            }
            return Ok(Some(FrameHeader {
                timestep,
                time,
                units,
                section,
                count,
                bounds,
                columns,
                first_line,
                data_line: r.line_number() + 1,
                row_digits: None,
            }));
        } else {
            return Err(r.error(ParseErrorKind::UnexpectedItem {
                expected: "one of TIMESTEP, NUMBER OF ATOMS/ENTRIES, BOX BOUNDS, ATOMS, ENTRIES, UNITS, TIME".into(),
                found: shorten(&line),
            }));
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
