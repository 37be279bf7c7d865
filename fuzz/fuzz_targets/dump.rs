//! Fuzz the particle-dump reader: any bytes (plain or gzip) must give packings or an error,
//! never a panic, a hang or unbounded memory.
#![no_main]

use granmod::io::{DumpReader, FrameSelection, ReadOptions};
use libfuzzer_sys::fuzz_target;
use std::io::Cursor;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    // Both the streaming path (every frame) and the keep-the-last path, which parse differently.
    for sel in [FrameSelection::All, FrameSelection::Last] {
        let Ok(reader) =
            DumpReader::from_reader(Cursor::new(data.to_vec()), Path::new("fuzz.dump"))
        else {
            continue;
        };
        for packing in reader.packings(sel, ReadOptions::default()) {
            let Ok((_, p)) = packing else { break };
            // What the readers promise of a packing they hand over.
            assert_eq!(p.positions.len(), p.radii.len());
            assert!(p.radii.iter().all(|r| r.is_finite() && *r > 0.0));
            assert!(p.positions.iter().flatten().all(|x| x.is_finite()));
        }
    }
});
