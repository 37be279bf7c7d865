//! Contact detection against a brute-force O(N²) reference over explicit periodic images, on
//! random inputs: orthogonal and triclinic cells, cells thinner than a particle, mixed periodic
//! and fixed axes, unequal radii, 2D and 3D.

mod common;

use granmod::cell::{Cell, CellGeometry, Dim};
use granmod::contact::{DetectOptions, Search, detect, detect_with};
use granmod::packing::Packing;
use proptest::prelude::*;
use std::collections::BTreeSet;

type Key = (usize, usize, [i32; 3]);

/// Every pair and image within reach, by exhaustive search over images `-m..=m`.
fn brute_force(p: &Packing, tol: f64, m: i32) -> BTreeSet<Key> {
    let g = CellGeometry::new(&p.cell).unwrap();
    let per = g.periodic();
    let w: Vec<[f64; 3]> = p
        .positions
        .iter()
        .map(|x| {
            let mut y = g.wrap(*x).0;
            if p.dim() == Dim::Two {
                y[2] = 0.0;
            }
            y
        })
        .collect();
    let range = |k: usize| if per[k] { -m..=m } else { 0..=0 };
    let mut out = BTreeSet::new();
    for a in 0..p.len() {
        for b in a..p.len() {
            for ix in range(0) {
                for iy in range(1) {
                    for iz in range(2) {
                        let im = [ix, iy, iz];
                        if a == b && im <= [0, 0, 0] {
                            continue;
                        }
                        let s = p.cell.image_shift(im);
                        let d: Vec<f64> = (0..3)
                            .map(|k| {
                                w[b][k]
                                    + if p.dim() == Dim::Two && k == 2 {
                                        0.0
                                    } else {
                                        s[k]
                                    }
                                    - w[a][k]
                            })
                            .collect();
                        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                        if len <= p.radii[a] + p.radii[b] + tol && len > 0.0 {
                            out.insert((a, b, im));
                        }
                    }
                }
            }
        }
    }
    out
}

fn arb_packing() -> impl Strategy<Value = (Packing, f64)> {
    (
        2usize..40,
        prop::bool::ANY,
        prop::bool::ANY,
        0.5f64..6.0,
        prop::array::uniform3(-0.45f64..0.45),
        prop::array::uniform3(prop::bool::weighted(0.8)),
        1.0f64..20.0,
        0u64..u64::MAX,
        0.0f64..0.2,
    )
        .prop_map(
            |(n, two_d, triclinic, size, tilt, periodic, ratio, seed, tol)| {
                let dim = if two_d { Dim::Two } else { Dim::Three };
                let l = [size, size * 1.3, size * 0.8];
                let t = if triclinic { tilt } else { [0.0; 3] };
                let edges = [
                    [l[0], 0.0, 0.0],
                    [t[0] * l[0], l[1], 0.0],
                    [t[1] * l[0], t[2] * l[1], l[2]],
                ];
                let cell = Cell::triclinic([-1.0, 0.5, 2.0], edges, periodic, dim);
                // A deterministic generator so that shrinking keeps the seed.
                let mut next = common::uniform(seed);
                let g = CellGeometry::new(&cell).unwrap();
                let mut pos = Vec::new();
                let mut rad = Vec::new();
                for _ in 0..n {
                    let f = [next(), next(), if two_d { 0.0 } else { next() }];
                    let mut x = g.to_cartesian(f);
                    if two_d {
                        x[2] = 0.0;
                    }
                    // Some positions outside the primary cell along periodic axes.
                    for k in 0..3 {
                        if periodic[k] && next() < 0.2 {
                            let sh = cell.image_shift([
                                (k == 0) as i32 * 2,
                                -((k == 1) as i32),
                                (k == 2 && !two_d) as i32,
                            ]);
                            x = [x[0] + sh[0], x[1] + sh[1], x[2] + sh[2]];
                        }
                    }
                    pos.push(x);
                    rad.push(0.3 * (1.0 + (ratio - 1.0) * next().powi(4)) / ratio.sqrt());
                }
                (Packing::new(cell, pos, rad), tol)
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn detect_equals_brute_force((p, tol) in arb_packing()) {
        let found = detect(&p, &DetectOptions { tolerance: tol }).unwrap();
        let got: BTreeSet<Key> = found.list.iter().map(|c| (c.a(), c.b(), c.image)).collect();
        prop_assert_eq!(got.len(), found.list.len(), "duplicate contacts");
        // No image beyond reach/width cells away can be within reach.
        let reach = 2.0 * p.radii.iter().copied().fold(0.0, f64::max) + tol;
        let w = p.cell.widths().iter().copied().fold(f64::INFINITY, f64::min);
        let want = brute_force(&p, tol, (reach / w).ceil() as i32 + 1);
        prop_assert_eq!(got, want);
        for c in &found.list {
            let len = c.length();
            prop_assert!((c.overlap - (p.radii[c.a()] + p.radii[c.b()] - len)).abs() < 1e-12);
            let n = c.n();
            let nn = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            prop_assert!((nn - 1.0).abs() < 1e-12);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]
    /// The cell list and the kd-trees are two searches for the same pairs with the same
    /// arithmetic. Where the radii lie within a factor of two (one radius class, where
    /// `detect` picks the cell list) both find every pair from its lower index: the same
    /// contacts bit for bit, in the same order. With wider size ratios (the cell list forced)
    /// the kd-trees find a pair across classes from its larger particle and flip the branch
    /// vector, which rounds differently: the same contacts, to rounding.
    #[test]
    fn cell_list_and_kd_trees_agree((p, tol) in arb_packing()) {
        let opts = DetectOptions { tolerance: tol };
        let grid = detect_with(&p, &opts, Search::Grid).unwrap();
        let trees = detect_with(&p, &opts, Search::KdTrees).unwrap();
        prop_assert_eq!(&grid.coincident, &trees.coincident);
        let r_min = p.radii.iter().copied().fold(f64::INFINITY, f64::min);
        if p.radii.iter().all(|r| r / r_min < 2.0) {
            prop_assert_eq!(&grid.list, &trees.list);
        } else {
            prop_assert_eq!(grid.list.len(), trees.list.len());
            for (g, t) in grid.list.iter().zip(&trees.list) {
                prop_assert_eq!((g.a(), g.b(), g.image), (t.a(), t.b(), t.image));
                for k in 0..3 {
                    prop_assert!((g.l[k] - t.l[k]).abs() <= 1e-12 * (1.0 + t.length()));
                }
                prop_assert!((g.overlap - t.overlap).abs() <= 1e-12 * (1.0 + t.length()));
            }
        }
    }
}

#[test]
fn two_touching_spheres_across_a_periodic_face() {
    let cell = Cell::orthogonal([0.0; 3], [10.0; 3], [true; 3], Dim::Three);
    let p = Packing::new(cell, vec![[0.2, 5.0, 5.0], [9.4, 5.0, 5.0]], vec![0.5, 0.5]);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    assert_eq!(c.len(), 1);
    let k = c.list[0];
    assert!((k.l[0] - (-0.8)).abs() < 1e-12, "{:?}", k.l);
    assert!((k.overlap - 0.2).abs() < 1e-12);
    assert_eq!(k.image, [-1, 0, 0]);
}

#[test]
fn output_is_independent_of_thread_count() {
    let cell = Cell::orthogonal([0.0; 3], [6.0; 3], [true; 3], Dim::Three);
    let mut pos = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..6 {
                pos.push([
                    i as f64 + 0.01 * (j as f64),
                    j as f64 + 0.013 * k as f64,
                    k as f64 + 0.007 * i as f64,
                ]);
            }
        }
    }
    let p = Packing::new(cell, pos, vec![0.51; 216]);
    let a = common::on_threads(1, || detect(&p, &DetectOptions::default()).unwrap());
    let b = common::on_threads(2, || detect(&p, &DetectOptions::default()).unwrap());
    assert_eq!(a, b);
    assert!(a.len() > 216 * 2);
}

#[test]
fn size_ratio_one_to_twenty_keeps_the_search_linear() {
    // Work done is counted, not timed: candidate pairs per contact stay bounded, and per
    // particle they do not grow with the packing (a search with one radius for all would
    // examine about (2 r_max / r_min)^3 / 8 = 1000 times more pairs around each small sphere).
    let small = common::polydisperse(4000, 5, 0.5);
    let big = granmod::tile::tile(&small, [2, 2, 2]).unwrap();
    let a = detect(&small, &DetectOptions::default()).unwrap();
    let b = detect(&big, &DetectOptions::default()).unwrap();
    assert_eq!(b.len(), 8 * a.len(), "tiling multiplies the contacts");
    let per_contact = a.candidates as f64 / a.len() as f64;
    let per_particle_small = a.candidates as f64 / small.len() as f64;
    let per_particle_big = b.candidates as f64 / big.len() as f64;
    println!(
        "1:20 polydisperse: {} contacts, {per_contact:.2} candidates per contact, {per_particle_small:.2} -> {per_particle_big:.2} per particle",
        a.len()
    );
    assert!(per_contact < 40.0, "{per_contact} candidates per contact");
    assert!(
        per_particle_big < 1.05 * per_particle_small,
        "{per_particle_small} -> {per_particle_big}"
    );
}
