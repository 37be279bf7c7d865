//! Checks of the matrix-free solver against the assembled matrix and across thread counts.

use super::super::FrameView;
use super::assembly::assemble;
use super::element::{Layout, basis_tensors};
use super::operator::ContactOperator;
use super::{NetworkOptions, Solver, network};
use crate::cell::Dim;
use crate::contact::Contact;
use crate::test_rng::Lcg;

/// A random network: `n` particles, each touching particles 1, 7 and 49 further on
/// (cyclically: a well-connected graph, not a chain) along random directions, with random radii and spring constants. Not a packing, but its stiffness has the
/// structure of one (and a translation null space, as a periodic cell has).
struct Random {
    dim: Dim,
    contacts: Vec<Contact>,
    radii: Vec<f64>,
    kn: Vec<f64>,
    ks: Vec<f64>,
    forces: Vec<f64>,
    local: Vec<f64>,
}

impl Random {
    fn new(dim: Dim, n: usize, seed: u64) -> Random {
        let mut g = Lcg::new(seed);
        let radii: Vec<f64> = (0..n).map(|_| 0.5 + 0.5 * g.unit()).collect();
        let mut contacts = Vec::new();
        for a in 0..n {
            for step in [1, 7, 49] {
                let b = (a + step) % n;
                let mut dir = [g.unit() - 0.5, g.unit() - 0.5, g.unit() - 0.5];
                if dim == Dim::Two {
                    dir[2] = 0.0;
                }
                let s = dir.iter().map(|v| v * v).sum::<f64>().sqrt();
                let len = 0.99 * (radii[a] + radii[b]);
                contacts.push(Contact::new(
                    a,
                    b,
                    [len * dir[0] / s, len * dir[1] / s, len * dir[2] / s],
                    0.01 * (radii[a] + radii[b]),
                    [0; 3],
                ));
            }
        }
        let nc = contacts.len();
        Random {
            dim,
            kn: (0..nc).map(|_| 1.0 + g.unit()).collect(),
            ks: (0..nc).map(|_| 0.2 + 0.5 * g.unit()).collect(),
            forces: (0..nc).map(|_| 0.01 * g.unit()).collect(),
            local: vec![1.0; n],
            contacts,
            radii,
        }
    }

    fn net(&self) -> FrameView<'_> {
        FrameView {
            dim: self.dim,
            volume: self.radii.len() as f64 * 4.0,
            n_particles: self.radii.len(),
            contacts: &self.contacts,
            kn: &self.kn,
            ks: &self.ks,
            local_volume: &self.local,
        }
    }
}

/// The matrix-free product equals the product with the matrix assembled from the elements, in
/// 2D and 3D, with and without rotations and prestress.
#[test]
fn the_operator_is_the_assembled_matrix() {
    for (dim, rot, pre) in [
        (Dim::Three, true, false),
        (Dim::Three, true, true),
        (Dim::Three, false, true),
        (Dim::Two, true, true),
        (Dim::Two, false, false),
    ] {
        let rnd = Random::new(dim, 60, 7);
        let net = rnd.net();
        let lay = Layout::new(dim, rot);
        let basis = basis_tensors(dim);
        let prestress = pre.then_some(rnd.forces.as_slice());
        let p = prestress.map(|normal| super::Prestress {
            normal,
            tangential: None,
            terms: super::IncrementalTerms {
                normal_geometric: true,
                ..Default::default()
            },
            rate: super::StressRate::ForceSum,
        });
        let boundary = vec![false; 60];
        let asm =
            assemble(&net, &rnd.radii, &boundary, &lay, &basis, p.as_ref()).expect("assemble");
        let op = ContactOperator::new(&net, &rnd.radii, &lay, prestress).expect("operator");
        let m = lay.m;
        let free: Vec<bool> = asm.map.iter().map(|g| *g != usize::MAX).collect();
        let mut g = Lcg::new(3);
        let x: Vec<f64> = (0..free.len() * m)
            .map(|i| if free[i / m] { g.unit() - 0.5 } else { 0.0 })
            .collect();
        let mut y = vec![0.0; x.len()];
        op.apply(&x, &mut y, &free);
        let xm = faer::Mat::from_fn(asm.nfree, m, |i, b| {
            let gi = asm.map.iter().position(|v| *v == i).expect("row");
            x[gi * m + b]
        });
        let kx = asm.kff.as_ref() * &xm;
        let scale = kx.norm_max();
        for (gi, &fi) in asm.map.iter().enumerate() {
            for b in 0..m {
                let want = if fi == usize::MAX { 0.0 } else { kx[(fi, b)] };
                let got = y[gi * m + b];
                assert!(
                    (got - want).abs() <= 1e-13 * scale,
                    "{dim:?} rot {rot} prestress {pre}: row {gi} column {b}: {got} vs {want}"
                );
            }
        }
    }
}

/// One and two threads give the same bits, and CG meets the direct solve.
#[test]
fn cg_has_the_same_bits_on_one_and_two_threads_and_meets_the_direct_solve() {
    let rnd = Random::new(Dim::Three, 1000, 11);
    let net = rnd.net();
    let boundary = vec![false; 1000];
    let run = |threads: usize, solver: Solver| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            let opts = NetworkOptions {
                rotations: true,
                solver,
            };
            network(&net, &rnd.radii, &boundary, &opts, None).expect("solve")
        })
    };
    let cg = Solver::Cg {
        tol: 1e-10,
        max_iter: 100_000,
        precond: Default::default(),
    };
    let (one, two) = (run(1, cg), run(2, cg));
    assert_eq!(one.report.iterations, two.report.iterations);
    for a in 0..6 {
        for b in 0..6 {
            let (x, y) = (one.stiffness.vd[(a, b)], two.stiffness.vd[(a, b)]);
            assert_eq!(x.to_bits(), y.to_bits(), "C[{a}][{b}]: {x} vs {y}");
        }
    }
    assert!(one.fluctuations == two.fluctuations);
    assert!(
        one.report.residuals.iter().all(|r| *r <= 1e-10),
        "{:?}",
        one.report
    );
    let direct = run(2, Solver::Direct);
    let scale = direct.stiffness.vd.norm_max();
    for a in 0..6 {
        for b in 0..6 {
            let (x, y) = (one.stiffness.vd[(a, b)], direct.stiffness.vd[(a, b)]);
            assert!((x - y).abs() <= 1e-8 * scale, "C[{a}][{b}]: {x} vs {y}");
        }
    }
    let worst = (0..6)
        .flat_map(|b| (0..1000).map(move |p| (b, p)))
        .map(|(b, p)| {
            (0..3)
                .map(|i| (one.fluctuations[b][p][i] - direct.fluctuations[b][p][i]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(worst <= 1e-6, "fluctuations differ by {worst}");
}

/// The LIGGGHTS Hertz fixture (2000 spheres), prepared with its law, and the normal force of
/// every contact the law gives.
fn hertz_fixture() -> (crate::Packing, crate::PreparedFrame<'static>, Vec<f64>) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let p = crate::io::read_packing(
        &root.join("fixtures/liggghts_hertz/packing.dump.gz"),
        crate::io::FrameSelection::Last,
        &crate::io::ReadOptions::default(),
    )
    .unwrap();
    let contacts = crate::contact::detect(&p, &crate::contact::DetectOptions::default()).unwrap();
    let law = crate::ContactLaw::HertzMindlin {
        materials: vec![crate::contact::law::Material {
            youngs_modulus: 1e7,
            poisson_ratio: 0.3,
        }],
    };
    let plan = crate::Plan::for_packing(&crate::AnalysisConfig::new(law.clone()), &p);
    let frame = crate::PreparedFrame::new_owned(&plan, &p, contacts).unwrap();
    let view = frame.view();
    let normal: Vec<f64> = view
        .contacts
        .iter()
        .zip(view.kn)
        .map(|(c, k)| law.normal_force(*k, c.overlap))
        .collect();
    (p, frame, normal)
}

/// The normal force's geometric term alone, with the virial rate.
fn normal_term(normal: &[f64]) -> super::Prestress<'_> {
    use super::{IncrementalTerms, Prestress, StressRate};
    Prestress {
        normal,
        tangential: None,
        terms: IncrementalTerms {
            normal_geometric: true,
            ..IncrementalTerms::default()
        },
        rate: StressRate::Virial,
    }
}

/// On the prestressed Hertz fixture the unpivoted `L D Lᵀ` is taken (its backward-error probe
/// passes), and it gives the same count of negative eigenvalues as Bunch–Kaufman's pivoted
/// `L B Lᵀ` of the same matrix, an independent factorization, and the same solve to 1e-9.
#[test]
fn the_unpivoted_factor_of_a_prestressed_packing_counts_what_bunch_kaufman_counts() {
    use super::symmetric_factor::{FactorKind, SymmetricFactor};
    use super::symmetric_part::SymmetricPart;
    let (p, frame, normal) = hertz_fixture();
    let view = frame.view();
    let lay = Layout::new(view.dim, true);
    let basis = basis_tensors(view.dim);
    let pre = normal_term(&normal);
    let boundary = vec![false; p.len()];
    let asm = assemble(&view, &p.radii, &boundary, &lay, &basis, Some(&pre)).unwrap();
    let ks = SymmetricPart::new(&asm).unwrap();
    let ldlt = SymmetricFactor::ldlt(&ks.symbolic, &ks.lower, ks.zero_pivot)
        .unwrap()
        .expect("the probe passes");
    let lblt = SymmetricFactor::lblt(&ks.symbolic, &ks.lower, ks.zero_pivot).unwrap();
    assert_eq!(ldlt.kind(), FactorKind::Ldlt);
    let (a, b) = (ldlt.inertia(), lblt.inertia());
    assert!(a.negative > 0, "{a:?}");
    assert_eq!(a, b);
    let (x, y) = (ldlt.solve(&asm.rhs), lblt.solve(&asm.rhs));
    let diff = (&x - &y).norm_max() / y.norm_max();
    assert!(diff < 1e-9, "{diff}");
}

/// The mode search on a neighbourhood of the most negative blocks (`mode_neighbourhood`)
/// against the search with the whole shifted factor, on the LIGGGHTS Hertz fixture (2000
/// spheres, 11 000 unknowns) with the normal force's geometric term: a neighbourhood of 2000
/// unknowns (333 spheres) must give the same worst eigenvalue to 1e-5, the same particle at its
/// centre and the same mode to an overlap of 0.9999, while the solve itself is untouched.
/// (Measured: 1.9e-6 and 0.99999998, although the neighbourhood's residual `‖K_s x - λ x‖/|λ|`
/// is 4e-2 against 5e-6: the residual weighs the far tail by `k_n / |λ|`.)
#[test]
fn a_neighbourhood_search_finds_the_worst_mode_of_the_whole_factor() {
    use super::prestressed_with;
    let (p, frame, normal) = hertz_fixture();
    let view = frame.view();
    let pre = normal_term(&normal);
    let boundary = vec![false; p.len()];
    let solve = |unknowns| {
        prestressed_with(
            &view,
            &p.radii,
            &boundary,
            &NetworkOptions::default(),
            Some(&pre),
            unknowns,
        )
        .unwrap()
    };
    let (whole, local) = (solve(usize::MAX), solve(2000));
    let (w, l) = (
        whole.report.unstable.expect("negative modes"),
        local.report.unstable.expect("negative modes"),
    );
    assert!(w.neighbourhood.is_none(), "{:?}", w.neighbourhood);
    assert!(
        l.neighbourhood.is_some_and(|n| n < p.len() / 4),
        "{:?}",
        l.neighbourhood
    );
    assert_eq!(l.count, w.count);
    let rel = (l.lowest_relative - w.lowest_relative).abs() / w.lowest_relative.abs();
    assert!(rel < 1e-5, "{} vs {}", l.lowest_relative, w.lowest_relative);
    // The Rayleigh quotient is an upper bound: the neighbourhood's value is not below.
    assert!(l.lowest_relative >= w.lowest_relative * (1.0 + 1e-12));
    assert_eq!(l.particles_90[0], w.particles_90[0]);
    let overlap: f64 = l
        .mode
        .iter()
        .zip(&w.mode)
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>())
        .sum();
    assert!(overlap.abs() > 0.9999, "overlap {overlap}");
    assert_eq!(local.stiffness, whole.stiffness);
}
