//! File sets, named as LAMMPS names them: a `%` in the file name stands for the MPI rank
//! (`dump ... run.%.dump` writes `run.0.dump`, `run.1.dump`, ..., each with that rank's atoms
//! and the whole box), a `*` for the timestep (`dump ... run.*.dump` writes one file per frame).
//!
//! A `%` set is read as one trajectory whose frames merge every rank's frame of the same
//! timestep; a `*` set as the files' frames in the order of their timesteps. Each file may be
//! in any format granmod reads (text, gzip, zstd, binary, VTK).

use super::frame::RawFrame;
use super::source::{self, FrameSource, SourceOptions};
use crate::error::{Error, ParseErrorKind, Result};
use std::path::{Path, PathBuf};

/// Which kind of set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetKind {
    /// `%`: one file per MPI rank.
    PerRank,
    /// `*`: one file per frame.
    PerFrame,
}

/// The files of a set, in order, each with the number that stands for the `%` or `*`.
pub fn members(pattern: &Path) -> Result<(SetKind, Vec<(u64, PathBuf)>)> {
    let name = pattern
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (kind, at) = match (name.find('*'), name.find('%')) {
        (Some(k), _) => (SetKind::PerFrame, k),
        (None, Some(k)) => (SetKind::PerRank, k),
        (None, None) => {
            return Err(Error::Invalid(format!(
                "{}: a file set needs `%` or `*` in the file name",
                pattern.display()
            )));
        }
    };
    let (prefix, suffix) = (&name[..at], &name[at + 1..]);
    let dir = match pattern.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let entries = std::fs::read_dir(&dir).map_err(|source| Error::Io {
        file: dir.clone(),
        source,
    })?;
    let mut out = Vec::new();
    for e in entries.flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        let middle = n
            .strip_prefix(prefix)
            .and_then(|rest| rest.strip_suffix(suffix));
        if let Some(m) = middle.filter(|m| !m.is_empty() && m.bytes().all(|b| b.is_ascii_digit()))
            && let Ok(k) = m.parse::<u64>()
        {
            out.push((k, dir.join(&n)));
        }
    }
    out.sort();
    if out.is_empty() {
        return Err(Error::Io {
            file: pattern.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!(
                    "no file matches this {} pattern in {}",
                    if kind == SetKind::PerRank {
                        "per-rank (`%`)"
                    } else {
                        "per-frame (`*`)"
                    },
                    dir.display()
                ),
            ),
        });
    }
    Ok((kind, out))
}

/// A file set being read.
pub struct FileSet {
    pattern: PathBuf,
    kind: SetKind,
    files: Vec<(u64, PathBuf)>,
    opts: SourceOptions,
    /// Per rank: every file open at once. Per frame: the open file, with its index.
    open: Vec<Box<dyn FrameSource>>,
    next_file: usize,
}

/// Open one member with the reader its format needs.
fn open_member(path: &Path, opts: &SourceOptions) -> Result<Box<dyn FrameSource>> {
    let format = source::detect(path)?;
    match source::open(path, format, opts)? {
        Some(s) => Ok(s),
        None => Ok(Box::new(super::DumpReader::open(path)?)),
    }
}

/// LIGGGHTS names the box file of a `*` set `PREFIXboundingBox_REST` (the `*` in REST).
fn vtk_box_file(pattern: &Path, timestep: u64) -> Option<PathBuf> {
    let name = pattern.file_name()?.to_string_lossy().into_owned();
    let at = name.find('*')?;
    let mut rest = name[at..].replacen('*', &timestep.to_string(), 1);
    if rest.ends_with(".vtu") || rest.ends_with(".vtp") {
        rest.pop();
        rest.push('r');
    }
    Some(pattern.with_file_name(format!("{}boundingBox_{rest}", &name[..at])))
}

impl FileSet {
    /// Find the files of `pattern` and open the set.
    pub fn open(pattern: &Path, opts: &SourceOptions) -> Result<FileSet> {
        let (kind, files) = members(pattern)?;
        let mut set = FileSet {
            pattern: pattern.to_path_buf(),
            kind,
            files,
            opts: opts.clone(),
            open: Vec::new(),
            next_file: 0,
        };
        if kind == SetKind::PerRank {
            set.check_ranks()?;
            for (_, f) in &set.files {
                set.open.push(open_member(f, &set.opts)?);
            }
        }
        Ok(set)
    }

    fn check_ranks(&self) -> Result<()> {
        for (k, (rank, _)) in self.files.iter().enumerate() {
            if *rank != k as u64 {
                let name = self
                    .pattern
                    .to_string_lossy()
                    .replacen('%', &k.to_string(), 1);
                return Err(Error::Parse {
                    file: self.pattern.clone(),
                    line: 0,
                    kind: ParseErrorKind::MissingRank {
                        missing: PathBuf::from(name),
                        found: self.files.len(),
                    },
                });
            }
        }
        Ok(())
    }

    /// Open the next per-frame file; `false` when there is none.
    fn advance(&mut self) -> Result<bool> {
        self.open.clear();
        let Some((t, f)) = self.files.get(self.next_file).cloned() else {
            return Ok(false);
        };
        let mut opts = self.opts.clone();
        if opts.box_file.is_none() {
            opts.box_file = vtk_box_file(&self.pattern, t).filter(|b| b.exists());
        }
        let mut s = open_member(&f, &opts)?;
        s.timestep_hint(t);
        self.open.push(s);
        self.next_file += 1;
        Ok(true)
    }

    fn next_per_frame(&mut self, parse: bool) -> Result<Option<Option<RawFrame>>> {
        loop {
            if let Some(s) = self.open.first_mut() {
                if parse {
                    if let Some(f) = s.next_raw()? {
                        return Ok(Some(Some(f)));
                    }
                } else if s.skip()? {
                    return Ok(Some(None));
                }
            }
            if !self.advance()? {
                return Ok(None);
            }
        }
    }

    /// Every rank's next frame merged into one, or `None` when every rank file has ended.
    fn next_merged(&mut self) -> Result<Option<RawFrame>> {
        let mut frames = Vec::with_capacity(self.open.len());
        for s in self.open.iter_mut() {
            frames.push(s.next_raw()?);
        }
        let ended = frames.iter().filter(|f| f.is_none()).count();
        if ended == frames.len() {
            return Ok(None);
        }
        let mut it = frames.into_iter().zip(&self.files);
        let Some((Some(mut merged), _)) = it.next() else {
            return Err(self.uneven(0));
        };
        for (f, (rank, path)) in it {
            let Some(f) = f else {
                return Err(self.uneven(*rank as usize));
            };
            let h = &f.header;
            let m = &merged.header;
            let why = if h.timestep != m.timestep {
                Some(format!(
                    "timestep {} where rank 0 has {}",
                    h.timestep, m.timestep
                ))
            } else if h.columns != m.columns {
                Some(format!(
                    "columns `{}` where rank 0 has `{}`",
                    h.columns.join(" "),
                    m.columns.join(" ")
                ))
            } else if h.bounds != m.bounds {
                Some("a different box than rank 0".to_string())
            } else {
                None
            };
            if let Some(why) = why {
                return Err(Error::Parse {
                    file: path.clone(),
                    line: h.first_line,
                    kind: ParseErrorKind::Other(format!(
                        "per-rank file set: this rank's frame has {why}"
                    )),
                });
            }
            merged.header.count += f.header.count;
            merged.data.extend_from_slice(&f.data);
            merged.header.row_digits = merged.header.row_digits.max(f.header.row_digits);
        }
        Ok(Some(merged))
    }

    fn uneven(&self, rank: usize) -> Error {
        Error::Parse {
            file: self.files[rank].1.clone(),
            line: 0,
            kind: ParseErrorKind::Other(
                "per-rank file set: this rank's file ends while other ranks' files have more frames"
                    .into(),
            ),
        }
    }
}

impl FrameSource for FileSet {
    fn path(&self) -> &Path {
        &self.pattern
    }

    fn next_raw(&mut self) -> Result<Option<RawFrame>> {
        match self.kind {
            SetKind::PerRank => self.next_merged(),
            SetKind::PerFrame => Ok(self.next_per_frame(true)?.flatten()),
        }
    }

    fn skip(&mut self) -> Result<bool> {
        match self.kind {
            SetKind::PerRank => {
                let mut any = 0;
                for s in self.open.iter_mut() {
                    any += usize::from(s.skip()?);
                }
                if any != 0 && any != self.open.len() {
                    return Err(Error::Parse {
                        file: self.pattern.clone(),
                        line: 0,
                        kind: ParseErrorKind::Other(
                            "per-rank file set: the rank files hold different numbers of frames"
                                .into(),
                        ),
                    });
                }
                Ok(any != 0)
            }
            SetKind::PerFrame => Ok(self.next_per_frame(false)?.is_some()),
        }
    }

    fn read_last(&mut self) -> Result<Option<(usize, RawFrame)>> {
        if self.kind == SetKind::PerRank {
            let mut last = None;
            let mut k = 0;
            while let Some(f) = self.next_merged()? {
                last = Some((k, f));
                k += 1;
            }
            return Ok(last);
        }
        // Count the frames of every file but the last, then read the last file's last.
        self.open.clear();
        let mut before = 0;
        while self.next_file + 1 < self.files.len() {
            self.advance()?;
            while self.open[0].skip()? {
                before += 1;
            }
        }
        if !self.advance()? {
            return Ok(None);
        }
        Ok(self.open[0].read_last()?.map(|(k, f)| (before + k, f)))
    }

    fn warnings(&self) -> Vec<String> {
        let mut w: Vec<String> = self.open.iter().flat_map(|s| s.warnings()).collect();
        w.dedup();
        w
    }
}
