//! The numbers of a frame's table, parsed on every core: the block of data lines is cut at
//! newlines into chunks of about [`CHUNK`] bytes, the lines of every chunk are counted in
//! parallel (so that each chunk knows where its rows go in the result), and each chunk then
//! parses straight into its own rows. Each number is read where it starts with
//! `fast_float2::parse_partial`, which finds its end itself: the line is walked once, not
//! once to cut it into tokens and again to parse them. No allocation per row or per number.
//!
//! The error reported is the first in the file: the earliest line, and within a line the
//! earliest column, as a line-by-line pass meets it.

use super::frame::shorten;
use crate::error::ParseErrorKind;
use rayon::prelude::*;

/// Chunks of about this many bytes are counted and parsed in parallel.
const CHUNK: usize = 1 << 18;

/// An error at a line of the block (0-based) with its kind.
pub(crate) type LineError = (usize, ParseErrorKind);

/// Parse `block` (lines ending in `\n`, as `LineReader::read_block` leaves them) into
/// row-major numbers, `columns.len()` a line; on failure the first failing line (0-based
/// within the block) and what was wrong.
pub(crate) fn parse_table(block: &[u8], columns: &[String]) -> Result<Vec<f64>, LineError> {
    let chunks = cut(block);
    let lines: Vec<usize> = chunks.par_iter().map(|c| count_lines(c)).collect();
    let rows: usize = lines.iter().sum();
    let mut data = vec![0.0; rows * columns.len()];
    parse_chunks(&chunks, &lines, columns, &mut data)?;
    Ok(data)
}

/// [`parse_table`] into `out`, which has room for exactly the block's lines (the caller knows
/// how many it read).
pub(crate) fn parse_table_into(
    block: &[u8],
    columns: &[String],
    out: &mut [f64],
) -> Result<(), LineError> {
    let chunks = cut(block);
    let lines: Vec<usize> = chunks.par_iter().map(|c| count_lines(c)).collect();
    assert_eq!(
        lines.iter().sum::<usize>() * columns.len(),
        out.len(),
        "a table's rows and its place"
    );
    parse_chunks(&chunks, &lines, columns, out)
}

/// Parse `chunks` (with `lines` lines each) into `out`, on every core.
fn parse_chunks(
    chunks: &[&[u8]],
    lines: &[usize],
    columns: &[String],
    out: &mut [f64],
) -> Result<(), LineError> {
    let ncol = columns.len();
    let mut outs = Vec::with_capacity(chunks.len());
    let mut rest = out;
    for n in lines {
        let (head, tail) = rest.split_at_mut(n * ncol);
        outs.push(head);
        rest = tail;
    }
    let parsed: Vec<Result<(), LineError>> = chunks
        .par_iter()
        .zip(outs.into_par_iter())
        .map(|(c, out)| parse_chunk(c, columns, out))
        .collect();
    let mut first_line = 0;
    for (p, n) in parsed.into_iter().zip(lines) {
        if let Err((k, kind)) = p {
            return Err((first_line + k, kind));
        }
        first_line += n;
    }
    Ok(())
}

/// `block` cut after a newline about every [`CHUNK`] bytes.
fn cut(block: &[u8]) -> Vec<&[u8]> {
    let mut chunks = Vec::with_capacity(block.len() / CHUNK + 1);
    let mut start = 0;
    while start < block.len() {
        let end = (start + CHUNK).min(block.len());
        let end = match memchr::memchr(b'\n', &block[end - 1..]) {
            Some(k) => end + k,
            None => block.len(),
        };
        chunks.push(&block[start..end]);
        start = end;
    }
    chunks
}

/// Lines of a chunk: its newlines, and one more for a last line without its `\n`.
fn count_lines(chunk: &[u8]) -> usize {
    let n = memchr::memchr_iter(b'\n', chunk).count();
    n + usize::from(!chunk.ends_with(b"\n") && !chunk.is_empty())
}

/// Parse the lines of `chunk` into `out` (`columns.len()` values a line).
fn parse_chunk(chunk: &[u8], columns: &[String], out: &mut [f64]) -> Result<(), LineError> {
    let ncol = columns.len();
    let body = chunk.strip_suffix(b"\n").unwrap_or(chunk);
    // The lines cut with `memchr` (`slice::split` looks for the newline a byte at a time).
    let mut start = 0;
    let ends = memchr::memchr_iter(b'\n', body).chain(std::iter::once(body.len()));
    for (k, (end, row)) in ends.zip(out.chunks_mut(ncol)).enumerate() {
        parse_line(&body[start..end], columns, row).map_err(|kind| (k, kind))?;
        start = end + 1;
    }
    Ok(())
}

/// Parse one line into `row`, every value finite, exactly `row.len()` of them.
#[inline]
fn parse_line(line: &[u8], columns: &[String], row: &mut [f64]) -> Result<(), ParseErrorKind> {
    let ncol = row.len();
    let mut n = 0;
    let mut p = 0;
    loop {
        while p < line.len() && line[p].is_ascii_whitespace() {
            p += 1;
        }
        if p == line.len() {
            break;
        }
        if n >= ncol {
            // Too many values: count the rest for the message.
            let extra = line[p..]
                .split(|b| b.is_ascii_whitespace())
                .filter(|t| !t.is_empty())
                .count();
            return Err(ParseErrorKind::ColumnCount {
                expected: ncol,
                found: n + extra,
            });
        }
        let rest = &line[p..];
        // A number never holds whitespace, so it ends the token exactly when the parse stops
        // at whitespace or at the end of the line: the token's end is only looked for to
        // name a bad one.
        let (v, used): (f64, usize) = match fast_float2::parse_partial(rest) {
            Ok((v, used)) if rest.get(used).is_none_or(u8::is_ascii_whitespace) => (v, used),
            _ => {
                let end = rest
                    .iter()
                    .position(|b| b.is_ascii_whitespace())
                    .unwrap_or(rest.len());
                return Err(ParseErrorKind::NotANumber {
                    column: columns[n].clone(),
                    token: shorten(&String::from_utf8_lossy(&rest[..end])),
                });
            }
        };
        if !v.is_finite() {
            return Err(ParseErrorKind::NonFinite {
                column: columns[n].clone(),
            });
        }
        row[n] = v;
        n += 1;
        p += used;
    }
    if n != ncol {
        return Err(ParseErrorKind::ColumnCount {
            expected: ncol,
            found: n,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tokenize-then-parse pass this replaced: the reference for [`parse_table`].
    fn reference(block: &[u8], columns: &[String]) -> Result<Vec<f64>, LineError> {
        let ncol = columns.len();
        let body = block.strip_suffix(b"\n").unwrap_or(block);
        let mut out = Vec::new();
        if block.is_empty() {
            return Ok(out);
        }
        for (k, line) in body.split(|b| *b == b'\n').enumerate() {
            let toks: Vec<&[u8]> = line
                .split(|b| b.is_ascii_whitespace())
                .filter(|t| !t.is_empty())
                .collect();
            for (n, tok) in toks.iter().take(ncol).enumerate() {
                let v: f64 = fast_float2::parse(tok).map_err(|_| {
                    (
                        k,
                        ParseErrorKind::NotANumber {
                            column: columns[n].clone(),
                            token: shorten(&String::from_utf8_lossy(tok)),
                        },
                    )
                })?;
                if !v.is_finite() {
                    return Err((
                        k,
                        ParseErrorKind::NonFinite {
                            column: columns[n].clone(),
                        },
                    ));
                }
                out.push(v);
            }
            if toks.len() != ncol {
                return Err((
                    k,
                    ParseErrorKind::ColumnCount {
                        expected: ncol,
                        found: toks.len(),
                    },
                ));
            }
        }
        Ok(out)
    }

    #[test]
    fn the_table_parse_meets_the_token_parse() {
        let cols: Vec<String> = ["id", "x", "y"].map(String::from).to_vec();
        let blocks: [&[u8]; 14] = [
            b"1 2 3\n4 5 6\n",
            b"1 2 3\n4 5 6",
            b"  1\t2.5e-3  -3 \n4 5 6\n",
            b"1 2 3 4\n",
            b"1 2\n",
            b"1 2 x\n",
            b"1 2 3.5.5\n",
            b"1 2 inf\n",
            b"1 nan 3\n",
            b"1 2 3\n\n4 5 6\n",
            b"1 2 3e\n",
            b"1 2 +3\n",
            b"1 2 3 junk junk\n",
            b"",
        ];
        for b in blocks {
            assert_eq!(parse_table(b, &cols), reference(b, &cols), "{b:?}");
        }
        // Many chunks: the first error is found in the file's order, at its line.
        let mut big = Vec::new();
        for i in 0..200_000 {
            big.extend_from_slice(format!("{i} {}.25 -{i}e-3\n", i % 7).as_bytes());
        }
        let want = reference(&big, &cols);
        assert_eq!(parse_table(&big, &cols), want);
        assert_eq!(want.as_ref().map(Vec::len), Ok(600_000));
        for at in [150_000usize, 3] {
            let mut bad = big.clone();
            let pos = memchr::memchr_iter(b'\n', &bad).nth(at).unwrap() + 1;
            bad[pos] = b'q';
            let got = parse_table(&bad, &cols);
            assert_eq!(got, reference(&bad, &cols));
            assert_eq!(got.unwrap_err().0, at + 1);
        }
    }
}
