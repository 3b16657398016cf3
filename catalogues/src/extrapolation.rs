//! Eq 5-1 of Asaki et al. (2007): the visibility amplitude of a circular Gaussian component,
//!
//! ```text
//! S(nu, B) = S0(nu) exp(-2 (pi nu B delta(nu) / c)^2)
//! ```
//!
//! with `S0` the zero-baseline flux density and `delta` the component size (rad), fitted per band
//! to the catalogue's visibility points ([`fit_band`]), and extrapolated in frequency with
//! `delta ~ nu^-alpha` and `S0 ~ nu^-beta`, `alpha` and `beta` fitted between a low (S) and a
//! high (X) reference band ([`predict`]). As in section 5.1: a source without a high-band
//! measurement gets no estimate; one without a low-band measurement only an estimate at the high
//! band's own frequencies (the window [`ExtrapolationConfig::high_band_hz`]).
//!
//! Choices where the paper is silent (each is documented on the item):
//! * the fit is least squares of `ln S` against `B^2` (exact for two points, the catalogues'
//!   case);
//! * a flux that does not fall with baseline (unresolved >= total, within the survey's noise) is
//!   a point source: `delta = 0` and `S0` the shortest-baseline flux (the total, as the paper
//!   takes it);
//! * when `alpha` cannot be fitted (a zero size in one band) it is
//!   [`ExtrapolationConfig::fallback_alpha`] (default 0: constant angular size);
//! * a prediction that uses an upper limit anywhere is flagged ([`Prediction::from_limit`]): it is
//!   then neither a measurement nor a one-sided bound.

use serde::Serialize;

use crate::SPEED_OF_LIGHT_M_S;
use crate::source::{BandFluxes, Source};

/// Eq 5-1: the visibility amplitude (Jy) of a Gaussian component of zero-baseline flux
/// `s0_jy` and size `delta_rad` at frequency `nu_hz` and projected baseline `baseline_m`.
pub fn eq_5_1_visibility_jy(s0_jy: f64, nu_hz: f64, baseline_m: f64, delta_rad: f64) -> f64 {
    let x = std::f64::consts::PI * nu_hz * baseline_m * delta_rad / SPEED_OF_LIGHT_M_S;
    s0_jy * (-2.0 * x * x).exp()
}

/// Eq 5-1 fitted to one band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GaussianFit {
    /// The band's frequency, Hz.
    pub frequency_hz: f64,
    /// Zero-baseline flux density S0, Jy.
    pub s0_jy: f64,
    /// Component size delta, rad (0 for a point source).
    pub delta_rad: f64,
    /// Some point used is an upper limit.
    pub from_limit: bool,
    /// The flux did not fall with baseline and the size was set to 0.
    pub point_source: bool,
}

/// Fit eq 5-1 to a band's visibility points: least squares of `ln S = ln S0 - k B^2` with
/// `k = 2 (pi nu delta / c)^2`, so `delta = (c / (pi nu)) sqrt(k / 2)`. Needs two points at
/// different baselines with positive flux; a fitted `k < 0` (flux rising with baseline) is
/// taken as a point source (`delta = 0`, `S0` = the shortest-baseline flux).
pub fn fit_band(band: &BandFluxes) -> Option<GaussianFit> {
    let pts: Vec<(f64, f64)> = band
        .points
        .iter()
        .map(|p| (p.baseline_m * p.baseline_m, p.flux.value_jy()))
        .collect();
    if pts.len() < 2 || pts.iter().any(|&(_, s)| !(s > 0.0 && s.is_finite())) {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1.ln()).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1.ln() - my)).sum();
    let k = -sxy / sxx;
    let from_limit = band.points.iter().any(|p| p.flux.is_upper_limit());
    let nu = band.frequency_hz;
    if k <= 0.0 {
        let shortest = band
            .points
            .iter()
            .min_by(|a, b| a.baseline_m.total_cmp(&b.baseline_m))
            .map(|p| p.flux.value_jy())?;
        return Some(GaussianFit {
            frequency_hz: nu,
            s0_jy: shortest,
            delta_rad: 0.0,
            from_limit,
            point_source: true,
        });
    }
    let s0 = (my + k * mx).exp();
    Some(GaussianFit {
        frequency_hz: nu,
        s0_jy: s0,
        delta_rad: SPEED_OF_LIGHT_M_S / (std::f64::consts::PI * nu) * (k / 2.0).sqrt(),
        from_limit,
        point_source: false,
    })
}

/// How to extrapolate (section 5.1 defaults).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExtrapolationConfig {
    /// Frequencies counted as the low reference band (S), Hz. Default 2-3 GHz.
    pub low_band_hz: std::ops::RangeInclusive<f64>,
    /// Frequencies counted as the high reference band (X), Hz. Default 7-10 GHz. A prediction
    /// at a frequency in this window needs no low-band measurement.
    pub high_band_hz: std::ops::RangeInclusive<f64>,
    /// `alpha` when it cannot be fitted (a zero size in either band). Default 0.
    pub fallback_alpha: f64,
}

impl Default for ExtrapolationConfig {
    fn default() -> Self {
        Self {
            low_band_hz: 2e9..=3e9,
            high_band_hz: 7e9..=10e9,
            fallback_alpha: 0.0,
        }
    }
}

/// A source's predicted visibility amplitude at another frequency and baseline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Prediction {
    /// Predicted correlated flux density S(nu, B) of eq 5-1, Jy.
    pub flux_jy: f64,
    /// S0 at nu, Jy.
    pub s0_jy: f64,
    /// delta at nu, rad.
    pub delta_rad: f64,
    /// `delta ~ nu^-alpha` (None when only the high band was used).
    pub alpha: Option<f64>,
    /// `S0 ~ nu^-beta` (None when only the high band was used).
    pub beta: Option<f64>,
    /// Some catalogue value used is an upper limit.
    pub from_limit: bool,
    /// The high band's fit alone (no low band; the frequency is in the high band's window).
    pub high_band_only: bool,
}

/// Eq 5-1 extrapolated to `nu_hz` and projected baseline `baseline_m`, section 5.1's way:
/// `S0(nu) = S0_X (nu/nu_X)^-beta`, `delta(nu) = delta_X (nu/nu_X)^-alpha` with
/// `beta = -ln(S0_X/S0_S)/ln(nu_X/nu_S)` and `alpha = -ln(delta_X/delta_S)/ln(nu_X/nu_S)`.
/// None if the source has no usable high-band fit, or no low-band fit and `nu_hz` is outside
/// the high band's window.
pub fn predict(
    source: &Source,
    nu_hz: f64,
    baseline_m: f64,
    cfg: &ExtrapolationConfig,
) -> Option<Prediction> {
    let high = fit_band(source.band_in(cfg.high_band_hz.clone())?)?;
    let low = source.band_in(cfg.low_band_hz.clone()).and_then(fit_band);
    match low {
        None if cfg.high_band_hz.contains(&nu_hz) => Some(Prediction {
            flux_jy: eq_5_1_visibility_jy(high.s0_jy, nu_hz, baseline_m, high.delta_rad),
            s0_jy: high.s0_jy,
            delta_rad: high.delta_rad,
            alpha: None,
            beta: None,
            from_limit: high.from_limit,
            high_band_only: true,
        }),
        None => None,
        Some(low) => {
            let lever = (high.frequency_hz / low.frequency_hz).ln();
            if lever.is_nan() || lever == 0.0 {
                return None;
            }
            let beta = -(high.s0_jy / low.s0_jy).ln() / lever;
            let alpha = if high.delta_rad > 0.0 && low.delta_rad > 0.0 {
                -(high.delta_rad / low.delta_rad).ln() / lever
            } else {
                cfg.fallback_alpha
            };
            let ratio = nu_hz / high.frequency_hz;
            let s0 = high.s0_jy * ratio.powf(-beta);
            let delta = high.delta_rad * ratio.powf(-alpha);
            let flux = eq_5_1_visibility_jy(s0, nu_hz, baseline_m, delta);
            if !flux.is_finite() {
                return None;
            }
            Some(Prediction {
                flux_jy: flux,
                s0_jy: s0,
                delta_rad: delta,
                alpha: Some(alpha),
                beta: Some(beta),
                from_limit: high.from_limit || low.from_limit,
                high_band_only: false,
            })
        }
    }
}
