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
    ///
    /// The lines are found with `memchr` in the reader's own buffer and copied in bulk, one
    /// buffer at a time: a copy per line was most of the time of a large parse on one core.
    pub fn read_block(&mut self, n: usize, out: &mut Vec<u8>) -> Result<(usize, bool)> {
        let mut k = 0;
        // Where the line being read starts in `out` (it may span several buffers).
        let mut line_start = out.len();
        while k < n {
            let buf = match self.inner.fill_buf() {
                Ok(b) => b,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(self.io_error(e)),
            };
            if buf.is_empty() {
                // The end of the file; a last line without its `\n` still counts.
                if out.len() > line_start {
                    self.line += 1;
                    if starts_item(&out[line_start..], &[]) {
                        out.truncate(line_start);
                        return Ok((k, true));
                    }
                    out.push(b'\n');
                    k += 1;
                }
                return Ok((k, false));
            }
            let mut seg = 0; // start of the current line in `buf`
            let mut take = buf.len();
            let mut item_at = None;
            for pos in memchr::memchr_iter(b'\n', buf) {
                self.line += 1;
                let carried = if seg == 0 { &out[line_start..] } else { &[] };
                if starts_item(carried, &buf[seg..pos]) {
                    item_at = Some((seg, pos + 1));
                    break;
                }
                k += 1;
                seg = pos + 1;
                if k == n {
                    take = seg;
                    break;
                }
            }
            if let Some((begin, end)) = item_at {
                if begin == 0 {
                    out.truncate(line_start);
                }
                out.extend_from_slice(&buf[..begin]);
                self.inner.consume(end);
                return Ok((k, true));
            }
            out.extend_from_slice(&buf[..take]);
            if seg > 0 {
                line_start = out.len() - (take - seg);
            }
            self.inner.consume(take);
        }
        Ok((n, false))
    }
}

/// Whether the line made of `head` followed by `tail` starts, after white space, with `ITEM:`.
fn starts_item(head: &[u8], tail: &[u8]) -> bool {
    // Data lines start with a digit or a sign: only an `I` or white space needs a closer look.
    let first = head.first().or(tail.first());
    if !matches!(first, Some(b) if *b == b'I' || b.is_ascii_whitespace()) {
        return false;
    }
    let mut rest = head
        .iter()
        .chain(tail)
        .skip_while(|b| b.is_ascii_whitespace());
    b"ITEM:".iter().all(|c| rest.next() == Some(c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    /// The line-at-a-time reader this replaced: the reference for [`LineReader::read_block`].
    fn reference(text: &[u8], n: usize) -> (Vec<u8>, usize, bool, usize) {
        let mut r = BufReader::new(Cursor::new(text.to_vec()));
        let mut out = Vec::new();
        let mut lines = 0;
        for k in 0..n {
            let start = out.len();
            if r.read_until(b'\n', &mut out).unwrap() == 0 {
                return (out, k, false, lines);
            }
            lines += 1;
            let line = &out[start..];
            let p = line.iter().position(|b| !b.is_ascii_whitespace());
            if line[p.unwrap_or(line.len())..].starts_with(b"ITEM:") {
                out.truncate(start);
                return (out, k, true, lines);
            }
            if !out.ends_with(b"\n") {
                out.push(b'\n');
            }
        }
        (out, n, false, lines)
    }

    /// The block, its count, the `ITEM:` flag, the line number and the next line, with the
    /// reader's buffer `cap` bytes long (small ones make lines span refills).
    fn fast(text: &[u8], n: usize, cap: usize) -> (Vec<u8>, usize, bool, usize, Option<String>) {
        let src = BufReader::with_capacity(cap, Cursor::new(text.to_vec()));
        let mut r = LineReader::new(Box::new(src), Path::new("t"));
        let mut out = Vec::new();
        let (k, hit) = r.read_block(n, &mut out).unwrap();
        let line = r.line_number();
        (out, k, hit, line, r.next_line().unwrap())
    }

    #[test]
    fn bulk_block_reads_what_the_line_reader_read() {
        let texts: [&[u8]; 7] = [
            b"1 2 3\n4 5 6\n7 8 9\n",
            b"1 2 3\n4 5 6\n7 8 9",
            b"1 2\n  ITEM: TIMESTEP\n5\n",
            b"1 2\n\n3 4\nITEM: ATOMS\n",
            b"ITEM: X\n1\n",
            b"12 34\nIT 5\n\tITEM:\n",
            b"",
        ];
        for text in texts {
            for n in 0..6 {
                let (out, k, hit, line) = reference(text, n);
                for cap in [1, 2, 3, 5, 7, 64] {
                    let got = fast(text, n, cap);
                    assert_eq!(
                        (&got.0, got.1, got.2, got.3),
                        (&out, k, hit, line),
                        "{text:?} n {n} cap {cap}"
                    );
                    // The reader stops right after the last line it took.
                    let mut rest = BufReader::new(Cursor::new(text.to_vec()));
                    let mut skip = String::new();
                    for _ in 0..line {
                        rest.read_line(&mut skip).unwrap();
                    }
                    let mut next = String::new();
                    let more = rest.read_line(&mut next).unwrap() > 0;
                    assert_eq!(
                        got.4,
                        more.then(|| next.trim_end().to_string()),
                        "{text:?} n {n} cap {cap}"
                    );
                }
            }
        }
    }
}
