//! The in-memory entry points the fuzz targets drive (`DumpReader::from_reader`,
//! `read_contacts_from_reader`) read exactly what the file readers read: the same packings and
//! contact lists from every fixture and odd input, the same error (kind and line) from every
//! bad input and every fuzz crasher kept in `tests/fuzz_regressions/`, plain or gzip.

use granmod::io::{
    DumpReader, FrameSelection, LocalLayout, ReadOptions, read_contacts, read_contacts_from_reader,
};
use std::io::Cursor;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.extension().is_none_or(|e| e != "md"))
        .collect();
    v.sort();
    v
}

/// Every frame, or the first error, as text (`Packing` has no `PartialEq`; its debug form
/// holds every value).
fn dump_outcome(reader: granmod::Result<DumpReader>) -> Vec<String> {
    let reader = match reader {
        Ok(r) => r,
        Err(e) => return vec![format!("open: {e}")],
    };
    reader
        .packings(FrameSelection::All, ReadOptions::default())
        .map(|r| match r {
            Ok((i, p)) => format!("{i}: {p:?}"),
            Err(e) => format!("error: {e}"),
        })
        .collect()
}

fn from_memory(p: &Path) -> granmod::Result<DumpReader> {
    DumpReader::from_reader(Cursor::new(std::fs::read(p).unwrap()), p)
}

#[test]
fn particle_dumps_read_the_same_from_memory() {
    let mut paths = files("tests/bad_inputs");
    paths.extend(files("tests/odd_inputs"));
    paths.extend(files("tests/fuzz_regressions"));
    paths.push(root().join("fixtures/lmp_bidisperse/packing.dump.gz"));
    paths.push(root().join("fixtures/lmp_2d_disks/packing.dump"));
    let mut errors = 0;
    for p in &paths {
        let a = dump_outcome(DumpReader::open(p));
        let b = dump_outcome(from_memory(p));
        assert_eq!(a, b, "{}", p.display());
        assert!(
            !a.is_empty() || p.ends_with("empty.dump"),
            "{}",
            p.display()
        );
        errors += a.iter().filter(|s| s.starts_with("error")).count();
    }
    assert!(
        errors >= 30,
        "the bad inputs give errors from memory too ({errors})"
    );
}

#[test]
fn contact_dumps_read_the_same_from_memory() {
    let mut paths: Vec<PathBuf> = [
        "lmp_2d_disks/contacts.dump",
        "lmp_bidisperse/contacts.dump.gz",
    ]
    .iter()
    .map(|f| root().join("fixtures").join(f))
    .collect();
    paths.extend(files("tests/bad_inputs"));
    paths.extend(files("tests/fuzz_regressions"));
    for p in &paths {
        for layout in [LocalLayout::Auto, LocalLayout::Spec("id1=2,id2=3".into())] {
            let a = read_contacts(p, None, &layout).map_err(|e| e.to_string());
            let bytes = std::fs::read(p).unwrap();
            let b = read_contacts_from_reader(Cursor::new(bytes), p, None, &layout)
                .map_err(|e| e.to_string());
            assert_eq!(a, b, "{}", p.display());
        }
    }
    let c = read_contacts(&paths[0], Some(0), &LocalLayout::Auto).unwrap();
    assert!(c.len() > 1000, "the 2D fixture has its contacts");
}
