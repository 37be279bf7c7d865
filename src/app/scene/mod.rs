//! Scenes: everything one run of granmod needs besides the data, as a TOML file (`granmod run
//! scene.toml`) or as the `analyze` flags that stand for one (`--print-scene` prints it).
//!
//! A scene names the input, the contact law, the effects the computation includes, the
//! estimates, the policies for hard cases and the outputs. [`Scene::plan`] turns it into the stages
//! that must run and no others; [`run`] runs them. Unknown keys and values of the wrong type are
//! errors that name the file and the line.
//!
//! ```toml
//! [input]
//! dump = "fixtures/lmp_hooke_history/packing.dump.gz"
//! frames = "last"                  # first, last, an index, every:K, all
//!
//! [law]
//! kind = "linear"                  # linear, hertz-lammps, hertz-mindlin
//! kn = 1e5
//! ks = 28571.428571428572
//!
//! [estimates]
//! piecewise = false
//! network = true                   # true, false or "auto"
//!
//! [output]
//! json = "out/analysis.json"
//! vtu = "out/particles.vtu"
//! ```

pub mod one_frame;
pub mod ordered;
pub mod outputs;
pub mod run;
pub mod series_stream;

use crate::config::{AnalysisConfig, display_fromstr};
use crate::error::{Error, ParseErrorKind, Result};
use crate::io::FrameSelection;
use crate::plan::{ContactSource, Io, Plan};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One run of granmod: the input, the analysis configuration and the outputs. In a scene
/// file the configuration's tables (`[law]`, `[effects]`, `[estimates]`, `[network]`,
/// `[policies]`) stand beside `[input]` and `[output]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "SceneFile", into = "SceneFile")]
pub struct Scene {
    /// What is read.
    pub input: InputSpec,
    /// The analysis.
    pub config: AnalysisConfig,
    /// What is written.
    pub output: Outputs,
}

/// The file layout of a scene: the configuration's tables at the top level. (Serde's
/// `flatten` would lose both the unknown-key check and the line numbers of errors.)
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    input: InputSpec,
    #[serde(with = "crate::config::law_table")]
    law: crate::contact::ContactLaw,
    #[serde(default)]
    effects: crate::config::Effects,
    #[serde(default)]
    estimates: crate::config::Estimates,
    #[serde(
        default = "crate::config::direct_solver",
        with = "crate::config::solver_table"
    )]
    network: crate::estimate::network::Solver,
    #[serde(default)]
    policies: crate::config::Policies,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    walls: Vec<crate::wall::WallSpec>,
    #[serde(default)]
    output: Outputs,
}

impl From<SceneFile> for Scene {
    fn from(f: SceneFile) -> Scene {
        Scene {
            input: f.input,
            config: AnalysisConfig {
                law: f.law,
                effects: f.effects,
                estimates: f.estimates,
                network: f.network,
                policies: f.policies,
                walls: f.walls,
            },
            output: f.output,
        }
    }
}

impl From<Scene> for SceneFile {
    fn from(s: Scene) -> SceneFile {
        let c = s.config;
        SceneFile {
            input: s.input,
            law: c.law,
            effects: c.effects,
            estimates: c.estimates,
            network: c.network,
            policies: c.policies,
            walls: c.walls,
            output: s.output,
        }
    }
}

/// The input files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    /// A LAMMPS or LIGGGHTS text dump, plain or gzipped.
    pub dump: PathBuf,
    /// Which frames: `first`, `last`, an index, `every:K` or `all`. More than one frame makes
    /// a time series.
    #[serde(default = "default_frames", with = "display_fromstr")]
    pub frames: FrameSelection,
    /// The dimension (2 or 3), when it should not be detected.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dim: Option<u8>,
    /// The radius of every particle, for dumps without a radius column.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Contacts from this `dump local` instead of a kd-tree search.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contacts: Option<PathBuf>,
    /// The columns of the contact dump, e.g. `id1=1,id2=2,dist=3`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_columns: Option<String>,
    /// Pairs with `|l| <= r_a + r_b + contact_tol` are contacts (length units).
    #[serde(default)]
    pub contact_tol: f64,
    /// Column names of a binary dump from before LAMMPS 2021, e.g. `id,type,x,y,z,radius`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub columns: Option<String>,
    /// The box of a VTK dump, `xlo xhi ylo yhi zlo zhi [xy xz yz] [pp pp pp]`.
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub box_bounds: Option<String>,
}

fn default_frames() -> FrameSelection {
    FrameSelection::Last
}

/// How results go to standard output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// The human-readable report.
    #[default]
    Table,
    /// The full record as JSON.
    Json,
    /// One line per estimate.
    Quiet,
    /// Nothing (files only).
    None,
}

/// A strain for the per-particle local strain field (tensor strain, symmetric part used).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Loading {
    /// `ε = diag(1, 1, 1)` (`diag(1, 1)` in 2D).
    Isotropic,
    /// `ε_zz = -1` (`ε_yy` in 2D): uniaxial compression.
    Uniaxial,
    /// `ε_xy = ε_yx = 1/2`: simple shear.
    ShearXy,
}

impl Loading {
    /// The strain tensor in dimension `d`.
    pub fn strain(self, d: usize) -> [[f64; 3]; 3] {
        let mut e = [[0.0; 3]; 3];
        match self {
            Loading::Isotropic => (0..d).for_each(|i| e[i][i] = 1.0),
            Loading::Uniaxial => e[d - 1][d - 1] = -1.0,
            Loading::ShearXy => {
                e[0][1] = 0.5;
                e[1][0] = 0.5;
            }
        }
        e
    }
}

/// What a run writes. Paths are relative to the working directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    /// What goes to standard output.
    #[serde(default)]
    pub format: Format,
    /// The full record (every frame) as JSON.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub json: Option<PathBuf>,
    /// The moduli of every estimate and frame as CSV (one row per frame and estimate).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<PathBuf>,
    /// The time series (one row per frame: coordination, void ratio, fabric anisotropy,
    /// moduli of each estimate); `.json` for JSON, anything else for CSV.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series: Option<PathBuf>,
    /// A directory for SVG plots.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plots: Option<PathBuf>,
    /// Per-particle fields of the last frame as VTK XML unstructured grid (ParaView).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vtu: Option<PathBuf>,
    /// Per-particle fields of the last frame as a LAMMPS dump with extra columns (OVITO).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub particles: Option<PathBuf>,
    /// The loading under which the per-particle local strain is computed (needs the network
    /// response); absent = no strain field.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loading: Option<Loading>,
    /// Progress bars on standard error (only when it is a terminal).
    #[serde(default = "crate::config::yes")]
    pub progress: bool,
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs {
            format: Format::Table,
            json: None,
            csv: None,
            series: None,
            plots: None,
            vtu: None,
            particles: None,
            loading: None,
            progress: true,
        }
    }
}

impl Outputs {
    /// Whether any per-particle output is asked for.
    pub fn particle_fields(&self) -> bool {
        self.vtu.is_some() || self.particles.is_some()
    }
}

impl Scene {
    /// Parse a scene from TOML text; `file` names it in errors.
    pub fn from_toml(text: &str, file: &Path) -> Result<Scene> {
        toml::from_str(text).map_err(|e| {
            let line = e.span().map_or(0, |s| {
                text[..s.start.min(text.len())].matches('\n').count() + 1
            });
            Error::Parse {
                file: file.to_path_buf(),
                line,
                kind: ParseErrorKind::Scene {
                    message: e.message().trim().to_string(),
                },
            }
        })
    }

    /// Read a scene file.
    pub fn read(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            file: path.to_path_buf(),
            source,
        })?;
        let mut scene = Scene::from_toml(&text, path)?;
        // Mesh walls' STL files are relative to the scene file.
        scene.config.walls = crate::wall::spec::relative_to_file(scene.config.walls, path);
        Ok(scene)
    }

    /// The scene as TOML.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::Invalid(format!("writing the scene: {e}")))
    }

    /// Check what can be checked before any data is read: the configuration, and that a
    /// loading has the network response and a per-particle output to go with.
    pub fn validate(&self) -> Result<()> {
        self.config.validate()?;
        if self.output.loading.is_some()
            && self.config.estimates.network == crate::config::Switch::Off
        {
            return Err(Error::Invalid(
                "output.loading asks for the local strain field, which needs the network response: set estimates.network = true (or leave out loading)".into(),
            ));
        }
        if self.output.loading.is_some() && !self.output.particle_fields() {
            return Err(Error::Invalid(
                "output.loading sets the local strain of the per-particle fields: give output.vtu or output.particles too".into(),
            ));
        }
        Ok(())
    }

    /// What the run reads and writes, as the planner sees it.
    pub fn io(&self) -> Io {
        Io {
            input: self.input.dump.display().to_string(),
            frames: self.input.frames,
            contacts: match &self.input.contacts {
                Some(p) => ContactSource::List(p.clone()),
                None => ContactSource::Search,
            },
            particle_fields: self.output.particle_fields(),
            local_strain: self.output.loading.is_some(),
            keep_other_columns: self.output.particles.is_some(),
            outputs: outputs::describe(&self.output),
        }
    }

    /// The plan of this scene for data of this shape.
    pub fn plan_for(&self, shape: &crate::plan::DataShape) -> Plan {
        Plan::new(&self.config, shape, &self.io())
    }
}
