//! Reading text inputs line by line, with the line numbers that error messages need, from plain,
//! gzip- or zstd-compressed files (detected by their magic bytes, concatenated members and
//! frames included).

use crate::error::{Error, ParseErrorKind, Result};
use flate2::read::MultiGzDecoder;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// Open a file for reading, decompressing it transparently if it is gzip.
pub fn open_maybe_gz(path: &Path) -> Result<Box<dyn BufRead + Send>> {
    let file = File::open(path).map_err(|source| Error::Io {
        file: path.to_path_buf(),
        source,
    })?;
    maybe_gz(BufReader::with_capacity(1 << 20, file), path)
}

/// The first bytes of every zstd frame (LAMMPS `dump custom/zstd`).
const ZSTD_MAGIC: [u8; 4] = [0x28, 0xb5, 0x2f, 0xfd];

/// Wrap an already open source, decompressing it transparently if it starts with the gzip or
/// the zstd magic bytes; `path` names it in errors.
pub fn maybe_gz(
    mut source: impl BufRead + Send + 'static,
    path: &Path,
) -> Result<Box<dyn BufRead + Send>> {
    let head = source.fill_buf().map_err(|source| Error::Io {
        file: path.to_path_buf(),
        source,
    })?;
    if head.len() >= 2 && head[0] == 0x1f && head[1] == 0x8b {
        Ok(Box::new(BufReader::with_capacity(
            1 << 20,
            MultiGzDecoder::new(source),
        )))
    } else if head.starts_with(&ZSTD_MAGIC) {
        // The streaming decoder reads every frame of a file, as restarted runs append them.
        let dec = zstd::stream::read::Decoder::with_buffer(source).map_err(|source| Error::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Ok(Box::new(BufReader::with_capacity(1 << 20, dec)))
    } else {
        Ok(Box::new(source))
    }
}

/// A line reader that counts lines and names its file in errors.
pub struct LineReader {
    inner: Box<dyn BufRead + Send>,
    path: PathBuf,
    line: usize,
    buf: Vec<u8>,
}

impl LineReader {
    /// Open `path` (plain or gzip).
    pub fn open(path: &Path) -> Result<LineReader> {
        Ok(LineReader::new(open_maybe_gz(path)?, path))
    }

    /// Read from any buffered source; `path` names it in errors.
    pub fn new(inner: Box<dyn BufRead + Send>, path: &Path) -> LineReader {
        LineReader {
            inner,
            path: path.to_path_buf(),
            line: 0,
            buf: Vec::with_capacity(256),
        }
    }

    /// The file being read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The number of the last line read (1-based; 0 before the first).
    pub fn line_number(&self) -> usize {
        self.line
    }

    /// An error at line `line` of this file.
    pub fn error_at(&self, line: usize, kind: ParseErrorKind) -> Error {
        Error::Parse {
            file: self.path.clone(),
            line,
            kind,
        }
    }

    /// An error at the last line read.
    pub fn error(&self, kind: ParseErrorKind) -> Error {
        self.error_at(self.line, kind)
    }

    fn io_error(&self, e: std::io::Error) -> Error {
        if e.kind() == std::io::ErrorKind::UnexpectedEof
            || e.kind() == std::io::ErrorKind::InvalidInput
        {
            // flate2 reports a gzip stream cut short as UnexpectedEof.
            self.error_at(
                self.line + 1,
                ParseErrorKind::Truncated {
                    expected: format!("more data (the compressed stream ends early: {e})"),
                },
            )
        } else if e.kind() == std::io::ErrorKind::InvalidData {
            self.error_at(
                self.line + 1,
                ParseErrorKind::Other(format!("corrupt compressed data: {e}")),
            )
        } else {
            Error::Io {
                file: self.path.clone(),
                source: e,
            }
        }
    }

    /// The next line with its end-of-line and trailing white space removed, or `None` at the
    /// end of the file.
    pub fn next_line(&mut self) -> Result<Option<String>> {
        self.buf.clear();
        let n = self
            .inner
            .read_until(b'\n', &mut self.buf)
            .map_err(|e| self.io_error(e))?;
        if n == 0 {
            return Ok(None);
        }
        self.line += 1;
        let text =
            std::str::from_utf8(&self.buf).map_err(|_| self.error(ParseErrorKind::NotText))?;
        if text.contains('\0') {
            return Err(self.error(ParseErrorKind::NotText));
        }
        Ok(Some(text.trim_end().to_string()))
    }

    /// Append up to `n` raw lines to `out` (each ending in `\n`), stopping early at the end of
    /// the file or at a line starting with `ITEM:` (which is consumed). Returns how many data
    /// lines were read and whether an `ITEM:` line cut the block short.
    pub fn read_block(&mut self, n: usize, out: &mut Vec<u8>) -> Result<(usize, bool)> {
        for k in 0..n {
            let start = out.len();
            let got = self
                .inner
                .read_until(b'\n', out)
                .map_err(|e| self.io_error(e))?;
            if got == 0 {
                return Ok((k, false));
            }
            self.line += 1;
            let line = &out[start..];
            let body = trim_ascii_start(line);
            if body.starts_with(b"ITEM:") {
                out.truncate(start);
                return Ok((k, true));
            }
            if !line.ends_with(b"\n") {
                out.push(b'\n');
            }
        }
        Ok((n, false))
    }
}

fn trim_ascii_start(s: &[u8]) -> &[u8] {
    let k = s
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(s.len());
    &s[k..]
}
