//! Each term of the incremental contact stiffness (`estimate::network::incremental`) against a
//! finite difference of the engines' own update rule, on a two- and a three-particle
//! configuration. The rule is written here independently, as LIGGGHTS 3.8
//! (`surface_model_default.h`, `tangential_model_history.h`, `normal_model_hertz.h`) and
//! LAMMPS 2021 (`pair_gran_hooke_history.cpp`) do one step: relative tangential velocity of
//! the contact points with the engine's arms, `shear += vtr dt`, projection onto the current
//! tangent plane, `F_t = -k_t(δ) shear`, torques `-c (n × F_t)`. A term is checked twice: the
//! element with it meets the finite difference, and the element without it does not (so the
//! term is both right and needed).

use granmod::cell::Dim;
use granmod::estimate::network::incremental::{
    ContactState, IncrementalTerms, MomentArms, StressRate, element,
};

type V3 = [f64; 3];
/// A dense matrix, row by row.
type Dense = Vec<Vec<f64>>;

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(s: f64, a: V3) -> V3 {
    [s * a[0], s * a[1], s * a[2]]
}
fn dotp(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn crossp(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The contact law of the rule.
#[derive(Clone, Copy)]
enum Law {
    /// Hooke springs.
    Hooke { kn: f64, kt: f64 },
    /// LIGGGHTS Hertz: `f_n = (4/3) E* √(R* δ) δ`, `k_t = 8 G* √(R* δ)`.
    Hertz { es: f64, gs: f64 },
}

#[derive(Clone, Copy, PartialEq)]
enum Engine {
    Liggghts,
    Lammps,
}

/// One step of the engine's rule for the pair (i, j) = (a, b): new positions `x + du`, spins
/// `dθ` (ω dt), the stored `shear` of i relative to j. Returns the forces and torques on a
/// and b and the new shear.
fn engine_step(
    x: [V3; 2],
    rad: [f64; 2],
    shear: V3,
    du: [V3; 2],
    dth: [V3; 2],
    law: Law,
    engine: Engine,
) -> ([V3; 4], V3) {
    let xi = add(x[0], du[0]);
    let xj = add(x[1], du[1]);
    let del = sub(xi, xj);
    let r = dotp(del, del).sqrt();
    let en = scale(1.0 / r, del);
    let deltan = rad[0] + rad[1] - r;
    let vr = sub(du[0], du[1]);
    let vt = sub(vr, scale(dotp(vr, en), en));
    let (cri, crj) = match engine {
        Engine::Liggghts => (rad[0] - 0.5 * deltan, rad[1] - 0.5 * deltan),
        Engine::Lammps => (rad[0], rad[1]),
    };
    let wr = scale(1.0 / r, add(scale(cri, dth[0]), scale(crj, dth[1])));
    let vtr = [
        vt[0] - (del[2] * wr[1] - del[1] * wr[2]),
        vt[1] - (del[0] * wr[2] - del[2] * wr[0]),
        vt[2] - (del[1] * wr[0] - del[0] * wr[1]),
    ];
    let mut s = add(shear, vtr);
    let rsht = dotp(s, en);
    s = sub(s, scale(rsht, en));
    let rstar = rad[0] * rad[1] / (rad[0] + rad[1]);
    let (fnorm, kt) = match law {
        Law::Hooke { kn, kt } => (kn * deltan, kt),
        Law::Hertz { es, gs } => {
            let a = (rstar * deltan).sqrt();
            (4.0 / 3.0 * es * a * deltan, 8.0 * gs * a)
        }
    };
    let ft = scale(-kt, s);
    let fi = add(scale(fnorm, en), ft);
    let ti = scale(-cri, crossp(en, ft));
    let tj = scale(-crj, crossp(en, ft));
    ([fi, ti, scale(-1.0, fi), tj], s)
}

/// A contact of the configuration: particle indices, and the stored shear of the first
/// relative to the second.
struct Pair {
    a: usize,
    b: usize,
    shear: V3,
}

struct Config {
    x: Vec<V3>,
    rad: Vec<f64>,
    pairs: Vec<Pair>,
    law: Law,
    engine: Engine,
}

/// Generalised forces on every particle unknown `[u, φ = R θ]` (6 per particle; torques over
/// R) after one step with unknown increments `q` and the affine branch change `ε x`.
fn generalized(cfg: &Config, q: &[f64], eps: &[[f64; 3]; 3]) -> Vec<f64> {
    let np = cfg.x.len();
    let mut g = vec![0.0; 6 * np];
    let aff = |p: usize| -> V3 {
        let x = cfg.x[p];
        [dotp(eps[0], x), dotp(eps[1], x), dotp(eps[2], x)]
    };
    for pr in &cfg.pairs {
        let ids = [pr.a, pr.b];
        let du = ids.map(|p| add([q[6 * p], q[6 * p + 1], q[6 * p + 2]], aff(p)));
        let dth = ids.map(|p| scale(1.0 / cfg.rad[p], [q[6 * p + 3], q[6 * p + 4], q[6 * p + 5]]));
        let (f, _) = engine_step(
            [cfg.x[pr.a], cfg.x[pr.b]],
            [cfg.rad[pr.a], cfg.rad[pr.b]],
            pr.shear,
            du,
            dth,
            cfg.law,
            cfg.engine,
        );
        for (k, p) in ids.iter().enumerate() {
            for c in 0..3 {
                g[6 * p + c] += f[2 * k][c];
                g[6 * p + 3 + c] += f[2 * k + 1][c] / cfg.rad[*p];
            }
        }
    }
    g
}

/// `-Σ F_b ⊗ l` after one step (l from a to b): the contact virial, `σ V`.
fn virial(cfg: &Config, q: &[f64], eps: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut s = [[0.0; 3]; 3];
    let aff = |p: usize| -> V3 {
        let x = cfg.x[p];
        [dotp(eps[0], x), dotp(eps[1], x), dotp(eps[2], x)]
    };
    for pr in &cfg.pairs {
        let ids = [pr.a, pr.b];
        let du = ids.map(|p| add([q[6 * p], q[6 * p + 1], q[6 * p + 2]], aff(p)));
        let dth = ids.map(|p| scale(1.0 / cfg.rad[p], [q[6 * p + 3], q[6 * p + 4], q[6 * p + 5]]));
        let (f, _) = engine_step(
            [cfg.x[pr.a], cfg.x[pr.b]],
            [cfg.rad[pr.a], cfg.rad[pr.b]],
            pr.shear,
            du,
            dth,
            cfg.law,
            cfg.engine,
        );
        let l = sub(add(cfg.x[pr.b], du[1]), add(cfg.x[pr.a], du[0]));
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] -= f[2][i] * l[j];
            }
        }
    }
    s
}

/// The element's state of a pair from the configuration (what granmod gets from the engine).
fn state(cfg: &Config, pr: &Pair) -> (ContactState, V3) {
    let l = sub(cfg.x[pr.b], cfg.x[pr.a]);
    let len = dotp(l, l).sqrt();
    let n = scale(1.0 / len, l);
    let (ra, rb) = (cfg.rad[pr.a], cfg.rad[pr.b]);
    let delta = ra + rb - len;
    let rstar = ra * rb / (ra + rb);
    let (kn, ks, fnorm, slope) = match cfg.law {
        Law::Hooke { kn, kt } => (kn, kt, kn * delta, 0.0),
        Law::Hertz { es, gs } => {
            let a = (rstar * delta).sqrt();
            (
                2.0 * es * a,
                8.0 * gs * a,
                4.0 / 3.0 * es * a * delta,
                0.5 / delta,
            )
        }
    };
    // Force on b: +k_t shear (the force on a is -k_t shear).
    let t = scale(ks, pr.shear);
    (
        ContactState {
            n,
            len,
            overlap: delta,
            radii: [ra, rb],
            kn,
            ks,
            normal_force: fnorm,
            tangential_force: t,
            ks_log_slope: slope,
        },
        l,
    )
}

fn basis() -> Vec<[[f64; 3]; 3]> {
    let mut out = Vec::new();
    for (i, j) in [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)] {
        let mut e = [[0.0; 3]; 3];
        e[i][j] = 0.5;
        e[j][i] += 0.5;
        out.push(e);
    }
    out
}

/// Global matrices from the elements: `K` (6 np × 6 np), `K_ε` (6 np × 6), stress rows
/// (6 × 6 np) and `∂(σV)/∂ε` (6 × 6).
fn assemble(cfg: &Config, terms: &IncrementalTerms) -> (Dense, Dense, Dense, Dense) {
    let nd = 6 * cfg.x.len();
    let b = basis();
    let mut k = vec![vec![0.0; nd]; nd];
    let mut ke = vec![vec![0.0; 6]; nd];
    let mut sq = vec![vec![0.0; nd]; 6];
    let mut se = vec![vec![0.0; 6]; 6];
    for pr in &cfg.pairs {
        let (s, l) = state(cfg, pr);
        let e = element(Dim::Three, true, &s, terms, l, &b, StressRate::Virial);
        assert_eq!(e.nloc, 12);
        let g = |q: usize| {
            if q < 6 {
                6 * pr.a + q
            } else {
                6 * pr.b + q - 6
            }
        };
        for p in 0..12 {
            for q in 0..12 {
                k[g(p)][g(q)] += e.k[p * 12 + q];
            }
            for m in 0..6 {
                ke[g(p)][m] += e.k_strain[p * 6 + m];
                sq[m][g(p)] += e.stress_q[m * 12 + p];
            }
        }
        for a in 0..6 {
            for m in 0..6 {
                se[a][m] += e.stress_strain[a * 6 + m];
            }
        }
    }
    (k, ke, sq, se)
}

/// The largest difference between the element's matrices and central finite differences of
/// the rule, relative to the largest stiffness entry.
fn mismatch(cfg: &Config, terms: &IncrementalTerms) -> f64 {
    let nd = 6 * cfg.x.len();
    let (k, ke, sq, se) = assemble(cfg, terms);
    let scale_k = k.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let h = 1e-7;
    let zero = [[0.0; 3]; 3];
    let mut worst: f64 = 0.0;
    let b = basis();
    let proj = |s: &[[f64; 3]; 3], a: usize| -> f64 {
        (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .map(|(i, j)| b[a][i][j] * s[i][j])
            .sum()
    };
    for q in 0..nd {
        let mut qp = vec![0.0; nd];
        let mut qm = vec![0.0; nd];
        qp[q] = h;
        qm[q] = -h;
        let (gp, gm) = (generalized(cfg, &qp, &zero), generalized(cfg, &qm, &zero));
        for p in 0..nd {
            let fd = -(gp[p] - gm[p]) / (2.0 * h);
            worst = worst.max((fd - k[p][q]).abs() / scale_k);
        }
        let (vp, vm) = (virial(cfg, &qp, &zero), virial(cfg, &qm, &zero));
        for a in 0..6 {
            let fd = (proj(&vp, a) - proj(&vm, a)) / (2.0 * h);
            worst = worst.max((fd - sq[a][q]).abs() / scale_k);
        }
    }
    let zq = vec![0.0; nd];
    for (m, e) in b.iter().enumerate() {
        let ep = e.map(|r| r.map(|v| h * v));
        let em = e.map(|r| r.map(|v| -h * v));
        let (gp, gm) = (generalized(cfg, &zq, &ep), generalized(cfg, &zq, &em));
        for p in 0..nd {
            let fd = -(gp[p] - gm[p]) / (2.0 * h);
            worst = worst.max((fd - ke[p][m]).abs() / scale_k);
        }
        let (vp, vm) = (virial(cfg, &zq, &ep), virial(cfg, &zq, &em));
        for a in 0..6 {
            let fd = (proj(&vp, a) - proj(&vm, a)) / (2.0 * h);
            worst = worst.max((fd - se[a][m]).abs() / scale_k);
        }
    }
    worst
}

/// A stored shear perpendicular to the branch `x_b - x_a`, of size `mag`.
fn tangent_shear(xa: V3, xb: V3, mag: f64, hint: V3) -> V3 {
    let l = sub(xb, xa);
    let n = scale(1.0 / dotp(l, l).sqrt(), l);
    let t = sub(hint, scale(dotp(hint, n), n));
    scale(mag / dotp(t, t).sqrt(), t)
}

/// Two unequal spheres, overlap a few 1e-3 of a radius, a large stored shear (so that the
/// force-dependent terms stand out against the finite-difference noise).
fn two(law: Law, engine: Engine) -> Config {
    let xa = [0.1, -0.2, 0.05];
    let xb = [0.1 + 0.95, -0.2 + 0.7, 0.05 + 0.3];
    let l = sub(xb, xa);
    let len = dotp(l, l).sqrt();
    let rad = vec![0.5, len + 0.004 - 0.5];
    let shear = tangent_shear(xa, xb, 2e-3, [0.3, -0.1, 0.8]);
    Config {
        x: vec![xa, xb],
        rad,
        pairs: vec![Pair { a: 0, b: 1, shear }],
        law,
        engine,
    }
}

/// Three spheres, b touching a and c (b is the second particle of one contact and the first of
/// the other), a touching c.
fn three(law: Law, engine: Engine) -> Config {
    let x = vec![[0.0, 0.0, 0.0], [0.996, 0.05, -0.02], [0.45, 0.86, 0.1]];
    let rad = vec![0.5, 0.5, 0.5];
    let mut pairs = Vec::new();
    for (a, b, hint) in [
        (0, 1, [0.0, 0.4, 1.0]),
        (1, 2, [1.0, 0.2, -0.3]),
        (0, 2, [0.5, -0.5, 0.7]),
    ] {
        let l = sub(x[b], x[a]);
        let len = dotp(l, l).sqrt();
        assert!(len < 1.0, "pair {a}-{b} overlaps");
        pairs.push(Pair {
            a,
            b,
            shear: tangent_shear(x[a], x[b], 1.5e-3, hint),
        });
    }
    Config {
        x,
        rad,
        pairs,
        law,
        engine,
    }
}

const HOOKE: Law = Law::Hooke {
    kn: 1e5,
    kt: 28571.428571428572,
};
const HERTZ: Law = Law::Hertz {
    es: 5.494505494505494e6,
    gs: 1.4792899408284023e6,
};

fn all_terms(arms: MomentArms) -> IncrementalTerms {
    IncrementalTerms {
        normal_geometric: true,
        tangential_geometric: true,
        hertz_history: true,
        arms,
    }
}

/// Rounding of the central difference: about 1e-9 of the largest entry at h = 1e-7.
const TOL: f64 = 1e-6;

fn check_each_term(cfg: &Config, arms: MomentArms, hertz: bool) {
    let all = IncrementalTerms {
        hertz_history: hertz,
        ..all_terms(arms)
    };
    let full = mismatch(cfg, &all);
    assert!(full < TOL, "all terms on: mismatch {full:e}");
    let mut off: Vec<(&str, IncrementalTerms)> = vec![
        (
            "(a) normal geometric",
            IncrementalTerms {
                normal_geometric: false,
                ..all
            },
        ),
        (
            "(b) tangential geometric",
            IncrementalTerms {
                tangential_geometric: false,
                ..all
            },
        ),
    ];
    if hertz {
        off.push((
            "(c) Hertz history",
            IncrementalTerms {
                hertz_history: false,
                ..all
            },
        ));
    }
    let other = if arms == MomentArms::Lammps {
        MomentArms::Liggghts
    } else {
        MomentArms::Lammps
    };
    off.push((
        "(d) the engine's arms",
        IncrementalTerms { arms: other, ..all },
    ));
    for (name, t) in off {
        let e = mismatch(cfg, &t);
        assert!(
            e > 100.0 * TOL.max(full),
            "{name} left out still meets the rule ({e:e}): the term is not tested"
        );
    }
}

#[test]
fn two_spheres_liggghts_hertz_every_term() {
    check_each_term(&two(HERTZ, Engine::Liggghts), MomentArms::Liggghts, true);
}

#[test]
fn two_spheres_lammps_hooke_every_term() {
    check_each_term(&two(HOOKE, Engine::Lammps), MomentArms::Lammps, false);
}

#[test]
fn three_spheres_liggghts_hertz_every_term() {
    check_each_term(&three(HERTZ, Engine::Liggghts), MomentArms::Liggghts, true);
}

#[test]
fn three_spheres_lammps_hooke_every_term() {
    check_each_term(&three(HOOKE, Engine::Lammps), MomentArms::Lammps, false);
}

#[test]
fn without_forces_the_element_is_the_symmetric_spring() {
    // No prestress: K is symmetric and K_ε = stress rowsᵀ (the energy form).
    let mut cfg = three(HOOKE, Engine::Lammps);
    for p in &mut cfg.pairs {
        p.shear = [0.0; 3];
    }
    let b = basis();
    for pr in &cfg.pairs {
        let (mut s, l) = state(&cfg, pr);
        s.normal_force = 0.0;
        let e = element(
            Dim::Three,
            true,
            &s,
            &all_terms(MomentArms::Proportional),
            l,
            &b,
            StressRate::Virial,
        );
        let top = e.k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for p in 0..12 {
            for q in 0..12 {
                assert!((e.k[p * 12 + q] - e.k[q * 12 + p]).abs() <= 1e-12 * top);
            }
            for m in 0..6 {
                assert!((e.k_strain[p * 6 + m] - e.stress_q[m * 12 + p]).abs() <= 1e-12 * top);
            }
        }
    }
}
