//! A spatial ordering of the particles: their slots sorted along a Morton (Z-order) curve of
//! the cell, so that the neighbours of a particle sit at nearby slots and the force loop reads
//! their positions from cache. The seed's random start puts particles in random order; at
//! 10^5 spheres that made a FIRE step cost 2.3 times as much per particle as at 10^4
//! (docs/generate.md, "Speed and memory").

/// Bits per axis of the Morton key: 21 × 3 fill 63 bits.
const BITS: u32 = 21;

/// Spread the low [`BITS`] bits of `v` to every third bit.
fn spread3(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// The Morton key of a point of a periodic cell of `edge` (coordinates folded into it first).
fn key(p: &[f64; 3], edge: f64, dim: usize) -> u64 {
    let scale = (1u64 << BITS) as f64;
    let mut k = 0;
    for (axis, &v) in p.iter().enumerate().take(dim) {
        let f = (v / edge).rem_euclid(1.0);
        let q = ((f * scale) as u64).min((1 << BITS) - 1);
        k |= spread3(q) << axis;
    }
    k
}

/// The slots in Morton order: `order[new] = old`. Ties (two points in one Morton box) keep
/// their old order, so the result depends on the positions alone.
pub(crate) fn morton(x: &[[f64; 3]], edge: f64, dim: usize) -> Vec<usize> {
    let mut keyed: Vec<(u64, usize)> = x
        .iter()
        .enumerate()
        .map(|(i, p)| (key(p, edge, dim), i))
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// `v` reordered as `out[new] = v[order[new]]`.
pub(crate) fn gather<T: Copy>(v: &[T], order: &[usize]) -> Vec<T> {
    order.iter().map(|&i| v[i]).collect()
}

/// `v` put back: `out[order[new]] = v[new]`.
pub(crate) fn scatter<T: Copy + Default>(v: &[T], order: &[usize]) -> Vec<T> {
    let mut out = vec![T::default(); v.len()];
    for (new, &old) in order.iter().enumerate() {
        out[old] = v[new];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The key interleaves the axes' bits: x in bits 0, 3, 6, ..., y in 1, 4, ..., z in 2, 5, ...
    #[test]
    fn key_interleaves_bits() {
        let step = 1.0 / (1u64 << BITS) as f64;
        // Box (1, 0, 0) -> 1, (0, 1, 0) -> 2, (0, 0, 1) -> 4, (3, 0, 0) -> 1 + 8.
        let at = |i: f64, j: f64, k: f64| {
            key(
                &[(i + 0.5) * step, (j + 0.5) * step, (k + 0.5) * step],
                1.0,
                3,
            )
        };
        assert_eq!(at(1.0, 0.0, 0.0), 1);
        assert_eq!(at(0.0, 1.0, 0.0), 2);
        assert_eq!(at(0.0, 0.0, 1.0), 4);
        assert_eq!(at(3.0, 0.0, 0.0), 9);
        assert_eq!(at(0.0, 3.0, 0.0), 18);
        // The largest box on every axis sets all 63 bits.
        let last = ((1u64 << BITS) - 1) as f64;
        assert_eq!(at(last, last, last), (1u64 << 63) - 1);
    }

    /// The order is a permutation; gather then scatter is the identity; points in one octant
    /// of the cell come out as one contiguous run (the curve visits octants one by one).
    #[test]
    fn morton_order_is_a_permutation_grouping_octants() {
        let n = 500;
        let x: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let t = i as f64;
                [
                    (t * 0.618).fract() * 4.0,
                    (t * 0.414).fract() * 4.0,
                    (t * 0.732).fract() * 4.0,
                ]
            })
            .collect();
        let order = morton(&x, 4.0, 3);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..n).collect::<Vec<_>>());
        let ids: Vec<usize> = (0..n).collect();
        assert_eq!(scatter(&gather(&ids, &order), &order), ids);
        let octant = |p: &[f64; 3]| (0..3).map(|k| usize::from(p[k] >= 2.0) << k).sum::<usize>();
        let octants: Vec<usize> = order.iter().map(|&i| octant(&x[i])).collect();
        assert!(
            octants.windows(2).all(|w| w[0] <= w[1]),
            "octants not contiguous"
        );
    }
}
