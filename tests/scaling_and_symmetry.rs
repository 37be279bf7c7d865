//! Property tests (proptest) of the scaling laws and of the symmetries of every tensor, over
//! random packings in 2D and 3D, for every estimate including the exact network response.
//!
//! Scaling (derived, not read off the code): `C = (1/V) Σ_c l ⊗ K ⊗ l`. Lengths × s with a
//! linear law (kn fixed) give `C × s² / s^d = s^(2-d)`; with the LAMMPS Hertz law
//! `kn = 3/2 Kn sqrt(r* δ)` (Kn a force per area) each kn is × s as well: `C × s^(3-d)`. The
//! best-fit and piece-wise flexibilities (built from `A = F⁻¹ ∝ s^(d-2)`) and the network
//! (a minimisation of the same energy) follow the same law. Every contact stiffness × k gives
//! every estimate × k.
//!
//! Symmetries: the raw Voigt tensor of eqn 26, `C_ijkl = (1/V) Σ l_i K_jk l_l` with `K`
//! symmetric, satisfies `C_ijkl = C_lkji`; it is fully symmetric when `ks = 0` (`K = kn n⊗n`).
//! The raw flexibilities `H_ijkl` are major-symmetric (`H_ijkl = H_klij`). The network stiffness
//! is a quadratic form on symmetric strains: major and both minor symmetries. Every estimate's
//! symmetric stiffness has all three and is positive semi-definite.

mod common;

use granmod::EstimateKind;
use granmod::analysis::{AnalysisResult, analyze};
use granmod::cell::Dim;
use granmod::config::AnalysisConfig;
use granmod::contact::{ContactLaw, DetectOptions, detect};
use granmod::packing::Packing;
use granmod::tensor::Tensor4;
use proptest::prelude::*;

fn packing(seed: u64, dim: Dim) -> Packing {
    let n = if dim == Dim::Two { 120 } else { 200 };
    let l = common::edge_for(n, dim, 1.0);
    common::random_packing(seed, n, dim, [l, 1.05 * l, l], (0.5, 0.7))
}

fn options(ratio: f64, hertz: bool, k: f64) -> AnalysisConfig {
    let mut o = common::linear_options(ratio, common::paper_estimates(true));
    if hertz {
        o.law = ContactLaw::HertzLammps {
            kn: 1e6 * k,
            kt: 1e6 * k * ratio,
        };
    } else if let ContactLaw::Linear { kn, .. } = &mut o.law {
        *kn *= k;
    }
    o
}

fn run(p: &Packing, o: &AnalysisConfig) -> AnalysisResult {
    let c = detect(p, &DetectOptions::default()).unwrap();
    analyze(p, &c, o).unwrap()
}

fn scaled(p: &Packing, s: f64) -> Packing {
    let mut q = p.clone();
    q.cell.origin = p.cell.origin.map(|x| x * s);
    q.cell.edges = p.cell.edges.map(|e| e.map(|x| x * s));
    q.positions = p.positions.iter().map(|x| x.map(|v| v * s)).collect();
    q.radii = p.radii.iter().map(|r| r * s).collect();
    q
}

/// Every estimate of `b` is `factor` times that of `a`, judged against the Voigt stiffness
/// (a floppy network's soft directions are rounding noise on their own scale).
fn assert_scaled(
    a: &AnalysisResult,
    b: &AnalysisResult,
    factor: f64,
    what: &str,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(a.contacts, b.contacts);
    let scale = a.estimates[0].stiffness.vd.norm_l2() * factor;
    for (e, f) in a.estimates.iter().zip(&b.estimates) {
        let d = (&e.stiffness.vd * faer::Scale(factor) - &f.stiffness.vd).norm_l2() / scale;
        prop_assert!(d < 1e-9, "{} {}: off by {:e} of Voigt", what, e.kind, d);
    }
    Ok(())
}

/// `max |sym(raw : ε) - sym : ε| / max |raw|` over the symmetric unit strains `ε`.
fn symmetric_action_defect(raw: &Tensor4, sym: &Tensor4, d: usize) -> f64 {
    let top = (0..d.pow(4))
        .map(|n| {
            raw.get(n / d.pow(3), n / d.pow(2) % d, n / d % d, n % d)
                .abs()
        })
        .fold(0.0f64, f64::max);
    let mut err = 0.0f64;
    for k in 0..d {
        for l in k..d {
            for i in 0..d {
                for j in 0..d {
                    // ε = (e_k ⊗ e_l + e_l ⊗ e_k) / 2, and the stress symmetrized in (i, j).
                    let act = |t: &Tensor4, i: usize, j: usize| {
                        (t.get(i, j, k, l) + t.get(i, j, l, k)) / 2.0
                    };
                    let from_raw = (act(raw, i, j) + act(raw, j, i)) / 2.0;
                    err = err.max((from_raw - act(sym, i, j)).abs());
                }
            }
        }
    }
    if top > 0.0 { err / top } else { err }
}

/// `max |T_ijkl - T_σ(ijkl)| / max |T|` for the index permutation `perm`.
fn defect(t: &Tensor4, d: usize, perm: fn([usize; 4]) -> [usize; 4]) -> f64 {
    let mut top = 0.0f64;
    let mut err = 0.0f64;
    for i in 0..d {
        for j in 0..d {
            for k in 0..d {
                for l in 0..d {
                    let p = perm([i, j, k, l]);
                    let x = t.get(i, j, k, l);
                    top = top.max(x.abs());
                    err = err.max((x - t.get(p[0], p[1], p[2], p[3])).abs());
                }
            }
        }
    }
    err / top.max(1e-300)
}

const MAJOR: fn([usize; 4]) -> [usize; 4] = |[i, j, k, l]| [k, l, i, j];
const MINOR_IJ: fn([usize; 4]) -> [usize; 4] = |[i, j, k, l]| [j, i, k, l];
const MINOR_KL: fn([usize; 4]) -> [usize; 4] = |[i, j, k, l]| [i, j, l, k];
const REVERSED: fn([usize; 4]) -> [usize; 4] = |[i, j, k, l]| [l, k, j, i];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    #[test]
    fn lengths_times_s_scale_every_estimate_as_s_to_the_2_minus_d_or_3_minus_d_for_hertz(
        seed in 1u64..10_000, two_d in any::<bool>(), hertz in any::<bool>(), log_s in -9.0f64..3.0,
    ) {
        let dim = if two_d { Dim::Two } else { Dim::Three };
        let s = 10f64.powf(log_s);
        let p = packing(seed, dim);
        let o = options(0.4, hertz, 1.0);
        let d = dim.n() as i32;
        let factor = s.powi(if hertz { 3 - d } else { 2 - d });
        assert_scaled(&run(&p, &o), &run(&scaled(&p, s), &o), factor, &format!("s = {s:e}"))?;
    }

    #[test]
    fn contact_stiffness_times_k_scales_every_estimate_by_k(
        seed in 1u64..10_000, two_d in any::<bool>(), hertz in any::<bool>(), log_k in -6.0f64..6.0,
    ) {
        let dim = if two_d { Dim::Two } else { Dim::Three };
        let k = 10f64.powf(log_k);
        let p = packing(seed, dim);
        assert_scaled(&run(&p, &options(0.4, hertz, 1.0)), &run(&p, &options(0.4, hertz, k)), k, &format!("k = {k:e}"))?;
    }

    #[test]
    fn every_tensor_has_the_symmetries_its_formula_implies(
        seed in 1u64..10_000, two_d in any::<bool>(), ratio in prop_oneof![Just(0.0), 0.05f64..2.0],
    ) {
        let dim = if two_d { Dim::Two } else { Dim::Three };
        let d = dim.n();
        let a = run(&packing(seed, dim), &options(ratio, false, 1.0));
        let voigt_top = a.estimates[0].stiffness.eigenvalues().iter().copied().fold(0.0, f64::max);
        for e in &a.estimates {
            let ev = e.stiffness.eigenvalues();
            let top = ev.iter().copied().fold(0.0, f64::max);
            // The network of a frictionless packing can be floppy (all of it, in a loose 2D
            // one): its soft directions come out as rounding of the direct solve, which the
            // report treats as zero below 1e-9 of the largest Voigt eigenvalue. The closed-form
            // estimates are sums of squares, exact to 1e-12 of their own largest.
            let (tol, top) = if e.kind == EstimateKind::Network { (1e-9, voigt_top) } else { (1e-12, top) };
            prop_assert!(ev.iter().all(|x| *x >= -tol * top), "{}: {:?}", e.kind, ev);
            let raw = &e.raw;
            match e.kind {
                EstimateKind::Voigt => {
                    prop_assert!(defect(raw, d, REVERSED) < 1e-14, "Voigt C_ijkl = C_lkji");
                    // The symmetric stiffness is the raw sum seen through symmetric strains
                    // and stresses: sym(C_raw : ε) = C_sym : ε for every symmetric ε.
                    let sym = e.stiffness.to_tensor4();
                    prop_assert!(symmetric_action_defect(raw, &sym, d) < 1e-13, "Voigt: C_sym is not the symmetric part of C_raw");
                    if ratio == 0.0 {
                        for perm in [MAJOR, MINOR_IJ, MINOR_KL] {
                            prop_assert!(defect(raw, d, perm) < 1e-14, "Voigt with ks = 0 is fully symmetric");
                        }
                    }
                }
                EstimateKind::Network | EstimateKind::BestFit => {
                    // Both lie below Voigt for every strain (the network minimises the energy
                    // that Voigt evaluates at the affine field; best fit is its dual bound).
                    let below = a.below_voigt(e.kind).unwrap_or(f64::NAN);
                    prop_assert!(below >= -1e-9, "{}: C_voigt - C has eigenvalue {:e} of Voigt", e.kind, below);
                    if e.kind == EstimateKind::BestFit {
                        prop_assert!(defect(raw, d, MAJOR) < 1e-13, "best fit: H_ijkl = H_klij");
                    }
                }
                _ => prop_assert!(defect(raw, d, MAJOR) < 1e-13, "{}: H_ijkl = H_klij", e.kind),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4))]

    /// Rotating the packing leaves the isotropic projection of every estimate unchanged, the
    /// network row included (tests/invariance.rs checks the rest of the rotation law without
    /// the network).
    #[test]
    fn isotropic_projections_are_invariant_under_rotation(
        seed in 1u64..10_000, two_d in any::<bool>(), a in 0.0f64..6.3, b in 0.0f64..3.1,
    ) {
        let dim = if two_d { Dim::Two } else { Dim::Three };
        let p = packing(seed, dim);
        let (ca, sa, cb, sb) = (a.cos(), a.sin(), b.cos(), b.sin());
        // R = Rz(a) Ry(b) in 3D, Rz(a) in 2D.
        let r = if two_d {
            [[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]]
        } else {
            [[ca * cb, -sa, ca * sb], [sa * cb, ca, sa * sb], [-sb, 0.0, cb]]
        };
        let rot = |v: [f64; 3]| [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2]);
        let mut q = p.clone();
        q.positions = p.positions.iter().map(|x| rot(*x)).collect();
        q.cell.origin = rot(p.cell.origin);
        q.cell.edges = p.cell.edges.map(rot);
        let o = options(0.4, false, 1.0);
        let (x, y) = (run(&p, &o), run(&q, &o));
        prop_assert_eq!(x.contacts, y.contacts);
        let v = x.estimates[0].moduli;
        for (e, f) in x.estimates.iter().zip(&y.estimates) {
            for (u, w, scale) in [(e.moduli.bulk, f.moduli.bulk, v.bulk), (e.moduli.shear, f.moduli.shear, v.shear)] {
                prop_assert!((u - w).abs() < 1e-10 * scale, "{}: {} vs {}", e.kind, u, w);
            }
        }
    }
}
