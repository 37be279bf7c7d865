//! A trajectory of more than 100 MB, generated here (never committed), read frame by frame in
//! bounded memory. Long: run with `cargo test --release --test large_trajectory -- --ignored
//! --nocapture`; it prints the file size, the time and the peak memory.

mod common;

use granmod::cell::{Cell, Dim};
use granmod::io::write::write_file;
use granmod::io::{DumpReader, FrameSelection, ReadOptions, write};
use granmod::packing::{Field, Packing};

/// Peak resident memory of this process so far, in bytes (Linux `VmHWM`).
fn peak_rss() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[test]
#[ignore = "writes and reads a 100+ MB file; run with --ignored"]
fn hundred_megabyte_trajectory_streams_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.dump");
    let n = 120_000;
    let frames = 12;
    let l = (n as f64).cbrt();
    let cell = Cell::orthogonal([0.0; 3], [l; 3], [true; 3], Dim::Three);
    let mut next = common::uniform(12345);
    let pos: Vec<[f64; 3]> = (0..n)
        .map(|_| [l * next(), l * next(), l * next()])
        .collect();
    let mut p = Packing::new(cell, pos, vec![0.5; n]);
    p.fields.push(Field {
        name: "vx".into(),
        values: (0..n).map(|_| next() - 0.5).collect(),
    });
    write_file(&path, |w| {
        for f in 0..frames {
            p.timestep = f as u64 * 1000;
            write::write_dump(w, &p, &[])?;
        }
        Ok(())
    })
    .unwrap();
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(size > 100_000_000, "only {size} bytes");
    drop(p);
    let before = peak_rss().unwrap_or(0);
    let t = std::time::Instant::now();
    let mut count = 0;
    let mut checksum = 0.0;
    for r in DumpReader::open(&path)
        .unwrap()
        .packings(FrameSelection::All, ReadOptions::default())
    {
        let (i, q) = r.unwrap();
        assert_eq!(q.timestep, i as u64 * 1000);
        assert_eq!(q.len(), n);
        checksum += q.positions[n / 2][0];
        count += 1;
    }
    let secs = t.elapsed().as_secs_f64();
    let after = peak_rss().unwrap_or(0);
    assert_eq!(count, frames);
    assert!(checksum.is_finite());
    let frame_bytes = size / frames as u64;
    println!(
        "read {frames} frames, {:.1} MB in {secs:.2} s ({:.0} MB/s); peak RSS {:.1} MB before reading, {:.1} MB after (one frame is {:.1} MB of text)",
        size as f64 / 1e6,
        size as f64 / 1e6 / secs,
        before as f64 / 1e6,
        after as f64 / 1e6,
        frame_bytes as f64 / 1e6
    );
    // Bounded: the peak grows by a few frames' worth at most, never by the file.
    assert!(
        after.saturating_sub(before) < 4 * frame_bytes + 64_000_000,
        "peak memory grew by {} bytes for a {size}-byte file",
        after - before
    );
}
