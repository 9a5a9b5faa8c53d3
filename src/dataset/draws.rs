//! A counter-based random stream for the dataset generator: value `n` of the stream keyed on
//! (dataset seed, sequence, stream) is `mix64(key + n * golden)`, with SplitMix64's mixer as
//! in [`crate::sampler`], so every draw is reproducible from its coordinates alone.

use crate::dataset::spec::Interval;
use crate::sampler::mix64;

/// A counter-based random stream: value `n` is `mix64(key + n * golden)`, the key mixing
/// (dataset seed, sequence, stream) with SplitMix64 as [`crate::sampler`] does.
#[derive(Clone, Debug)]
pub struct Draws {
    key: u64,
    n: u64,
}

impl Draws {
    /// The stream `stream` of sequence `sequence` under `seed`.
    pub fn new(seed: u64, sequence: u32, stream: u64) -> Self {
        let key = mix64(mix64(mix64(seed ^ 0x5851_f42d_4c95_7f2d) ^ sequence as u64) ^ stream);
        Self { key, n: 0 }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let h = mix64(self.key.wrapping_add(self.n.wrapping_mul(0x9e37_79b9_7f4a_7c15)));
        self.n += 1;
        h
    }

    /// Uniform in [0, 1) (53 bits).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[r.lo, r.hi]`.
    pub fn range(&mut self, r: Interval) -> f64 {
        r.lo + (r.hi - r.lo) * self.uniform()
    }

    /// Uniform in `[lo, hi]`.
    pub fn between(&mut self, lo: f64, hi: f64) -> f64 {
        self.range(Interval::new(lo, hi))
    }

    /// A uniform integer in `[lo, hi]`.
    pub fn int(&mut self, lo: u32, hi: u32) -> u32 {
        let span = (hi - lo) as u64 + 1;
        lo + (self.next_u64() % span) as u32
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }

    /// A uniform index into a non-empty slice of length `n`.
    pub fn index(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// An index drawn with probabilities proportional to `weights` (non-empty, sum > 0).
    pub fn weighted(&mut self, weights: &[f64]) -> usize {
        let total: f64 = weights.iter().sum();
        let mut x = self.uniform() * total;
        for (i, w) in weights.iter().enumerate() {
            if x < *w {
                return i;
            }
            x -= w;
        }
        weights.len() - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_uniform_and_keyed() {
        let mut a = Draws::new(1, 2, 3);
        let mut b = Draws::new(1, 2, 3);
        let mut c = Draws::new(1, 3, 3);
        assert_eq!(a.next_u64(), b.next_u64());
        assert_ne!(a.next_u64(), c.next_u64());
        // Mean of n uniforms: standard error sqrt(1/12/n), 4 sigma.
        let n = 100_000;
        let mean = (0..n).map(|_| a.uniform()).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 4.0 * (1.0 / 12.0 / n as f64).sqrt(), "{mean}");
        assert!((0..1000).all(|_| (3..=5).contains(&a.int(3, 5))));
    }
}
