//! One analysis of one frame, from a packing and its contacts to every estimate the user asked
//! for, with the closed forms beside them and a record of what each numerically delicate step
//! did. This is the library's main entry point; the CLI and scenes only configure it.

use crate::closed_form::{self, ClosedFormInput};
use crate::contact::{ContactLaw, Contacts, Coordination, RattlerCriterion, Stiffness};
use crate::error::{Error, Result};
use crate::estimate::fabric::{self, Fabric, LocalCounts, LocalPolicy};
use crate::estimate::network::{MomentArms, NetworkOptions, NetworkReport, network_prestressed};
use crate::estimate::piecewise::{PiecewiseForm, piecewise, piecewise_streamed};
use crate::estimate::{Estimate, Network, best_fit::best_fit, voigt::voigt};
use crate::packing::{Packing, Stats};
use crate::tensor::Isotropic;
use crate::volume::{VolumeMethod, Volumes, volumes};
use serde::Serialize;
use std::borrow::Cow;
use std::time::Instant;

/// Inversion residuals (`‖A G A - A‖ / ‖A‖`) above this get a note: a sound inversion in double
/// precision leaves about `condition × 1e-16`, so this flags a condition near `1e6` and worse
/// rounding, or a wrong inverse.
pub const RESIDUAL_WARNING: f64 = 1e-10;

/// Which estimates to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct EstimateSet {
    /// Eqn 26.
    pub voigt: bool,
    /// Eqn 30.
    pub best_fit: bool,
    /// Eqn 32 (paper form).
    pub piecewise: bool,
    /// The energy-consistent piece-wise variant.
    pub piecewise_energy: bool,
    /// The exact network response: `Some(true)` always, `Some(false)` never, `None` only for
    /// packings of at most [`NETWORK_AUTO_LIMIT`] particles.
    pub network: Option<bool>,
}

/// Without an explicit request, the network row runs only up to this many particles: the
/// sparse factorization took 0.5 s and 180 MB for 2000 spheres but 34 s and 3.4 GB for 16 000
/// (`examples/network_scaling.rs`), and a user analysing 10^7 spheres must not wait for it
/// unasked.
pub const NETWORK_AUTO_LIMIT: usize = 20_000;

impl Default for EstimateSet {
    fn default() -> Self {
        EstimateSet {
            voigt: true,
            best_fit: true,
            piecewise: true,
            piecewise_energy: false,
            network: None,
        }
    }
}

impl std::str::FromStr for EstimateSet {
    type Err = Error;
    /// A comma-separated list of `voigt`, `best-fit`, `piecewise`, `piecewise-energy`.
    fn from_str(s: &str) -> Result<EstimateSet> {
        let mut e = EstimateSet {
            voigt: false,
            best_fit: false,
            piecewise: false,
            piecewise_energy: false,
            network: Some(false),
        };
        for w in s.split(',').map(str::trim).filter(|w| !w.is_empty()) {
            match w.replace('_', "-").as_str() {
                "voigt" => e.voigt = true,
                "best-fit" | "bestfit" => e.best_fit = true,
                "piecewise" | "piece-wise" => e.piecewise = true,
                "piecewise-energy" => e.piecewise_energy = true,
                "network" | "exact" => e.network = Some(true),
                other => {
                    return Err(Error::Invalid(format!(
                        "unknown estimate `{other}`: expected voigt, best-fit, piecewise, piecewise-energy, network"
                    )));
                }
            }
        }
        Ok(e)
    }
}

/// Everything an analysis needs besides the data.
#[derive(Debug, Clone)]
pub struct AnalysisOptions {
    /// The contact law.
    pub law: ContactLaw,
    /// The estimates.
    pub estimates: EstimateSet,
    /// What to do with singular local fabrics.
    pub local_policy: LocalPolicy,
    /// How `V` is measured.
    pub volume: VolumeMethod,
    /// Leave out the contacts of rattlers (see [`RattlerCriterion`]) before any estimate.
    pub remove_rattlers: bool,
    /// The rattler criterion's minimum contact count; `None` follows the law (`d + 1` without
    /// friction, 2 with it).
    pub rattler_min: Option<usize>,
    /// How the network response is computed.
    pub network: NetworkOptions,
    /// Add the geometric stiffness of the contact forces to the network response: from
    /// `contact_forces` when given, else from the overlaps and the law.
    pub prestress: bool,
    /// The engine's force on `b` from `a` for each contact (aligned with the contact list),
    /// e.g. from a `dump local`: its normal and tangential parts are the prestress.
    pub contact_forces: Option<Vec<[f64; 3]>>,
    /// Tangential springs; `false` sets every `ks` to zero (a frictionless analysis).
    pub tangential: bool,
    /// The contact arms of the network row's rotations (with `prestress`, their change acts on
    /// the tangential forces): follow the engine that made the packing.
    pub moment_arms: MomentArms,
    /// Along non-periodic axes, particles touching the box faces move with the mean strain in
    /// the network response (affine walls); `false` leaves the faces free.
    pub walls: bool,
    /// Keep the local fabrics and the network's fluctuations for per-particle output.
    pub keep_particle_data: bool,
}

impl AnalysisOptions {
    /// The default options for a law: Voigt, best fit, piece-wise (and the network up to
    /// [`NETWORK_AUTO_LIMIT`] particles), no prestress, rattlers kept, affine walls.
    pub fn new(law: ContactLaw) -> AnalysisOptions {
        AnalysisOptions {
            law,
            estimates: EstimateSet::default(),
            local_policy: LocalPolicy::default(),
            volume: VolumeMethod::default(),
            remove_rattlers: false,
            rattler_min: None,
            network: NetworkOptions::default(),
            prestress: false,
            contact_forces: None,
            tangential: true,
            moment_arms: MomentArms::Proportional,
            walls: true,
            keep_particle_data: false,
        }
    }
}

/// The work an analysis did, counted (not timed): which stages ran and how large they were.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Work {
    /// Local fabrics built (one per particle when the piece-wise estimate or per-particle
    /// fabric output asked for them, else zero).
    pub local_fabrics: usize,
    /// Whether the global fabric was built.
    pub global_fabric: bool,
    /// Unknowns of the network system (zero when it did not run).
    pub network_dofs: usize,
    /// Unknowns per particle in the network system (`d` without rotations).
    pub network_dof_per_particle: usize,
    /// Contacts whose geometric (prestress) stiffness was assembled.
    pub prestress_terms: usize,
    /// Particles held on an affine wall in the network response.
    pub wall_particles: usize,
}

/// Per-particle data kept for output when [`AnalysisOptions::keep_particle_data`] is set.
#[derive(Debug, Clone)]
pub struct ParticleData {
    /// The contacts the estimates used (rattlers' removed when asked).
    pub contacts: Vec<crate::contact::Contact>,
    /// Local fabrics (always built for per-particle output).
    pub local: fabric::LocalFabrics,
    /// The network's fluctuating translations per basis strain, when it ran.
    pub fluctuations: Option<Vec<Vec<[f64; 3]>>>,
}

/// The closed forms next to one estimate.
#[derive(Debug, Clone, Serialize)]
pub struct ClosedFormComparison {
    /// Which closed form: `voigt` (eqns 42/43) or `best_fit` (eqns 44/45).
    pub form: String,
    /// With `r` the mean radius.
    pub nominal_radius: Isotropic,
    /// With `r` the mean of `|l|/2`.
    pub mean_half_branch: Isotropic,
    /// With `r² = mean(|l|²/4)`: for Voigt with uniform stiffness this is an identity.
    pub rms_half_branch: Isotropic,
    /// `(computed - closed form) / closed form` for `E`, against the rms form.
    pub deviation_youngs: f64,
    /// The same for `ν` (absolute difference, `ν` may be zero).
    pub deviation_poisson: f64,
    /// The same for `B`.
    pub deviation_bulk: f64,
}

/// The radii the closed forms can use.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Radii {
    /// Mean particle radius.
    pub nominal: f64,
    /// Mean `|l|/2` over contacts.
    pub mean_half_branch: f64,
    /// `sqrt(mean(|l|²/4))`.
    pub rms_half_branch: f64,
}

/// The result of [`analyze`].
#[derive(Debug, Clone)]
pub struct Analysis {
    /// Particles.
    pub particles: usize,
    /// 2 or 3.
    pub dimension: usize,
    /// The contacts.
    pub contacts: usize,
    /// Coordination and rattlers.
    pub coordination: Coordination,
    /// Volumes.
    pub volumes: Volumes,
    /// Per-contact stiffness statistics.
    pub kn: Stats,
    /// Per-contact stiffness statistics.
    pub ks: Stats,
    /// Contacts with zero stiffness.
    pub zero_stiffness: usize,
    /// The global fabric.
    pub fabric: Option<Fabric>,
    /// The local fabric classes (when the piece-wise estimate ran).
    pub local: Option<LocalCounts>,
    /// Condition numbers and inversion residuals of the local fabrics that enter the
    /// piece-wise estimates.
    pub local_conditions: Option<crate::estimate::fabric::ConditionStats>,
    /// The policy for local fabrics.
    pub local_policy: LocalPolicy,
    /// The estimates.
    pub estimates: Vec<Estimate>,
    /// What the network solve did, when it ran.
    pub network: Option<NetworkReport>,
    /// Closed forms by estimate name.
    pub closed_forms: Vec<(String, ClosedFormComparison)>,
    /// Radii used by the closed forms.
    pub radii: Radii,
    /// Whether `kn`, `ks` are the same for every contact (the closed forms assume so; with a
    /// non-uniform law they are evaluated at the mean stiffnesses).
    pub uniform_stiffness: bool,
    /// Wall time of each stage, seconds.
    pub timings: Vec<(String, f64)>,
    /// Sentences about what was done to keep the numbers finite.
    pub notes: Vec<String>,
    /// For each estimate other than Voigt: the smallest eigenvalue of `C_voigt - C_estimate`
    /// over the largest of `C_voigt`. Non-negative (to rounding) means the estimate lies below
    /// Voigt in the energy sense for every strain.
    pub below_voigt: Vec<(String, f64)>,
    /// What was computed, counted.
    pub work: Work,
    /// Per-particle data, when asked for.
    pub particle_data: Option<ParticleData>,
}

/// Run the estimates on a packing and its contacts.
pub fn analyze(packing: &Packing, contacts: &Contacts, opts: &AnalysisOptions) -> Result<Analysis> {
    let mut timings = Vec::new();
    let mut notes = packing.warnings.clone();
    let mut t = Instant::now();
    let mut lap = |name: &str, timings: &mut Vec<(String, f64)>| {
        timings.push((name.to_string(), t.elapsed().as_secs_f64()));
        t = Instant::now();
    };
    let vols = volumes(packing, opts.volume)?;
    lap("volumes", &mut timings);
    let Stiffness {
        kn,
        ks,
        zero_stiffness,
    } = opts.law.stiffness(packing, contacts)?;
    let mut ks = ks;
    if !opts.tangential {
        ks.iter_mut().for_each(|k| *k = 0.0);
        notes.push("tangential springs left out (ks = 0 on every contact)".into());
    }
    lap("stiffness", &mut timings);
    let mut work = Work::default();
    let frictional = ks.iter().any(|k| *k > 0.0);
    let criterion = match opts.rattler_min {
        Some(k) => RattlerCriterion::Iterative(k),
        None => RattlerCriterion::default_for(packing.dim(), frictional),
    };
    let coordination = Coordination::new(contacts, criterion);
    lap("coordination", &mut timings);
    // Without rattlers: keep the contacts (and their stiffnesses) between non-rattlers; with
    // them, borrow the list (a copy is 90 bytes per contact, the largest array of a run).
    let (kept, kn, ks): (Cow<[_]>, Vec<f64>, Vec<f64>) = if opts.remove_rattlers {
        let mut kept = Vec::new();
        let (mut kn2, mut ks2) = (Vec::new(), Vec::new());
        for (k, c) in contacts.list.iter().enumerate() {
            if !coordination.rattler[c.a] && !coordination.rattler[c.b] {
                kept.push(*c);
                kn2.push(kn[k]);
                ks2.push(ks[k]);
            }
        }
        notes.push(format!(
            "{} rattlers and their {} contacts left out of every estimate",
            coordination.rattlers,
            contacts.len() - kept.len()
        ));
        (Cow::Owned(kept), kn2, ks2)
    } else {
        (Cow::Borrowed(&contacts.list), kn, ks)
    };
    let net = Network {
        dim: packing.dim(),
        volume: vols.total,
        n_particles: packing.len(),
        contacts: &kept,
        kn: &kn,
        ks: &ks,
        local_volume: &vols.local,
    };
    let mut estimates = Vec::new();
    if opts.estimates.voigt {
        estimates.push(voigt(&net));
        lap("voigt", &mut timings);
    }
    let needs_fabric = opts.estimates.best_fit;
    let fabric = if needs_fabric || !contacts.is_empty() {
        match fabric::global(&net) {
            Ok(f) => Some(f),
            Err(e) if needs_fabric => {
                notes.push(format!("best fit skipped: {e}"));
                None
            }
            Err(_) => None,
        }
    } else {
        None
    };
    work.global_fabric = fabric.is_some();
    if let (true, Some(f)) = (opts.estimates.best_fit, &fabric) {
        if f.condition > 1e8 {
            notes.push(format!(
                "the global fabric is ill-conditioned (condition number {:.3e})",
                f.condition
            ));
        }
        if f.residual > RESIDUAL_WARNING {
            notes.push(format!(
                "the global fabric inversion has a relative residual of {:.3e} (above {RESIDUAL_WARNING:.0e})",
                f.residual
            ));
        }
        estimates.push(best_fit(&net, f));
        lap("best_fit", &mut timings);
    }
    let mut local_counts = None;
    let mut local_conditions = None;
    let mut kept_local = None;
    let wants_piecewise = opts.estimates.piecewise || opts.estimates.piecewise_energy;
    if wants_piecewise || opts.keep_particle_data {
        // The paper's form alone needs no stored local fabrics (each is built, used and
        // dropped); the energy-consistent form needs both ends' fabrics of every contact, and
        // per-particle output keeps them.
        let (c, conditions) = if opts.estimates.piecewise_energy || opts.keep_particle_data {
            let local = fabric::local(&net, opts.local_policy);
            work.local_fabrics = local.fabrics.len();
            lap("local_fabrics", &mut timings);
            if opts.estimates.piecewise {
                estimates.push(piecewise(&net, &local, PiecewiseForm::Paper));
                lap("piecewise", &mut timings);
            }
            if opts.estimates.piecewise_energy {
                estimates.push(piecewise(&net, &local, PiecewiseForm::EnergyConsistent));
                lap("piecewise_energy", &mut timings);
            }
            let summary = (local.counts, local.conditions);
            if opts.keep_particle_data {
                kept_local = Some(local);
            }
            summary
        } else {
            let (e, summary) = piecewise_streamed(&net, opts.local_policy);
            work.local_fabrics = net.n_particles;
            estimates.push(e);
            lap("piecewise", &mut timings);
            (summary.counts, summary.conditions)
        };
        local_counts = Some(c);
        local_conditions = Some(conditions);
        if conditions.max_residual > RESIDUAL_WARNING {
            notes.push(format!(
                "a local fabric inversion has a relative residual of {:.3e} (above {RESIDUAL_WARNING:.0e}): its inverse is unreliable",
                conditions.max_residual
            ));
        }
        let worst = conditions.max_regular;
        if c.singular + c.ill_conditioned > 0 {
            notes.push(format!(
                "{} particles have a singular and {} an ill-conditioned local fabric (condition above {:.0e}); policy {:?} applied to them; {} have no contacts and contribute nothing",
                c.singular,
                c.ill_conditioned,
                LocalPolicy::condition_limit(),
                opts.local_policy,
                c.no_contacts
            ));
        }
        if worst > 1e3 && wants_piecewise {
            notes.push(format!(
                "the worst invertible local fabric in the piece-wise estimate has condition number {worst:.3e}: such particles (usually rattlers resting on a few nearly coplanar contacts) dominate the piece-wise flexibility{}",
                if opts.remove_rattlers { "" } else { "; --remove-rattlers (with a stricter --rattler-min) leaves such particles out" }
            ));
        }
    }
    let run_network = match opts.estimates.network {
        Some(b) => b,
        None => {
            let run = packing.len() <= NETWORK_AUTO_LIMIT;
            if !run {
                notes.push(format!(
                    "the network row was skipped: {} particles is above the automatic limit of {NETWORK_AUTO_LIMIT}; ask for it with --estimates ...,network",
                    packing.len()
                ));
            }
            run
        }
    };
    let mut network_report = None;
    let mut fluctuations = None;
    if run_network {
        let boundary = if opts.walls {
            boundary_particles(packing)
        } else {
            vec![false; packing.len()]
        };
        work.wall_particles = boundary.iter().filter(|b| **b).count();
        let prestress = if opts.prestress {
            let engine = match (&opts.contact_forces, opts.remove_rattlers) {
                (Some(_), true) => {
                    notes.push("network: the engine's contact forces were dropped with the rattlers' contacts (they align with the full list); prestress from the law instead".into());
                    None
                }
                (f, _) => f.as_deref(),
            };
            Some(crate::prestress::prestress_input(
                &opts.law,
                &kept,
                &kn,
                engine,
                opts.moment_arms,
                &mut notes,
            )?)
        } else {
            None
        };
        work.prestress_terms = prestress.as_ref().map_or(0, |p| p.normal.len());
        let view = prestress.as_ref().map(|p| p.view());
        let r = network_prestressed(
            &net,
            &packing.radii,
            &boundary,
            &opts.network,
            view.as_ref(),
        )?;
        notes.extend(crate::prestress::prestress_notes(&r.report, &packing.ids));
        work.network_dofs = r.report.dof_total;
        work.network_dof_per_particle = r.report.dof_per_particle;
        let raw = r.stiffness.to_tensor4();
        let top = r.voigt.eigenvalues().last().copied().unwrap_or(0.0);
        let floppy = r
            .stiffness
            .eigenvalues()
            .iter()
            .filter(|e| e.abs() < 1e-9 * top)
            .count();
        if floppy > 0 {
            notes.push(format!(
                "network: {floppy} of the {} strain directions meet no stiffness (below 1e-9 of Voigt): the contact network is floppy against them, and the moduli that depend on them are zero to rounding",
                crate::tensor::sym_dim(net.dim)
            ));
        }
        estimates.push(Estimate::from_stiffness("network", raw, r.stiffness));
        if r.report.shift > 0.0 {
            notes.push(format!("network: {}", r.report.solver));
        }
        let worst = r.report.residuals.iter().copied().fold(0.0, f64::max);
        if worst > 1e-6 {
            notes.push(format!(
                "network: the largest true relative residual is {worst:.3e}"
            ));
        }
        match r.report.condition {
            // With floppy modes the shifted matrix is ill-conditioned by design and the note
            // on the solver says so; the residuals then tell how well refinement did.
            Some(k) if k > 1e12 && r.report.shift == 0.0 => notes.push(format!(
                "network: the factored stiffness matrix is ill-conditioned (estimated condition number {k:.3e}): the fluctuations carry relative errors up to about {:.0e}, the residuals above say how far the solve is from K x = b",
                k * f64::EPSILON
            )),
            _ => {}
        }
        network_report = Some(r.report);
        if opts.keep_particle_data {
            fluctuations = Some(r.fluctuations);
        }
        lap("network", &mut timings);
    }
    for e in &estimates {
        if e.infinite_compliance_contacts > 0 {
            notes.push(format!(
                "{}: {} contacts have zero stiffness in some direction (infinite compliance); the stiffness is the limit, over the {} directions of finite compliance",
                e.name,
                e.infinite_compliance_contacts,
                e.inversion.map_or(0, |r| net.dim.n() * (net.dim.n() + 1) / 2 - r.infinite)
            ));
        }
        if let Some(r) = e.inversion {
            if r.dropped > 0 {
                notes.push(format!(
                    "{}: {} singular directions dropped in the inversion (pseudo-inverse)",
                    e.name, r.dropped
                ));
            }
            if r.residual > RESIDUAL_WARNING {
                notes.push(format!(
                    "{}: the inversion has a relative residual of {:.3e} (above {RESIDUAL_WARNING:.0e})",
                    e.name, r.residual
                ));
            }
            if r.condition > 1e12 {
                notes.push(format!(
                    "{}: the flexibility is ill-conditioned (scaled condition number {:.3e})",
                    e.name, r.condition
                ));
            }
        }
    }
    if zero_stiffness > 0 {
        notes.push(format!(
            "{zero_stiffness} contacts have zero normal stiffness (Hertz law at zero overlap)"
        ));
    }
    // Closed forms.
    let n_c = contacts.len() as f64;
    let radii = Radii {
        nominal: packing.radius_stats().mean,
        mean_half_branch: if n_c > 0.0 {
            contacts.list.iter().map(|c| c.length() / 2.0).sum::<f64>() / n_c
        } else {
            0.0
        },
        rms_half_branch: if n_c > 0.0 {
            (contacts
                .list
                .iter()
                .map(|c| c.length().powi(2) / 4.0)
                .sum::<f64>()
                / n_c)
                .sqrt()
        } else {
            0.0
        },
    };
    let kn_stats = Stats::of(&kn);
    let ks_stats = Stats::of(&ks);
    let uniform = kn_stats.min == kn_stats.max && ks_stats.min == ks_stats.max;
    let mut closed_forms = Vec::new();
    // The paper's closed forms exist for its own estimates; the network row has none.
    for e in estimates.iter().filter(|e| e.name != "network") {
        let form = if e.name == "voigt" {
            "voigt"
        } else {
            "best_fit"
        };
        let eval = |r: f64| {
            let x = ClosedFormInput {
                n_contacts: n_c,
                volume: vols.total,
                kn: kn_stats.mean,
                ks: ks_stats.mean,
                r,
            };
            if form == "voigt" {
                closed_form::voigt(net.dim, x)
            } else {
                closed_form::best_fit(net.dim, x)
            }
        };
        let rms = eval(radii.rms_half_branch);
        let dev = |a: f64, b: f64| if b != 0.0 { (a - b) / b } else { 0.0 };
        closed_forms.push((
            e.name.clone(),
            ClosedFormComparison {
                form: form.into(),
                nominal_radius: eval(radii.nominal),
                mean_half_branch: eval(radii.mean_half_branch),
                rms_half_branch: rms,
                deviation_youngs: dev(e.moduli.youngs, rms.youngs),
                deviation_poisson: e.moduli.poisson - rms.poisson,
                deviation_bulk: dev(e.moduli.bulk, rms.bulk),
            },
        ));
    }
    if !uniform {
        notes.push("the contact stiffness varies between contacts: the closed forms are evaluated at the mean kn and ks".into());
    }
    let mut below_voigt = Vec::new();
    if let Some(v) = estimates.iter().find(|e| e.name == "voigt") {
        let top = v.stiffness.eigenvalues().last().copied().unwrap_or(0.0);
        for e in estimates.iter().filter(|e| e.name != "voigt") {
            let low = v
                .stiffness
                .minus(&e.stiffness)
                .eigenvalues()
                .first()
                .copied()
                .unwrap_or(0.0);
            below_voigt.push((e.name.clone(), if top > 0.0 { low / top } else { 0.0 }));
        }
    }
    let particle_data = kept_local.map(|local| ParticleData {
        contacts: kept.to_vec(),
        local,
        fluctuations,
    });
    Ok(Analysis {
        work,
        particle_data,
        below_voigt,
        particles: packing.len(),
        dimension: packing.dim().n(),
        contacts: kept.len(),
        coordination,
        volumes: vols,
        kn: kn_stats,
        ks: ks_stats,
        zero_stiffness,
        fabric,
        local: local_counts,
        local_conditions,
        local_policy: opts.local_policy,
        estimates,
        network: network_report,
        closed_forms,
        radii,
        uniform_stiffness: uniform,
        timings,
        notes,
    })
}

/// Particles touching a face of the box along a non-periodic in-plane axis (centre within its
/// radius of the face): in the network response they move with the mean strain (an affine
/// wall).
pub fn boundary_particles(p: &Packing) -> Vec<bool> {
    let periodic = p.cell.periodic();
    let d = p.dim().n();
    let Some(g) = crate::cell::CellGeometry::new(&p.cell) else {
        return vec![false; p.len()];
    };
    let widths = p.cell.widths();
    p.positions
        .iter()
        .zip(&p.radii)
        .map(|(x, r)| {
            let s = g.to_fractional(*x);
            // A particle resting on a face touches it to rounding: allow 1e-9 of its radius.
            let reach = r * (1.0 + 1e-9);
            (0..d).any(|k| {
                !periodic[k] && (s[k] * widths[k] <= reach || (1.0 - s[k]) * widths[k] <= reach)
            })
        })
        .collect()
}
