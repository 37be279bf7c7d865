//! A frame's table read and parsed at once: the data lines are read in pieces of
//! [`PIECE_LINES`], and each piece is parsed (on every free core, [`super::split`]) while the
//! next one is read, instead of the whole block being read first and parsed after.
//!
//! Why: reading is serial (the lines must be found one after another, and a fresh process
//! faults in every page it copies them into), and at 10^6 spheres it was about 40 % of the
//! parse stage with the other core idle. Pieces also bound the text held at once: each is
//! freed when parsed, and the reader waits (parsing a piece itself meanwhile) while
//! [`MAX_PENDING_BYTES`] of text are read but not parsed, so the frame's text is never all in memory
//! (200 MB for a 13-column dump of 10^6 spheres).
//!
//! The values and the errors are the whole-block pass's ([`super::frame::read_block`] then
//! [`super::frame::parse_block`]): a short or truncated block is reported first, as there,
//! and otherwise the earliest bad line (its earliest bad column).

use super::frame::{FrameHeader, first_row_digits, parse_block, read_block, read_lines};
use super::lines::LineReader;
use super::split::{LineError, parse_table_into};
use crate::error::{ParseErrorKind, Result};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Lines read and handed to the parse at a time (about 4 MB of a typical 6-column dump).
const PIECE_LINES: usize = 1 << 16;

/// The text of the pieces read and not yet parsed, at most, in bytes (the reader stops
/// reading while more is waiting). Without a bound the reader, faster than the parse, ran
/// ahead of it: at 10^6 spheres (a 13-column, 200 MB dump) the process's peak when the frame
/// had been parsed was 243-257 MB, and that had been the run's peak. With this budget it is
/// 187-193 MB (161 MB with at most two of its 12.8 MB pieces waiting, which made the parse
/// bench slower), below the 283 MB of the contact search. A budget in bytes rather than
/// pieces keeps as many of a narrow table's smaller pieces in flight as of a wide one's.
const MAX_PENDING_BYTES: usize = 48 << 20;

/// A frame's values row by row, and the most significant digits of its first row (see
/// [`first_row_digits`]).
pub type Parsed = (Vec<f64>, Option<usize>);

/// Read the data lines of the frame `header` heads and parse them. The outer result is the
/// reading's (a short or truncated block, an I/O error), the inner one the parse's, so that a
/// caller that may not need this frame can read past a bad one. Frames of a few pieces, and
/// frames without column names, take the whole-block pass in `block`.
pub fn read_and_parse(
    r: &mut LineReader,
    header: &FrameHeader,
    block: &mut Vec<u8>,
) -> Result<Result<Parsed>> {
    read_in_pieces(r, header, block, PIECE_LINES, MAX_PENDING_BYTES)
}

/// [`read_and_parse`] with pieces of `piece_lines` lines, and at most `budget` bytes of text
/// waiting for their parse.
fn read_in_pieces(
    r: &mut LineReader,
    header: &FrameHeader,
    block: &mut Vec<u8>,
    piece_lines: usize,
    budget: usize,
) -> Result<Result<Parsed>> {
    if header.columns.is_empty() || header.count <= 2 * piece_lines {
        read_block(r, header, block)?;
        let digits = first_row_digits(block);
        return Ok(parse_block(r, header, block).map(|data| (data, digits)));
    }
    let ncol = header.columns.len();
    let mut data = vec![0.0; header.count * ncol];
    let first_error: Mutex<Option<LineError>> = Mutex::new(None);
    let mut digits = None;
    let mut read = Ok(());
    let pending = AtomicUsize::new(0);
    rayon::scope(|s| {
        let mut rest: &mut [f64] = &mut data;
        let mut done = 0;
        while done < header.count {
            wait_for_parses(&pending, budget);
            let want = piece_lines.min(header.count - done);
            let mut piece = Vec::new();
            if let Err(e) = read_lines(r, header, done, want, &mut piece) {
                read = Err(e);
                return;
            }
            if done == 0 {
                digits = first_row_digits(&piece);
            }
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(want * ncol);
            rest = tail;
            let (first, columns, errors, pending) = (done, &header.columns, &first_error, &pending);
            let bytes = piece.len();
            pending.fetch_add(bytes, Ordering::AcqRel);
            s.spawn(move |_| {
                if let Err((k, kind)) = parse_table_into(&piece, columns, head) {
                    note_error(errors, first + k, kind);
                }
                drop(piece);
                pending.fetch_sub(bytes, Ordering::AcqRel);
            });
            done += want;
        }
    });
    read.map_err(|e| e.in_frame(None, Some(header.timestep)))?;
    let first = first_error.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(match first {
        Some((k, kind)) => Err(r
            .error_at(header.data_line + k, kind)
            .in_frame(None, Some(header.timestep))),
        None => Ok((data, digits)),
    })
}

/// Return once less than `budget` bytes of text wait for their parse. The reader runs on a
/// worker of the pool (`rayon::scope` runs there), so it parses waiting pieces itself
/// (`rayon::yield_now`) rather than block: with a pool of one thread nobody else would.
fn wait_for_parses(pending: &AtomicUsize, budget: usize) {
    while pending.load(Ordering::Acquire) >= budget {
        if rayon::yield_now() != Some(rayon::Yield::Executed) {
            // The waiting pieces are being parsed on other threads.
            std::thread::sleep(std::time::Duration::from_micros(20));
        }
    }
}

/// Keep the earliest of the errors the pieces report.
fn note_error(errors: &Mutex<Option<LineError>>, line: usize, kind: ParseErrorKind) {
    let mut e = errors.lock().unwrap_or_else(|e| e.into_inner());
    if e.as_ref().is_none_or(|(k, _)| line < *k) {
        *e = Some((line, kind));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::frame::read_header;
    use std::io::{BufReader, Cursor};
    use std::path::Path;

    fn reader(text: &str) -> LineReader {
        let src = BufReader::with_capacity(64, Cursor::new(text.as_bytes().to_vec()));
        LineReader::new(Box::new(src), Path::new("t.dump"))
    }

    /// A one-frame dump declaring `declared` rows, with `rows` written (row `k` is `k+1 1 x y z
    /// r`), each line through `edit`.
    fn dump(declared: usize, rows: usize, edit: impl Fn(usize, String) -> String) -> String {
        let mut t = format!(
            "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n{declared}\nITEM: BOX BOUNDS pp pp pp\n\
             0 10\n0 10\n0 10\nITEM: ATOMS id type x y z radius\n"
        );
        for k in 0..rows {
            let line = format!(
                "{} 1 {} {:e} 0.{k} 0.5",
                k + 1,
                k as f64 / 7.0,
                1e-3 * k as f64
            );
            t.push_str(&edit(k, line));
            t.push('\n');
        }
        t
    }

    /// What the pieces give and what the whole block gives, for one text.
    fn both(text: &str) -> (String, String) {
        let run = |piece| {
            let mut r = reader(text);
            let h = read_header(&mut r, None).unwrap().unwrap();
            let mut block = Vec::new();
            format!("{:?}", read_in_pieces(&mut r, &h, &mut block, piece, 200))
        };
        (run(7), run(usize::MAX / 4))
    }

    /// The same values, and the same error, as the whole block read then parsed: with the
    /// rows in many pieces, a last short piece, bad tokens in one or several pieces (the
    /// earliest is reported), and short or truncated blocks (reported before any bad token).
    #[test]
    fn the_pieces_meet_the_whole_block() {
        let bad_at = |at: &'static [usize]| {
            move |k: usize, l: String| {
                if at.contains(&k) {
                    l.replace(" 0.5", " x")
                } else {
                    l
                }
            }
        };
        let cases = [
            dump(100, 100, |_, l| l),
            dump(103, 103, |_, l| l),
            dump(100, 100, bad_at(&[40])),
            dump(100, 100, bad_at(&[90, 40, 41])),
            dump(100, 100, bad_at(&[0])),
            dump(100, 100, |k, l| if k == 60 { l + " 9" } else { l }),
            dump(100, 60, |_, l| l),
            dump(100, 60, bad_at(&[10])),
            dump(100, 60, |_, l| l) + "ITEM: TIMESTEP\n6\n",
        ];
        for text in &cases {
            let (pieces, whole) = both(text);
            assert_eq!(pieces, whole);
        }
        // The pieces' path was taken, and the values are the rows written.
        let text = dump(100, 100, |_, l| l);
        let mut r = reader(&text);
        let h = read_header(&mut r, None).unwrap().unwrap();
        let (data, digits) = read_in_pieces(&mut r, &h, &mut Vec::new(), 7, MAX_PENDING_BYTES)
            .unwrap()
            .unwrap();
        assert_eq!(data.len(), 600);
        assert_eq!(data[6 * 99 + 2], 99.0 / 7.0);
        assert_eq!(digits, Some(1));
    }

    /// With one thread in the pool the reader, held back by the budget of text waiting,
    /// parses them itself: the frame of 143 pieces is read in full and gives the whole
    /// block's values (a reader that only waited would wait for ever; the test would fail
    /// on the timeout).
    #[test]
    fn one_thread_reads_a_frame_of_many_pieces() {
        let text = dump(1000, 1000, |_, l| l);
        let (tx, rx) = std::sync::mpsc::channel();
        let t = text.clone();
        std::thread::spawn(move || {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap();
            let got = pool.install(|| {
                let mut r = reader(&t);
                let h = read_header(&mut r, None).unwrap().unwrap();
                // A budget of about one piece (7 lines of about 40 bytes).
                format!("{:?}", read_in_pieces(&mut r, &h, &mut Vec::new(), 7, 200))
            });
            let _ = tx.send(got);
        });
        let got = rx
            .recv_timeout(std::time::Duration::from_secs(60))
            .expect("the one-thread read finishes");
        assert_eq!(got, both(&text).1);
    }
}
