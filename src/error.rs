//! The crate's error type. Every error that comes from a user's input names the file, the line
//! (where there is one) and what was expected, so that the message alone tells the user what to
//! fix.

use std::fmt;
use std::path::PathBuf;

/// Result alias used throughout granmod.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What went wrong while reading an input file, independent of where it happened.
///
/// Tests match on these variants, so each kind of bad input has its own.
#[derive(Debug, Clone, PartialEq)]
pub enum ParseErrorKind {
    /// The file ended inside a frame.
    Truncated {
        /// What the reader was waiting for when the file ended.
        expected: String,
    },
    /// An `ITEM:` line other than the one expected.
    UnexpectedItem {
        /// What was expected here.
        expected: String,
        /// What the line says.
        found: String,
    },
    /// The number of data lines differs from `NUMBER OF ATOMS` / `NUMBER OF ENTRIES`.
    CountMismatch {
        /// The count declared in the header.
        declared: usize,
        /// The count of data lines actually present before the next item or the end.
        found: usize,
    },
    /// A data line has a different number of values than the `ITEM: ATOMS` header has columns.
    ColumnCount {
        /// Columns named in the header.
        expected: usize,
        /// Values on the line.
        found: usize,
    },
    /// A required column is absent.
    MissingColumn {
        /// What the reader needs, e.g. "x y z, xs ys zs, xu yu zu or xsu ysu zsu".
        needed: String,
    },
    /// A token that should be a number is not one.
    NotANumber {
        /// The column (or header field) the token belongs to.
        column: String,
        /// The token as it stands in the file (shortened).
        token: String,
    },
    /// A number that is NaN or infinite.
    NonFinite {
        /// The column (or header field) the value belongs to.
        column: String,
    },
    /// A number that is outside the range its column allows (negative counts, non-integer ids).
    OutOfRange {
        /// The column (or header field).
        column: String,
        /// Why the value is not acceptable.
        why: String,
    },
    /// Two particles share an id.
    DuplicateId {
        /// The repeated id.
        id: u64,
        /// The data line where it first appeared.
        first_line: usize,
    },
    /// A radius (or diameter) that is zero or negative.
    NonPositiveRadius {
        /// The particle's id.
        id: u64,
        /// The radius read.
        radius: f64,
    },
    /// A particle outside a non-periodic box.
    OutsideBox {
        /// The particle's id.
        id: u64,
        /// The axis, `x`, `y` or `z`.
        axis: char,
        /// The coordinate.
        value: f64,
        /// The box bounds along that axis.
        lo: f64,
        /// The box bounds along that axis.
        hi: f64,
    },
    /// An `ITEM: BOX BOUNDS` line or its three bound lines that granmod cannot interpret.
    UnknownBoxFormat {
        /// What was found.
        found: String,
    },
    /// A box with zero or negative extent, or a degenerate triclinic cell.
    DegenerateBox {
        /// Why.
        why: String,
    },
    /// Bytes that are not text.
    NotText,
    /// The requested frame does not exist in the file.
    NoSuchFrame {
        /// What was requested.
        requested: String,
        /// How many frames the file has.
        available: usize,
    },
    /// A contact entry names a particle id absent from the packing.
    UnknownId {
        /// The id.
        id: u64,
    },
    /// A scene file that is not valid TOML, has an unknown key, or a value of the wrong type.
    Scene {
        /// What the TOML reader said.
        message: String,
    },
    /// A binary dump whose endian word is not 1: written on a machine of the other byte order
    /// (or not a LAMMPS binary dump).
    WrongEndian {
        /// The endian word as read.
        found: i32,
    },
    /// A per-rank file set (`%`) with a rank's file missing.
    MissingRank {
        /// The file that should hold the rank.
        missing: PathBuf,
        /// The number of rank files found.
        found: usize,
    },
    /// Anything else, with a sentence saying what.
    Other(String),
}

impl fmt::Display for ParseErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ParseErrorKind::*;
        match self {
            Truncated { expected } => write!(f, "file ends early: expected {expected}"),
            UnexpectedItem { expected, found } => {
                write!(f, "expected {expected}, found `{found}`")
            }
            CountMismatch { declared, found } => write!(
                f,
                "the header declares {declared} lines of data but {found} follow"
            ),
            ColumnCount { expected, found } => write!(
                f,
                "expected {expected} values (one per column of the header), found {found}"
            ),
            MissingColumn { needed } => write!(f, "missing column: need {needed}"),
            NotANumber { column, token } => {
                write!(f, "expected a number for `{column}`, found `{token}`")
            }
            NonFinite { column } => write!(f, "`{column}` is NaN or infinite"),
            OutOfRange { column, why } => write!(f, "`{column}`: {why}"),
            DuplicateId { id, first_line } => {
                write!(
                    f,
                    "particle id {id} appears twice (first at line {first_line})"
                )
            }
            NonPositiveRadius { id, radius } => {
                write!(
                    f,
                    "particle {id} has radius {radius}: radii must be positive"
                )
            }
            OutsideBox {
                id,
                axis,
                value,
                lo,
                hi,
            } => write!(
                f,
                "particle {id} has {axis} = {value}, outside the non-periodic box [{lo}, {hi}]"
            ),
            UnknownBoxFormat { found } => write!(
                f,
                "unknown box format `{found}`: expected `ITEM: BOX BOUNDS` with optional \
                 `xy xz yz` or `abc origin` and boundary flags such as `pp pp pp`"
            ),
            DegenerateBox { why } => write!(f, "degenerate box: {why}"),
            NotText => write!(f, "not a text dump (invalid UTF-8 or binary data)"),
            NoSuchFrame {
                requested,
                available,
            } => write!(
                f,
                "no frame {requested}: the file holds {available} frame(s)"
            ),
            UnknownId { id } => write!(f, "particle id {id} is not in the packing"),
            Scene { message } => write!(f, "scene: {message}"),
            WrongEndian { found } => write!(
                f,
                "the endian word of this binary dump is {found:#010x}, not 1: it was written on \
                 a machine of the other byte order; convert it there with LAMMPS's binary2txt"
            ),
            MissingRank { missing, found } => write!(
                f,
                "per-rank file set: {} is missing ({found} rank files found; LAMMPS writes one \
                 per rank, numbered from 0)",
                missing.display()
            ),
            Other(s) => f.write_str(s),
        }
    }
}

/// granmod's error.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be opened or read.
    #[error("{}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A file was read but its content is not what was expected.
    #[error("{}:{line}: {kind}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// The 1-based line number (0 when the problem concerns the file as a whole).
        line: usize,
        /// What was wrong.
        kind: ParseErrorKind,
    },
    /// A request that does not fit the data (an option out of range, a mismatch between inputs).
    #[error("{0}")]
    Invalid(String),
    /// An output could not be written (it was written through a temporary file, which is gone,
    /// so no half-written file is left under its name).
    #[error("{} while writing {}", crate::io::atomic::in_words(source), file.display())]
    Write {
        /// The output.
        file: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// An error inside one frame of a trajectory: which frame and timestep it was (where known).
    #[error("{}", in_frame(error, *frame, *timestep))]
    InFrame {
        /// The 0-based index of the frame.
        frame: Option<usize>,
        /// The frame's timestep, where its header was read.
        timestep: Option<u64>,
        /// The error itself.
        error: Box<Error>,
    },
}

/// `file:line: frame K (timestep T): what`, the frame's place after the file's.
fn in_frame(error: &Error, frame: Option<usize>, timestep: Option<u64>) -> String {
    let place = match (frame, timestep) {
        (Some(k), Some(t)) => format!("frame {k} (timestep {t})"),
        (Some(k), None) => format!("frame {k}"),
        (None, Some(t)) => format!("the frame of timestep {t}"),
        (None, None) => return error.to_string(),
    };
    match error {
        Error::Parse { file, line, kind } => format!("{}:{line}: {place}: {kind}", file.display()),
        e => format!("{place}: {e}"),
    }
}

impl Error {
    /// The parse error kind, if this is a parse error.
    pub fn parse_kind(&self) -> Option<&ParseErrorKind> {
        match self {
            Error::Parse { kind, .. } => Some(kind),
            Error::InFrame { error, .. } => error.parse_kind(),
            _ => None,
        }
    }

    /// The line number of a parse error.
    pub fn line(&self) -> Option<usize> {
        match self {
            Error::Parse { line, .. } => Some(*line),
            Error::InFrame { error, .. } => error.line(),
            _ => None,
        }
    }
}

impl Error {
    /// This error placed in a frame: its index and timestep, where known (an error already
    /// placed keeps what it has and gains what it lacked).
    pub fn in_frame(self, frame: Option<usize>, timestep: Option<u64>) -> Error {
        match self {
            Error::InFrame {
                frame: f,
                timestep: t,
                error,
            } => Error::InFrame {
                frame: f.or(frame),
                timestep: t.or(timestep),
                error,
            },
            e => Error::InFrame {
                frame,
                timestep,
                error: Box::new(e),
            },
        }
    }

    /// The error without the frame it was placed in.
    pub fn unplaced(&self) -> &Error {
        match self {
            Error::InFrame { error, .. } => error.unplaced(),
            e => e,
        }
    }

    /// Whether this error is about the content of an input file (a malformed, truncated or
    /// corrupt frame), as opposed to a failed system call or a request that does not fit.
    pub fn is_input_content(&self) -> bool {
        matches!(self.unplaced(), Error::Parse { .. })
    }
}
