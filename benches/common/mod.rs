//! What the benches time, in one place: the packings (the frictional LAMMPS fixture, 2000
//! spheres, tiled `k³` times), the bench sizes, and each stage of a run as a function. The
//! benches call these; `tests/benches_smoke.rs` calls the same functions on the untiled
//! fixture and checks their results, so a bench cannot silently time something broken.
//!
//! Sizes: `GRANMOD_BENCH_SIZES` is a comma-separated list of `1e4`, `1e5`, `1e6` (the tilings
//! 2³, 4³, 8³: 16 000, 128 000 and 1 024 000 spheres); the default `1e4` keeps `cargo bench`
//! short. `GRANMOD_BENCH_SIZES=1e4,1e5,1e6 cargo bench` runs them all.
//!
//! Every bench first sets the allocation policy of the `granmod` process
//! (`granmod::app::memory::reuse_freed_memory`), so that a stage is timed as the program runs
//! it. Without it every iteration's large blocks are mapped afresh and faulted in page by page:
//! at 10^6 spheres the parse and the contact search benches ran slower than the same stages of
//! `large_pipeline`, which sets it. The binary's allocator (large blocks on huge pages) is
//! this module's global allocator for the same reason.

#![allow(dead_code)] // each bench uses a part

/// The `granmod` binary's allocator, so that a stage's blocks sit on the pages they get there.
#[global_allocator]
static HEAP: granmod::app::memory::HugePageHeap = granmod::app::memory::HugePageHeap;

pub mod prestress;

use granmod::contact::law::Tangential;
use granmod::contact::{
    ContactLaw, Contacts, Coordination, DetectOptions, RattlerCriterion, Stiffness, detect,
};
use granmod::estimate::fabric::{self, LocalPolicy};
use granmod::estimate::piecewise::{PiecewiseForm, piecewise, piecewise_streamed};
use granmod::estimate::{Estimate, FrameView, best_fit::best_fit, voigt::voigt};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use granmod::volume::{VolumeMethod, Volumes, volumes};
use granmod::{AnalysisConfig, EstimateKind, Packing, Plan, PreparedFrame, Result};
use std::path::{Path, PathBuf};

/// Spheres in the fixture.
pub const BASE: usize = 2000;

/// The fixture's law (LAMMPS gran/hooke/history, `in.lmp`: kn 1e5, kt = 2/7 kn).
pub fn law() -> ContactLaw {
    ContactLaw::Linear {
        kn: 1e5,
        ks: Tangential::Ratio(2.0 / 7.0),
    }
}

/// The frictional fixture, 2000 spheres.
pub fn fixture() -> Result<Packing> {
    read_packing(
        &fixture_path(),
        FrameSelection::Last,
        &ReadOptions::default(),
    )
}

/// Where the fixture is.
pub fn fixture_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/lmp_hooke_history/packing.dump.gz")
}

/// The tile counts `k` (packings of `2000 k³` spheres) named by `GRANMOD_BENCH_SIZES`.
pub fn tilings() -> Vec<usize> {
    tilings_from(std::env::var("GRANMOD_BENCH_SIZES").ok().as_deref())
}

/// The tile counts for a size list such as `1e4,1e6` (`None`: the default, `1e4`).
pub fn tilings_from(spec: Option<&str>) -> Vec<usize> {
    spec.unwrap_or("1e4")
        .split(',')
        .filter_map(|s| match s.trim() {
            "1e4" => Some(2),
            "1e5" => Some(4),
            "1e6" => Some(8),
            "" => None,
            other => {
                eprintln!("GRANMOD_BENCH_SIZES: `{other}` ignored (expected 1e4, 1e5, 1e6)");
                None
            }
        })
        .collect()
}

/// The fixture tiled `k³` times.
pub fn tiled(base: &Packing, k: usize) -> Result<Packing> {
    granmod::tile::tile(base, [k, k, k])
}

/// Write `p` as a plain-text dump in a fresh temporary directory (deleted when the returned
/// guard drops) and return its path and size in bytes.
pub fn write_dump(p: &Packing) -> Result<(tempfile::TempDir, PathBuf, u64)> {
    let io = |e: std::io::Error| granmod::Error::Io {
        file: std::env::temp_dir(),
        source: e,
    };
    let dir = tempfile::tempdir().map_err(io)?;
    let path = dir.path().join("packing.dump");
    granmod::io::write::write_file(&path, |w| granmod::io::write::write_dump(w, p, &[]))?;
    let size = std::fs::metadata(&path).map_err(io)?.len();
    Ok((dir, path, size))
}

/// Stage: parse a dump.
pub fn parse(path: &Path) -> Result<Packing> {
    read_packing(path, FrameSelection::Last, &ReadOptions::default())
}

/// Stage: parse a dump as an analysis does when no output writes the dump's other columns
/// back (they are not kept).
pub fn parse_for_analysis(path: &Path) -> Result<Packing> {
    let opts = ReadOptions {
        keep_other_columns: false,
        ..ReadOptions::default()
    };
    read_packing(path, FrameSelection::Last, &opts)
}

/// Stage: contact detection.
pub fn contacts(p: &Packing) -> Result<Contacts> {
    detect(p, &DetectOptions::default())
}

/// Stage: volumes.
pub fn vols(p: &Packing) -> Result<Volumes> {
    volumes(p, VolumeMethod::Cell)
}

/// The plan of a bench run: the fixture's law, Voigt, best fit and piece-wise.
pub fn plan(p: &Packing) -> Plan {
    let config = AnalysisConfig::new(law()).with_estimates(&[
        EstimateKind::Voigt,
        EstimateKind::BestFit,
        EstimateKind::Piecewise,
    ]);
    Plan::for_packing(&config, p)
}

/// Contacts, volumes, stiffnesses and coordination of `p`: what every estimate reads.
pub fn prepared(p: &Packing) -> Result<PreparedFrame<'static>> {
    let plan = plan(p);
    let contacts = contacts(p)?;
    let volumes = vols(p)?;
    let s = law().stiffness(p, &contacts)?;
    let z = coordination(p, &contacts, &s);
    Ok(PreparedFrame::assemble_owned(
        &plan, contacts, volumes, s, z,
    ))
}

/// Stage: coordination and rattlers, by the criterion the analysis uses for this law.
pub fn coordination(p: &Packing, c: &Contacts, s: &Stiffness) -> Coordination {
    let frictional = s.ks.iter().any(|k| *k > 0.0);
    Coordination::new(c, RattlerCriterion::default_for(p.dim(), frictional))
}

/// Stage: Voigt.
pub fn stage_voigt(net: &FrameView) -> Estimate {
    voigt(net)
}

/// Stage: global fabric and best fit.
pub fn stage_best_fit(net: &FrameView) -> Result<Estimate> {
    Ok(best_fit(net, &fabric::global(net)?))
}

/// Stage: local fabrics and piece-wise (paper form), as `analyze` runs it.
pub fn stage_piecewise(net: &FrameView) -> Estimate {
    piecewise_streamed(net, LocalPolicy::PseudoInverse).0
}

/// The piece-wise estimate from stored local fabrics (the energy-consistent form needs them).
pub fn stage_piecewise_stored(net: &FrameView) -> Estimate {
    let local = fabric::local(net, LocalPolicy::PseudoInverse);
    piecewise(net, &local, PiecewiseForm::Paper)
}

/// End to end: read the dump, find the contacts, run Voigt, best fit and piece-wise through
/// the library's entry point.
pub fn end_to_end(path: &Path) -> Result<granmod::AnalysisResult> {
    let p = parse_for_analysis(path)?;
    let c = contacts(&p)?;
    granmod::execute(&plan(&p), &p, &c)
}

/// The peak resident memory of this process so far (Linux `VmHWM`), bytes; NaN elsewhere.
pub fn peak_rss_bytes() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb * 1024.0)
}

/// The CPU time of this process so far, all threads, user and system (Linux
/// `/proc/self/stat`, in clock ticks of 10 ms); NaN elsewhere.
pub fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // Fields after the command name (which may hold spaces) in parentheses.
            let rest = s.rsplit_once(')')?.1;
            let f: Vec<&str> = rest.split_whitespace().collect();
            let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
            Some(ticks / 100.0)
        })
        .unwrap_or(f64::NAN)
}
