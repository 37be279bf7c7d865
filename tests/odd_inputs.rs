//! Odd but valid files that real users have: each reads to the same three particles that the
//! plain file `crlf.dump` describes (ids 1..3 at known positions and radii).

use granmod::Dim;
use granmod::io::{DumpReader, FrameSelection, ReadOptions, read_packing};
use std::path::PathBuf;

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/odd_inputs")
        .join(name)
}

/// The particles every file in the folder describes, by id: position and radius.
const EXPECTED: [(u64, [f64; 3], f64); 3] = [
    (1, [1.0, 1.0, 1.0], 0.5),
    (2, [2.25, 1.5, 1.0], 0.75),
    (3, [3.0, 1.0, 9.5], 0.5),
];

fn check(name: &str) -> granmod::Packing {
    let p = read_packing(&path(name), FrameSelection::First, &ReadOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(p.len(), 3, "{name}");
    assert_eq!(p.dim(), Dim::Three, "{name}");
    assert_eq!(p.cell.volume(), 1000.0, "{name}");
    let by_id = p.index_by_id();
    for (id, x, r) in EXPECTED {
        let i = by_id[&id];
        let w = p.wrapped()[i];
        for k in 0..3 {
            assert!(
                (w[k] - x[k]).abs() < 1e-12,
                "{name}: particle {id} at {w:?}, expected {x:?}"
            );
        }
        assert!((p.radii[i] - r).abs() < 1e-12, "{name}: radius of {id}");
    }
    p
}

#[test]
fn crlf_line_endings() {
    check("crlf.dump");
}

#[test]
fn trailing_spaces() {
    check("trailing_spaces.dump");
}

#[test]
fn tabs_and_repeated_spaces() {
    check("tabs.dump");
}

#[test]
fn columns_in_an_unusual_order_keep_extra_columns() {
    let p = check("columns_reordered.dump");
    assert_eq!(p.fields.len(), 1);
    assert_eq!(p.fields[0].name, "vx");
    assert_eq!(p.types[p.index_by_id()[&2]], 2);
}

#[test]
fn diameter_instead_of_radius() {
    check("diameter.dump");
}

#[test]
fn exponent_notation_values() {
    check("percent_g.dump");
}

#[test]
fn units_and_time_items_before_the_timestep() {
    let p = check("units_time_header.dump");
    assert_eq!(p.timestep, 5);
}

#[test]
fn box_bounds_without_flags_are_periodic() {
    let p = check("no_boundary_flags.dump");
    assert!(p.cell.fully_periodic());
}

#[test]
fn scaled_coordinates_without_radius_use_the_default() {
    let opts = ReadOptions {
        default_radius: Some(0.5),
        ..Default::default()
    };
    let p = read_packing(&path("scaled.dump"), FrameSelection::First, &opts).unwrap();
    assert_eq!(p.positions[1], [2.25, 1.5, 1.0]);
    assert_eq!(p.radii, vec![0.5; 3]);
}

#[test]
fn unwrapped_coordinates_wrap_into_the_cell() {
    check("unwrapped.dump");
}

#[test]
fn concatenated_gzip_members_are_all_read() {
    let r = DumpReader::open(&path("concatenated.dump.gz")).unwrap();
    let frames: Vec<_> = r
        .packings(FrameSelection::All, ReadOptions::default())
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(frames.len(), 2);
    assert_eq!(frames[1].1.timestep, 6);
    let (_, last) = DumpReader::open(&path("concatenated.dump.gz"))
        .unwrap()
        .read_one(FrameSelection::Last, &ReadOptions::default())
        .unwrap();
    assert_eq!(last.timestep, 6);
}

#[test]
fn blank_line_between_frames() {
    let r = DumpReader::open(&path("blank_line_between_frames.dump")).unwrap();
    let steps: Vec<u64> = r
        .packings(FrameSelection::All, ReadOptions::default())
        .map(|f| f.unwrap().1.timestep)
        .collect();
    assert_eq!(steps, vec![5, 6]);
}

#[test]
fn forced_dimension_overrides_detection() {
    let opts = ReadOptions {
        dim: Some(Dim::Two),
        ..Default::default()
    };
    let p = read_packing(&path("crlf.dump"), FrameSelection::First, &opts).unwrap();
    assert_eq!(p.dim(), Dim::Two);
    assert_eq!(p.cell.volume(), 100.0);
}
