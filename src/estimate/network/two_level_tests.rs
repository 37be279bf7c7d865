//! Checks of the two-level preconditioner's parts on the frictional fixture: the prolongator
//! holds every aggregate's rigid-body motions exactly, and the preconditioner is symmetric
//! positive definite.

use super::super::super::FrameView;
use super::super::aggregates::Aggregates;
use super::super::block_jacobi::BlockJacobi;
use super::super::element::{Layout, basis_tensors};
use super::super::prolongator::Prolongator;
use super::super::stream::Elements;
use super::{CAP, PASSES, TwoLevel, active_particles};
use crate::cell::CellGeometry;
use crate::contact::{DetectOptions, detect};
use crate::io::{FrameSelection, ReadOptions, read_packing};
use crate::packing::Packing;

fn fixture() -> (Packing, crate::contact::Contacts) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/lmp_hooke_history/packing.dump.gz");
    let p = read_packing(&path, FrameSelection::Last, &ReadOptions::default()).expect("fixture");
    let c = detect(&p, &DetectOptions::default()).expect("contacts");
    (p, c)
}

/// A deterministic stream in [-0.5, 0.5).
fn stream(seed: u64) -> impl FnMut() -> f64 {
    let mut rng = crate::test_rng::Lcg::new(seed);
    move || rng.unit() - 0.5
}

struct Case {
    p: Packing,
    c: crate::contact::Contacts,
    kn: Vec<f64>,
    ks: Vec<f64>,
    local: Vec<f64>,
}

impl Case {
    fn new() -> Case {
        let (p, c) = fixture();
        let nc = c.list.len();
        Case {
            kn: vec![1e5; nc],
            ks: vec![1e5 * 2.0 / 7.0; nc],
            local: vec![1.0; p.len()],
            p,
            c,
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
            local_volume: &self.local,
        }
    }
}

/// Rows with stiffness on their diagonal.
fn free_rows(elems: &Elements) -> (Vec<bool>, Vec<f64>) {
    let setup = elems.setup();
    let top = setup.diag.iter().copied().fold(0.0, f64::max);
    (
        setup.diag.iter().map(|d| *d > 1e-12 * top).collect(),
        setup.blocks,
    )
}

/// `P Pᵀ v = v` for a rigid motion `v` of one aggregate (translation plus rotation about an
/// arbitrary point, spins `r ω`), with the members' positions from the packing's minimum
/// images (not the contacts the prolongator walks).
#[test]
fn the_prolongator_reproduces_each_aggregates_rigid_motions() {
    let case = Case::new();
    let net = case.net();
    let lay = Layout::new(net.dim, true);
    let basis = basis_tensors(net.dim);
    let elems = Elements {
        net: &net,
        radii: &case.p.radii,
        lay,
        basis: &basis,
        prestress: None,
    };
    let (free, _) = free_rows(&elems);
    let active = active_particles(&free, &lay, net.n_particles);
    let edges = net.contacts.iter().map(|c| (c.a(), c.b()));
    let agg = Aggregates::new(net.n_particles, edges, &active, PASSES, CAP);
    let geo = CellGeometry::new(&case.p.cell).expect("cell");
    let (per, m) = (lay.per, 1);
    let members: Vec<Vec<u32>> = (0..agg.len()).map(|a| agg.members(a).to_vec()).collect();
    let prol = Prolongator::new(&net, &case.p.radii, &lay, &free, agg);
    let mut rnd = stream(5);
    let mut worst: f64 = 0.0;
    let width = case
        .p
        .cell
        .widths()
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    let mut skipped = 0;
    for mem in &members {
        let x0 = case.p.positions[mem[0] as usize];
        let t = [rnd(), rnd(), rnd()];
        let w = [rnd(), rnd(), rnd()];
        let o = [rnd(), rnd(), rnd()];
        let rel: Vec<[f64; 3]> = mem
            .iter()
            .map(|&q| {
                geo.minimum_image(std::array::from_fn(|i| {
                    case.p.positions[q as usize][i] - x0[i]
                }))
            })
            .collect();
        // The minimum image is the member's place only inside half the cell (orthogonal cell).
        let span = rel.iter().flatten().map(|x| x.abs()).fold(0.0, f64::max);
        if span > 0.49 * width {
            skipped += 1;
            continue;
        }
        let mut v = vec![0.0; net.n_particles * per];
        for (&q, d) in mem.iter().zip(&rel) {
            let q = q as usize;
            let x: [f64; 3] = std::array::from_fn(|i| d[i] - o[i]);
            let wx = [
                w[1] * x[2] - w[2] * x[1],
                w[2] * x[0] - w[0] * x[2],
                w[0] * x[1] - w[1] * x[0],
            ];
            for i in 0..3 {
                v[q * per + i] = t[i] + wx[i];
                v[q * per + 3 + i] = case.p.radii[q] * w[i];
            }
        }
        for (g, f) in free.iter().enumerate() {
            if !f {
                v[g] = 0.0;
            }
        }
        let mut rc = vec![0.0; prol.aggregates() * prol.k * m];
        prol.restrict(&v, &mut rc, m);
        let mut back = vec![0.0; v.len()];
        prol.prolong_add(&rc, &mut back, m);
        let scale = v.iter().map(|x| x.abs()).fold(0.0, f64::max);
        let err = v
            .iter()
            .zip(&back)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        worst = worst.max(err / scale);
    }
    assert!(
        members.len() > 10 && skipped * 5 < members.len(),
        "{} aggregates, {skipped} too wide to test",
        members.len()
    );
    assert!(
        worst < 1e-12,
        "P Pᵀ v differs from the rigid motion v by {worst:e}"
    );
}

/// `xᵀ M y = yᵀ M x` and `xᵀ M x > 0` for random `x`, `y` on the solved rows.
#[test]
fn the_preconditioner_is_symmetric_positive_definite() {
    let case = Case::new();
    let net = case.net();
    let lay = Layout::new(net.dim, true);
    let basis = basis_tensors(net.dim);
    let elems = Elements {
        net: &net,
        radii: &case.p.radii,
        lay,
        basis: &basis,
        prestress: None,
    };
    let (free, blocks) = free_rows(&elems);
    let m = lay.m;
    let jacobi = BlockJacobi::new(&blocks, &free, lay.per, m);
    let two = TwoLevel::new(&elems, &free, jacobi).expect("two-level");
    let mut rnd = stream(9);
    let mut draw = || -> Vec<f64> {
        (0..free.len() * m)
            .map(|i| if free[i / m] { rnd() } else { 0.0 })
            .collect()
    };
    let (x, y) = (draw(), draw());
    let (mut mx, mut my) = (vec![0.0; x.len()], vec![0.0; x.len()]);
    two.apply(&x, &mut mx);
    two.apply(&y, &mut my);
    for b in 0..m {
        let col = |u: &[f64], v: &[f64]| {
            (0..free.len())
                .map(|g| u[g * m + b] * v[g * m + b])
                .sum::<f64>()
        };
        let (xmy, ymx, xmx) = (col(&x, &my), col(&y, &mx), col(&x, &mx));
        let scale = col(&x, &x).sqrt() * col(&mx, &mx).sqrt();
        assert!(
            (xmy - ymx).abs() <= 1e-12 * scale,
            "column {b}: {xmy} vs {ymx}"
        );
        assert!(
            xmx > 1e-6 * scale,
            "column {b}: xᵀ M x = {xmx:e}, scale {scale:e}"
        );
    }
}
