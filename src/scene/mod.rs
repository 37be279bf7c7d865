//! Scenes: everything one run of granmod needs besides the data, as a TOML file (`granmod run
//! scene.toml`) or as the `analyze` flags that stand for one (`--print-scene` prints it).
//!
//! A scene names the input, the contact law, the effects the computation includes, the
//! estimates, the policies for hard cases and the outputs. [`plan`] turns it into the stages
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

mod display_fromstr;
pub mod outputs;
pub mod plan;
pub mod run;
mod switch;

pub use plan::{Plan, Stage};
pub use switch::Switch;

use crate::contact::ContactLaw;
use crate::contact::law::{Material, Tangential};
use crate::error::{Error, ParseErrorKind, Result};
use crate::estimate::fabric::LocalPolicy;
use crate::estimate::network::{NetworkOptions, Solver};
use crate::io::FrameSelection;
use crate::volume::VolumeMethod;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One run of granmod.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// What is read.
    pub input: InputSpec,
    /// The contact law.
    pub law: LawSpec,
    /// Which physical effects the computation includes.
    #[serde(default)]
    pub effects: Effects,
    /// Which estimates are computed.
    #[serde(default)]
    pub estimates: Estimates,
    /// How the exact network response is solved.
    #[serde(default)]
    pub network: NetworkSpec,
    /// What to do in the hard cases.
    #[serde(default)]
    pub policies: Policies,
    /// What is written.
    #[serde(default)]
    pub output: Outputs,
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
}

fn default_frames() -> FrameSelection {
    FrameSelection::Last
}

/// The kinds of contact law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    /// Constant `kn`, `ks` (LAMMPS `gran/hooke`): give `kn` and `ks` or `ks_ratio`.
    Linear,
    /// LAMMPS `gran/hertz/history` constants `kn` (its `Kn`) and `kt` (its `Kt`).
    HertzLammps,
    /// Hertz-Mindlin from Young's modulus and Poisson ratio per particle type: `materials`.
    HertzMindlin,
}

/// The contact law: its `kind` and the parameters that kind takes. (A flat table rather than
/// a tagged enum so that an unknown key or a wrong type is reported at its own line.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawSpec {
    /// Which law.
    pub kind: LawKind,
    /// Normal stiffness (linear) or LAMMPS's `Kn` (hertz-lammps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kn: Option<f64>,
    /// Tangential stiffness (linear).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ks: Option<f64>,
    /// Tangential stiffness as a fraction of `kn` (linear).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ks_ratio: Option<f64>,
    /// LAMMPS's `Kt` (hertz-lammps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt: Option<f64>,
    /// One material per particle type, or one for all (hertz-mindlin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub materials: Option<Vec<Material>>,
}

impl LawSpec {
    /// A linear law.
    pub fn linear(kn: f64, ks: Tangential) -> LawSpec {
        let (ks, ks_ratio) = match ks {
            Tangential::Value(v) => (Some(v), None),
            Tangential::Ratio(r) => (None, Some(r)),
        };
        LawSpec {
            kind: LawKind::Linear,
            kn: Some(kn),
            ks,
            ks_ratio,
            kt: None,
            materials: None,
        }
    }

    /// LAMMPS `gran/hertz/history` constants.
    pub fn hertz_lammps(kn: f64, kt: f64) -> LawSpec {
        LawSpec {
            kind: LawKind::HertzLammps,
            kn: Some(kn),
            kt: Some(kt),
            ..LawSpec::linear(0.0, Tangential::Value(0.0)).cleared()
        }
    }

    /// Hertz-Mindlin from materials.
    pub fn hertz_mindlin(materials: Vec<Material>) -> LawSpec {
        LawSpec {
            kind: LawKind::HertzMindlin,
            materials: Some(materials),
            ..LawSpec::linear(0.0, Tangential::Value(0.0)).cleared()
        }
    }

    fn cleared(self) -> LawSpec {
        LawSpec {
            kn: None,
            ks: None,
            ks_ratio: None,
            kt: None,
            materials: None,
            ..self
        }
    }

    /// The law the library uses, validated: each kind takes exactly its own keys.
    pub fn law(&self) -> Result<ContactLaw> {
        let bad = |why: &str| {
            Err(Error::Invalid(format!(
                "law (kind = {}): {why}",
                serde_json::to_value(self.kind)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default()
            )))
        };
        let law = match self.kind {
            LawKind::Linear => {
                if self.kt.is_some() || self.materials.is_some() {
                    return bad("takes kn and one of ks, ks_ratio only");
                }
                let Some(kn) = self.kn else {
                    return bad("needs kn");
                };
                ContactLaw::Linear {
                    kn,
                    ks: match (self.ks, self.ks_ratio) {
                        (Some(v), None) => Tangential::Value(v),
                        (None, Some(r)) => Tangential::Ratio(r),
                        _ => return bad("needs exactly one of ks and ks_ratio"),
                    },
                }
            }
            LawKind::HertzLammps => {
                if self.ks.is_some() || self.ks_ratio.is_some() || self.materials.is_some() {
                    return bad("takes kn and kt only");
                }
                match (self.kn, self.kt) {
                    (Some(kn), Some(kt)) => ContactLaw::HertzLammps { kn, kt },
                    _ => return bad("needs kn and kt"),
                }
            }
            LawKind::HertzMindlin => {
                if self.kn.is_some()
                    || self.ks.is_some()
                    || self.ks_ratio.is_some()
                    || self.kt.is_some()
                {
                    return bad("takes materials only");
                }
                match &self.materials {
                    Some(m) => ContactLaw::HertzMindlin {
                        materials: m.clone(),
                    },
                    None => {
                        return bad(
                            "needs materials = [{ youngs_modulus = E, poisson_ratio = nu }, ...]",
                        );
                    }
                }
            }
        };
        law.validate()?;
        Ok(law)
    }

    /// Whether the law gives contacts a tangential stiffness (decided before any data is
    /// read: a linear law with `ks = 0` does not).
    pub fn tangential(&self) -> bool {
        match self.kind {
            LawKind::Linear => self.ks.or(self.ks_ratio).is_some_and(|v| v > 0.0),
            LawKind::HertzLammps => self.kt.is_some_and(|v| v > 0.0),
            LawKind::HertzMindlin => true,
        }
    }
}

/// What the boundary of a non-periodic axis does in the network response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Walls {
    /// Particles touching a face of the box move with the mean strain (rigid, affine walls).
    #[default]
    Affine,
    /// No walls: the faces are free surfaces (a slab's in-plane response).
    Free,
}

/// The effects the computation includes. Each enters only when asked for (or, for `auto`,
/// when the data has it), and costs nothing otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Effects {
    /// Particle rotations in the network response: `auto` = when some contact has tangential
    /// stiffness.
    #[serde(default)]
    pub rotations: Switch,
    /// Tangential springs; `false` sets `ks = 0` (a frictionless analysis of any packing).
    #[serde(default = "yes")]
    pub tangential: bool,
    /// The geometric stiffness of the contact forces (from the overlaps and the law, or from
    /// the contact dump's force columns).
    #[serde(default)]
    pub prestress: bool,
    /// The contact arms of the rotations (`proportional`, `liggghts`: R - δ/2, `lammps`: R).
    #[serde(default)]
    pub moment_arms: crate::estimate::network::MomentArms,
    /// Periodic axes; absent = the box's own flags.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub periodic: Option<[bool; 3]>,
    /// The boundary along non-periodic axes.
    #[serde(default)]
    pub walls: Walls,
}

fn yes() -> bool {
    true
}

impl Default for Effects {
    fn default() -> Self {
        Effects {
            rotations: Switch::Auto,
            tangential: true,
            prestress: false,
            moment_arms: crate::estimate::network::MomentArms::Proportional,
            periodic: None,
            walls: Walls::Affine,
        }
    }
}

/// Which estimates are computed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Estimates {
    /// Eqn 26.
    #[serde(default = "yes")]
    pub voigt: bool,
    /// Eqn 30.
    #[serde(default = "yes")]
    pub best_fit: bool,
    /// Eqn 32 (the paper's form).
    #[serde(default = "yes")]
    pub piecewise: bool,
    /// The energy-consistent piece-wise variant.
    #[serde(default)]
    pub piecewise_energy: bool,
    /// The exact network response: `auto` = for packings up to
    /// [`crate::analysis::NETWORK_AUTO_LIMIT`] particles.
    #[serde(default)]
    pub network: Switch,
}

impl Default for Estimates {
    fn default() -> Self {
        Estimates {
            voigt: true,
            best_fit: true,
            piecewise: true,
            piecewise_energy: false,
            network: Switch::Auto,
        }
    }
}

impl Estimates {
    /// As the analysis takes them.
    pub fn set(&self) -> crate::analysis::EstimateSet {
        crate::analysis::EstimateSet {
            voigt: self.voigt,
            best_fit: self.best_fit,
            piecewise: self.piecewise,
            piecewise_energy: self.piecewise_energy,
            network: self.network.as_option(),
        }
    }

    /// From the analysis's set.
    pub fn from_set(s: crate::analysis::EstimateSet) -> Estimates {
        Estimates {
            voigt: s.voigt,
            best_fit: s.best_fit,
            piecewise: s.piecewise,
            piecewise_energy: s.piecewise_energy,
            network: Switch::from_option(s.network),
        }
    }
}

/// The linear solver of the network response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SolverKind {
    /// Sparse Cholesky.
    #[default]
    Direct,
    /// Block-Jacobi conjugate gradients.
    Cg,
}

/// How the network response is solved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkSpec {
    /// `direct` or `cg`.
    #[serde(default)]
    pub solver: SolverKind,
    /// Relative residual of CG.
    #[serde(default = "default_tol")]
    pub tol: f64,
    /// Iteration limit of CG per right-hand side.
    #[serde(default = "default_max_iter")]
    pub max_iter: usize,
}

fn default_tol() -> f64 {
    1e-10
}

fn default_max_iter() -> usize {
    100_000
}

impl Default for NetworkSpec {
    fn default() -> Self {
        NetworkSpec {
            solver: SolverKind::Direct,
            tol: default_tol(),
            max_iter: default_max_iter(),
        }
    }
}

impl NetworkSpec {
    /// The solver, validated.
    pub fn solver(&self) -> Result<Solver> {
        match self.solver {
            SolverKind::Direct => Ok(Solver::Direct),
            SolverKind::Cg if self.tol > 0.0 && self.tol < 1.0 && self.max_iter > 0 => {
                Ok(Solver::Cg {
                    tol: self.tol,
                    max_iter: self.max_iter,
                })
            }
            SolverKind::Cg => Err(Error::Invalid(format!(
                "network: tol = {} and max_iter = {}: expected 0 < tol < 1 and max_iter > 0",
                self.tol, self.max_iter
            ))),
        }
    }
}

/// The volume measure, as a scene writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum VolumeSpec {
    /// The cell (the periodic cell or the box).
    #[default]
    Cell,
    /// The convex hull of the particles (non-periodic packings).
    ConvexHull,
}

/// What to do in the hard cases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Policies {
    /// Singular local fabrics: `pinv`, `exclude` or `regularize:LAMBDA`.
    #[serde(default, with = "display_fromstr")]
    pub local_fabric: LocalPolicy,
    /// Leave rattlers and their contacts out of every estimate.
    #[serde(default)]
    pub remove_rattlers: bool,
    /// Rattlers have fewer than this many contacts after repeated removal; absent = `d + 1`
    /// without friction, 2 with it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rattler_min: Option<usize>,
    /// How `V` is measured.
    #[serde(default)]
    pub volume: VolumeSpec,
}

impl Default for Policies {
    fn default() -> Self {
        Policies {
            local_fabric: LocalPolicy::PseudoInverse,
            remove_rattlers: false,
            rattler_min: None,
            volume: VolumeSpec::Cell,
        }
    }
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    #[serde(default = "yes")]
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
        Scene::from_toml(&text, path)
    }

    /// The scene as TOML.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::Invalid(format!("writing the scene: {e}")))
    }

    /// The analysis options this scene stands for (contact forces are added by the runner).
    pub fn analysis_options(&self) -> Result<crate::analysis::AnalysisOptions> {
        if self.output.loading.is_some() && self.estimates.network == Switch::Off {
            return Err(Error::Invalid(
                "output.loading asks for the local strain field, which needs the network response: set estimates.network = true (or leave out loading)".into(),
            ));
        }
        if self.output.loading.is_some() && !self.output.particle_fields() {
            return Err(Error::Invalid(
                "output.loading sets the local strain of the per-particle fields: give output.vtu or output.particles too".into(),
            ));
        }
        Ok(crate::analysis::AnalysisOptions {
            law: self.law.law()?,
            tangential: self.effects.tangential,
            walls: self.effects.walls == Walls::Affine,
            estimates: self.estimates.set(),
            local_policy: self.policies.local_fabric,
            volume: match self.policies.volume {
                VolumeSpec::Cell => VolumeMethod::Cell,
                VolumeSpec::ConvexHull => VolumeMethod::ConvexHull,
            },
            remove_rattlers: self.policies.remove_rattlers,
            rattler_min: self.policies.rattler_min,
            network: NetworkOptions {
                rotations: self.effects.rotations.resolve(true),
                solver: self.network.solver()?,
            },
            prestress: self.effects.prestress,
            moment_arms: self.effects.moment_arms,
            contact_forces: None,
            keep_particle_data: self.output.particle_fields(),
        })
    }
}
