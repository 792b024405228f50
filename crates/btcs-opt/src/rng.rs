//! The optimisers' random generator: xoshiro256** (Blackman & Vigna 2018) seeded through
//! SplitMix64, from `rand_xoshiro`. Its whole state is four words, so an optimiser's state —
//! generator included — serialises (`{"s": [...]}`) and a resumed run continues bit for bit.

use rand_xoshiro::Xoshiro256StarStar;
use rand_xoshiro::rand_core::{Rng as _, SeedableRng};
use serde::{Deserialize, Serialize};

/// xoshiro256** with its state, and the two draws the optimisers make.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Rng(Xoshiro256StarStar);

impl Rng {
    /// A generator from a seed (any seed, 0 included, gives a full-period state).
    pub fn seeded(seed: u64) -> Self {
        Self(Xoshiro256StarStar::seed_from_u64(seed))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform integer in [0, n) (n > 0), by rejection (no modulo bias).
    pub fn below(&mut self, n: usize) -> usize {
        let n = n as u64;
        let zone = u64::MAX - u64::MAX % n;
        loop {
            let x = self.next_u64();
            if x < zone {
                return (x % n) as usize;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream_and_uniform_moments() {
        let (mut a, mut b) = (Rng::seeded(7), Rng::seeded(7));
        assert!((0..100).all(|_| a.next_u64() == b.next_u64()));
        let mut r = Rng::seeded(1);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| r.uniform()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005 && (var - 1.0 / 12.0).abs() < 0.002, "{mean} {var}");
        assert!((0..1000).all(|_| r.below(7) < 7));
    }

    #[test]
    fn the_stream_and_the_checkpoint_form_are_those_of_the_earlier_hand_written_generator() {
        // Seed 7 through SplitMix64 (its reference recurrence, computed by hand in Python)
        // and the first xoshiro256** output: checkpoints written before the switch to
        // rand_xoshiro resume bit for bit.
        let mut r = Rng::seeded(7);
        let json = serde_json::to_string(&r).unwrap();
        assert_eq!(
            json,
            r#"{"s":[7191089600892374487,309689372594955804,16616101746815609346,10753165928301472203]}"#
        );
        assert_eq!(r.next_u64(), 12923355070828475994);
        let back: Rng = serde_json::from_str(&json).unwrap();
        assert_eq!(back, Rng::seeded(7));
    }
}
