//! Fuzz the VTK readers (legacy and XML, particles and `local/gran/vtk` contacts): any bytes
//! after a VTK header must give a packing, a contact list or an error, never a panic.
#![no_main]

use granmod::io::{
    DumpReader, FrameSelection, LocalLayout, ReadOptions, read_contacts_from_reader,
};
use libfuzzer_sys::fuzz_target;
use std::io::Cursor;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    // The first byte picks the dialect, so that the fuzzer need not find the headers itself.
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    let head: &[u8] = if pick % 2 == 0 {
        b"# vtk DataFile Version 5.1\nfuzz\nASCII\nDATASET POLYDATA\n"
    } else {
        b"<?xml version=\"1.0\"?>\n"
    };
    let bytes = [head, rest].concat();
    // Beside a box file that does not exist: `--box` stands in for it.
    let name = Path::new("/nonexistent/fuzz.vtk");
    if let Ok(reader) = DumpReader::from_reader(Cursor::new(bytes.clone()), name) {
        for packing in reader.packings(FrameSelection::All, ReadOptions::default()) {
            let Ok((_, p)) = packing else { break };
            assert_eq!(p.positions.len(), p.radii.len());
            assert!(p.radii.iter().all(|r| r.is_finite() && *r > 0.0));
        }
    }
    if let Ok(c) = read_contacts_from_reader(Cursor::new(bytes), name, None, &LocalLayout::Auto) {
        assert!(c.overlap.as_ref().is_none_or(|d| d.len() == c.len()));
    }
});
