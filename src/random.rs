//! camsim's one random-number generator: a counter-based stream whose `n`-th value is
//! `mix64(key + n * φ)` (φ = 2^64 / golden ratio), with SplitMix64's output mixer (Steele,
//! Lea and Flood, "Fast Splittable Pseudorandom Number Generators", OOPSLA 2014), which passes
//! BigCrush on counters. Every value is a pure function of (key, counter): no state is shared
//! between threads, so every output is bit-identical for any thread count, tile order or
//! shard split.
//!
//! The key names what the numbers are for, from the coordinates of the work item:
//! - [`RandomStream::pixel`]: (scene seed, pixel, sample), the counter being the sample's
//!   dimension (the path tracer's and the truth pass's samples);
//! - [`RandomStream::sensor`]: (seed, frame, pixel, stage) of the sensor noise;
//! - [`RandomStream::dataset`]: (dataset seed, sequence, stream) of the dataset draws;
//! - [`RandomStream::seeded`]: a plain seed (RANSAC samples, synthetic test data); its
//!   sequence equals the classic sequential SplitMix64 generator started at that seed.
//!
//! The keyed constructors keep the key derivations the generators they replaced used (issue
//! 13), so no render, dataset or noise output changed when they were merged.

use glam::Vec2;

/// 2^64 / φ, SplitMix64's increment.
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64's output function: a bijective 64-bit mixer (a good 64-bit hash).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// One step of sequential SplitMix64 as a hash: `mix64(x + GOLDEN)`, for chains of hashes
/// (`h = splitmix64(h)`) where a stream's counter is not at hand.
#[inline]
pub fn splitmix64(x: u64) -> u64 {
    mix64(x.wrapping_add(GOLDEN))
}

/// A counter-based random stream: value `n` is `mix64(key + n * GOLDEN)`. Copying a stream
/// copies its position.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RandomStream {
    key: u64,
    counter: u64,
}

impl RandomStream {
    /// The stream with this raw key, at counter 0.
    #[inline]
    pub fn from_key(key: u64) -> Self {
        Self { key, counter: 0 }
    }

    /// The stream of a plain seed: the same numbers as sequential SplitMix64 seeded with
    /// `seed` (whose `n`-th output is `mix64(seed + (n + 1) * GOLDEN)`).
    #[inline]
    pub fn seeded(seed: u64) -> Self {
        Self::from_key(seed.wrapping_add(GOLDEN))
    }

    /// The stream of sample `sample` of pixel `pixel` (row-major index) under the scene's
    /// `seed`; the counter is the sample's dimension (see [`RandomStream::set_counter`]).
    #[inline]
    pub fn pixel(seed: u64, pixel: u32, sample: u32) -> Self {
        Self::from_key(mix64(
            mix64(seed ^ 0x6a09_e667_f3bc_c909) ^ ((pixel as u64) << 32 | sample as u64),
        ))
    }

    /// The stream of (`a`, `b`, `c`, `stage`), used by the sensor as (seed, frame, pixel,
    /// noise stage).
    #[inline]
    pub fn sensor(a: u64, b: u64, c: u64, stage: u64) -> Self {
        let k = mix64(mix64(mix64(a ^ 0x243f_6a88_85a3_08d3).wrapping_add(b)).wrapping_add(c));
        Self::from_key(mix64(k ^ stage.wrapping_add(1).wrapping_mul(0xd1b5_4a32_d192_ed03)))
    }

    /// The stream `stream` of sequence `sequence` of a dataset with seed `seed`.
    pub fn dataset(seed: u64, sequence: u32, stream: u64) -> Self {
        Self::from_key(mix64(
            mix64(mix64(seed ^ 0x5851_f42d_4c95_7f2d) ^ sequence as u64) ^ stream,
        ))
    }

    /// Moves to counter `n`, e.g. so that each path bounce uses a fixed block of dimensions.
    #[inline]
    pub fn set_counter(&mut self, n: u64) {
        self.counter = n;
    }

    /// The counter of the next value.
    #[inline]
    pub fn counter(&self) -> u64 {
        self.counter
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let h = mix64(self.key.wrapping_add(self.counter.wrapping_mul(GOLDEN)));
        self.counter += 1;
        h
    }

    /// Uniform in `[0, 1)` with 24 bits (every value exactly representable in f32).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }

    /// Two uniform numbers in `[0, 1)` (24 bits each), x drawn first.
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let x = self.next_f32();
        Vec2::new(x, self.next_f32())
    }

    /// Uniform in `[0, 1)` with 53 bits.
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi]` (53 bits; `lo + (hi - lo) u`).
    #[inline]
    pub fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// True with probability `p`.
    #[inline]
    pub fn chance(&mut self, p: f64) -> bool {
        self.next_f64() < p
    }

    /// Uniform integer in `0..n` by Lemire's multiply-shift (bias below `n / 2^64`); 0 for
    /// `n = 0`.
    #[inline]
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() as u128 * n as u128) >> 64) as usize
    }

    /// Uniform integer in `0..n` by the remainder `bits mod n` (bias below `n / 2^64`), as the
    /// dataset generator draws; panics for `n = 0`.
    #[inline]
    pub fn index(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// Uniform integer in `[lo, hi]` by the remainder, as [`RandomStream::index`].
    #[inline]
    pub fn int(&mut self, lo: u32, hi: u32) -> u32 {
        let span = (hi - lo) as u64 + 1;
        lo + (self.next_u64() % span) as u32
    }

    /// An index drawn with probabilities proportional to `weights` (non-empty, sum > 0).
    pub fn weighted(&mut self, weights: &[f64]) -> usize {
        let total: f64 = weights.iter().sum();
        let mut x = self.next_f64() * total;
        for (i, w) in weights.iter().enumerate() {
            if x < *w {
                return i;
            }
            x -= w;
        }
        weights.len() - 1
    }

    /// A standard normal number by Box-Muller from two 53-bit uniforms (`u1` in (0, 1]).
    #[inline]
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
#[path = "random_tests.rs"]
mod tests;
