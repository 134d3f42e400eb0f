//! Poisson arrivals: exponential gaps drawn from a seeded stream, counted per car step.

use rand_core::Rng;

use sotl_grid::seed::{Pcg64Mcg, mix64};

/// A Poisson process of `rate_per_h` events per hour on its own generator.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PoissonArrivals {
    rng: Pcg64Mcg,
    /// Events per second (bit pattern of an `f64`, so the process is `Eq`).
    rate_per_s: u64,
    /// Time of the next event in seconds (bit pattern of an `f64`).
    next: u64,
}

impl PoissonArrivals {
    /// The process of `rate_per_h` (finite, ≥ 0) for stream `stream` of the run seeded `seed`.
    #[must_use]
    pub fn new(rate_per_h: f64, seed: u64, stream: u64) -> PoissonArrivals {
        let hi = mix64(seed ^ mix64(0x5EED_0000 ^ stream));
        let lo = mix64(hi ^ stream.wrapping_mul(0xD6E8_FEB8_6659_FD93));
        let rng = Pcg64Mcg::new((u128::from(hi) << 64) | u128::from(lo));
        let rate = rate_per_h / 3600.0;
        let mut p = PoissonArrivals { rng, rate_per_s: rate.to_bits(), next: 0 };
        p.next = p.gap().to_bits();
        p
    }

    fn gap(&mut self) -> f64 {
        let rate = f64::from_bits(self.rate_per_s);
        if rate <= 0.0 {
            return f64::INFINITY;
        }
        // A uniform draw in (0, 1): 53 random bits, offset by half a step from 0.
        let u = ((self.rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64);
        -u.ln() / rate
    }

    /// Events in the second `[second, second + 1)`.
    pub fn count_in_second(&mut self, second: u64) -> u32 {
        let end = (second + 1) as f64;
        let mut n = 0;
        while f64::from_bits(self.next) < end {
            n += 1;
            let next = f64::from_bits(self.next) + self.gap();
            self.next = next.to_bits();
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_count_matches_the_rate_and_a_seed_repeats() {
        let mut p = PoissonArrivals::new(720.0, 7, 3);
        let counts: Vec<u32> = (0..36_000).map(|s| p.count_in_second(s)).collect();
        let total: u32 = counts.iter().sum();
        // 720/h over 10 h: 7200 expected, σ ≈ 85.
        assert!((6900..7500).contains(&total), "{total}");
        let mut again = PoissonArrivals::new(720.0, 7, 3);
        assert!(counts.iter().enumerate().all(|(s, &c)| again.count_in_second(s as u64) == c));
    }

    #[test]
    fn a_zero_rate_never_arrives() {
        let mut p = PoissonArrivals::new(0.0, 1, 0);
        assert_eq!((0..1000).map(|s| p.count_in_second(s)).sum::<u32>(), 0);
    }
}
