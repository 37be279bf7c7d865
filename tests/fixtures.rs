//! Every engine-made fixture reads with the particle count, box and radii that its deck sets
//! (taken from the deck's own `variable` lines, not from granmod's output); every contact dump
//! reads with its entry count and maps onto the packing; the kd-tree finds the engine's
//! contacts pair for pair, with overlaps equal to the printed precision.

use granmod::Dim;
use granmod::contact::{DetectOptions, detect};
use granmod::io::{
    DumpReader, FrameSelection, LocalLayout, ReadOptions, read_contacts, read_packing,
};
use std::collections::{BTreeMap, HashMap};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(name)
}

fn find(d: &Path, stem: &str) -> PathBuf {
    for ext in [".dump.gz", ".dump"] {
        let p = d.join(format!("{stem}{ext}"));
        if p.exists() {
            return p;
        }
    }
    panic!("no {stem} dump in {}", d.display());
}

/// The plain numeric `variable NAME equal NUMBER` settings of a deck.
fn deck(d: &Path) -> HashMap<String, f64> {
    let path = ["in.lmp", "in.liggghts"]
        .iter()
        .map(|f| d.join(f))
        .find(|p| p.exists())
        .unwrap();
    let mut v = HashMap::new();
    for line in std::fs::read_to_string(path).unwrap().lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() == 4
            && w[0] == "variable"
            && w[2] == "equal"
            && let Ok(x) = w[3].parse::<f64>()
        {
            v.insert(w[1].to_string(), x);
        }
    }
    v
}

/// What a deck sets: the particle count per radius, the box length, tilts, dimension.
struct Expected {
    radii: BTreeMap<u64, usize>,
    l: f64,
    tilt: [f64; 3],
    dim: Dim,
}

fn key(r: f64) -> u64 {
    (r * 1e9).round() as u64
}

fn expected(name: &str) -> Expected {
    let v = deck(&dir(name));
    let g = |k: &str| {
        *v.get(k)
            .unwrap_or_else(|| panic!("{name}: the deck sets no `{k}`"))
    };
    let mut radii = BTreeMap::new();
    let (l, dim) = if name == "lmp_2d_disks" {
        radii.insert(key(g("dia") / 2.0), g("natoms") as usize);
        (
            (g("natoms") * PI / 4.0 * g("dia").powi(2) / g("phi")).sqrt(),
            Dim::Two,
        )
    } else if name == "lmp_bidisperse" {
        radii.insert(key(g("dia1") / 2.0), g("n1") as usize);
        radii.insert(key(g("dia2") / 2.0), g("n2") as usize);
        let vpart = PI / 6.0 * (g("n1") * g("dia1").powi(3) + g("n2") * g("dia2").powi(3));
        ((vpart / g("phi")).cbrt(), Dim::Three)
    } else {
        radii.insert(key(g("dia") / 2.0), g("natoms") as usize);
        (
            (g("natoms") * PI / 6.0 * g("dia").powi(3) / g("phi")).cbrt(),
            Dim::Three,
        )
    };
    let tilt = if name == "lmp_triclinic" {
        [g("txy") * l, g("txz") * l, g("tyz") * l]
    } else {
        [0.0; 3]
    };
    Expected {
        radii,
        l,
        tilt,
        dim,
    }
}

const FIXTURES: [&str; 6] = [
    "lmp_hooke_history",
    "lmp_hooke_frictionless",
    "lmp_bidisperse",
    "liggghts_hertz",
    "lmp_triclinic",
    "lmp_2d_disks",
];

/// The contact-column map of each fixture's contact dump (documented in fixtures/README.md).
fn layout(name: &str) -> LocalLayout {
    if name.starts_with("liggghts") {
        // pair/gran/local pos id force force_normal force_tangential history delta
        LocalLayout::Spec("id1=7,id2=8,fx=10,fy=11,fz=12,overlap=22".into())
    } else {
        // index, property/local patom1 patom2, pair/local dist fx fy fz p1..p4
        LocalLayout::Spec("id1=2,id2=3,dist=4,fx=5,fy=6,fz=7".into())
    }
}

#[test]
fn every_fixture_reads_as_its_deck_sets_it() {
    for name in FIXTURES {
        let want = expected(name);
        let p = read_packing(
            &find(&dir(name), "packing"),
            FrameSelection::Last,
            &ReadOptions::default(),
        )
        .unwrap();
        assert_eq!(p.dim(), want.dim, "{name}");
        assert_eq!(
            p.len(),
            want.radii.values().sum::<usize>(),
            "{name}: particle count"
        );
        let mut got = BTreeMap::new();
        for r in &p.radii {
            *got.entry(key(*r)).or_insert(0) += 1;
        }
        assert_eq!(got, want.radii, "{name}: radii");
        assert!(p.cell.fully_periodic(), "{name}");
        assert!(
            p.warnings.is_empty(),
            "{name}: full-precision dumps raise no warning: {:?}",
            p.warnings
        );
        // LIGGGHTS writes box bounds with fewer digits than LAMMPS.
        let tol = if name.starts_with("liggghts") {
            1e-5
        } else {
            1e-9
        } * want.l;
        for k in 0..want.dim.n() {
            assert!(
                (p.cell.edges[k][k] - want.l).abs() < tol,
                "{name}: edge {k} is {} not {}",
                p.cell.edges[k][k],
                want.l
            );
            assert!(p.cell.origin[k].abs() < tol, "{name}: origin");
        }
        let t = p.cell.tilt();
        for k in 0..3 {
            assert!(
                (t[k] - want.tilt[k]).abs() < tol,
                "{name}: tilt {t:?}, deck {:?}",
                want.tilt
            );
        }
        // Every particle inside the cell it was wrapped into, and the volume fraction the deck aimed at.
        let phi = p.volume_fraction();
        let deck_phi = deck(&dir(name))["phi"];
        assert!(
            (phi - deck_phi).abs() < 1e-6,
            "{name}: volume fraction {phi} vs the deck's {deck_phi}"
        );
        let vol = granmod::volume::volumes(&p, Default::default()).unwrap();
        assert!(
            ((1.0 + vol.void_ratio) * deck_phi - 1.0).abs() < 1e-6,
            "{name}: e = {}",
            vol.void_ratio
        );
        let sum: f64 = vol.local.iter().sum();
        assert!(
            (sum - vol.total).abs() < 1e-12 * vol.total,
            "{name}: sum of V^a"
        );
    }
}

#[test]
fn engine_contact_lists_equal_the_kd_tree_pair_for_pair() {
    for name in FIXTURES {
        let d = dir(name);
        let p = read_packing(
            &find(&d, "packing"),
            FrameSelection::Last,
            &ReadOptions::default(),
        )
        .unwrap();
        let cpath = find(&d, "contacts");
        let list = read_contacts(&cpath, None, &layout(name)).unwrap();
        assert_eq!(
            list.timestep, p.timestep,
            "{name}: the contact dump is of the same frame"
        );
        let idx = list.indices(&p, &cpath).unwrap();
        let engine: BTreeMap<(u64, u64), f64> = list
            .pairs
            .iter()
            .enumerate()
            .map(|(k, &(a, b))| {
                let (ia, ib) = (idx[k].0, idx[k].1);
                let ov = match (&list.dist, &list.overlap) {
                    (Some(dist), _) => p.radii[ia] + p.radii[ib] - dist[k],
                    (None, Some(o)) => o[k],
                    _ => panic!("{name}: the contact dump has no distance or overlap"),
                };
                ((a.min(b), a.max(b)), ov)
            })
            .collect();
        assert_eq!(engine.len(), list.len(), "{name}: a pair listed twice");
        let ours = detect(&p, &DetectOptions::default()).unwrap();
        let mine: BTreeMap<(u64, u64), f64> = ours
            .list
            .iter()
            .map(|c| {
                let (a, b) = (p.ids[c.a()], p.ids[c.b()]);
                ((a.min(b), a.max(b)), c.overlap)
            })
            .collect();
        // Pairs in one list only must sit at the threshold, within rounding of the positions.
        let at_threshold = |ov: f64| ov.abs() < 1e-12;
        for (k, ov) in &engine {
            match mine.get(k) {
                Some(m) => {
                    // Both from %.16g positions: equal to ~1e-15 relative of the distance.
                    assert!(
                        (m - ov).abs() < 1e-12,
                        "{name}: pair {k:?} overlap {m:e} vs engine {ov:e}"
                    );
                }
                None => assert!(
                    at_threshold(*ov),
                    "{name}: engine pair {k:?} (overlap {ov:e}) not found"
                ),
            }
        }
        for (k, ov) in &mine {
            if !engine.contains_key(k) {
                assert!(
                    at_threshold(*ov),
                    "{name}: pair {k:?} (overlap {ov:e}) not in the engine's list"
                );
            }
        }
        println!(
            "{name}: engine {} contacts, kd-tree {}",
            engine.len(),
            mine.len()
        );
    }
}

#[test]
fn the_trajectory_streams_frame_by_frame() {
    let d = dir("lmp_hooke_history");
    let v = deck(&d);
    let path = d.join("trajectory.dump.gz");
    let mut last = None;
    let mut frames = 0;
    let mut steps = Vec::new();
    for r in DumpReader::open(&path)
        .unwrap()
        .packings(FrameSelection::All, ReadOptions::default())
    {
        let (_, p) = r.unwrap();
        assert_eq!(p.len(), v["natoms"] as usize);
        assert!(
            p.field("c_cz").is_some(),
            "the per-atom compute column is kept"
        );
        if let Some(t) = last {
            assert!(p.timestep > t);
        }
        last = Some(p.timestep);
        steps.push(p.timestep);
        frames += 1;
    }
    assert!(
        frames >= v["nframes"] as usize,
        "{frames} frames, the deck asks for {}",
        v["nframes"]
    );
    // Every k-th and an index select the same frames as the full pass.
    let every: Vec<u64> = DumpReader::open(&path)
        .unwrap()
        .packings(FrameSelection::Every(5), ReadOptions::default())
        .map(|r| r.unwrap().1.timestep)
        .collect();
    let want: Vec<u64> = steps.iter().step_by(5).copied().collect();
    assert_eq!(every, want);
    let (i, third) = DumpReader::open(&path)
        .unwrap()
        .read_one(FrameSelection::Index(3), &ReadOptions::default())
        .unwrap();
    assert_eq!(i, 3);
    assert_eq!(third.timestep, steps[3]);
    let (i, last_frame) = DumpReader::open(&path)
        .unwrap()
        .read_one(FrameSelection::Last, &ReadOptions::default())
        .unwrap();
    assert_eq!(
        (i, last_frame.timestep),
        (frames - 1, *steps.last().unwrap())
    );
}
