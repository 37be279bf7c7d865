//! Time and peak memory of the network solve against packing size, one size and solver per
//! process (so that the peak resident memory belongs to that run alone):
//!
//! ```sh
//! cargo run --release --example network_scaling -- K|DUMP direct|cg [TOL] [frictional] [two-level]
//! ```
//!
//! tiles the frictionless fixture (or, with `frictional`, the frictional one) K×K×K times
//! (2000·K³ spheres), or reads the last frame of the dump DUMP (e.g. one `granmod generate`
//! wrote; the fixture argument is then ignored), and prints one line. The contacts get
//! kn = 1e5, ks = 2/7 kn; CG's preconditioner is block Jacobi unless `two-level` is given.

use granmod::contact::law::Tangential;
use granmod::contact::{ContactLaw, DetectOptions, detect};
use granmod::estimate::network::{NetworkOptions, Preconditioner, Solver, network};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use std::time::Instant;

#[path = "../benches/common/mod.rs"]
mod common;

/// Peak resident memory in MiB.
fn peak_rss_mb() -> f64 {
    common::peak_rss_bytes() / (1024.0 * 1024.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The allocator policy of the `granmod` process, so that the peak is the CLI's.
    granmod::app::memory::reuse_freed_memory();
    let args: Vec<String> = std::env::args().collect();
    let source = args.get(1).map_or("1", String::as_str);
    let precond = match args.get(5).map(String::as_str) {
        Some("two-level") => Preconditioner::TwoLevel,
        _ => Preconditioner::BlockJacobi,
    };
    let solver = match args.get(2).map(String::as_str) {
        Some("cg") => Solver::Cg {
            tol: args.get(3).map_or(Ok(1e-8), |s| s.parse())?,
            max_iter: 1_000_000,
            precond,
        },
        _ => Solver::Direct,
    };
    let fixture = match args.get(4).map(String::as_str) {
        Some("frictional") => "lmp_hooke_history",
        _ => "lmp_hooke_frictionless",
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("fixtures/{fixture}/packing.dump.gz"));
    let p = match source.parse::<usize>() {
        Ok(k) => {
            let base = read_packing(&path, FrameSelection::Last, &ReadOptions::default())?;
            granmod::tile::tile(&base, [k, k, k])?
        }
        Err(_) => read_packing(
            std::path::Path::new(source),
            FrameSelection::Last,
            &ReadOptions::default(),
        )?,
    };
    let c = detect(&p, &DetectOptions::default())?;
    let law = ContactLaw::Linear {
        kn: 1e5,
        ks: Tangential::Ratio(0.2857142857142857),
    };
    let plan = granmod::Plan::for_packing(&granmod::AnalysisConfig::new(law.clone()), &p);
    let frame = granmod::PreparedFrame::new_owned(&plan, &p, c)?;
    let net = frame.view();
    let before = peak_rss_mb();
    let t = Instant::now();
    let r = network(
        &net,
        &p.radii,
        &vec![false; p.len()],
        &NetworkOptions {
            rotations: true,
            solver,
        },
        None,
    )?;
    let secs = t.elapsed().as_secs_f64();
    let iso = r.stiffness.isotropic();
    println!(
        "particles {} dofs {} nnz {} solver {:?} time_s {:.3} peak_rss_mb {:.0} (before solve {:.0}) B {:.6e} G {:.6e} max_residual {:.1e} iterations {:?}",
        p.len(),
        r.report.dof_solved,
        r.report.nonzeros,
        solver,
        secs,
        peak_rss_mb(),
        before,
        iso.bulk,
        iso.shear,
        r.report.residuals.iter().copied().fold(0.0, f64::max),
        r.report.iterations
    );
    Ok(())
}
