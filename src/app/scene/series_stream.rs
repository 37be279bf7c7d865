//! The time series file of a run, written as the run goes. A CSV series is streamed: each
//! frame's row is written and flushed as soon as it and every row before it are done, into the
//! series' temporary file (`.NAME.PID.N.part` beside it, see `io::atomic`), which is renamed
//! to the series' name when the run ends, whether it ran to the end, was stopped by Ctrl-C or
//! SIGTERM, or met an incomplete input. Meanwhile a reader sees the previous file of that
//! name (if any) under the name, and the whole rows so far in the temporary file. A run that
//! fails removes the temporary file.
//!
//! The columns are those of the first row: the plan fixes the estimates once for the whole
//! run, so every frame has the same ones. A JSON series is one document; it is written whole
//! at the end (also of a stopped run).

use crate::app::report::series::{self, SeriesRow};
use crate::error::Result;
use crate::estimate::EstimateKind;
use crate::io::atomic::{AtomicFile, write_error};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The series output of a run.
#[derive(Debug)]
pub enum SeriesStream {
    /// No series asked for.
    None,
    /// A CSV series, streamed; its columns once the first row is known.
    Csv {
        /// The file being written.
        file: AtomicFile,
        /// The estimates of the columns (set by the first row).
        names: Option<Vec<EstimateKind>>,
    },
    /// A JSON series, written at the end.
    Json(PathBuf),
}

impl SeriesStream {
    /// Open the series output `path` (JSON when it ends in `.json`, else CSV).
    pub fn create(path: Option<&Path>) -> Result<SeriesStream> {
        Ok(match path {
            None => SeriesStream::None,
            Some(p) if p.extension().is_some_and(|e| e == "json") => {
                SeriesStream::Json(p.to_path_buf())
            }
            Some(p) => SeriesStream::Csv {
                file: AtomicFile::create(p)?,
                names: None,
            },
        })
    }

    /// Write one row (the rows come in frame order) and flush it.
    pub fn push(&mut self, row: &SeriesRow) -> Result<()> {
        let SeriesStream::Csv { file, names } = self else {
            return Ok(());
        };
        let mut text = String::new();
        let names = names.get_or_insert_with(|| {
            let n = series::estimate_names(std::slice::from_ref(row));
            text.push_str(&series::csv_header(&n));
            n
        });
        text.push_str(&series::csv_row(row, names));
        file.write_all(text.as_bytes())
            .map_err(|e| write_error(file.target(), e))?;
        file.flush_now()
    }

    /// Put the series in place: rename the streamed CSV, or write the JSON of `rows`. Returns
    /// the path written.
    pub fn finish(self, rows: &[SeriesRow]) -> Result<Option<PathBuf>> {
        match self {
            SeriesStream::None => Ok(None),
            SeriesStream::Csv { mut file, names } => {
                if names.is_none() {
                    file.write_all(series::csv_header(&[]).as_bytes())
                        .map_err(|e| write_error(file.target(), e))?;
                }
                let path = file.target().to_path_buf();
                file.commit()?;
                Ok(Some(path))
            }
            SeriesStream::Json(path) => {
                let text = serde_json::to_string_pretty(&series::json(rows))
                    .map_err(|e| crate::error::Error::Invalid(format!("JSON: {e}")))?;
                crate::io::atomic::write_text(&path, &(text + "\n"))?;
                Ok(Some(path))
            }
        }
    }
}
