//! A byte-offset index of the frames of a text dump, so that one frame of a long trajectory can
//! be read on its own (by another process, on another machine) without reading the frames
//! before it: a scan records where each frame starts, and [`read_indexed`] reads one frame
//! from there.
//!
//! Offsets count bytes of the text: of the file itself for a plain dump, where reading a frame
//! is a seek; of the decompressed stream for a gzip or zstd dump, where a compressed stream
//! cannot be entered in the middle, so reading frame `k` decompresses (without parsing) the
//! text before it. Binary dumps, VTK files and file sets are not indexed (a `*` file set
//! already has one file per frame).

use super::dump::{DumpReader, FrameSelection, ReadOptions};
use super::lines::open_maybe_gz;
use crate::error::{Error, ParseErrorKind, Result};
use crate::packing::Packing;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// Where one frame starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameOffset {
    /// The 0-based frame index.
    pub index: usize,
    /// Byte offset of the frame's first line (`ITEM: UNITS`, `ITEM: TIME` or `ITEM: TIMESTEP`)
    /// in the text.
    pub offset: u64,
    /// 1-based line number of that line, so that errors name the file's own lines.
    pub line: usize,
    /// The timestep the header gives.
    pub timestep: u64,
}

/// The frames of one text dump.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameIndex {
    /// The dump.
    pub path: PathBuf,
    /// Whether the file is gzip or zstd (offsets are then in the decompressed text).
    pub compressed: bool,
    /// One entry per frame, in file order.
    pub frames: Vec<FrameOffset>,
}

/// The magic bytes of gzip and zstd streams (what [`open_maybe_gz`] decompresses).
fn is_compressed(head: &[u8]) -> bool {
    head.starts_with(&[0x1f, 0x8b]) || head.starts_with(&[0x28, 0xb5, 0x2f, 0xfd])
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        file: path.to_path_buf(),
        source,
    }
}

/// Whether a file is compressed, from its first bytes; an error for formats without an index.
fn check_format(path: &Path) -> Result<bool> {
    use super::source::{DumpFormat, detect};
    match detect(path)? {
        DumpFormat::Text => {}
        other => {
            return Err(Error::Invalid(format!(
                "{}: a frame index is made for text dumps only (this is {other:?})",
                path.display()
            )));
        }
    }
    let mut head = [0u8; 4];
    let mut f = std::fs::File::open(path).map_err(io_error(path))?;
    let n = f.read(&mut head).map_err(io_error(path))?;
    Ok(is_compressed(&head[..n]))
}

/// Scan a text dump (plain, gzip or zstd) for the start of every frame. Only header lines are
/// looked at; the frames' numbers are checked when a frame is read.
pub fn index_frames(path: &Path) -> Result<FrameIndex> {
    let compressed = check_format(path)?;
    let mut r = open_maybe_gz(path)?;
    let mut frames: Vec<FrameOffset> = Vec::new();
    let (mut offset, mut line) = (0u64, 0usize);
    // The first line of a header that starts with UNITS or TIME (before its TIMESTEP).
    let mut start: Option<(u64, usize)> = None;
    let mut expect_timestep = false;
    let mut buf = Vec::with_capacity(256);
    loop {
        buf.clear();
        let n = r.read_until(b'\n', &mut buf).map_err(io_error(path))?;
        if n == 0 {
            break;
        }
        line += 1;
        let text = String::from_utf8_lossy(&buf);
        let t = text.trim();
        if expect_timestep {
            expect_timestep = false;
            let step: f64 = t.parse().map_err(|_| Error::Parse {
                file: path.to_path_buf(),
                line,
                kind: ParseErrorKind::NotANumber {
                    column: "TIMESTEP".into(),
                    token: t.chars().take(40).collect(),
                },
            })?;
            if let Some(f) = frames.last_mut() {
                f.timestep = step.max(0.0) as u64;
            }
        } else if let Some(item) = t.strip_prefix("ITEM:") {
            match item.trim() {
                "UNITS" | "TIME" => {
                    start.get_or_insert((offset, line));
                }
                "TIMESTEP" => {
                    let (o, l) = start.take().unwrap_or((offset, line));
                    frames.push(FrameOffset {
                        index: frames.len(),
                        offset: o,
                        line: l,
                        timestep: 0,
                    });
                    expect_timestep = true;
                }
                _ => {}
            }
        }
        offset += n as u64;
    }
    Ok(FrameIndex {
        path: path.to_path_buf(),
        compressed,
        frames,
    })
}

/// Read the frame an index entry names: a seek in a plain file; in a compressed one, the text
/// before it is decompressed and skipped. Errors name the file's own line numbers.
pub fn read_indexed(
    index: &FrameIndex,
    entry: &FrameOffset,
    opts: &ReadOptions,
) -> Result<Packing> {
    let path = index.path.as_path();
    let source: Box<dyn BufRead + Send> = if index.compressed {
        let mut r = open_maybe_gz(path)?;
        let skipped = std::io::copy(&mut (&mut r).take(entry.offset), &mut std::io::sink())
            .map_err(io_error(path))?;
        if skipped < entry.offset {
            return Err(stale(path, entry));
        }
        r
    } else {
        let mut f = std::fs::File::open(path).map_err(io_error(path))?;
        f.seek(SeekFrom::Start(entry.offset))
            .map_err(io_error(path))?;
        Box::new(BufReader::with_capacity(1 << 20, f))
    };
    let reader = DumpReader::from_reader(source, path)?;
    let (_, p) = reader
        .read_one(FrameSelection::First, opts)
        .map_err(|e| placed(e, entry))?;
    if p.timestep != entry.timestep {
        return Err(stale(path, entry));
    }
    Ok(p)
}

/// The error of an index that no longer fits its file.
fn stale(path: &Path, entry: &FrameOffset) -> Error {
    Error::Invalid(format!(
        "{}: frame {} (timestep {}) is not at byte {} any more: the file changed since it was indexed; index it again",
        path.display(),
        entry.index,
        entry.timestep,
        entry.offset
    ))
}

/// An error of the frame read alone, placed in the file: line numbers counted from the
/// frame's start made the file's own, and the frame's index in the whole file where the
/// error names one.
fn placed(e: Error, entry: &FrameOffset) -> Error {
    match e {
        Error::Parse { file, line, kind } if line > 0 => Error::Parse {
            file,
            line: line + entry.line - 1,
            kind,
        },
        Error::InFrame {
            frame,
            timestep,
            error,
        } => Error::InFrame {
            // Where the frame read alone knew its index (0), it is the file's one.
            frame: frame.map(|_| entry.index),
            timestep,
            error: Box::new(placed(*error, entry)),
        },
        e => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three frames with UNITS/TIME headers on the second, in a plain and a gzip file: the
    /// offsets point at the lines a reader of the whole file sees frame by frame, and each
    /// indexed frame equals that frame read from the start.
    #[test]
    fn indexed_frames_equal_sequential_frames() {
        let frame = |step: u64, x: f64, extra: &str| {
            format!(
                "{extra}ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 4\n0 4\n0 4\nITEM: ATOMS id type x y z radius\n1 1 1 1 1 0.5\n2 1 {x} 1 1 0.5\n"
            )
        };
        let text = frame(0, 2.0, "")
            + &frame(10, 1.9, "ITEM: UNITS\nlj\nITEM: TIME\n0.5\n")
            + &frame(20, 1.8, "");
        let dir = tempfile::tempdir().expect("a temporary directory");
        let plain = dir.path().join("t.dump");
        std::fs::write(&plain, &text).expect("write");
        let gz = dir.path().join("t.dump.gz");
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        std::io::Write::write_all(&mut enc, text.as_bytes()).expect("gzip");
        std::fs::write(&gz, enc.finish().expect("gzip")).expect("write");
        for path in [&plain, &gz] {
            let idx = index_frames(path).expect("index");
            assert_eq!(idx.compressed, path == &gz);
            assert_eq!(
                idx.frames
                    .iter()
                    .map(|f| (f.timestep, f.line))
                    .collect::<Vec<_>>(),
                vec![(0, 1), (10, 12), (20, 27)]
            );
            // The offset of frame 1 is where its UNITS line starts in the text.
            assert_eq!(
                idx.frames[1].offset as usize,
                text.find("ITEM: UNITS").expect("units")
            );
            let opts = ReadOptions::default();
            for f in &idx.frames {
                let seq = crate::io::read_packing(path, FrameSelection::Index(f.index), &opts)
                    .expect("sequential");
                let one = read_indexed(&idx, f, &opts).expect("indexed");
                assert_eq!(seq, one);
            }
        }
    }

    /// A bad number in frame 2 is reported at the file's own line through the index.
    #[test]
    fn errors_name_the_files_line() {
        let good = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 4\n0 4\n0 4\nITEM: ATOMS id type x y z radius\n1 1 1 1 1 0.5\n";
        let bad = good
            .replace("1 1 1 1 1 0.5", "1 1 1 x 1 0.5")
            .replace("\n0\n", "\n5\n");
        let dir = tempfile::tempdir().expect("a temporary directory");
        let path = dir.path().join("bad.dump");
        std::fs::write(&path, format!("{good}{bad}")).expect("write");
        let idx = index_frames(&path).expect("index");
        let err =
            read_indexed(&idx, &idx.frames[1], &ReadOptions::default()).expect_err("a bad number");
        let seq = crate::io::read_packing(&path, FrameSelection::Index(1), &ReadOptions::default())
            .expect_err("a bad number");
        assert_eq!(err.line(), Some(20));
        assert_eq!(err.to_string(), seq.to_string());
    }
}
