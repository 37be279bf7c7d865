//! What a finished run writes: the files its scene names and the text for standard output.

use super::run::{Completion, RunResult};
use super::{Format, Outputs, Scene};
use crate::app::report::record;
use crate::app::report::{particles, plots, series};
use crate::error::{Error, Result};
use std::path::Path;

fn write_text(path: &Path, text: &str) -> Result<()> {
    crate::io::write::write_file(path, |w| std::io::Write::write_all(w, text.as_bytes()))
}

fn pretty(v: &serde_json::Value) -> Result<String> {
    serde_json::to_string_pretty(v)
        .map(|s| s + "\n")
        .map_err(|e| Error::Invalid(format!("JSON: {e}")))
}

/// Write the files the scene names (JSON, CSV, time series, per-particle fields).
pub fn write_files(scene: &Scene, r: &RunResult) -> Result<Vec<String>> {
    let o = &scene.output;
    let mut wrote = Vec::new();
    if let Some(path) = &o.json {
        write_text(path, &pretty(&record::run(scene, r)?)?)?;
        wrote.push(path.display().to_string());
    }
    if let Some(path) = &o.csv {
        write_text(path, &moduli_csv(r))?;
        wrote.push(path.display().to_string());
    }
    // The runner streamed the series as the frames completed.
    if let Some(path) = &r.series_file {
        wrote.push(path.display().to_string());
    }
    if let Some(dir) = &o.plots {
        for path in write_plots(dir, scene, r)? {
            wrote.push(path.display().to_string());
        }
    }
    if o.particle_fields() {
        let eps = o.loading.map(|l| l.strain(r.last_packing.dim().n()));
        let fields = crate::fields::particle_fields(&r.last.analysis, eps)?;
        if let Some(path) = &o.vtu {
            particles::write_vtu(path, &r.last_packing, &fields)?;
            wrote.push(path.display().to_string());
        }
        if let Some(path) = &o.particles {
            particles::write_dump(path, &r.last_packing, &fields)?;
            wrote.push(path.display().to_string());
        }
    }
    Ok(wrote)
}

/// The names of the plots a run can write (each as `NAME.svg` and `NAME.csv`).
pub const PLOTS: [&str; 4] = [
    "moduli_vs_ks_E",
    "moduli_vs_ks_nu",
    "contact_normals",
    "moduli_series",
];

/// The plots of a run: `E`, `ν` against `Ks/Kn` with the closed forms and the contact normals
/// (of the last frame), and the moduli along the trajectory (series runs).
pub fn write_plots(dir: &Path, scene: &Scene, r: &RunResult) -> Result<Vec<std::path::PathBuf>> {
    let mut wrote = Vec::new();
    let [e, nu] = plots::moduli_vs_ks(
        &r.last_packing,
        &r.last.contacts,
        &scene.config,
        &r.last.analysis,
    )?;
    let [e_name, nu_name, normals, series_name] = PLOTS;
    wrote.extend(plots::write(dir, e_name, &e)?);
    wrote.extend(plots::write(dir, nu_name, &nu)?);
    wrote.extend(plots::write(
        dir,
        normals,
        &plots::contact_normals(&r.last.contacts),
    )?);
    if scene.input.frames.is_series() {
        wrote.extend(plots::write(
            dir,
            series_name,
            &plots::moduli_series(&r.series),
        )?);
    }
    Ok(wrote)
}

/// One row per frame and estimate: the moduli.
pub fn moduli_csv(r: &RunResult) -> String {
    let mut s = String::from("frame,timestep,estimate,B,G,E,nu\n");
    for row in &r.series {
        for (name, m) in &row.moduli {
            s.push_str(&format!(
                "{},{},{name},{:e},{:e},{:e},{:e}\n",
                row.frame, row.timestep, m.bulk, m.shear, m.youngs, m.poisson
            ));
        }
    }
    s
}

/// The text for standard output in the scene's format.
pub fn stdout_text(scene: &Scene, r: &RunResult) -> Result<String> {
    let series_run = scene.input.frames.is_series();
    Ok(match scene.output.format {
        Format::None => String::new(),
        Format::Json => pretty(&record::run(scene, r)?)?,
        Format::Quiet if series_run => series::csv(&r.series),
        Format::Quiet => crate::app::report::table::quiet(&r.last.analysis),
        Format::Table if series_run => format!(
            "granmod: {} frames of {} (selection {})\n{}",
            r.series.len(),
            scene.input.dump.display(),
            scene.input.frames,
            series::table(&r.series)
        ),
        Format::Table => {
            let header = format!(
                "granmod analyze {} (frame {}, timestep {}; contacts: {})",
                scene.input.dump.display(),
                r.last.index,
                r.last.timestep,
                r.last.contacts_source
            );
            crate::app::report::table::table(
                &r.last.analysis,
                &header,
                &scene.config.law.describe(),
            )
        }
    })
}

/// How a run that did not run to its end ended, for standard error: the frames done and not
/// done, and why; `None` for a complete run.
pub fn ending(scene: &Scene, r: &RunResult) -> Option<String> {
    let done = r.series.len();
    let frames = match (r.series.first(), r.series.last()) {
        (Some(a), Some(b)) if done > 1 => format!("frames {} to {}", a.frame, b.frame),
        (Some(a), _) => format!("frame {}", a.frame),
        _ => "no frame".into(),
    };
    let last = r.series.last().map_or(0, |row| row.frame);
    let dump = scene.input.dump.display();
    match &r.completion {
        Completion::Complete => None,
        Completion::Interrupted { signal } => Some(format!(
            "granmod: stopped by {}: {done} frame(s) done ({frames} of {dump}), written whole; the frames after frame {last} were not analysed",
            signal_name(*signal)
        )),
        Completion::InputIncomplete(e) => Some(format!(
            "granmod: input incomplete: {e}\ngranmod: {done} complete frame(s) before it analysed and written ({frames}); the frames from there on were not (--strict makes this an error)"
        )),
    }
}

fn signal_name(signal: usize) -> String {
    match signal {
        2 => "SIGINT (Ctrl-C)".into(),
        15 => "SIGTERM".into(),
        n => format!("signal {n}"),
    }
}

/// The outputs, as a sentence for the plan.
pub fn describe(o: &Outputs) -> String {
    let mut parts = vec![format!("{:?} on standard output", o.format).to_lowercase()];
    let files = [
        ("json", &o.json),
        ("csv", &o.csv),
        ("series", &o.series),
        ("plots", &o.plots),
        ("vtu", &o.vtu),
        ("particles", &o.particles),
    ];
    for (name, path) in files {
        if let Some(p) = path {
            parts.push(format!("{name} {}", p.display()));
        }
    }
    parts.join("; ")
}
