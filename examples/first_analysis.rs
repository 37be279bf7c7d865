//! A new user's first granmod program: read a shipped LAMMPS packing, configure an analysis,
//! and read the moduli of the exact network response through typed accessors.
//!
//! ```sh
//! cargo run --release --example first_analysis
//! ```
//!
//! `tests/first_analysis.rs` runs it.

use granmod::{AnalysisConfig, ContactLaw, EstimateKind, FrameSelection, Switch, Tangential};

/// The bulk and shear moduli of the Voigt estimate and of the network response of the
/// frictionless fixture, with prestress (`[effects] prestress = true` in a scene).
pub fn moduli() -> granmod::Result<[(f64, f64); 2]> {
    let packing = granmod::read_packing(
        "fixtures/lmp_hooke_frictionless/packing.dump.gz".as_ref(),
        FrameSelection::Last,
        &Default::default(),
    )?;
    let contacts = granmod::detect(&packing, &Default::default())?;
    // The deck's law: LAMMPS gran/hooke with kn = 1e5 and no tangential spring.
    let mut config = AnalysisConfig::new(ContactLaw::Linear {
        kn: 1e5,
        ks: Tangential::Value(0.0),
    })
    .with_estimates(&[EstimateKind::Voigt, EstimateKind::Network]);
    config.effects.prestress = true;
    config.effects.rotations = Switch::Off;
    let result = granmod::analyze(&packing, &contacts, &config)?;
    let pick = |kind| {
        result
            .estimate(kind)
            .map(|e| (e.moduli.bulk, e.moduli.shear))
            .ok_or_else(|| granmod::Error::Invalid(format!("{kind} was not computed")))
    };
    Ok([pick(EstimateKind::Voigt)?, pick(EstimateKind::Network)?])
}

fn main() -> granmod::Result<()> {
    let [(bv, gv), (b, g)] = moduli()?;
    println!("Voigt:   B = {bv:.4e}, G = {gv:.4e}");
    println!(
        "network: B = {b:.4e}, G = {g:.4e} (G/G_Voigt = {:.3})",
        g / gv
    );
    Ok(())
}
