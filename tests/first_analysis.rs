//! The new user's example (`examples/first_analysis.rs`) runs, and its numbers mean what it
//! says: on the frictionless fixture the exact network response lies below Voigt, and with
//! prestress its shear modulus follows the near-jamming law `G ≈ G_V (1 - 6/z)` closely enough
//! to tell it from Voigt (Zaccone & Scossa-Romano 2011; `fixture_estimates.rs` checks the law
//! itself to 0.1 of G_V).

#[path = "../examples/first_analysis.rs"]
#[allow(dead_code)]
mod first_analysis;

#[test]
fn the_first_analysis_example_reads_typed_moduli() {
    let [(bv, gv), (b, g)] = first_analysis::moduli().unwrap();
    assert!(bv > 0.0 && gv > 0.0);
    assert!(
        b > 0.0 && b <= bv * (1.0 + 1e-12),
        "B {b} against Voigt {bv}"
    );
    // A near-isostatic frictionless packing: G far below Voigt, but not zero.
    assert!(g > 0.0 && g < 0.5 * gv, "G {g} against Voigt {gv}");
}
