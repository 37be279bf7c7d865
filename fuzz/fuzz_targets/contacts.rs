//! Fuzz the `dump local` contact reader: any bytes (plain or gzip) must give a contact list or
//! an error, never a panic, a hang or unbounded memory.
#![no_main]

use granmod::io::{LocalLayout, read_contacts_from_reader};
use libfuzzer_sys::fuzz_target;
use std::io::Cursor;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let name = Path::new("fuzz.local");
    // The automatic layout and an explicit spec, as `--contact-columns` gives it.
    for layout in [
        LocalLayout::Auto,
        LocalLayout::Spec("id1=1,id2=2,dist=3,fx=4,fy=5,fz=6".into()),
    ] {
        for index in [None, Some(0)] {
            if let Ok(c) =
                read_contacts_from_reader(Cursor::new(data.to_vec()), name, index, &layout)
            {
                assert!(c.dist.as_ref().is_none_or(|d| d.len() == c.len()));
                assert!(c.force.as_ref().is_none_or(|f| f.len() == c.len()));
            }
        }
    }
});
