//! Writes the network system of a tiled fixture as `.npy` files for the scipy peers
//! (`benches/peers/network.py`), and times granmod's own CG solve of it in the same process:
//!
//! ```sh
//! cargo run --release --example network_export -- K DIR [frictional]
//! ```
//!
//! tiles the frictionless fixture (or the frictional one) K×K×K times, writes `DIR/*.npy`
//! (see `granmod::estimate::network::export`) and prints one line with granmod's CG time to
//! 1e-6 and its bulk and shear moduli.

use granmod::contact::law::Tangential;
use granmod::contact::{ContactLaw, DetectOptions, detect};
use granmod::estimate::network::export::export_system;
use granmod::estimate::network::{NetworkOptions, Solver, network};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let k: usize = args.get(1).map_or(Ok(1), |s| s.parse())?;
    let dir = std::path::PathBuf::from(
        args.get(2)
            .ok_or("usage: network_export K DIR [frictional]")?,
    );
    let fixture = match args.get(3).map(String::as_str) {
        Some("frictional") => "lmp_hooke_history",
        _ => "lmp_hooke_frictionless",
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("fixtures/{fixture}/packing.dump.gz"));
    let base = read_packing(&path, FrameSelection::Last, &ReadOptions::default())?;
    let p = granmod::tile::tile(&base, [k, k, k])?;
    let c = detect(&p, &DetectOptions::default())?;
    let law = ContactLaw::Linear {
        kn: 1e5,
        ks: Tangential::Ratio(0.2857142857142857),
    };
    let plan = granmod::Plan::for_packing(&granmod::AnalysisConfig::new(law), &p);
    let frame = granmod::PreparedFrame::new(&plan, &p, &c)?;
    let net = frame.view();
    let boundary = vec![false; p.len()];
    let t = Instant::now();
    let opts = NetworkOptions {
        rotations: true,
        solver: Solver::Cg {
            tol: 1e-6,
            max_iter: 1_000_000,
            precond: Default::default(),
        },
    };
    let r = network(&net, &p.radii, &boundary, &opts, None)?;
    let secs = t.elapsed().as_secs_f64();
    let sys = export_system(&net, &p.radii, &boundary, &opts, &dir)?;
    let iso = r.stiffness.isotropic();
    println!(
        "granmod particles {} nfree {} nnz {} cg_1e-6_s {:.3} B {:.6e} G {:.6e} iterations {:?}",
        p.len(),
        sys.nfree,
        sys.nonzeros,
        secs,
        iso.bulk,
        iso.shear,
        r.report.iterations
    );
    Ok(())
}
