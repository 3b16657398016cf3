//! Seekable Gaussian thermal noise: one random stream per baseline, positioned by time, so
//! that a fringe's noise depends only on (seed, baseline, second) and never on which other
//! fringes were formed before it (docs/ARCHITECTURE.md, "Determinism and seeding").

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use recordings::seeds::{component, derive_seed};

/// The noise stream of one baseline.
pub struct BaselineNoise {
    rng: ChaCha8Rng,
    words_per_second: u128,
}

impl BaselineNoise {
    /// The stream of baseline `(i, j)` under master seed `seed`, for `channels` channels.
    pub fn new(seed: u64, i: u16, j: u16, channels: usize) -> Self {
        let rng = ChaCha8Rng::seed_from_u64(derive_seed(
            seed,
            component::THERMAL_NOISE,
            &[u64::from(i), u64::from(j)],
        ));
        // Each channel consumes exactly two u64 (four 32-bit words): one Box-Muller pair.
        BaselineNoise {
            rng,
            words_per_second: 4 * channels as u128,
        }
    }

    /// Fill `out` with independent N(0, sigma^2) real and imaginary parts for second `t_s`.
    pub fn fill(&mut self, t_s: u32, sigma: f64, out: &mut [recordings::Complex]) {
        // Seeking refills the generator's buffer; a baseline seen in consecutive seconds is
        // already there (the stream is the same either way).
        let pos = u128::from(t_s) * self.words_per_second;
        if self.rng.get_word_pos() != pos {
            self.rng.set_word_pos(pos);
        }
        for z in out.iter_mut() {
            let (a, b) = box_muller(self.rng.next_u64(), self.rng.next_u64());
            *z += recordings::Complex::new(sigma * a, sigma * b);
        }
    }
}

/// Two independent standard normal deviates from two uniform 64-bit words (Box & Muller
/// 1958). Used instead of a rejection sampler because it consumes a fixed number of words,
/// which keeps the stream seekable.
fn box_muller(a: u64, b: u64) -> (f64, f64) {
    // Uniform in (0, 1]: never zero, so the logarithm is finite.
    let u1 = ((a >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64);
    let u2 = (b >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    (r * c, r * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_standard_normal_and_seekable() {
        let mut n = BaselineNoise::new(7, 0, 1, 4);
        let mut sum = 0.0;
        let mut sum2 = 0.0;
        let mut sum4 = 0.0;
        let count = 200_000;
        for t in 0..count / 8 {
            let mut z = [recordings::Complex::new(0.0, 0.0); 4];
            n.fill(t, 1.0, &mut z);
            for c in z {
                for x in [c.re, c.im] {
                    sum += x;
                    sum2 += x * x;
                    sum4 += x.powi(4);
                }
            }
        }
        let c = f64::from(count);
        // Mean 0 +- 5/sqrt(N), variance 1 +- 5 sqrt(2/N), kurtosis 3 +- 5 sqrt(96/N).
        assert!((sum / c).abs() < 5.0 / c.sqrt());
        assert!((sum2 / c - 1.0).abs() < 5.0 * (2.0 / c).sqrt());
        assert!((sum4 / c - 3.0).abs() < 5.0 * (96.0 / c).sqrt());
        // Seeking: second 10 drawn directly equals second 10 drawn after others.
        let mut a = [recordings::Complex::new(0.0, 0.0); 4];
        let mut b = [recordings::Complex::new(0.0, 0.0); 4];
        BaselineNoise::new(7, 0, 1, 4).fill(10, 1.0, &mut a);
        let mut m = BaselineNoise::new(7, 0, 1, 4);
        m.fill(3, 1.0, &mut [recordings::Complex::new(0.0, 0.0); 4]);
        m.fill(10, 1.0, &mut b);
        assert_eq!(a, b);
    }
}
