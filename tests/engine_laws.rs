//! The contact laws against the engines' own contact forces: granmod's stiffnesses, from its
//! own geometry (contacts rebuilt from the particle dump), must give back the forces the
//! engine wrote in its `dump local`.
//!
//! - LIGGGHTS Hertz-Mindlin (`fixtures/liggghts_hertz`): the normal force is the secant
//!   spring `(2/3) kn δ = (4/3) E* a δ` plus the engine's normal damping
//!   `-γn v_n`, `γn = 2 √(5/6) |β| √(kn m*)`, `β = ln e / √(ln² e + π²)` (LIGGGHTS
//!   `normal_model_hertz`, with `Sn = 2 E* a` our tangent `kn`); the tangential force is
//!   `-ks s` with `ks = 8 G* a` and `s` the history column, plus a tangential damping this dump
//!   cannot recompute (it needs the spins, which the dump lacks).
//! - LAMMPS `gran/hertz/history` (`fixtures/lmp_hertz_contacts`, a static lattice at zero
//!   velocity after `run 0`): `|F_n| = Kn δ √(R* δ) = (2/3) kn δ` exactly.

use granmod::contact::{ContactLaw, law::Material};
use granmod::contact::{Contacts, from_list};
use granmod::io::local::{LocalLayout, read_contacts};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use granmod::packing::Packing;
use std::path::{Path, PathBuf};

fn fixture(dir: &str, file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(dir)
        .join(file)
}

/// The packing, the contacts rebuilt from the dump's id pairs, the dump's columns (index
/// `k - 1` for column `k`) and its `(i, j)` particle pairs, both aligned with the contacts.
type Loaded = (Packing, Contacts, Vec<Vec<f64>>, Vec<(usize, usize)>);

fn load(dir: &str, particles: &str, ids: &str) -> Loaded {
    let p = read_packing(
        &fixture(dir, particles),
        FrameSelection::Last,
        &ReadOptions::default(),
    )
    .unwrap();
    let path = fixture(dir, "contacts.dump");
    let path = if path.exists() {
        path
    } else {
        fixture(dir, "contacts.dump.gz")
    };
    let list = read_contacts(&path, None, &LocalLayout::Spec(ids.into())).unwrap();
    let pairs = list.indices(&p, Path::new(&path)).unwrap();
    let c = from_list(&p, &pairs).unwrap();
    assert_eq!(c.len(), list.len(), "every entry is a contact");
    let src = c.source.clone().unwrap();
    let cols = list
        .columns
        .iter()
        .map(|f| src.iter().map(|&k| f.values[k]).collect())
        .collect();
    let ends = src.iter().map(|&k| pairs[k]).collect();
    (p, c, cols, ends)
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn vector(cols: &[Vec<f64>], first: usize, row: usize) -> [f64; 3] {
    [cols[first - 1][row], cols[first][row], cols[first + 1][row]]
}

#[test]
fn hertz_mindlin_law_meets_the_liggghts_contact_forces() {
    let (p, c, cols, ends) = load("liggghts_hertz", "packing.dump.gz", "id1=7,id2=8");
    let law = ContactLaw::HertzMindlin {
        materials: vec![Material {
            youngs_modulus: 1e7,
            poisson_ratio: 0.3,
        }],
    };
    let k = law.stiffness(&p, &c).unwrap();
    let vel = |a: usize| {
        let f = |n: &str| p.field(n).unwrap()[a];
        [f("vx"), f("vy"), f("vz")]
    };
    let e = 0.5f64.ln();
    let beta = (e / (e * e + std::f64::consts::PI.powi(2)).sqrt()).abs();
    let mass = |a: usize| 4.0 / 3.0 * std::f64::consts::PI * p.radii[a].powi(3);
    let mut damping_max = 0.0f64;
    let mut spring_only = Vec::new();
    for (row, ct) in c.list.iter().enumerate() {
        // granmod's overlap against the engine's own `delta` column.
        assert!((ct.overlap - cols[21][row]).abs() < 1e-12, "row {row}");
        let f_n = vector(&cols, 13, row);
        let spring = law.normal_force(k.kn[row], ct.overlap);
        let n = f_n.map(|x| x / norm(f_n));
        // The dump's force acts on its first particle i (granmod may store the pair either way).
        let (i, j) = ends[row];
        let (vi, vj) = (vel(i), vel(j));
        let v_n: f64 = (0..3).map(|i| (vi[i] - vj[i]) * n[i]).sum();
        let m_star = mass(ct.a()) * mass(ct.b()) / (mass(ct.a()) + mass(ct.b()));
        let gamma = 2.0 * (5.0f64 / 6.0).sqrt() * beta * (k.kn[row] * m_star).sqrt();
        damping_max = damping_max.max((gamma * v_n).abs());
        let ratio = norm(f_n) / (spring - gamma * v_n);
        // The force goes as δ^(3/2): granmod's δ (from positions) carries its rounding in.
        let tol = 1e-12 + 2.0 * (ct.overlap - cols[21][row]).abs() / ct.overlap;
        assert!(
            (ratio - 1.0).abs() < tol,
            "row {row}: {ratio} delta {} {} damping {} spring {spring}",
            ct.overlap,
            cols[21][row],
            gamma * v_n
        );
        spring_only.push((norm(f_n) / spring - 1.0).abs());
    }
    // Without the damping the spring alone meets the force to 1e-6 on most contacts; the
    // exceptions are contacts whose force is as small as the damping.
    spring_only.sort_by(f64::total_cmp);
    assert!(
        spring_only[spring_only.len() / 2] < 1e-6,
        "median {}",
        spring_only[spring_only.len() / 2]
    );
    let mut tangential = Vec::new();
    for (row, _) in c.list.iter().enumerate() {
        let (f_t, s) = (vector(&cols, 16, row), vector(&cols, 19, row));
        if norm(f_t) >= 0.499 * norm(vector(&cols, 13, row)) {
            continue; // sliding at the Coulomb limit: not the spring
        }
        let miss = norm([0, 1, 2].map(|i| f_t[i] + k.ks[row] * s[i]));
        assert!(
            miss <= 2.0 * damping_max,
            "row {row}: |F_t + ks s| = {miss:e}, damping scale {damping_max:e}"
        );
        tangential.push(miss / norm(f_t));
    }
    tangential.sort_by(f64::total_cmp);
    assert!(tangential.len() > 4000);
    assert!(
        tangential[tangential.len() / 2] < 1e-6,
        "median {}",
        tangential[tangential.len() / 2]
    );
}

#[test]
fn lammps_hertz_law_meets_the_lammps_contact_forces() {
    let (p, c, cols, _) = load("lmp_hertz_contacts", "lattice.dump", "id1=2,id2=3");
    assert!(c.len() > 500);
    let law = ContactLaw::HertzLammps {
        kn: 1e5,
        kt: 28571.428571428572,
    };
    let k = law.stiffness(&p, &c).unwrap();
    assert!(
        p.radii.contains(&0.5) && p.radii.contains(&0.515),
        "both sizes"
    );
    for (row, ct) in c.list.iter().enumerate() {
        // granmod's distance against the engine's `dist` column.
        assert!((ct.length() - cols[3][row]).abs() < 1e-13, "row {row}");
        let f = norm(vector(&cols, 5, row));
        let want = law.normal_force(k.kn[row], ct.overlap);
        assert!(
            (f / want - 1.0).abs() < 1e-9,
            "row {row}: {f} against {want}"
        );
        // Zero velocities and zero shear history: no tangential force to test here.
        assert_eq!(cols[10][row], 0.0);
    }
}
