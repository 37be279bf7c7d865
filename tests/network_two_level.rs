//! The two-level preconditioner of the network CG: it meets the direct solve on the fixtures
//! (frictional, frictionless with and without tangential springs, 2D disks), gives the same
//! bits on one and two threads, and its iteration count stays flat from N to 8N on generated
//! (non-tiled) packings, where block Jacobi's grows.

use granmod::contact::law::Tangential;
use granmod::contact::{ContactLaw, Contacts, DetectOptions, detect};
use granmod::estimate::network::{
    NetworkOptions, NetworkResponse, Preconditioner, Solver, network,
};
use granmod::generate::{GenerateOptions, PressureControl, Target, generate};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use granmod::packing::Packing;

fn fixture(name: &str) -> Packing {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(name);
    let gz = dir.join("packing.dump.gz");
    let path = if gz.exists() {
        gz
    } else {
        dir.join("packing.dump")
    };
    read_packing(&path, FrameSelection::Last, &ReadOptions::default()).expect("fixture")
}

fn cg(tol: f64, precond: Preconditioner) -> Solver {
    Solver::Cg {
        tol,
        max_iter: 100_000,
        precond,
    }
}

/// The network response of `p` with kn = 1e5 and ks = `ratio` kn.
fn solve(p: &Packing, c: &Contacts, ratio: f64, solver: Solver) -> NetworkResponse {
    let law = ContactLaw::Linear {
        kn: 1e5,
        ks: Tangential::Ratio(ratio),
    };
    let plan = granmod::Plan::for_packing(&granmod::AnalysisConfig::new(law), p);
    let frame = granmod::PreparedFrame::new(&plan, p, c).expect("frame");
    let opts = NetworkOptions {
        rotations: true,
        solver,
    };
    network(&frame.view(), &p.radii, &vec![false; p.len()], &opts, None).expect("solve")
}

/// Two-level CG to 1e-10 gives the direct solve's moduli to 1e-8 of the Voigt scale.
#[test]
fn two_level_cg_meets_the_direct_solve_on_the_fixtures() {
    for (name, ratio) in [
        ("lmp_hooke_history", 2.0 / 7.0),
        ("lmp_hooke_frictionless", 0.0),
        ("lmp_hooke_frictionless", 2.0 / 7.0),
        ("lmp_2d_disks", 2.0 / 7.0),
        ("lmp_2d_disks", 0.0),
    ] {
        let p = fixture(name);
        let c = detect(&p, &DetectOptions::default()).expect("contacts");
        let direct = solve(&p, &c, ratio, Solver::Direct);
        let two = solve(&p, &c, ratio, cg(1e-10, Preconditioner::TwoLevel));
        assert!(
            two.report.solver.contains("two-level"),
            "{}",
            two.report.solver
        );
        assert!(
            two.report.residuals.iter().all(|r| *r <= 1e-10),
            "{name}: {:?}",
            two.report.residuals
        );
        let d = (&direct.stiffness.vd - &two.stiffness.vd).norm_max() / direct.voigt.vd.norm_max();
        assert!(
            d < 1e-8,
            "{name} ks/kn {ratio}: two-level and direct differ by {d:e}"
        );
    }
}

/// The two-level solve has the same bits on one and two threads.
#[test]
fn two_level_cg_has_the_same_bits_on_one_and_two_threads() {
    let p = fixture("lmp_hooke_history");
    let c = detect(&p, &DetectOptions::default()).expect("contacts");
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| solve(&p, &c, 2.0 / 7.0, cg(1e-8, Preconditioner::TwoLevel)))
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.report.iterations, two.report.iterations);
    let m = one.stiffness.vd.nrows();
    for a in 0..m {
        for b in 0..m {
            let (x, y) = (one.stiffness.vd[(a, b)], two.stiffness.vd[(a, b)]);
            assert_eq!(x.to_bits(), y.to_bits(), "C[{a}][{b}]: {x} vs {y}");
        }
    }
    assert!(one.fluctuations == two.fluctuations);
}

/// A jammed packing from `granmod::generate` at p = 1e-3 (seed 3).
fn generated(n: usize) -> (Packing, Contacts) {
    let mut o = GenerateOptions::new(n, granmod::cell::Dim::Three, Target::Pressure(1e-3));
    o.seed = 3;
    o.control = PressureControl::Fraction;
    o.force_tol = 1e-4;
    let g = generate(&o).expect("generate");
    (g.packing, g.contacts)
}

/// The largest iteration count of the CG columns at 1e-6, with `precond`, on `(p, c)`.
fn iterations(p: &Packing, c: &Contacts, precond: Preconditioner) -> usize {
    let r = solve(p, c, 2.0 / 7.0, cg(1e-6, precond));
    r.report.iterations.iter().copied().max().unwrap_or(0)
}

/// From `n` to `8 n` generated spheres, two-level CG's iteration count grows by at most 1.5
/// and by less than block Jacobi's.
fn flat_from(n: usize) {
    let small = generated(n);
    let large = generated(8 * n);
    let ratio = |k: Preconditioner| {
        let (a, b) = (
            iterations(&small.0, &small.1, k),
            iterations(&large.0, &large.1, k),
        );
        (b as f64 / a as f64, a, b)
    };
    let (tl, a, b) = ratio(Preconditioner::TwoLevel);
    let (bj, c, d) = ratio(Preconditioner::BlockJacobi);
    assert!(
        tl <= 1.5,
        "two-level: {a} -> {b} iterations from {n} to {} spheres",
        8 * n
    );
    assert!(
        tl < bj,
        "two-level {a} -> {b}, block Jacobi {c} -> {d}: the two-level count grows as fast"
    );
}

/// The default-size check: 250 and 2000 generated spheres.
#[test]
fn two_level_iterations_stay_flat_from_250_to_2000_generated_spheres() {
    flat_from(250);
}

/// The brief's sizes, 1000 and 8000 spheres (the 8000-sphere generation takes minutes):
/// `cargo test --release --test network_two_level -- --ignored`.
#[test]
#[ignore]
fn two_level_iterations_stay_flat_from_1000_to_8000_generated_spheres() {
    flat_from(1000);
}
