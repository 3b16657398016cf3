//! The fit of section 4.3: image coherence against the calibrator-scan SNR of a space
//! baseline, `Q = Q0 (1 - exp(-xi SNR_c))`.
//!
//! For a fixed `xi` the best `Q0` is linear least squares, `Q0 = sum(Q f) / sum(f^2)` with
//! `f = 1 - exp(-xi SNR)`; the residual is then minimised over `log xi` by a coarse scan and
//! a golden-section refinement.

use serde::Serialize;

/// A fitted `Q0 (1 - exp(-xi SNR))`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SaturationFit {
    /// Asymptotic coherence.
    pub q0: f64,
    /// Rate, per unit SNR.
    pub xi: f64,
    /// RMS residual.
    pub rms: f64,
}

impl SaturationFit {
    /// The fitted curve at `snr`.
    pub fn at(&self, snr: f64) -> f64 {
        self.q0 * (1.0 - (-self.xi * snr).exp())
    }
}

fn q0_and_cost(points: &[(f64, f64)], xi: f64) -> (f64, f64) {
    let (mut qf, mut ff) = (0.0, 0.0);
    for &(s, q) in points {
        let f = 1.0 - (-xi * s).exp();
        qf += q * f;
        ff += f * f;
    }
    let q0 = if ff > 0.0 { qf / ff } else { 0.0 };
    let cost = points
        .iter()
        .map(|&(s, q)| (q - q0 * (1.0 - (-xi * s).exp())).powi(2))
        .sum();
    (q0, cost)
}

/// Fit (SNR, Q) points; `None` with fewer than two finite points with positive SNR.
pub fn fit_saturation(points: &[(f64, f64)]) -> Option<SaturationFit> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(s, q)| s.is_finite() && q.is_finite() && *s > 0.0)
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let (lo, hi) = (1e-3_f64.ln(), 1e3_f64.ln());
    let n = 400;
    let cost = |lx: f64| q0_and_cost(&pts, lx.exp()).1;
    let mut best = (lo, f64::INFINITY);
    for k in 0..=n {
        let lx = lo + (hi - lo) * k as f64 / n as f64;
        let c = cost(lx);
        if c < best.1 {
            best = (lx, c);
        }
    }
    let step = (hi - lo) / n as f64;
    let (mut a, mut b) = ((best.0 - step).max(lo), (best.0 + step).min(hi));
    let g = (5.0_f64.sqrt() - 1.0) / 2.0;
    for _ in 0..100 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if cost(c) < cost(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let xi = (0.5 * (a + b)).exp();
    let (q0, c) = q0_and_cost(&pts, xi);
    Some(SaturationFit {
        q0,
        xi,
        rms: (c / pts.len() as f64).sqrt(),
    })
}
