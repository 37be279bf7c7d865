//! The unit tests' random cases: one seeded 64-bit linear congruential generator (Knuth's
//! MMIX constants), defined once instead of once per test module. A case is replayed by its
//! seed; the draws are those every module made with its own copy before.

/// A seeded stream of pseudo-random numbers.
pub(crate) struct Lcg(u64);

impl Lcg {
    /// The stream that starts after `seed`.
    pub(crate) fn new(seed: u64) -> Lcg {
        Lcg(seed)
    }

    fn step(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0
    }

    /// Uniform in `[0, 1)`, from the top 53 bits.
    pub(crate) fn unit(&mut self) -> f64 {
        (self.step() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The top 31 bits, as an index to reduce (the low bits of an LCG are poor).
    pub(crate) fn index(&mut self) -> usize {
        (self.step() >> 33) as usize
    }
}
