//! Reading a dump that an engine is still writing (`--follow`): a reader of a file that, at
//! the file's current end, waits for it to grow instead of reporting the end. It reports the
//! end only once the file has not grown for a timeout (the engine has stopped) or a stop is
//! asked for (Ctrl-C, SIGTERM).
//!
//! Over it, the text dump reader yields each frame as soon as its last row is complete: a
//! frame's rows are counted from its header, so the reader knows when they are all there (the
//! next `ITEM: TIMESTEP` need not have appeared). A frame the engine left unfinished when it
//! stopped is an incomplete input, reported like a truncated file.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{self, Read, Seek};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How often the file's size is looked at while waiting.
const POLL: Duration = Duration::from_millis(50);

/// A reader that waits at the end of a growing file (see the module's documentation).
pub struct FollowReader {
    file: File,
    timeout: Duration,
    stop: Option<Arc<AtomicUsize>>,
}

impl FollowReader {
    /// Follow `path` until it has not grown for `timeout`, or until `stop` holds a non-zero
    /// value (the number of the signal that asked for the stop).
    pub fn open(
        path: &Path,
        timeout: Duration,
        stop: Option<Arc<AtomicUsize>>,
    ) -> Result<FollowReader> {
        let file = File::open(path).map_err(|source| Error::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Ok(FollowReader {
            file,
            timeout,
            stop,
        })
    }

    fn stopped(&self) -> bool {
        self.stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed) != 0)
    }
}

impl Read for FollowReader {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if buf.is_empty() {
            return Ok(0);
        }
        let mut quiet_since = Instant::now();
        loop {
            // Reading at the end of a regular file gives 0 bytes; bytes appended later are
            // read by the next call from the same offset.
            let n = self.file.read(buf)?;
            if n > 0 {
                return Ok(n);
            }
            if self.stopped() || quiet_since.elapsed() >= self.timeout {
                return Ok(0);
            }
            std::thread::sleep(POLL.min(self.timeout));
            // A file truncated under the reader (an engine restarted over it) ends the run.
            let here = self.file.stream_position()?;
            let len = self.file.metadata()?.len();
            if len < here {
                return Ok(0);
            }
            if len > here {
                quiet_since = Instant::now();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn sees_bytes_appended_after_the_end_and_stops_after_the_timeout() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("grow.txt");
        std::fs::write(&path, "one\n").unwrap();
        let writer_path = path.clone();
        let writer = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(200));
            let mut f = File::options().append(true).open(writer_path).unwrap();
            f.write_all(b"two\n").unwrap();
        });
        let mut r = FollowReader::open(&path, Duration::from_millis(800), None).unwrap();
        let mut text = String::new();
        let t0 = Instant::now();
        r.read_to_string(&mut text).unwrap();
        writer.join().unwrap();
        assert_eq!(text, "one\ntwo\n");
        // It waited for the append (200 ms) and then for the quiet timeout (800 ms).
        assert!(
            t0.elapsed() >= Duration::from_millis(900),
            "{:?}",
            t0.elapsed()
        );
    }

    #[test]
    fn a_stop_ends_the_wait() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("still.txt");
        std::fs::write(&path, "x").unwrap();
        let stop = Arc::new(AtomicUsize::new(15));
        let mut r = FollowReader::open(&path, Duration::from_secs(600), Some(stop)).unwrap();
        let mut text = String::new();
        r.read_to_string(&mut text).unwrap();
        assert_eq!(text, "x");
    }
}
