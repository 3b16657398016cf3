//! Section 5.1's Monte Carlo: the probability that a target placed at random in a region of the
//! sky has at least one calibrator candidate within a given separation (table 5-1).
//!
//! Targets are uniform in solid angle over the region (RA uniform, sin(dec) uniform between
//! the region's limits). The estimate is `p = hits / N` with the binomial standard error
//! `sqrt(p (1 - p) / N)`. The random stream is ChaCha8 seeded from the seed and split into
//! fixed blocks of trials, each with its own stream, so the result does not depend on the
//! number of threads.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::sky::SkyIndex;

/// A declination band (all right ascensions) of the sky.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SkyRegion {
    /// Lower declination limit, rad.
    pub dec_min_rad: f64,
    /// Upper declination limit, rad.
    pub dec_max_rad: f64,
}

impl SkyRegion {
    /// The northern hemisphere (dec >= 0), the paper's region for table 5-1.
    pub fn northern() -> Self {
        Self::band(0.0, 90f64.to_radians())
    }

    /// The southern hemisphere.
    pub fn southern() -> Self {
        Self::band(-90f64.to_radians(), 0.0)
    }

    /// The whole sky.
    pub fn all_sky() -> Self {
        Self::band(-90f64.to_radians(), 90f64.to_radians())
    }

    /// The band between two declinations (rad), in either order.
    pub fn band(a: f64, b: f64) -> Self {
        Self {
            dec_min_rad: a.min(b),
            dec_max_rad: a.max(b),
        }
    }

    /// Solid angle, sr: `2 pi (sin dec_max - sin dec_min)`.
    pub fn solid_angle_sr(&self) -> f64 {
        std::f64::consts::TAU * (self.dec_max_rad.sin() - self.dec_min_rad.sin())
    }

    /// Whether a declination lies in the region.
    pub fn contains_dec(&self, dec: f64) -> bool {
        (self.dec_min_rad..=self.dec_max_rad).contains(&dec)
    }

    /// A direction uniform in solid angle over the region, from two uniform numbers in [0, 1).
    pub fn direction(&self, u: f64, v: f64) -> (f64, f64) {
        let (s0, s1) = (self.dec_min_rad.sin(), self.dec_max_rad.sin());
        let s = (s0 + v * (s1 - s0)).clamp(-1.0, 1.0);
        (std::f64::consts::TAU * u, s.asin())
    }
}

/// A Monte Carlo estimate of a probability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Probability {
    /// Random targets drawn.
    pub trials: u64,
    /// Targets with at least one candidate within the radius.
    pub hits: u64,
    /// hits / trials.
    pub probability: f64,
    /// Binomial standard error `sqrt(p (1 - p) / trials)`.
    pub sigma: f64,
}

/// Trials per random stream (and per unit of work).
pub const BLOCK: u64 = 4096;

/// The probability that a random target in `region` has a point of `candidates` within
/// `radius_rad`, from `trials` targets drawn with `seed`, on up to `threads` threads.
/// `progress` is called with the number of trials done after each block.
pub fn monte_carlo(
    candidates: &SkyIndex,
    region: SkyRegion,
    radius_rad: f64,
    trials: u64,
    seed: u64,
    threads: usize,
    progress: &(dyn Fn(u64) + Sync),
) -> Probability {
    let blocks = trials.div_ceil(BLOCK);
    let next = std::sync::atomic::AtomicU64::new(0);
    let threads = threads.max(1);
    let hits: u64 = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut hits = 0u64;
                    loop {
                        let b = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if b >= blocks {
                            break;
                        }
                        let mut rng = ChaCha8Rng::seed_from_u64(seed);
                        rng.set_stream(b);
                        let n = BLOCK.min(trials - b * BLOCK);
                        for _ in 0..n {
                            let (ra, dec) = region.direction(rng.random(), rng.random());
                            if candidates.any_within(ra, dec, radius_rad) {
                                hits += 1;
                            }
                        }
                        progress(n);
                    }
                    hits
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .sum()
    });
    let p = if trials == 0 {
        0.0
    } else {
        hits as f64 / trials as f64
    };
    Probability {
        trials,
        hits,
        probability: p,
        sigma: if trials == 0 {
            0.0
        } else {
            (p * (1.0 - p) / trials as f64).sqrt()
        },
    }
}
