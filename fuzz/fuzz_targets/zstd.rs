//! Fuzz the zstd path of the text reader (LAMMPS `dump custom/zstd`): any bytes after the zstd
//! magic must give packings or an error (a corrupt or truncated stream), never a panic.
#![no_main]

use granmod::io::{DumpReader, FrameSelection, ReadOptions};
use libfuzzer_sys::fuzz_target;
use std::io::Cursor;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let bytes = if data.starts_with(&[0x28, 0xb5, 0x2f, 0xfd]) {
        data.to_vec()
    } else {
        [&[0x28, 0xb5, 0x2f, 0xfd][..], data].concat()
    };
    let Ok(reader) = DumpReader::from_reader(Cursor::new(bytes), Path::new("fuzz.dump.zst")) else {
        return;
    };
    for packing in reader.packings(FrameSelection::All, ReadOptions::default()) {
        let Ok((_, p)) = packing else { break };
        assert_eq!(p.positions.len(), p.radii.len());
    }
});
