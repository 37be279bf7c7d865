//! A flat wall contact carrying a tangential force has no geometric stiffness from it: the
//! engine's history update (LAMMPS `fix wall/gran hooke/history`: the shear displacement grows
//! by the contact point's tangential displacement, then is projected onto the plane normal
//! to the centre-to-wall vector, which on a plane never turns) changes the force by exactly
//! `-K (u + n × φ)`, the wall spring's own block, with the prestress (normal and tangential
//! force) present. Checked by a finite difference of that update rule for one sphere
//! pressing a plane.

use granmod::estimate::network::walled::WallSpring;
use granmod::wall::{WallSpec, build_walls, wall_contacts};
use granmod::{Cell, Dim, Packing};

const KN: f64 = 1e5;
const KT: f64 = 28571.428571428572;

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The wall's force on the sphere after one engine step that moves the centre from `x0` to
/// `x0 + u`, with the shear history `xi0` before it: the normal force from the new overlap, the
/// tangential from the updated, projected history.
fn engine_force(x0: [f64; 3], u: [f64; 3], xi0: [f64; 3], r: f64, plane_z: f64) -> [f64; 3] {
    let x = [x0[0] + u[0], x0[1] + u[1], x0[2] + u[2]];
    // Centre-to-wall vector's direction (the wall below the sphere): dx = x - x_wall.
    let dx = [0.0, 0.0, x[2] - plane_z];
    let rr = dx[2].abs();
    let n = dx.map(|v| v / rr);
    let delta = r - rr;
    // The contact point's displacement, tangential part: u - (u·n) n (no spin here).
    let un = dot(u, n);
    let vt = sub(u, n.map(|v| v * un));
    let mut xi = [xi0[0] + vt[0], xi0[1] + vt[1], xi0[2] + vt[2]];
    // LAMMPS: rsht = shear·dx / rsq; shear -= rsht dx.
    let rsht = dot(xi, dx) / (rr * rr);
    xi = sub(xi, dx.map(|v| v * rsht));
    [0, 1, 2].map(|i| KN * delta * n[i] - KT * xi[i])
}

#[test]
fn a_plane_contact_s_tangential_prestress_adds_no_stiffness() {
    let cell = Cell::orthogonal([0.0; 3], [3.0, 3.0, 3.0], [true, true, false], Dim::Three);
    let (r, x0) = (0.5, [1.0, 1.0, 0.499]);
    let p = Packing::new(cell, vec![x0], vec![r]);
    let walls = build_walls(
        &p,
        [true, true, false],
        &[WallSpec::plane([0.0; 3], [0.0, 0.0, 1.0])],
    )
    .unwrap();
    let c = wall_contacts(&p, &walls, 0.0).unwrap();
    assert_eq!(c.len(), 1);
    assert_eq!(c[0].turn, None, "a plane's normal does not turn");
    // The stage's spring for this contact with prestress on: no geometric part on a plane.
    let spring = WallSpring {
        particle: 0,
        normal: c[0].normal,
        kn: KN,
        kt: KT,
        wall: 0,
        geometric: c[0].turn.map(|t| t.matrix(c[0].normal)),
    };
    let block = spring.translation_block();
    // A tangential force of 0.4 of the normal one, in a general direction.
    let f_n = KN * c[0].overlap;
    let xi0 = [-0.4 * f_n / KT * 0.6, -0.4 * f_n / KT * 0.8, 0.0];
    let h = 1e-7;
    for j in 0..3 {
        let mut u = [0.0; 3];
        u[j] = h;
        let fp = engine_force(x0, u, xi0, r, 0.0);
        u[j] = -h;
        let fm = engine_force(x0, u, xi0, r, 0.0);
        for i in 0..3 {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            assert!(
                (fd + block[i][j]).abs() < 1e-6 * KN,
                "dF_{i}/du_{j}: engine {fd}, granmod {}",
                -block[i][j]
            );
        }
    }
    // The force itself carries the prestress the test claims.
    let f0 = engine_force(x0, [0.0; 3], xi0, r, 0.0);
    assert!((f0[0].hypot(f0[1]) - 0.4 * f_n).abs() < 1e-9 * f_n && f0[2] > 0.0);
}
