//! Every dump format against the full-precision text dump of the same state, written by the
//! same engine run (`fixtures/lmp_formats/`, `fixtures/liggghts_vtk/`): the same particles and
//! box, and the same Voigt tensor to 1e-12 for the lossless formats (binary, zstd, `%` and `*`
//! file sets); for LIGGGHTS's single-precision VTK points, within a tolerance derived from the
//! digits the file keeps. Also: the older binary layout (made here from the engine's file),
//! seeking by frame, and a general triclinic `abc origin` box (built by hand: the Debian
//! LAMMPS cannot write one).

mod common;

use granmod::Packing;
use granmod::analysis::analyze;
use granmod::contact::{DetectOptions, detect};
use granmod::io::{DumpReader, FrameSelection, ReadOptions, SourceOptions, read_contacts};
use granmod::plan::{DataShape, Io, Plan};
use granmod::{EstimateKind, config::Estimates};
use std::path::{Path, PathBuf};

fn fx(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(rel)
}

fn all_frames(path: &Path, src: &SourceOptions) -> Vec<(usize, Packing)> {
    DumpReader::open_with(path, src)
        .unwrap()
        .packings(FrameSelection::All, ReadOptions::default())
        .collect::<Result<Vec<_>, _>>()
        .unwrap()
}

fn one(path: &Path, sel: FrameSelection) -> (usize, Packing) {
    DumpReader::open(path)
        .unwrap()
        .read_one(sel, &ReadOptions::default())
        .unwrap()
}

/// `(id, position, radius, type)` sorted by id.
fn by_id(p: &Packing) -> Vec<(u64, [f64; 3], f64, u32)> {
    let mut v: Vec<_> = (0..p.len())
        .map(|i| (p.ids[i], p.positions[i], p.radii[i], p.types[i]))
        .collect();
    v.sort_by_key(|r| r.0);
    v
}

/// The 81 components of the Voigt stiffness (linear law, `ks/kn = 0.4`).
fn voigt(p: &Packing, tol: f64) -> Vec<f64> {
    let c = detect(p, &DetectOptions { tolerance: tol }).unwrap();
    let set = Estimates::only(&[EstimateKind::Voigt]);
    let a = analyze(p, &c, &common::linear_options(0.4, set)).unwrap();
    let v = a.estimate(EstimateKind::Voigt).unwrap();
    v.raw.components()
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / scale)
        .fold(0.0, f64::max)
}

/// Lossless: the same timestep, box, ids, types, radii and positions bit for bit, and the
/// Voigt tensor to 1e-12 (only the order of the particles may differ).
fn assert_lossless(what: &str, got: &Packing, want: &Packing) {
    assert_eq!(got.timestep, want.timestep, "{what}");
    assert_eq!(got.cell, want.cell, "{what}: box");
    assert_eq!(by_id(got), by_id(want), "{what}: particles");
    let d = max_rel(&voigt(got, 0.0), &voigt(want, 0.0));
    assert!(d < 1e-12, "{what}: Voigt tensors differ by {d:e}");
}

fn text_frames() -> Vec<(usize, Packing)> {
    all_frames(&fx("lmp_formats/text.dump.gz"), &SourceOptions::default())
}

#[test]
fn binary_dump_with_per_rank_chunks_matches_the_text_dump() {
    let bin = fx("lmp_formats/packing.bin");
    let got = all_frames(&bin, &SourceOptions::default());
    let want = text_frames();
    assert_eq!(got.len(), 3);
    assert_eq!(want.len(), 3);
    for ((i, g), (j, w)) in got.iter().zip(&want) {
        assert_eq!(i, j);
        assert_lossless(&format!("packing.bin frame {i}"), g, w);
    }
    // Two MPI ranks wrote the file: the first frame holds two chunks (checked byte by byte
    // below by the converter, which walks them).
    let bytes = std::fs::read(&bin).unwrap();
    assert_eq!(chunk_counts(&bytes), vec![2, 2, 2]);
}

#[test]
fn binary_frames_are_seekable() {
    let bin = fx("lmp_formats/packing.bin");
    let want = text_frames();
    let (k, last) = one(&bin, FrameSelection::Last);
    assert_eq!(k, 2);
    assert_lossless("last", &last, &want[2].1);
    let (k, second) = one(&bin, FrameSelection::Index(1));
    assert_eq!(k, 1);
    assert_lossless("index 1", &second, &want[1].1);
    let every: Vec<usize> = all_frames_sel(&bin, FrameSelection::Every(2));
    assert_eq!(every, vec![0, 2]);
    let e = DumpReader::open(&bin)
        .unwrap()
        .read_one(FrameSelection::Index(3), &ReadOptions::default())
        .unwrap_err();
    assert!(
        matches!(
            e.parse_kind(),
            Some(granmod::ParseErrorKind::NoSuchFrame { available: 3, .. })
        ),
        "{e}"
    );
}

fn all_frames_sel(path: &Path, sel: FrameSelection) -> Vec<usize> {
    DumpReader::open(path)
        .unwrap()
        .packings(sel, ReadOptions::default())
        .map(|r| r.unwrap().0)
        .collect()
}

/// Walk a revision-2 binary dump (native byte order) and call `f` on each frame's pieces:
/// the magic block, the fixed header, the revision-2 strings, and the chunks.
fn walk(bytes: &[u8], mut f: impl FnMut(&[u8], &[u8], &[u8], &[u8])) {
    let i32_at = |p: usize| i32::from_ne_bytes(bytes[p..p + 4].try_into().unwrap());
    let i64_at = |p: usize| i64::from_ne_bytes(bytes[p..p + 8].try_into().unwrap());
    let mut p = 0;
    while p < bytes.len() {
        let magic_len = (-i64_at(p)) as usize;
        let m_end = p + 8 + magic_len + 8; // length, magic, endian, revision
        let tri = i32_at(m_end + 16);
        let h_end = m_end + 16 + 4 + 24 + 8 * if tri != 0 { 9 } else { 6 } + 4;
        let mut q = h_end;
        q += 4 + i32_at(q) as usize; // units
        let time_flag = bytes[q];
        q += 1 + if time_flag != 0 { 8 } else { 0 };
        q += 4 + i32_at(q) as usize; // columns
        let s_end = q;
        let nchunk = i32_at(q) as usize;
        q += 4;
        for _ in 0..nchunk {
            q += 4 + 8 * i32_at(q) as usize;
        }
        f(
            &bytes[p..m_end],
            &bytes[m_end..h_end],
            &bytes[h_end..s_end],
            &bytes[s_end..q],
        );
        p = q;
    }
}

fn chunk_counts(bytes: &[u8]) -> Vec<i32> {
    let mut out = Vec::new();
    walk(bytes, |_, _, _, chunks| {
        out.push(i32::from_ne_bytes(chunks[..4].try_into().unwrap()))
    });
    out
}

/// The layout before LAMMPS 2021, which the Debian LAMMPS no longer writes: the same file
/// without the magic string, endian word, revision, units, time and column names.
fn to_old_layout(bytes: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    walk(bytes, |_, head, _, chunks| {
        out.extend_from_slice(head);
        out.extend_from_slice(chunks);
    });
    out
}

#[test]
fn old_layout_binary_needs_and_takes_the_column_names() {
    let bytes = std::fs::read(fx("lmp_formats/packing.bin")).unwrap();
    let old = to_old_layout(&bytes);
    assert!(old.len() < bytes.len());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("old.bin");
    std::fs::write(&path, &old).unwrap();
    let e = DumpReader::open(&path)
        .unwrap()
        .read_one(FrameSelection::First, &ReadOptions::default())
        .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("old.bin") && msg.contains("--columns"),
        "{msg}"
    );
    let src = SourceOptions::from_flags(Some("id,type,x,y,z,radius"), None).unwrap();
    let got = all_frames(&path, &src);
    let want = text_frames();
    assert_eq!(got.len(), 3);
    for ((_, g), (_, w)) in got.iter().zip(&want) {
        assert_lossless("old layout", g, w);
    }
    // Five names for six values is an error naming both.
    let src = SourceOptions::from_flags(Some("id,type,x,y,z"), None).unwrap();
    let e = DumpReader::open_with(&path, &src)
        .unwrap()
        .read_one(FrameSelection::First, &ReadOptions::default())
        .unwrap_err();
    assert!(e.to_string().contains("5 column names"), "{e}");
}

#[test]
fn zstd_dump_matches_the_text_dump() {
    let got = all_frames(
        &fx("lmp_formats/packing.dump.zst"),
        &SourceOptions::default(),
    );
    let want = text_frames();
    assert_eq!(got.len(), 3);
    for ((_, g), (_, w)) in got.iter().zip(&want) {
        assert_lossless("zstd", g, w);
        assert!(g.warnings.is_empty(), "{:?}", g.warnings);
    }
}

#[test]
fn per_rank_file_set_merges_into_the_text_frame() {
    let set = fx("lmp_formats/rank.%.dump");
    let got = all_frames(&set, &SourceOptions::default());
    assert_eq!(got.len(), 1);
    let want = text_frames();
    assert_lossless("rank.%.dump", &got[0].1, &want[0].1);
    // Each rank file alone holds only part of the particles.
    let (_, r0) = one(&fx("lmp_formats/rank.0.dump"), FrameSelection::First);
    let (_, r1) = one(&fx("lmp_formats/rank.1.dump"), FrameSelection::First);
    assert!(!r0.is_empty() && !r1.is_empty());
    assert_eq!(r0.len() + r1.len(), want[0].1.len());
}

#[test]
fn per_frame_file_set_is_ordered_by_timestep_and_seekable() {
    let set = fx("lmp_formats/frame.*.dump.gz");
    let got = all_frames(&set, &SourceOptions::default());
    let want = text_frames();
    assert_eq!(got.len(), 3);
    for ((i, g), (j, w)) in got.iter().zip(&want) {
        assert_eq!(i, j);
        assert_lossless("frame.*.dump.gz", g, w);
    }
    let (k, last) = one(&set, FrameSelection::Last);
    assert_eq!(k, 2);
    assert_lossless("frame set, last", &last, &want[2].1);
    assert_eq!(all_frames_sel(&set, FrameSelection::Every(2)), vec![0, 2]);
}

/// A VTK packing against the text dump: same ids, radii and box; positions within `eps`
/// (absolute); the Voigt tensor within the tolerance that error implies.
fn assert_close_vtk(what: &str, got: &Packing, want: &Packing, eps: f64) {
    assert_eq!(got.cell, want.cell, "{what}: box");
    let (g, w) = (by_id(got), by_id(want));
    assert_eq!(g.len(), w.len());
    for (a, b) in g.iter().zip(&w) {
        assert_eq!((a.0, a.2, a.3), (b.0, b.2, b.3), "{what}");
        for k in 0..3 {
            assert!(
                (a.1[k] - b.1[k]).abs() <= eps,
                "{what}: id {} axis {k}",
                a.0
            );
        }
    }
    // Each branch vector moves by at most 2·sqrt(3)·eps; a Voigt term ~ kn l⊗l/|l|² ·|l|²
    // changes by at most 2·δl/|l| of itself, and contacts whose overlap is below δl may
    // appear or vanish, each worth at most the largest term.
    let dl = 2.0 * 3f64.sqrt() * eps;
    let c = detect(want, &DetectOptions::default()).unwrap();
    let lmin = c
        .list
        .iter()
        .map(|k| k.length())
        .fold(f64::INFINITY, f64::min);
    let marginal = c.list.iter().filter(|k| k.overlap < dl).count()
        + detect(want, &DetectOptions { tolerance: dl })
            .unwrap()
            .len()
            .saturating_sub(c.len());
    let tol = 2.0 * dl / lmin + 2.0 * marginal as f64 / c.len() as f64;
    let d = max_rel(&voigt(got, 0.0), &voigt(want, 0.0));
    assert!(d <= tol, "{what}: Voigt tensors differ by {d:e} > {tol:e}");
    assert!(
        got.warnings.iter().any(|w| w.contains("single precision")),
        "{what}: no precision warning in {:?}",
        got.warnings
    );
}

fn liggghts_text() -> Packing {
    one(&fx("liggghts_vtk/text.dump.gz"), FrameSelection::Last).1
}

#[test]
fn legacy_vtk_matches_the_text_dump_to_six_digits() {
    let (_, got) = one(&fx("liggghts_vtk/packing.vtk"), FrameSelection::Last);
    let want = liggghts_text();
    // Two roundings: to a float32 (half an ulp), then to 6 significant digits (`%g`, half a
    // unit of the 6th digit), both at the largest coordinate.
    let xmax = 12.21f64;
    let eps =
        xmax * f64::from(f32::EPSILON) / 2.0 + 0.5 * 10f64.powi(xmax.log10().floor() as i32 - 5);
    assert_close_vtk("packing.vtk", &got, &want, eps);
}

#[test]
fn xml_vtu_matches_the_text_dump_to_single_precision() {
    let (_, got) = one(&fx("liggghts_vtk/packing.vtu"), FrameSelection::Last);
    let want = liggghts_text();
    // Float32: half an ulp at the largest coordinate.
    let eps = 12.21 * f64::from(f32::EPSILON) / 2.0;
    assert_close_vtk("packing.vtu", &got, &want, eps);
    // Box from --box instead of the bounding-box file; boundary flags from it too.
    let src = SourceOptions::from_flags(None, Some("0 12.21 0 12.21 0 12.21 pp pp ff")).unwrap();
    let p = DumpReader::open_with(&fx("liggghts_vtk/packing.vtu"), &src)
        .unwrap()
        .read_one(FrameSelection::Last, &ReadOptions::default())
        .unwrap()
        .1;
    assert!(!p.cell.periodic()[2] && p.cell.periodic()[0]);
}

#[test]
fn local_gran_vtk_contacts_are_the_touching_pairs_of_the_text_dump() {
    let want = liggghts_text();
    let c = detect(&want, &DetectOptions::default()).unwrap();
    let list = read_contacts(
        &fx("liggghts_vtk/contacts.vtk"),
        None,
        &granmod::io::LocalLayout::Auto,
    )
    .unwrap();
    let mut got: Vec<(u64, u64)> = list
        .pairs
        .iter()
        .map(|&(a, b)| (a.min(b), a.max(b)))
        .collect();
    got.sort();
    let mut expect: Vec<(u64, u64)> = c
        .list
        .iter()
        .map(|k| {
            let (a, b) = (want.ids[k.a()], want.ids[k.b()]);
            (a.min(b), a.max(b))
        })
        .collect();
    expect.sort();
    assert_eq!(got, expect);
    // LIGGGHTS's overlaps are doubles: they match the text dump's geometry.
    let ov = list.overlap.as_ref().expect("delta column");
    let idx = want.index_by_id();
    for (k, &(a, b)) in list.pairs.iter().enumerate() {
        let (ia, ib) = (idx[&a], idx[&b]);
        let k2 = c
            .list
            .iter()
            .find(|x| (x.a() == ia && x.b() == ib) || (x.a() == ib && x.b() == ia))
            .unwrap();
        assert!((ov[k] - k2.overlap).abs() < 1e-12, "pair {a}-{b}");
    }
}

/// A rotation by `angle` about the unit axis `u` (Rodrigues), as rows.
fn rotation(u: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let (s, c) = angle.sin_cos();
    let [x, y, z] = u;
    [
        [
            c + x * x * (1.0 - c),
            x * y * (1.0 - c) - z * s,
            x * z * (1.0 - c) + y * s,
        ],
        [
            y * x * (1.0 - c) + z * s,
            c + y * y * (1.0 - c),
            y * z * (1.0 - c) - x * s,
        ],
        [
            z * x * (1.0 - c) - y * s,
            z * y * (1.0 - c) + x * s,
            c + z * z * (1.0 - c),
        ],
    ]
}

fn apply(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

/// LAMMPS 2024's `ITEM: BOX BOUNDS abc origin`, made by hand (the Debian LAMMPS of 2021
/// cannot write it): the triclinic fixture's restricted cell and particles turned by a known
/// rotation. The reader must give back LAMMPS's restricted form and the same Voigt moduli.
#[test]
fn general_triclinic_box_is_rotated_into_the_restricted_form() {
    let (_, p) = one(&fx("lmp_triclinic/packing.dump.gz"), FrameSelection::Last);
    let n = (1.0f64 / 3.0).sqrt();
    let q = rotation([n, -n, n], 0.7);
    let o = p.cell.origin;
    let mut text = format!(
        "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS abc origin pp pp pp\n",
        p.timestep,
        p.len()
    );
    for k in 0..3 {
        let e = apply(&q, p.cell.edges[k]);
        text += &format!("{:?} {:?} {:?} {:?}\n", e[0], e[1], e[2], o[k]);
    }
    text += "ITEM: ATOMS id type x y z radius vx vy vz\n";
    for i in 0..p.len() {
        let x = p.positions[i];
        let g = apply(&q, [x[0] - o[0], x[1] - o[1], x[2] - o[2]]);
        // A velocity along x in the restricted frame, turned like the positions.
        let v = apply(&q, [1.0, 0.0, 0.0]);
        text += &format!(
            "{} {} {:?} {:?} {:?} {:?} {:?} {:?} {:?}\n",
            p.ids[i],
            p.types[i],
            o[0] + g[0],
            o[1] + g[1],
            o[2] + g[2],
            p.radii[i],
            v[0],
            v[1],
            v[2]
        );
    }
    let name = Path::new("general.dump");
    let (_, g) = DumpReader::from_reader(std::io::Cursor::new(text.into_bytes()), name)
        .unwrap()
        .read_one(FrameSelection::First, &ReadOptions::default())
        .unwrap();
    let scale = p.cell.edges[0][0];
    for k in 0..3 {
        assert!((g.cell.origin[k] - o[k]).abs() < 1e-12 * scale);
        for j in 0..3 {
            assert!(
                (g.cell.edges[k][j] - p.cell.edges[k][j]).abs() < 1e-12 * scale,
                "edge {k}: {:?} vs {:?}",
                g.cell.edges[k],
                p.cell.edges[k]
            );
        }
    }
    // Restricted: a along x, b in the xy plane.
    assert_eq!(g.cell.edges[0][1], 0.0);
    assert_eq!(g.cell.edges[0][2], 0.0);
    assert_eq!(g.cell.edges[1][2], 0.0);
    for i in 0..p.len() {
        for k in 0..3 {
            assert!((g.positions[i][k] - p.positions[i][k]).abs() < 1e-12 * scale);
        }
    }
    let vx = &g.fields.iter().find(|f| f.name == "vx").unwrap().values;
    assert!(
        vx.iter().all(|v| (v - 1.0).abs() < 1e-12),
        "velocities rotate too"
    );
    let d = max_rel(&voigt(&g, 0.0), &voigt(&p, 0.0));
    assert!(d < 1e-10, "Voigt tensors differ by {d:e}");
}

/// A left-handed general triclinic box is refused (LAMMPS does not allow one).
#[test]
fn left_handed_general_box_is_an_error() {
    let text = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS abc origin pp pp pp\n1 0 0 0\n0 1 0 0\n0 0 -1 0\nITEM: ATOMS id x y z radius\n1 0.5 0.5 -0.5 0.1\n";
    let r = DumpReader::from_reader(
        std::io::Cursor::new(text.as_bytes().to_vec()),
        Path::new("left.dump"),
    )
    .and_then(|d| d.read_one(FrameSelection::First, &ReadOptions::default()));
    let e = r.unwrap_err();
    assert!(
        e.to_string().contains("right-handed") && e.to_string().contains("left.dump"),
        "{e}"
    );
}

/// `granmod info` and `granmod analyze` (with `--frame all` on the multi-frame ones) read
/// every shipped format.
#[test]
fn the_cli_reads_every_format() {
    let exe = env!("CARGO_BIN_EXE_granmod");
    let files = [
        ("lmp_formats/packing.bin", 3),
        ("lmp_formats/packing.dump.zst", 3),
        ("lmp_formats/rank.%.dump", 1),
        ("lmp_formats/frame.*.dump.gz", 3),
        ("liggghts_vtk/packing.vtk", 1),
        ("liggghts_vtk/packing.vtu", 1),
    ];
    for (f, frames) in files {
        let path = fx(f);
        let out = std::process::Command::new(exe)
            .args(["info", "--json"])
            .arg(&path)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "info {f}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(stdout.contains("2000"), "info {f}: {stdout}");
        let out = std::process::Command::new(exe)
            .args([
                "analyze",
                "--frame",
                "all",
                "--estimates",
                "voigt",
                "--kn",
                "1e5",
                "--ks-ratio",
                "0.4",
                "-q",
            ])
            .arg(&path)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "analyze {f}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rows = stdout.lines().filter(|l| !l.trim().is_empty()).count();
        assert_eq!(rows, frames + 1, "analyze {f}: {stdout}");
    }
}

/// granmod's VTU read by the VTK library (what ParaView runs on) and its per-particle dump
/// read by OVITO, every value compared with what was written (`tests/external/
/// check_vtu_ovito.py`). Needs Python with `vtk` and `ovito`:
///
/// ```text
/// python3 -m venv /tmp/venv-vtk && /tmp/venv-vtk/bin/pip install vtk ovito
/// GRANMOD_PYTHON=/tmp/venv-vtk/bin/python cargo test --test formats -- --ignored external
/// ```
#[test]
#[ignore = "needs Python with vtk and ovito: see the doc comment"]
fn external_readers_read_every_value() {
    let (_, p) = one(
        &fx("lmp_hooke_history/packing.dump.gz"),
        FrameSelection::Last,
    );
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let o = common::linear_options(2.0 / 7.0, common::paper_estimates(true));
    let io = Io {
        particle_fields: true,
        ..Io::in_memory()
    };
    let a = granmod::execute(&Plan::new(&o, &DataShape::of(&p), &io), &p, &c).unwrap();
    let strain = granmod::app::scene::Loading::Uniaxial.strain(2);
    let fields = granmod::fields::particle_fields(&a, Some(strain)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (vtu, dump, json) = (
        dir.path().join("particles.vtu"),
        dir.path().join("particles.dump"),
        dir.path().join("expected.json"),
    );
    granmod::app::report::particles::write_vtu(&vtu, &p, &fields).unwrap();
    granmod::app::report::particles::write_dump(&dump, &p, &fields).unwrap();
    let expected = serde_json::json!({
        "ids": p.ids,
        "types": p.types,
        "positions": p.positions,
        "radii": p.radii,
        "fields": fields
            .iter()
            .map(|f| (f.name.clone(), serde_json::json!(f.values)))
            .collect::<serde_json::Map<_, _>>(),
    });
    std::fs::write(&json, expected.to_string()).unwrap();
    let python = std::env::var("GRANMOD_PYTHON").unwrap_or_else(|_| "python3".into());
    let out = std::process::Command::new(python)
        .arg(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/external/check_vtu_ovito.py"))
        .args([&vtu, &dump, &json])
        .output()
        .unwrap();
    let (so, se) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{so}\n{se}");
    println!("{so}");
}
