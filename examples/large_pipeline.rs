//! The whole pipeline on one large packing, stage by stage, with the wall time of each stage
//! and the peak resident memory after it (Linux `VmHWM`), in one process:
//!
//! ```sh
//! # read a dump (plain or .gz), e.g. one written by `granmod tile`
//! cargo run --release --example large_pipeline -- /tmp/p1m.dump
//! # tile the frictional fixture 17x17x18 times in memory (10 404 000 spheres)
//! cargo run --release --example large_pipeline -- --tile 17x17x18
//! # the same, written to a dump first and parsed back (the dump is deleted afterwards)
//! cargo run --release --example large_pipeline -- --tile 17x17x18 --via /tmp/p10m.dump
//! ```
//!
//! Stages: parse, contacts, volumes, stiffness (the fixture's linear law), Voigt, best fit (with
//! its global fabric), piece-wise (with the local fabrics). Run it under `/usr/bin/time -v` for
//! the maximum resident set size of the whole run.

#[path = "../benches/common/mod.rs"]
mod common;

use std::time::Instant;

struct Table {
    n: usize,
    t: Instant,
    cpu: f64,
    after_parse: f64,
}

impl Table {
    fn row(&mut self, stage: &str, extra: &str) {
        let s = self.t.elapsed().as_secs_f64();
        if !["tile", "write", "parse"].contains(&stage) {
            self.after_parse += s;
        }
        let rss = common::peak_rss_bytes();
        // CPU time of all threads: on a machine shared with other work the wall time
        // includes waiting for a core, the CPU time does not.
        let cpu = common::cpu_seconds();
        println!(
            "{stage:<12} {s:>9.3} s  cpu {:>7.2} s   peak RSS {:>9.1} MB ({:>6.0} B/particle)  {extra}",
            cpu - self.cpu,
            rss / 1e6,
            rss / self.n.max(1) as f64
        );
        self.cpu = cpu;
        self.t = Instant::now();
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // As the `granmod` command does, so that the peak is the command's.
    granmod::app::memory::reuse_freed_memory();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut tile = None;
    let mut via = None;
    let mut dump = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--tile" => tile = it.next().cloned(),
            "--via" => via = it.next().cloned(),
            _ => dump = Some(a.clone()),
        }
    }
    let t0 = Instant::now();
    let mut tab = Table {
        n: 0,
        t: Instant::now(),
        cpu: common::cpu_seconds(),
        after_parse: 0.0,
    };
    let p = match (tile, dump) {
        (Some(reps), None) => {
            let r: Vec<usize> = reps.split('x').map(str::parse).collect::<Result<_, _>>()?;
            let [a, b, c] = r[..] else {
                return Err(format!("--tile {reps}: expected NXxNYxNZ").into());
            };
            let p = granmod::tile::tile(&common::fixture()?, [a, b, c])?;
            tab.n = p.len();
            tab.row("tile", &format!("{} spheres", p.len()));
            match via {
                None => p,
                Some(path) => {
                    let path = std::path::PathBuf::from(path);
                    granmod::io::write::write_file(&path, |w| {
                        granmod::io::write::write_dump(w, &p, &[])
                    })?;
                    drop(p);
                    let bytes = std::fs::metadata(&path)?.len() as f64;
                    tab.row("write", &format!("{:.1} MB", bytes / 1e6));
                    let t = Instant::now();
                    let q = common::parse_for_analysis(&path);
                    let mbs = bytes / 1e6 / t.elapsed().as_secs_f64();
                    std::fs::remove_file(&path)?;
                    let q = q?;
                    tab.row("parse", &format!("{mbs:.0} MB/s"));
                    q
                }
            }
        }
        (None, Some(path)) => {
            let path = std::path::PathBuf::from(path);
            let bytes = std::fs::metadata(&path)?.len() as f64;
            let p = common::parse_for_analysis(&path)?;
            let mbs = bytes / 1e6 / tab.t.elapsed().as_secs_f64();
            tab.n = p.len();
            tab.row(
                "parse",
                &format!("{} spheres, {:.1} MB, {mbs:.0} MB/s", p.len(), bytes / 1e6),
            );
            p
        }
        _ => return Err("usage: large_pipeline DUMP | --tile NXxNYxNZ [--via DUMP]".into()),
    };
    let contacts = common::contacts(&p)?;
    tab.row("contacts", &format!("{} contacts", contacts.len()));
    let volumes = common::vols(&p)?;
    tab.row("volumes", "");
    let s = common::law().stiffness(&p, &contacts)?;
    tab.row("stiffness", "");
    let z = common::coordination(&p, &contacts, &s);
    tab.row("coordination", &format!("z = {:.4}", z.mean));
    let input = granmod::PreparedFrame::assemble_owned(&common::plan(&p), contacts, volumes, s, z);
    let net = input.view();
    let v = common::stage_voigt(&net);
    tab.row("voigt", &format!("B = {:.12e}", v.moduli.bulk));
    let bf = common::stage_best_fit(&net)?;
    tab.row("best_fit", &format!("B = {:.12e}", bf.moduli.bulk));
    let pw = common::stage_piecewise(&net);
    tab.row("piecewise", &format!("B = {:.12e}", pw.moduli.bulk));
    println!(
        "contacts + volumes + stiffness + coordination + voigt + best fit + piece-wise: {:.3} s; whole run {:.3} s; {} particles; peak RSS {:.1} MB = {:.0} B/particle",
        tab.after_parse,
        t0.elapsed().as_secs_f64(),
        tab.n,
        common::peak_rss_bytes() / 1e6,
        common::peak_rss_bytes() / tab.n.max(1) as f64
    );
    Ok(())
}
