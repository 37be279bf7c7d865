//! Output files written whole or not at all. Every output of granmod goes through an
//! [`AtomicFile`]: the bytes go to a temporary file in the target's own folder (so that the
//! final rename never crosses a file system), which is flushed, synced to disk and renamed over
//! the target only when it is complete. Any failure, and dropping the file without
//! [`AtomicFile::commit`], removes the temporary file and leaves an older file of the target's
//! name untouched. POSIX `rename` replaces the target in one step, so a reader of the target
//! sees either the old file or the whole new one.
//!
//! While a file is being written, its bytes are in `.NAME.PID.N.part` beside it (a streamed
//! time series grows there row by row; see `app::scene::series_stream`).
//!
//! The errors say what failed in words ("no space left on device while writing x.vtu"), see
//! [`in_words`].

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Tells apart the temporary files of one process.
static SERIAL: AtomicU64 = AtomicU64::new(0);

/// A file being written under a temporary name, renamed to its target by
/// [`AtomicFile::commit`]; removed when dropped uncommitted.
pub struct AtomicFile {
    target: PathBuf,
    tmp: PathBuf,
    file: Option<BufWriter<File>>,
}

impl std::fmt::Debug for AtomicFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AtomicFile")
            .field("target", &self.target)
            .field("tmp", &self.tmp)
            .finish()
    }
}

/// The temporary name beside `target`: hidden, with the process id and a serial number.
fn temporary(target: &Path) -> PathBuf {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let n = SERIAL.fetch_add(1, Ordering::Relaxed);
    target.with_file_name(format!(".{name}.{}.{n}.part", std::process::id()))
}

impl AtomicFile {
    /// Start writing `target` (nothing appears under its name until [`commit`](Self::commit)).
    pub fn create(target: &Path) -> Result<AtomicFile> {
        if target.is_dir() {
            return Err(Error::Invalid(format!(
                "cannot write {}: it is a folder; name a file",
                target.display()
            )));
        }
        let tmp = temporary(target);
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| write_error(target, e))?;
        Ok(AtomicFile {
            target: target.to_path_buf(),
            tmp,
            file: Some(BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// The name the file will have once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The temporary file the bytes go to until the commit.
    pub fn temporary_path(&self) -> &Path {
        &self.tmp
    }

    /// Flush the bytes written so far to the temporary file (readers of it see whole writes).
    pub fn flush_now(&mut self) -> Result<()> {
        self.flush().map_err(|e| write_error(&self.target, e))
    }

    /// Flush, sync to disk and rename over the target. On failure the temporary file is
    /// removed and the target is left as it was.
    pub fn commit(mut self) -> Result<()> {
        let Some(w) = self.file.take() else {
            return Ok(());
        };
        let done = w
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|f| f.sync_all())
            .and_then(|()| std::fs::rename(&self.tmp, &self.target));
        if let Err(e) = done {
            let _ = std::fs::remove_file(&self.tmp);
            return Err(write_error(&self.target, e));
        }
        // The rename is durable once the folder is synced; a failure here loses nothing
        // already written, so it is not reported.
        if let Some(dir) = self.target.parent() {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            let _ = File::open(dir).and_then(|d| d.sync_all());
        }
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self.file.as_mut() {
            Some(f) => f.write(buf),
            None => Err(io::Error::other("the file was already committed")),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match self.file.as_mut() {
            Some(f) => f.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Write `target` whole with `body`, or not at all.
pub fn write_atomically(
    target: &Path,
    body: impl FnOnce(&mut AtomicFile) -> io::Result<()>,
) -> Result<()> {
    let mut f = AtomicFile::create(target)?;
    body(&mut f).map_err(|e| write_error(target, e))?;
    f.commit()
}

/// Write `text` to `target` whole, or not at all.
pub fn write_text(target: &Path, text: &str) -> Result<()> {
    write_atomically(target, |w| w.write_all(text.as_bytes()))
}

/// The error of a failed write of `file`.
pub fn write_error(file: &Path, source: io::Error) -> Error {
    Error::Write {
        file: file.to_path_buf(),
        source,
    }
}

/// What an I/O error means to a user, in words: "no space left on device", "permission
/// denied", ...; the system's own message for kinds without a sentence here.
pub fn in_words(e: &io::Error) -> String {
    use io::ErrorKind as K;
    let words = match e.kind() {
        K::StorageFull => "no space left on device",
        K::QuotaExceeded => "disk quota exceeded",
        K::PermissionDenied => "permission denied",
        K::ReadOnlyFilesystem => "the file system is read-only",
        K::NotFound => "its folder does not exist",
        K::IsADirectory => "it is a folder",
        K::NotADirectory => "a part of its path is not a folder",
        K::FileTooLarge => "the file is too large for the file system",
        K::AlreadyExists => "a file of that name appeared meanwhile",
        K::BrokenPipe => "the reader closed the pipe",
        K::TimedOut => "the device timed out",
        _ => return e.to_string(),
    };
    words.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncommitted_file_leaves_the_old_one_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        std::fs::write(&target, "old").unwrap();
        {
            let mut f = AtomicFile::create(&target).unwrap();
            f.write_all(b"new, half").unwrap();
            f.flush_now().unwrap();
            assert!(f.temporary_path().exists());
        }
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn failing_body_removes_the_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        let e = write_atomically(&target, |w| {
            w.write_all(b"part")?;
            Err(io::Error::from(io::ErrorKind::StorageFull))
        })
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("no space left on device while writing {}", target.display())
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn commit_replaces_the_target() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        std::fs::write(&target, "old").unwrap();
        write_text(&target, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_folder_is_not_overwritten() {
        let dir = tempfile::tempdir().unwrap();
        assert!(write_text(dir.path(), "x").is_err());
        assert!(dir.path().is_dir());
    }
}
