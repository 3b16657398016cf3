//! What a catalogue holds: sources with positions and per-band visibility points.

use serde::Serialize;

/// A flux density from a catalogue, Jy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Flux {
    /// A measured value, Jy.
    Measured(f64),
    /// An upper limit, Jy (RFC: a negative number; VLBA list: `<x`).
    UpperLimit(f64),
}

impl Flux {
    /// The number, Jy (the limit for an upper limit).
    pub fn value_jy(self) -> f64 {
        match self {
            Flux::Measured(v) | Flux::UpperLimit(v) => v,
        }
    }

    /// Whether this is an upper limit.
    pub fn is_upper_limit(self) -> bool {
        matches!(self, Flux::UpperLimit(_))
    }
}

/// One visibility amplitude: the correlated flux density at a projected baseline length
/// (eq 5-1's `S(nu, B)` at one `B`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct VisibilityPoint {
    /// Projected baseline length B, m (0 for a total, i.e. integrated map, flux density).
    pub baseline_m: f64,
    /// The flux density.
    pub flux: Flux,
}

/// The measurements of one source in one band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandFluxes {
    /// Frequency of the band as the catalogue states it, Hz.
    pub frequency_hz: f64,
    /// Visibility points, shortest baseline first; missing values are absent.
    pub points: Vec<VisibilityPoint>,
}

/// One catalogue source.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Source {
    /// The J2000 name (the first name the catalogue gives when it has no J2000 name).
    pub name: String,
    /// The other names (B1950, ICRF, ...), as given.
    pub aliases: Vec<String>,
    /// Right ascension (J2000), rad.
    pub ra_rad: f64,
    /// Declination (J2000), rad.
    pub dec_rad: f64,
    /// Right-ascension error as the file gives it, mas (RFC: without the cos(dec) factor).
    pub ra_error_mas: Option<f64>,
    /// Declination error, mas.
    pub dec_error_mas: Option<f64>,
    /// The measured bands, in the catalogue's order.
    pub bands: Vec<BandFluxes>,
    /// Line of the file where the source's record starts (1-based).
    pub line: usize,
}

impl Source {
    /// The first band whose frequency lies in `range_hz`, if any.
    pub fn band_in(&self, range_hz: std::ops::RangeInclusive<f64>) -> Option<&BandFluxes> {
        self.bands
            .iter()
            .find(|b| range_hz.contains(&b.frequency_hz) && !b.points.is_empty())
    }
}

/// A line (or record) that was skipped on request, with the reason.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SkippedLine {
    /// Line number, 1-based.
    pub line: usize,
    /// What was wrong with it.
    pub message: String,
}

/// A catalogue read from a file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Catalogue {
    /// The file (or built-in name) it came from.
    pub file: String,
    /// The sources, in the file's order.
    pub sources: Vec<Source>,
    /// Bad lines skipped because [`crate::ReadOptions::skip_bad_lines`] was set.
    pub skipped: Vec<SkippedLine>,
}
