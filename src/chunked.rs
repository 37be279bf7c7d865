//! Reductions over large slices on every core that give the same bits whatever the thread
//! count: the slice is cut into fixed chunks of [`CHUNK`] items, each chunk is folded in
//! order by one thread, and the chunks' results are combined in chunk order. A slice within
//! one chunk is therefore reduced exactly as a serial loop would (so results on small sets,
//! the fixtures among them, keep their bits); a longer one differs from the serial loop only
//! by the rounding of the chunk order, which is, if anything, more accurate.

use rayon::prelude::*;

/// Items per chunk: large enough that a chunk's fold outweighs its scheduling, and above
/// the contact and particle counts of the fixtures.
pub const CHUNK: usize = 1 << 16;

/// Fold each chunk of `v` with `fold` from `init()`, then combine the chunks' results in
/// order with `combine` (starting from the first chunk's; `init()` for an empty slice).
pub fn reduce<T, A, I, F, C>(v: &[T], init: I, fold: F, combine: C) -> A
where
    T: Sync,
    A: Send,
    I: Fn() -> A + Sync,
    F: Fn(A, &T) -> A + Sync,
    C: Fn(A, A) -> A,
{
    reduce_indices(v.len(), init, |a, i| fold(a, &v[i]), combine)
}

/// [`reduce`] over the indices `0..n`, for folds that read several aligned slices.
pub fn reduce_indices<A, I, F, C>(n: usize, init: I, fold: F, combine: C) -> A
where
    A: Send,
    I: Fn() -> A + Sync,
    F: Fn(A, usize) -> A + Sync,
    C: Fn(A, A) -> A,
{
    let parts: Vec<A> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).fold(init(), &fold))
        .collect();
    let mut it = parts.into_iter();
    match it.next() {
        None => init(),
        Some(first) => it.fold(first, combine),
    }
}

/// `Σ f(x)` over `v`, in chunks (see the module docs).
pub fn sum_by<T: Sync>(v: &[T], f: impl Fn(&T) -> f64 + Sync) -> f64 {
    reduce(v, || 0.0, |s, x| s + f(x), |a, b| a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Within one chunk the sum is the serial loop's, bit for bit; over many chunks it is
    /// the sum of the chunks' serial sums in order, and it agrees with the serial loop to
    /// rounding.
    #[test]
    fn chunked_sum_is_the_serial_sum_within_a_chunk_and_the_chunk_sum_beyond() {
        let v: Vec<f64> = (0..5 * CHUNK + 17)
            .map(|i| ((i as f64) * 0.618_033_988_7).sin() * 1e3 + 1.0 / (1.0 + i as f64))
            .collect();
        let small = &v[..CHUNK];
        let serial = small.iter().fold(0.0, |s, x| s + x);
        assert_eq!(sum_by(small, |x| *x).to_bits(), serial.to_bits());
        let by_chunks = v
            .chunks(CHUNK)
            .map(|c| c.iter().fold(0.0, |s, x| s + x))
            .fold(0.0, |s, x| s + x);
        assert_eq!(sum_by(&v, |x| *x).to_bits(), by_chunks.to_bits());
        let serial_all: f64 = v.iter().sum();
        assert!(
            (sum_by(&v, |x| *x) - serial_all).abs()
                <= 1e-9 * v.iter().map(|x| x.abs()).sum::<f64>()
        );
        assert_eq!(sum_by(&[] as &[f64], |x| *x), 0.0);
    }

    /// The reduction of integers and of a minimum is exact whatever the chunking.
    #[test]
    fn exact_reductions_match_the_serial_ones() {
        let v: Vec<u64> = (0..3 * CHUNK as u64 + 5).map(|i| i * i % 1013).collect();
        let (count, min) = reduce(
            &v,
            || (0usize, u64::MAX),
            |(n, m), x| (n + usize::from(*x > 500), m.min(*x)),
            |a, b| (a.0 + b.0, a.1.min(b.1)),
        );
        assert_eq!(count, v.iter().filter(|x| **x > 500).count());
        assert_eq!(min, *v.iter().min().unwrap());
    }
}
