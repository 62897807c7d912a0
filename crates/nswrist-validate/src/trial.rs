//! Seeded streams and random draws for one trial.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// SplitMix64: a strong 64-bit mix, used to derive a trial's seed.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream of trial `index` of check `check` under `seed`: the same three
/// numbers always give the same stream, on any thread, in any shard.
pub fn stream(seed: u64, check: u64, index: u64) -> Draw {
    let s = mix(mix(seed) ^ mix(check.wrapping_mul(0xD6E8_FEB8_6659_FD93)) ^ index);
    Draw(ChaCha8Rng::seed_from_u64(s))
}

/// Uniform draws from one trial's stream.
#[derive(Debug)]
pub struct Draw(ChaCha8Rng);

impl Draw {
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in [−a, a).
    pub fn symmetric(&mut self, a: f64) -> f64 {
        self.uniform(-a, a)
    }

    /// A raw 64-bit word (for seeds of sub-streams).
    pub fn word(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}
