//! Fuzz the LAMMPS binary-dump reader: any bytes read as a `.bin` file must give packings or an
//! error, never a panic, a hang or unbounded memory (counts and lengths in the file are
//! checked against the file's size before anything is allocated).
#![no_main]

use granmod::io::{DumpReader, FrameSelection, ReadOptions};
use libfuzzer_sys::fuzz_target;
use std::io::Cursor;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    // Every frame (reading and skipping), and the last one (seeking back to it).
    for sel in [
        FrameSelection::All,
        FrameSelection::Every(2),
        FrameSelection::Last,
    ] {
        let Ok(reader) = DumpReader::from_reader(Cursor::new(data.to_vec()), Path::new("fuzz.bin"))
        else {
            continue;
        };
        for packing in reader.packings(sel, ReadOptions::default()) {
            let Ok((_, p)) = packing else { break };
            assert_eq!(p.positions.len(), p.radii.len());
            assert!(p.radii.iter().all(|r| r.is_finite() && *r > 0.0));
            assert!(p.positions.iter().flatten().all(|x| x.is_finite()));
        }
    }
});
