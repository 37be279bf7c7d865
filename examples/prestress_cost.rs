//! The cost of the incremental stiffness's terms, one solve per process: the LIGGGHTS Hertz
//! fixture tiled K×K×K times (2000·K³ spheres), direct solver, one variant
//! (`none`, `normal`, `all`: see `benches/common/prestress.rs`):
//!
//! ```sh
//! cargo run --release --example prestress_cost -- K none|normal|all
//! ```
//!
//! prints one line with the solve's wall time and the moduli; the criterion bench
//! `cargo bench --bench network -- prestress` times the same solves with statistics.

use granmod::contact::{DetectOptions, detect};
use granmod::estimate::network::{NetworkOptions, Solver, network_prestressed};
use std::time::Instant;

#[path = "../benches/common/mod.rs"]
mod common;

use common::prestress::{Variant, forces, hertz_law, hertz_packing, prestress};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let k: usize = args.get(1).map_or(Ok(1), |s| s.parse())?;
    let variant = match args.get(2).map(String::as_str) {
        None | Some("all") => Variant::All,
        Some("none") => Variant::None,
        Some("normal") => Variant::Normal,
        Some(other) => {
            return Err(format!("variant `{other}`: expected none, normal or all").into());
        }
    };
    let p = hertz_packing(k)?;
    let contacts = detect(&p, &DetectOptions::default())?;
    let law = hertz_law();
    let plan = granmod::Plan::for_packing(&granmod::AnalysisConfig::new(law.clone()), &p);
    let frame = granmod::PreparedFrame::new(&plan, &p, &contacts)?;
    let (normal, tangential) = forces(&contacts, &frame.kn, &law);
    let pre = prestress(variant, &normal, &tangential);
    let opts = NetworkOptions {
        rotations: true,
        solver: Solver::Direct,
    };
    let t = Instant::now();
    let r = network_prestressed(
        &frame.view(),
        &p.radii,
        &vec![false; p.len()],
        &opts,
        pre.as_ref(),
    )?;
    let secs = t.elapsed().as_secs_f64();
    let iso = r.stiffness.isotropic();
    println!(
        "particles {} variant {} time_s {secs:.3} symmetric {} unstable {} B {:.6e} G {:.6e} peak_rss_mb {:.0}",
        p.len(),
        variant.name(),
        r.report.symmetric,
        r.report.unstable.as_ref().map_or(0, |u| u.count),
        iso.bulk,
        iso.shear,
        common::peak_rss_bytes() / (1024.0 * 1024.0)
    );
    if let Some(u) = &r.report.unstable {
        println!(
            "worst mode: lowest/kn {:.9e} shift {:e} factorizations {} neighbourhood {} block solves {} residual {:.1e} particles_90 {} rotational {:.4}",
            u.lowest_relative,
            u.shift,
            u.attempts,
            u.neighbourhood
                .map_or("whole network".to_string(), |p| format!("{p} particles")),
            u.solves,
            u.residual,
            u.particles_90.len(),
            u.rotational_share
        );
    }
    Ok(())
}
