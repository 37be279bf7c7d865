//! The analysis of a packing in the run that generated it (`--then-analyze`): granmod's own
//! analysis on the generator's contacts, with the generator's law (harmonic, frictionless,
//! `kn` given) and the geometric stiffness of the contact forces (frictionless packings need it:
//! without it the network's shear modulus comes out far too stiff). Rattlers are left out.

use super::Generated;
use crate::analysis::{AnalysisResult, analyze};
use crate::config::{AnalysisConfig, Switch};
use crate::contact::ContactLaw;
use crate::contact::law::Tangential;
use crate::error::Result;
use crate::estimate::EstimateKind;
use crate::plan::NETWORK_AUTO_LIMIT;

/// The options the generator's packings are analysed with: Voigt, best fit and the network
/// (this last one up to [`NETWORK_AUTO_LIMIT`] particles, or always with `network`), prestress
/// on, tangential springs off, rattlers left out (a particle that FIRE left with a few
/// vanishing overlaps is not in stable equilibrium and would make the prestressed network
/// indefinite).
pub fn options(kn: f64, particles: usize, network: bool) -> Result<AnalysisConfig> {
    let mut config = AnalysisConfig::new(ContactLaw::Linear {
        kn,
        ks: Tangential::Value(0.0),
    })
    .with_estimates(&[EstimateKind::Voigt, EstimateKind::BestFit]);
    if network || particles <= NETWORK_AUTO_LIMIT {
        config.estimates.network = Switch::On;
    }
    config.effects.prestress = true;
    config.effects.tangential = false;
    config.policies.remove_rattlers = true;
    Ok(config)
}

/// Analyse a generated packing on its own contacts (no second contact search). `kn` scales
/// every modulus; the generator's forces are those of `kn = 1`.
pub fn analyze_generated(g: &Generated, kn: f64, network: bool) -> Result<AnalysisResult> {
    analyze(
        &g.packing,
        &g.contacts,
        &options(kn, g.packing.len(), network)?,
    )
}
