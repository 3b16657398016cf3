//! The sweep file: which configuration keys vary, over which values, and what to plot.
//!
//! ```toml
//! [sweep]
//! name = "fig4-9"
//! title = "Figure 4-9: ..."
//! presets = []                  # configuration presets under everything
//! position_angles = 16          # n angles 360/n apart from 0, or a list ["0 deg", "90 deg"]
//! seeds = [1]                   # master seeds; one simulation per point x angle x seed
//! space_baselines_only = false  # imaging.baselines = "space" (figures 4-13, 4-16)
//! no_atmospheric_systematic_errors = false  # static troposphere and ionosphere off (4-14)
//!
//! [config]                      # any configuration keys, as in a configuration file
//! observation.duration = "15 h"
//!
//! [[axis]]                      # a configuration key and its values ...
//! name = "separation"
//! key = "sources.separation"
//! values = ["0.5 deg", "1 deg"] # or range = { from = "2 cm", to = "32 cm", steps = 5, scale = "log" }
//!                               # or factors = [0.1, 1.0] (times the value below)
//! [[axis]]                      # ... or named levels, each presets and keys
//! name = "band"
//! [[axis.level]]
//! label = "8.4 GHz"
//! value = 8.4
//! presets = ["8ghz"]
//! set = { "troposphere.c_w" = 1.0 }
//! ```
//!
//! Dotted keys address the configuration file; `space.odda` sets the key in every `[[space]]`
//! antenna, `space[0].odda` in one.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A problem with a sweep file, naming the file and where in it.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The file could not be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
    /// Not a valid sweep file (syntax, unknown field, wrong type): the parser's message
    /// carries the line and column.
    #[error("{origin}: {message}")]
    Syntax {
        /// The file.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// A value that is impossible.
    #[error("{origin}{line}: {what}: {message}")]
    Invalid {
        /// The file.
        origin: String,
        /// " line N" where known.
        line: String,
        /// What (an axis, a key).
        what: String,
        /// Why.
        message: String,
    },
}

/// `[sweep]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepHead {
    /// Short name (used in reports).
    pub name: String,
    /// One-line description.
    #[serde(default)]
    pub title: String,
    /// Configuration presets applied over the built-in default, in order.
    #[serde(default)]
    pub presets: Vec<String>,
    /// Position angles: a count or a list of angles.
    #[serde(default = "default_angles")]
    pub position_angles: Angles,
    /// Master seeds.
    #[serde(default = "default_seeds")]
    pub seeds: Vec<u64>,
    /// Image only the space baselines.
    #[serde(default)]
    pub space_baselines_only: bool,
    /// Switch off the static (systematic) troposphere and ionosphere.
    #[serde(default)]
    pub no_atmospheric_systematic_errors: bool,
}

fn default_angles() -> Angles {
    Angles::Count(16)
}

fn default_seeds() -> Vec<u64> {
    vec![1]
}

/// Position angles: `16` or `["0 deg", "90 deg"]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Angles {
    /// n angles 360/n deg apart from 0 (section 4.2.1: 16, 22.5 deg apart).
    Count(i64),
    /// Given angles.
    List(Vec<String>),
}

/// A range of values with a unit.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// First value, e.g. "2 cm".
    pub from: String,
    /// Last value, same unit.
    pub to: String,
    /// Number of values (>= 2).
    pub steps: i64,
    /// "log" or "linear".
    #[serde(default = "linear")]
    pub scale: String,
}

fn linear() -> String {
    "linear".into()
}

/// One named level of an axis.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Level {
    /// Its label.
    pub label: String,
    /// Its numeric value for plots (the level's index if absent).
    #[serde(default)]
    pub value: Option<f64>,
    /// Configuration presets applied for this level.
    #[serde(default)]
    pub presets: Vec<String>,
    /// Configuration keys set for this level.
    #[serde(default)]
    pub set: BTreeMap<String, toml::Value>,
}

/// `[[axis]]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawAxis {
    /// Axis name (plots and reports refer to it).
    pub name: String,
    /// Configuration key of a key axis.
    #[serde(default)]
    pub key: Option<String>,
    /// Its values.
    #[serde(default)]
    pub values: Option<Vec<toml::Value>>,
    /// Or a range.
    #[serde(default)]
    pub range: Option<Range>,
    /// Or factors times the value the key has below.
    #[serde(default)]
    pub factors: Option<Vec<f64>>,
    /// Or named levels.
    #[serde(default)]
    pub level: Option<Vec<Level>>,
}

/// `[[plot]]`: one figure of the report.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// "coherence-loss" (contours, figure 4-9), "offset" (contours, 4-10), "offset-curve"
    /// (offset against x per series, 4-11), "coherence-snr" (Q against SNR_c with the fit,
    /// 4-15).
    pub kind: String,
    /// File name (without .png).
    pub file: String,
    /// Axis along x (for "coherence-snr": the axis whose points are joined; SNR_c is x).
    #[serde(default)]
    pub x: Option<String>,
    /// Axis along y (contours).
    #[serde(default)]
    pub y: Option<String>,
    /// Axis of the panel rows.
    #[serde(default)]
    pub rows: Option<String>,
    /// Axis of the panel columns.
    #[serde(default)]
    pub columns: Option<String>,
    /// Axis of the curves within a panel.
    #[serde(default)]
    pub series: Option<String>,
    /// Reference points drawn as crosses (e.g. SPRINT's figures in 4-11).
    #[serde(default)]
    pub reference: Vec<ReferencePoint>,
}

/// A reference point of a plot.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ReferencePoint {
    /// x in the axis unit.
    pub x: f64,
    /// y (uas for offsets).
    pub y: f64,
    /// Legend text.
    pub label: String,
}

/// `[[claim]]`: one of the paper's stated conclusions, checked against the results.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Claim {
    /// "max-separation", "offset-below", "xi-range", "odda-insensitive", "value".
    pub kind: String,
    /// The paper's words.
    pub paper: String,
    /// Which points: axis name -> level label.
    #[serde(default)]
    pub r#where: BTreeMap<String, String>,
    /// Lower bound of the paper's figure (deg, uas, xi ...).
    #[serde(default)]
    pub low: Option<f64>,
    /// Upper bound.
    #[serde(default)]
    pub high: Option<f64>,
    /// The axis a claim runs along (separation for max-separation, ODDA for insensitivity).
    #[serde(default)]
    pub along: Option<String>,
    /// For "max-separation": the ODDA-like axis over which the claim must hold for every level.
    #[serde(default)]
    pub over: Option<String>,
    /// Value of the `along` axis for "value" claims.
    #[serde(default)]
    pub at: Option<f64>,
}

/// A whole sweep file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// `[sweep]`.
    pub sweep: SweepHead,
    /// `[config]`: configuration keys under the axes.
    #[serde(default)]
    pub config: toml::Table,
    /// `[[axis]]`, outermost first.
    #[serde(default)]
    pub axis: Vec<RawAxis>,
    /// `[[plot]]`.
    #[serde(default)]
    pub plot: Vec<PlotSpec>,
    /// `[[claim]]`.
    #[serde(default)]
    pub claim: Vec<Claim>,
}

impl SweepSpec {
    /// Parse a sweep file's text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, SpecError> {
        toml::from_str(text).map_err(|e| SpecError::Syntax {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })
    }
}

/// The 1-based line of the first occurrence of `needle` in `text`, as " line N".
pub fn line_of(text: &str, needle: &str) -> String {
    if needle.is_empty() {
        return String::new();
    }
    text.lines()
        .position(|l| l.contains(needle))
        .map_or(String::new(), |i| format!(" line {}", i + 1))
}

/// A quantity string split into its number and unit: "2 cm" -> (2, "cm"); "1.5" -> (1.5, "").
pub fn split_quantity(text: &str) -> Option<(f64, String)> {
    let t = text.trim();
    let end = t
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '-'
                || c == '+'
                || ((c == 'e' || c == 'E')
                    && t[i + 1..]
                        .chars()
                        .next()
                        .is_some_and(|n| n.is_ascii_digit() || n == '-' || n == '+')))
        })
        .map_or(t.len(), |(i, _)| i);
    let v: f64 = t[..end].parse().ok()?;
    Some((v, t[end..].trim().to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantities_split() {
        assert_eq!(split_quantity("2 cm"), Some((2.0, "cm".into())));
        assert_eq!(split_quantity("1e-5"), Some((1e-5, String::new())));
        assert_eq!(split_quantity("232.6 mJy"), Some((232.6, "mJy".into())));
        assert_eq!(split_quantity("8.4GHz"), Some((8.4, "GHz".into())));
        assert_eq!(split_quantity("deg"), None);
    }
}
