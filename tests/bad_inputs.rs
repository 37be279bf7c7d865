//! Every malformed file in `tests/bad_inputs/` gives its own error, naming the file and the
//! line, and never panics. One test per case.

use granmod::ParseErrorKind as K;
use granmod::io::{FrameSelection, LocalLayout, ReadOptions, read_contacts, read_packing};
use std::path::PathBuf;

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/bad_inputs")
        .join(name)
}

/// Read every frame of `name`; return the first error.
fn first_error(name: &str) -> granmod::Error {
    let p = path(name);
    let reader = granmod::io::DumpReader::open(&p).expect("the corpus file exists");
    let mut n = 0;
    for r in reader.packings(FrameSelection::All, ReadOptions::default()) {
        match r {
            Ok(_) => n += 1,
            Err(e) => {
                let msg = e.to_string();
                assert!(msg.contains(name), "error does not name the file: {msg}");
                return e;
            }
        }
    }
    if n == 0 {
        // An empty file: reading one frame must fail.
        return read_packing(&p, FrameSelection::First, &ReadOptions::default())
            .expect_err("no frame");
    }
    panic!("{name}: read {n} frames without an error");
}

macro_rules! bad {
    ($test:ident, $file:expr, $line:expr, $pat:pat) => {
        #[test]
        fn $test() {
            let e = first_error($file);
            let kind = e
                .parse_kind()
                .unwrap_or_else(|| panic!("not a parse error: {e}"));
            assert!(
                matches!(kind, $pat),
                "{}: unexpected error kind: {e}",
                $file
            );
            assert_eq!(e.line(), Some($line), "{}: wrong line in `{e}`", $file);
        }
    };
}

bad!(
    truncated_atoms,
    "truncated_atoms.dump",
    12,
    K::Truncated { .. }
);
bad!(
    truncated_header,
    "truncated_header.dump",
    5,
    K::Truncated { .. }
);
bad!(truncated_box, "truncated_box.dump", 7, K::Truncated { .. });
bad!(
    count_too_high,
    "count_too_high.dump",
    13,
    K::CountMismatch {
        declared: 4,
        found: 3
    }
);
bad!(
    count_too_low,
    "count_too_low.dump",
    12,
    K::CountMismatch {
        declared: 2,
        found: 3
    }
);
bad!(
    missing_coordinates,
    "missing_coordinates.dump",
    9,
    K::MissingColumn { .. }
);
bad!(
    missing_radius,
    "missing_radius.dump",
    9,
    K::MissingColumn { .. }
);
bad!(not_a_number, "not_a_number.dump", 11, K::NotANumber { .. });
bad!(nan_value, "nan_value.dump", 11, K::NonFinite { .. });
bad!(
    infinite_value,
    "infinite_value.dump",
    12,
    K::NonFinite { .. }
);
bad!(huge_value, "huge_value.dump", 11, K::NonFinite { .. });
bad!(
    duplicate_id,
    "duplicate_id.dump",
    12,
    K::DuplicateId {
        id: 1,
        first_line: 10
    }
);
bad!(
    zero_radius,
    "zero_radius.dump",
    11,
    K::NonPositiveRadius { id: 2, .. }
);
bad!(
    negative_radius,
    "negative_radius.dump",
    12,
    K::NonPositiveRadius { id: 3, .. }
);
bad!(
    negative_diameter,
    "negative_diameter.dump",
    11,
    K::NonPositiveRadius { id: 2, .. }
);
bad!(
    outside_fixed_box,
    "outside_fixed_box.dump",
    11,
    K::OutsideBox {
        id: 2,
        axis: 'z',
        ..
    }
);
bad!(
    unknown_box_format,
    "unknown_box_format.dump",
    5,
    K::UnknownBoxFormat { .. }
);
bad!(
    bad_boundary_flag,
    "bad_boundary_flag.dump",
    5,
    K::UnknownBoxFormat { .. }
);
bad!(
    box_line_wrong_count,
    "box_line_wrong_count.dump",
    7,
    K::UnknownBoxFormat { .. }
);
bad!(
    inverted_box,
    "inverted_box.dump",
    8,
    K::DegenerateBox { .. }
);
bad!(
    column_count,
    "column_count.dump",
    11,
    K::ColumnCount {
        expected: 6,
        found: 5
    }
);
bad!(
    negative_count,
    "negative_count.dump",
    4,
    K::OutOfRange { .. }
);
bad!(
    fractional_id,
    "fractional_id.dump",
    11,
    K::OutOfRange { .. }
);
bad!(no_timestep, "no_timestep.dump", 7, K::UnexpectedItem { .. });
bad!(bad_timestep, "bad_timestep.dump", 2, K::NotANumber { .. });
bad!(
    unknown_item,
    "unknown_item.dump",
    3,
    K::UnexpectedItem { .. }
);
bad!(
    atoms_before_box,
    "atoms_before_box.dump",
    5,
    K::UnexpectedItem { .. }
);
bad!(stray_text, "stray_text.dump", 1, K::UnexpectedItem { .. });
bad!(
    mixed_frames,
    "mixed_frames.dump",
    13,
    K::UnexpectedItem { .. }
);
bad!(binary_garbage, "binary_garbage.dump", 1, K::NotText);
bad!(
    corrupt_gzip,
    "corrupt.dump.gz",
    1,
    K::Other(_) | K::NotText | K::Truncated { .. }
);
bad!(
    empty_file,
    "empty.dump",
    0,
    K::NoSuchFrame { available: 0, .. }
);

#[test]
fn frame_index_beyond_the_end() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/odd_inputs/crlf.dump");
    let e = read_packing(&p, FrameSelection::Index(3), &ReadOptions::default()).unwrap_err();
    assert!(
        matches!(e.parse_kind(), Some(K::NoSuchFrame { available: 1, .. })),
        "{e}"
    );
}

#[test]
fn contact_dump_naming_unknown_ids() {
    let packing = read_packing(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/odd_inputs/columns_reordered.dump"),
        FrameSelection::First,
        &ReadOptions::default(),
    )
    .unwrap();
    let p = path("unknown_contact_id.local");
    let c = read_contacts(&p, None, &LocalLayout::Auto).unwrap();
    assert_eq!(c.len(), 2);
    let e = c.indices(&packing, &p).unwrap_err();
    assert!(
        matches!(e.parse_kind(), Some(K::UnknownId { id: 7 })),
        "{e}"
    );
    assert_eq!(e.line(), Some(11));
}

#[test]
fn particle_dump_read_as_contacts_and_back() {
    let e = read_contacts(&path("missing_radius.dump"), None, &LocalLayout::Auto).unwrap_err();
    assert!(
        matches!(e.parse_kind(), Some(K::UnexpectedItem { .. })),
        "{e}"
    );
    let e = read_packing(
        &path("unknown_contact_id.local"),
        FrameSelection::First,
        &ReadOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e.parse_kind(), Some(K::UnexpectedItem { .. })),
        "{e}"
    );
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = read_packing(
        &path("no_such_file.dump"),
        FrameSelection::First,
        &ReadOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, granmod::Error::Io { .. }));
    assert!(e.to_string().contains("no_such_file.dump"));
}

#[test]
fn truncated_gzip() {
    // Where the stream breaks depends on the decoder's buffering; the kind must be Truncated.
    let e = first_error("truncated.dump.gz");
    assert!(matches!(e.parse_kind(), Some(K::Truncated { .. })), "{e}");
    assert!(
        e.to_string().contains("compressed stream ends early"),
        "{e}"
    );
}

/// The first error of opening `name` (with `%` a file set) and reading all its frames; it
/// must name the file.
fn any_error(name: &str) -> granmod::Error {
    let p = path(name);
    let e = match granmod::io::DumpReader::open(&p) {
        Err(e) => e,
        Ok(r) => r
            .packings(FrameSelection::All, ReadOptions::default())
            .find_map(|r| r.err())
            .unwrap_or_else(|| panic!("{name}: read without an error")),
    };
    let stem = name.split(['%', '.']).next().unwrap();
    assert!(
        e.to_string().contains(stem),
        "error does not name the file: {e}"
    );
    e
}

#[test]
fn truncated_binary_frame() {
    // The first 400 bytes of the binary fixture: the frame ends inside its first chunk.
    let e = any_error("truncated_frame.bin");
    assert!(matches!(e.parse_kind(), Some(K::Truncated { .. })), "{e}");
    assert!(e.to_string().contains("at byte"), "{e}");
}

#[test]
fn binary_with_the_wrong_endian_flag() {
    // The endian word of the binary fixture byte-swapped, as a big-endian machine writes it.
    let e = any_error("wrong_endian.bin");
    assert!(
        matches!(e.parse_kind(), Some(K::WrongEndian { found: 0x0100_0000 })),
        "{e}"
    );
}

#[test]
fn per_rank_set_with_a_missing_rank() {
    // missing_rank.0.dump and missing_rank.2.dump: rank 1 is missing.
    let e = any_error("missing_rank.%.dump");
    match e.parse_kind() {
        Some(K::MissingRank { missing, found: 2 }) => {
            assert!(missing.ends_with("missing_rank.1.dump"), "{e}")
        }
        _ => panic!("unexpected error kind: {e}"),
    }
}

#[test]
fn vtk_file_without_points() {
    let e = any_error("no_points.vtk");
    assert!(
        matches!(e.parse_kind(), Some(K::MissingColumn { needed }) if needed.contains("POINTS")),
        "{e}"
    );
}

/// `last` reads past a bad earlier frame, whose parse it starts at once (in case it is the
/// only one) and drops when another frame follows; `first` reports the bad token.
#[test]
fn the_last_frame_is_read_past_a_bad_first_one() {
    let frame = |step: u32, z: &str| {
        format!(
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n\
             0 10\n0 10\n0 10\nITEM: ATOMS id type x y z radius\n\
             1 1 1 1 {z} 0.5\n2 1 3 1 1 0.5\n"
        )
    };
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("two.dump");
    std::fs::write(&p, frame(1, "oops") + &frame(2, "1.25")).unwrap();
    let last = read_packing(&p, FrameSelection::Last, &ReadOptions::default()).unwrap();
    assert_eq!(last.positions[0][2], 1.25);
    let e = read_packing(&p, FrameSelection::First, &ReadOptions::default()).unwrap_err();
    assert!(matches!(e.parse_kind(), Some(K::NotANumber { .. })), "{e}");
    assert_eq!(e.line(), Some(10));
}
