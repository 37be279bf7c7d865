//! The exact network response: Voigt is an upper bound (`C_voigt - C_exact` positive
//! semi-definite), the direct and CG solvers agree to the CG tolerance (also with rattlers and
//! with `ks = 0`), and a perfect crystal with one particle per periodic cell moves affinely.

mod common;

use granmod::cell::{Cell, Dim};
use granmod::contact::{DetectOptions, detect};
use granmod::estimate::network::{NetworkOptions, Solver, network};
use granmod::estimate::{FrameView, voigt::voigt};
use granmod::packing::Packing;
use granmod::tensor::SymTensor4;

fn random_packing(seed: u64, n: usize, dim: Dim) -> Packing {
    let l = common::edge_for(n, dim, 1.0);
    common::random_packing(seed, n, dim, [l; 3], (0.45, 0.65))
}

struct Case {
    p: Packing,
    c: granmod::contact::Contacts,
    kn: Vec<f64>,
    ks: Vec<f64>,
    lv: Vec<f64>,
}

impl Case {
    fn new(p: Packing, tol: f64, ratio: f64) -> Case {
        let c = detect(&p, &DetectOptions { tolerance: tol }).unwrap();
        let lv = granmod::volume::volumes(&p, Default::default())
            .unwrap()
            .local;
        Case {
            kn: vec![1e5; c.len()],
            ks: vec![1e5 * ratio; c.len()],
            p,
            c,
            lv,
        }
    }
    fn net(&self) -> FrameView<'_> {
        FrameView {
            dim: self.p.dim(),
            volume: self.p.cell.volume(),
            n_particles: self.p.len(),
            contacts: &self.c.list,
            kn: &self.kn,
            ks: &self.ks,
            local_volume: &self.lv,
        }
    }
    fn solve(
        &self,
        solver: Solver,
        rotations: bool,
    ) -> granmod::estimate::network::NetworkResponse {
        let boundary = vec![false; self.p.len()];
        network(
            &self.net(),
            &self.p.radii,
            &boundary,
            &NetworkOptions { rotations, solver },
            None,
        )
        .unwrap()
    }
}

fn min_eig_rel(t: &SymTensor4, scale: &SymTensor4) -> f64 {
    let e = t.eigenvalues();
    e[0] / scale.eigenvalues().last().copied().unwrap()
}

#[test]
fn voigt_bounds_the_exact_response() {
    for (dim, ratio) in [
        (Dim::Three, 0.4),
        (Dim::Two, 0.4),
        (Dim::Three, 0.0),
        (Dim::Two, 2.0),
    ] {
        let case = Case::new(
            random_packing(3, if dim == Dim::Two { 400 } else { 600 }, dim),
            0.05,
            ratio,
        );
        let r = case.solve(Solver::Direct, true);
        let v = voigt(&case.net());
        // The assembly's own K_ee / V is the Voigt tensor of eqn 26.
        assert!((&r.voigt.vd - &v.stiffness.vd).norm_l2() < 1e-10 * v.stiffness.vd.norm_l2());
        let diff = r.voigt.minus(&r.stiffness);
        let m = min_eig_rel(&diff, &r.voigt);
        assert!(
            m > -1e-10,
            "{dim:?} ks/kn={ratio}: C_voigt - C_exact has eigenvalue {m:e}"
        );
        assert!(r.stiffness.isotropic().bulk <= r.voigt.isotropic().bulk * (1.0 + 1e-12));
        assert!(
            r.report.residuals.iter().all(|x| *x < 1e-8),
            "{:?}",
            r.report.residuals
        );
    }
}

#[test]
fn direct_and_cg_agree_to_the_cg_tolerance() {
    for (dim, ratio) in [(Dim::Three, 0.4), (Dim::Three, 0.0), (Dim::Two, 0.4)] {
        let case = Case::new(
            random_packing(17, if dim == Dim::Two { 400 } else { 600 }, dim),
            0.05,
            ratio,
        );
        // The packing has rattlers (particles with no contact): their rows are removed.
        let z = granmod::contact::Coordination::new(
            &case.c,
            granmod::contact::RattlerCriterion::default_for(dim, false),
        );
        assert!(
            z.zero_contacts > 0 || z.rattlers > 0,
            "{dim:?}: the test wants rattlers"
        );
        let a = case.solve(Solver::Direct, true);
        let tol = 1e-10;
        let b = case.solve(
            Solver::Cg {
                tol,
                max_iter: 20_000,
                precond: Default::default(),
            },
            true,
        );
        let d = (&a.stiffness.vd - &b.stiffness.vd).norm_l2() / a.voigt.vd.norm_l2();
        assert!(
            d < 1e3 * tol,
            "{dim:?} ks/kn={ratio}: direct and CG differ by {d:e}"
        );
        assert!(
            b.report.residuals.iter().all(|x| *x <= 10.0 * tol),
            "{:?}",
            b.report.residuals
        );
        if ratio == 0.0 {
            assert!(
                !a.report.rotations,
                "no rotations are assembled when ks = 0"
            );
            assert_eq!(a.report.dof_per_particle, dim.n());
        }
    }
}

#[test]
fn one_particle_per_cell_crystals_move_affinely() {
    // FCC primitive cell: edges (0,1,1)a/2, (1,0,1)a/2, (1,1,0)a/2 with a = 2√2 r.
    let r = 0.5;
    let a = 2.0 * 2f64.sqrt() * r;
    let h = a / 2.0;
    let cell = Cell::triclinic(
        [0.0; 3],
        [[0.0, h, h], [h, 0.0, h], [h, h, 0.0]],
        [true; 3],
        Dim::Three,
    );
    let fcc = Packing::new(cell, vec![[0.1, 0.2, 0.3]], vec![r]);
    // Hexagonal (triangular) lattice in 2D: edges (1,0), (1/2, √3/2) times 2r.
    let cell2 = Cell::triclinic(
        [0.0, 0.0, -0.5],
        [
            [2.0 * r, 0.0, 0.0],
            [r, 3f64.sqrt() * r, 0.0],
            [0.0, 0.0, 1.0],
        ],
        [true; 3],
        Dim::Two,
    );
    let hex = Packing::new(cell2, vec![[0.3, 0.4, 0.0]], vec![r]);
    for (p, contacts) in [(fcc, 6), (hex, 3)] {
        let case = Case::new(p, 1e-9, 0.37);
        assert_eq!(case.c.len(), contacts, "one contact per neighbour pair");
        for rot in [true, false] {
            let res = case.solve(Solver::Direct, rot);
            let d = (&res.voigt.vd - &res.stiffness.vd).norm_l2() / res.voigt.vd.norm_l2();
            assert!(d < 1e-10, "crystal does not move affinely: {d:e}");
        }
    }
}

#[test]
fn affine_walls_hold_a_non_periodic_crystal_affinely() {
    // An FCC block in a fixed (non-periodic) box: the particles touching the box faces move
    // with the mean strain, and by the lattice's symmetry every interior particle then moves
    // affinely too, so the network response equals Voigt.
    let r = 0.5;
    let a = 2.0 * 2f64.sqrt() * r;
    let n = 4;
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    let mut pos = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                for b in basis {
                    pos.push([
                        (i as f64 + b[0]) * a + r,
                        (j as f64 + b[1]) * a + r,
                        (k as f64 + b[2]) * a + r,
                    ]);
                }
            }
        }
    }
    let l = (n as f64 - 0.5) * a + 2.0 * r;
    let cell = Cell::orthogonal([0.0; 3], [l; 3], [false; 3], Dim::Three);
    let p = Packing::new(cell, pos, vec![r; 4 * n * n * n]);
    let boundary = granmod::analysis::boundary_particles(&p);
    let fixed = boundary.iter().filter(|b| **b).count();
    assert!(fixed > 0 && fixed < p.len(), "{fixed} boundary particles");
    let case = Case::new(p, 1e-9, 0.37);
    let res = network(
        &case.net(),
        &case.p.radii,
        &boundary,
        &NetworkOptions::default(),
        None,
    )
    .unwrap();
    assert_eq!(res.report.boundary_particles, fixed);
    let d = (&res.voigt.vd - &res.stiffness.vd).norm_l2() / res.voigt.vd.norm_l2();
    assert!(
        d < 1e-10,
        "the walled crystal does not move affinely: {d:e}"
    );
}
