//! The project's pinned random number generator and its sampling routines.
//!
//! Generator: ChaCha8 (`rand_chacha` 0.10, pinned in Cargo.lock), seeded with
//! `seed_from_u64` (PCG32 expansion of the 64-bit seed, as `rand_core` 0.10 defines it).
//! The samplers below are written here, not taken from `rand_distr`, because that
//! crate's floating-point algorithms may change between minor versions: these are
//! fixed, and use `libm` so they give the same bits on every platform.

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng as _, SeedableRng};

/// The seeded generator.
#[derive(Clone, Debug)]
pub struct Rng(ChaCha8Rng);

impl Rng {
    /// A generator from a 64-bit seed.
    pub fn new(seed: u64) -> Self {
        Rng(ChaCha8Rng::seed_from_u64(seed))
    }

    /// Next raw 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in `[0, 1)`: the top 53 bits of a `u64` times 2⁻⁵³.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal by the Box-Muller transform (one of the pair is used, so each
    /// call consumes exactly two uniforms).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * std::f64::consts::PI * u2)
    }

    /// Normal with `mean` and standard deviation `sd`, truncated below `lo` by
    /// rejection (as Itasca's FishTank draws bond strengths).
    pub fn truncated_normal(&mut self, mean: f64, sd: f64, lo: f64) -> f64 {
        if sd == 0.0 {
            return mean.max(lo);
        }
        loop {
            let x = mean + sd * self.normal();
            if x >= lo {
                return x;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_and_normal_moments() {
        // 10^5 samples: the standard error of a mean is 1/sqrt(12e5) ~ 9e-4 (uniform)
        // and 3e-3 (normal); 5 standard errors is a test that fails only if broken.
        let mut r = Rng::new(7);
        let n = 100_000;
        let (mut su, mut sn, mut sn2) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            su += r.uniform();
            let z = r.normal();
            sn += z;
            sn2 += z * z;
        }
        let n = n as f64;
        assert!((su / n - 0.5).abs() < 5.0 * 9.2e-4);
        assert!((sn / n).abs() < 5.0 * 3.2e-3);
        assert!((sn2 / n - 1.0).abs() < 5.0 * 4.5e-3);
    }

    #[test]
    fn truncated_normal_respects_bound() {
        let mut r = Rng::new(1);
        for _ in 0..1000 {
            assert!(r.truncated_normal(1.0, 2.0, 0.0) >= 0.0);
        }
    }
}
