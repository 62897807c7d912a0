//! Seeded streams for one trial. Draws go through `rand`'s distributions
//! ([`rand::Rng::random_bool`], [`rand::distr::Uniform`]) over a ChaCha8 stream.

use rand::Rng;
use rand::distr::{Distribution, Uniform};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

/// The random stream of one trial.
pub type Stream = ChaCha8Rng;

/// SplitMix64: a strong 64-bit mix, used to derive a trial's seed.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream of trial `index` of the check with stream id `check` under
/// `seed`: the same three numbers always give the same stream, on any thread, in any
/// shard.
pub fn stream(seed: u64, check: u64, index: u64) -> Stream {
    let s = mix(mix(seed) ^ mix(check.wrapping_mul(0xD6E8_FEB8_6659_FD93)) ^ index);
    ChaCha8Rng::seed_from_u64(s)
}

/// Uniform in [lo, hi); `lo` when the range is empty or not finite (a zero bound from a
/// user's scenario must not panic).
pub fn uniform(rng: &mut Stream, lo: f64, hi: f64) -> f64 {
    Uniform::new(lo, hi).map_or(lo, |u| u.sample(rng))
}

/// Uniform in [−a, a) (0 when a ≤ 0).
pub fn symmetric(rng: &mut Stream, a: f64) -> f64 {
    uniform(rng, -a, a)
}

/// A fair coin.
pub fn coin(rng: &mut Stream) -> bool {
    rng.random_bool(0.5)
}

/// A 64-bit seed for a sub-stream (a disturbance's or a sensor's).
pub fn seed(rng: &mut Stream) -> u64 {
    rng.random()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_stay_in_range_and_empty_ranges_do_not_panic() {
        let mut r = stream(1, 2, 3);
        for _ in 0..1000 {
            let x = uniform(&mut r, -0.5, 2.0);
            assert!((-0.5..2.0).contains(&x));
        }
        assert_eq!(uniform(&mut r, 1.0, 1.0), 1.0);
        assert_eq!(symmetric(&mut r, 0.0), 0.0);
        assert_eq!(uniform(&mut r, 0.0, f64::NAN), 0.0);
    }

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u64> = (0..4).map(|_| seed(&mut stream(5, 1, 9))).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(seed(&mut stream(5, 1, 9)), seed(&mut stream(5, 1, 10)));
        assert_ne!(seed(&mut stream(5, 1, 9)), seed(&mut stream(5, 2, 9)));
        assert_ne!(seed(&mut stream(5, 1, 9)), seed(&mut stream(6, 1, 9)));
    }
}
