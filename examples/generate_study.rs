//! Studies on generated packings (3D, monodisperse, FIRE, harmonic), written as CSV + SVG
//! into `docs/figures/` and printed as Markdown tables:
//!
//! ```sh
//! # z - z_iso and the network's G/B against p (N spheres, several seeds)
//! cargo run --example generate_study -- scaling 1000 4 1e-5,1e-4,1e-3,1e-2
//! # best fit against eqn 44 and the fabric anisotropy against N at p = 1e-3 (ks/kn = 0.5),
//! # means and standard errors over SEEDS seeds (default 1)
//! cargo run --example generate_study -- sizes 1000,3000,10000 4
//! # LAMMPS packings (DIR/packing.dump[.gz] of the frictionless fixture's deck, kn = 1e5) and
//! # generated ones at each one's pressure (SEEDS seeds, both pressure controls): z, phi, G/B
//! cargo run --example generate_study -- fixture 4 fixtures/lmp_hooke_frictionless /tmp/s777
//! ```

use granmod::Dim;
use granmod::EstimateKind;
use granmod::analysis::analyze;
use granmod::app::chart::{Chart, Legend, Series, Style};
use granmod::config::AnalysisConfig;
use granmod::contact::law::Tangential;
use granmod::contact::{ContactLaw, Coordination, RattlerCriterion};
use granmod::contact::{DetectOptions, detect};
use granmod::generate::{GenerateOptions, Generated, PressureControl, Target, generate};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use std::path::Path;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn jammed(n: usize, p: f64, seed: u64) -> Res<Generated> {
    let mut o = GenerateOptions::new(n, Dim::Three, Target::Pressure(p));
    o.seed = seed;
    let g = generate(&o)?;
    if !g.protocol.converged {
        return Err(format!("N {n} p {p} seed {seed}: not converged").into());
    }
    Ok(g)
}

/// Comma-separated numbers (`1e5` is accepted for a count too).
fn list(s: &str) -> Res<Vec<f64>> {
    s.split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .map_err(|_| format!("`{v}` is not a number").into())
        })
        .collect()
}

fn write(name: &str, chart: &Chart) -> Res<()> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/figures");
    granmod::app::chart::write_svg(&dir.join(format!("{name}.svg")), chart)?;
    granmod::app::chart::write_csv(&dir.join(format!("{name}.csv")), chart)?;
    eprintln!("wrote docs/figures/{name}.svg and .csv");
    Ok(())
}

fn scaling(n: usize, seeds: u64, pressures: &[f64]) -> Res<()> {
    println!("| p | z − z_iso | G/B (network) | φ | steps | seconds |\n|---|---|---|---|---|---|");
    let (mut dz, mut gb) = (Vec::new(), Vec::new());
    for &p in pressures {
        let (mut s_dz, mut s_gb, mut phi, mut steps, mut secs) = (0.0, 0.0, 0.0, 0, 0.0);
        for seed in 1..=seeds {
            let g = jammed(n, p, seed)?;
            let z = Coordination::new(&g.contacts, RattlerCriterion::Iterative(4));
            // The Maxwell count of a periodic cell with N' non-rattlers, as in tests/generate.rs.
            let nn = (g.packing.len() - z.rattlers) as f64;
            s_dz += (z.mean_without_rattlers - 6.0 * (1.0 - 1.0 / nn)) / seeds as f64;
            let a = granmod::generate::analyze::analyze_generated(&g, 1.0, true)?;
            let net = a
                .estimates
                .iter()
                .find(|e| e.kind == EstimateKind::Network)
                .ok_or("no network")?;
            s_gb += net.moduli.shear / net.moduli.bulk / seeds as f64;
            phi += g.packing.volume_fraction() / seeds as f64;
            steps += g.protocol.steps;
            secs += g.protocol.seconds;
        }
        println!(
            "| {p:e} | {s_dz:.4} | {s_gb:.4} | {phi:.4} | {} | {secs:.1} |",
            steps / seeds as usize
        );
        dz.push((p, s_dz));
        gb.push((p, s_gb));
    }
    let guide: Vec<(f64, f64)> = pressures
        .iter()
        .map(|&p| {
            (
                p,
                gb[gb.len() - 1].1 * (p / pressures[pressures.len() - 1]).sqrt(),
            )
        })
        .collect();
    let chart = Chart {
        title: format!("Generated packings, N = {n}, {seeds} seeds"),
        x_label: "p d / kn".into(),
        y_label: "z - z_iso, G/B".into(),
        x_log: true,
        y_log: true,
        series: vec![
            Series::new("z - z_iso", dz, Style::Markers),
            Series::new("G/B (network)", gb, Style::Markers),
            Series::new("p^(1/2)", guide, Style::Line),
        ],
        legend: Legend::LowerRight,
    };
    write("generate_scaling", &chart)
}

/// Best fit's `E` against eqn 44 (relative deviation) and the fabric anisotropy (the largest
/// deviation of a fabric eigenvalue from their mean, over the mean) of one generated packing.
fn size_point(n: usize, seed: u64) -> Res<(f64, f64, f64)> {
    let g = jammed(n, 1e-3, seed)?;
    let mut opts = AnalysisConfig::new(ContactLaw::Linear {
        kn: 1.0,
        ks: Tangential::Ratio(0.5),
    });
    opts.estimates =
        granmod::config::Estimates::only(&[EstimateKind::Voigt, EstimateKind::BestFit]);
    let a = analyze(&g.packing, &g.contacts, &opts)?;
    let cf = &a
        .closed_forms
        .iter()
        .find(|(k, _)| *k == EstimateKind::BestFit)
        .ok_or("no best fit")?
        .1;
    let f = a.fabric.as_ref().ok_or("no fabric")?;
    let tr: f64 = f.eigenvalues.iter().sum::<f64>() / 3.0;
    let aniso = f
        .eigenvalues
        .iter()
        .map(|v| (v - tr).abs())
        .fold(0.0, f64::max)
        / tr;
    eprintln!(
        "  N {n} seed {seed}: E vs eqn 44 {:+.3e}, B {:+.3e}, anisotropy {aniso:.3e}, {:.1} s",
        cf.deviation_youngs, cf.deviation_bulk, g.protocol.seconds
    );
    Ok((cf.deviation_youngs, aniso, g.protocol.seconds))
}

/// The mean and its standard error (zero for one value).
fn mean_and_error(v: &[f64]) -> (f64, f64) {
    let k = v.len() as f64;
    let mean = v.iter().sum::<f64>() / k;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0);
    (mean, (var / k).sqrt())
}

fn sizes(ns: &[usize], seeds: u64) -> Res<()> {
    println!(
        "| N | seeds | mean abs(E_best-fit / E_eqn44 - 1) | fabric anisotropy, mean | mean seconds |\n|---|---|---|---|---|"
    );
    let (mut de, mut an) = (Vec::new(), Vec::new());
    for &n in ns {
        let points = (1..=seeds)
            .map(|seed| size_point(n, seed))
            .collect::<Res<Vec<_>>>()?;
        let abs_dev: Vec<f64> = points.iter().map(|p| p.0.abs()).collect();
        let aniso: Vec<f64> = points.iter().map(|p| p.1).collect();
        let ((d, d_err), (a, a_err)) = (mean_and_error(&abs_dev), mean_and_error(&aniso));
        let secs = points.iter().map(|p| p.2).sum::<f64>() / seeds as f64;
        println!("| {n} | {seeds} | {d:.3e} ± {d_err:.1e} | {a:.3e} ± {a_err:.1e} | {secs:.1} |");
        de.push((n as f64, d.max(1e-16)));
        an.push((n as f64, a));
        // Written after every size, so a long run leaves the chart of the sizes done so far.
        write("generate_sizes", &sizes_chart(&de, &an))?;
    }
    Ok(())
}

fn sizes_chart(de: &[(f64, f64)], an: &[(f64, f64)]) -> Chart {
    Chart {
        title: "Generated packings at p = 1e-3: best fit against eqn 44, fabric anisotropy".into(),
        x_label: "N".into(),
        y_label: "relative deviation".into(),
        x_log: true,
        y_log: true,
        series: vec![
            Series::new(
                "mean |E_best-fit / E_eqn44 - 1|",
                de.to_vec(),
                Style::Markers,
            ),
            Series::new("mean fabric anisotropy", an.to_vec(), Style::Markers),
        ],
        legend: Legend::LowerRight,
    }
}

/// Network `G/B` of an analysis.
fn shear_to_bulk(a: &granmod::AnalysisResult) -> Res<f64> {
    let net = a
        .estimates
        .iter()
        .find(|e| e.kind == EstimateKind::Network)
        .ok_or("no network")?;
    Ok(net.moduli.shear / net.moduli.bulk)
}

/// A LAMMPS packing's reduced pressure `Σ δ|l| / (3V)` (diameter 1, so `P d / kn`), `z`,
/// `phi` and network `G/B`, analysed as tests/generate.rs analyses the fixture.
fn lammps_state(dir: &Path) -> Res<(usize, f64, [f64; 3])> {
    let gz = dir.join("packing.dump.gz");
    let path = if gz.exists() {
        gz
    } else {
        dir.join("packing.dump")
    };
    let fx = read_packing(&path, FrameSelection::Last, &ReadOptions::default())?;
    let c = detect(&fx, &DetectOptions::default())?;
    let virial: f64 = c.list.iter().map(|k| k.overlap * k.length()).sum();
    let p = virial / (3.0 * fx.cell.volume());
    let opts = granmod::generate::analyze::options(1e5, fx.len(), true)?;
    let a = analyze(&fx, &c, &opts)?;
    let state = [
        a.coordination.mean,
        fx.volume_fraction(),
        shear_to_bulk(&a)?,
    ];
    Ok((fx.len(), p, state))
}

fn fixture(seeds: u64, dirs: &[String]) -> Res<()> {
    println!("| packing | p | z | phi | G/B (network) | steps |\n|---|---|---|---|---|---|");
    for dir in dirs {
        let (n, p, s) = lammps_state(Path::new(dir))?;
        println!(
            "| LAMMPS {dir} | {p:.5e} | {:.3} | {:.4} | {:.4} | |",
            s[0], s[1], s[2]
        );
        for control in [PressureControl::Cell, PressureControl::Fraction] {
            if seeds == 0 {
                break;
            }
            let mut m = [0.0; 4];
            for seed in 1..=seeds {
                let mut o = GenerateOptions::new(n, Dim::Three, Target::Pressure(p));
                o.seed = seed;
                o.control = control;
                let g = generate(&o)?;
                if !g.protocol.converged {
                    return Err(format!("seed {seed} {control:?}: not converged").into());
                }
                let a = granmod::generate::analyze::analyze_generated(&g, 1.0, true)?;
                let v = [
                    a.coordination.mean,
                    g.packing.volume_fraction(),
                    shear_to_bulk(&a)?,
                    g.protocol.steps as f64,
                ];
                eprintln!("  {control:?} seed {seed}: {v:?}");
                for k in 0..4 {
                    m[k] += v[k] / seeds as f64;
                }
            }
            println!(
                "| generated, {control:?}, {seeds} seeds | {p:.5e} | {:.3} | {:.4} | {:.4} | {:.0} |",
                m[0], m[1], m[2], m[3]
            );
        }
    }
    Ok(())
}

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("scaling") if args.len() == 4 => {
            scaling(args[1].parse()?, args[2].parse()?, &list(&args[3])?)
        }
        Some("sizes") if args.len() == 2 || args.len() == 3 => {
            let ns: Vec<usize> = list(&args[1])?.iter().map(|&n| n as usize).collect();
            let seeds = args.get(2).map_or(Ok(1), |s| s.parse())?;
            sizes(&ns, seeds)
        }
        Some("fixture") if args.len() >= 3 => fixture(args[1].parse()?, &args[2..]),
        _ => Err(
            "usage: generate_study scaling N SEEDS P1,P2,... | sizes N1,N2,... [SEEDS] | fixture SEEDS DIR..."
                .into(),
        ),
    }
}
