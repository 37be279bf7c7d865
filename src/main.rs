//! The `granmod` command line: argument parsing and printing only; the library does the work.

use clap::{Parser, Subcommand};
use granmod::io::{DumpReader, FrameSelection, ReadOptions};
use granmod::report::info::PackingInfo;
use granmod::{Dim, Error};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "granmod", version, about = "Micromechanics of granular packings from LAMMPS and LIGGGHTS dumps")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// How to pick and read a frame; shared by every command that reads a dump.
#[derive(clap::Args)]
struct Input {
    /// A LAMMPS or LIGGGHTS text dump (`dump atom` / `dump custom`), plain or .gz.
    file: PathBuf,
    /// Which frame: first, last, or a 0-based index.
    #[arg(long, default_value = "last")]
    frame: String,
    /// Force the dimension (2 or 3) instead of detecting it.
    #[arg(long)]
    dim: Option<u8>,
    /// Radius for dumps that carry none (`dump atom`).
    #[arg(long)]
    radius: Option<f64>,
}

impl Input {
    fn options(&self) -> Result<ReadOptions, Error> {
        let dim = match self.dim {
            None => None,
            Some(2) => Some(Dim::Two),
            Some(3) => Some(Dim::Three),
            Some(d) => return Err(Error::Invalid(format!("--dim {d}: expected 2 or 3"))),
        };
        Ok(ReadOptions {
            dim,
            default_radius: self.radius,
        })
    }
}

#[derive(Subcommand)]
enum Command {
    /// A first look at a dump frame: particles, dimension, cell, radii, volume fraction, void ratio.
    Info {
        #[command(flatten)]
        input: Input,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Info { input, json } => {
            let opts = input.options()?;
            let sel: FrameSelection = input.frame.parse()?;
            let reader = DumpReader::open(&input.file)?;
            let (index, p) = reader.read_one(sel, &opts)?;
            let frames = (sel == FrameSelection::Last).then_some(index + 1);
            let info = PackingInfo::new(&input.file.display().to_string(), index, frames, &p);
            if json {
                let s = serde_json::to_string_pretty(&info).map_err(|e| Error::Invalid(e.to_string()))?;
                println!("{s}");
            } else {
                print!("{info}");
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("granmod: error: {e}");
            let mut src = std::error::Error::source(&e);
            while let Some(s) = src {
                eprintln!("  caused by: {s}");
                src = s.source();
            }
            ExitCode::FAILURE
        }
    }
}
