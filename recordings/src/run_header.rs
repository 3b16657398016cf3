//! The run header: everything needed to interpret (and re-run) the streams of one run.

use serde::{Deserialize, Serialize};

/// Ground or orbiting antenna.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StationKind {
    /// A terrestrial radio telescope (TRT).
    Ground,
    /// A satellite radio telescope (SRT).
    Space,
}

/// One station of the array, in stream index order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StationInfo {
    /// Short code, e.g. `KP` or `VSOP2`.
    pub code: String,
    /// Ground or space.
    pub kind: StationKind,
    /// Zenith SEFD (ground) or SEFD (space), Jy.
    pub sefd_zenith_jy: f64,
}

/// One source of the observation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SourceInfo {
    /// Name used in reports.
    pub name: String,
    /// True right ascension (ICRS), radians; the correlator's phase centre.
    pub ra_rad: f64,
    /// True declination (ICRS), radians.
    pub dec_rad: f64,
    /// Total flux density of the model, Jy.
    pub flux_jy: f64,
}

/// One random draw of a per-pass ("type T" / "type S" of table 4-1) error, logged so that a
/// recording says what the simulation drew.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StaticDraw {
    /// Station code, or `"*"` for a draw shared by the whole array (type S).
    pub station: String,
    /// What was drawn, e.g. `zenith_excess_path`.
    pub name: String,
    /// The drawn value, SI units.
    pub value: f64,
    /// The unit of `value`, e.g. `m`.
    pub unit: String,
}

/// Describes a run: written first to every recording, printed in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunHeader {
    /// Version of the `aris` program that made the run.
    pub aris_version: String,
    /// The complete resolved configuration, as TOML.
    pub config_toml: String,
    /// The master seed.
    pub seed: u64,
    /// Observation start, UTC, ISO 8601.
    pub start_utc: String,
    /// Number of 1-s samples per station.
    pub duration_s: u32,
    /// Stations in stream index order.
    pub stations: Vec<StationInfo>,
    /// Target, calibrator and, in bigradient runs, the secondary calibrator (index by
    /// `SourceRole::index`).
    pub sources: Vec<SourceInfo>,
    /// Sky frequency of each channel, Hz (nu = nu_0 + m/M dnu, section 4.1.3).
    pub channel_frequencies_hz: Vec<f64>,
    /// Width of one channel, Hz.
    pub channel_width_hz: f64,
    /// Per-pass random draws.
    pub static_draws: Vec<StaticDraw>,
    /// The Earth-orientation series the run's dates fall in, when not the IERS C04 alone
    /// (e.g. "IERS Bulletin A predictions (finals2000A)"); absent: C04 throughout.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eop_series: Option<String>,
}
