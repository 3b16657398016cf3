//! Reading a catalogue: format detection, options, and the skip-or-fail policy for bad lines.

use std::path::Path;

use crate::error::CatalogueError;
use crate::sexagesimal::{self, Sexagesimal};
use crate::source::{Catalogue, SkippedLine, Source};

/// The catalogue formats this crate reads.
#[derive(Debug, Clone, PartialEq)]
pub enum Format {
    /// SCHED keyin records (`source='...' RA= ... DEC= ... FLUX= f, Stot, Sunres, ... /`), as
    /// Petrov's RFC is distributed for SCHED (e.g. `rfc_2015a_cat.key`).
    Rfc,
    /// The NRAO VLBA calibrator list (`vlbaCalib_allfreq_full.txt`): one source a line,
    /// Sh (400 km) and Lg (5000 km) correlated flux at S, C, X, U, K.
    Vlba,
    /// A CSV file with named columns, read through a [`crate::csv::ColumnMap`].
    Csv(crate::csv::ColumnMap),
}

/// How to read a catalogue.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    /// Skip (and count) malformed lines or records instead of failing on the first one.
    pub skip_bad_lines: bool,
    /// Projected baseline the RFC "unresolved" flux density refers to, m. Default 8,000 km:
    /// the paper's choice for the VLBA calibrator list (section 5.1); the VCS definition is the
    /// mean over 0.7-1.0 of the VLBA's longest spacing, about 5,900-8,600 km.
    pub rfc_unresolved_baseline_m: f64,
    /// Projected baseline of the VLBA list's "Sh" column, m (its header: 400 km).
    pub vlba_short_baseline_m: f64,
    /// Projected baseline of the VLBA list's "Lg" column, m (its header: 5000 km).
    pub vlba_long_baseline_m: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            skip_bad_lines: false,
            rfc_unresolved_baseline_m: 8_000e3,
            vlba_short_baseline_m: 400e3,
            vlba_long_baseline_m: 5_000e3,
        }
    }
}

/// Guess the format from the text: keyin records (`source=`) or the VLBA list's header
/// (`VLBA Calibrator` in a leading `#` comment, or a first data line with `h`/`m`/`s`
/// coordinates).
pub fn detect_format(text: &str) -> Option<Format> {
    for line in text.lines().take(400) {
        let t = line.trim_start();
        if t.is_empty() || t.starts_with('!') {
            continue;
        }
        if t.starts_with('#') {
            if t.contains("VLBA Calibrator") {
                return Some(Format::Vlba);
            }
            continue;
        }
        if t.to_ascii_lowercase().starts_with("source") && t.contains('=') {
            return Some(Format::Rfc);
        }
        let fields: Vec<&str> = t.split_whitespace().collect();
        if fields.len() > 6 && fields[4].contains('h') && fields[4].contains('m') {
            return Some(Format::Vlba);
        }
        return None;
    }
    None
}

/// Read a catalogue file; the format is detected from the text when `format` is `None`.
pub fn read(
    path: &Path,
    format: Option<Format>,
    options: &ReadOptions,
) -> Result<Catalogue, CatalogueError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CatalogueError::Io {
        file: file.clone(),
        source,
    })?;
    let text = String::from_utf8_lossy(&bytes);
    parse(&text, &file, format, options)
}

/// Parse catalogue text; `file` names it in messages. The format is detected when `None`.
pub fn parse(
    text: &str,
    file: &str,
    format: Option<Format>,
    options: &ReadOptions,
) -> Result<Catalogue, CatalogueError> {
    let format = match format {
        Some(f) => f,
        None => detect_format(text).ok_or_else(|| CatalogueError::Format {
            file: file.to_string(),
            message: "not a catalogue this program recognises (neither SCHED keyin records \
                      `source= ... /` nor the NRAO VLBA calibrator list); give the format"
                .to_string(),
        })?,
    };
    let mut sink = Sink {
        file,
        skip: options.skip_bad_lines,
        sources: Vec::new(),
        skipped: Vec::new(),
    };
    match &format {
        Format::Rfc => crate::rfc::parse(text, options, &mut sink)?,
        Format::Vlba => crate::vlba::parse(text, options, &mut sink)?,
        Format::Csv(map) => crate::csv::parse(text, map, &mut sink)?,
    }
    Ok(Catalogue {
        file: file.to_string(),
        sources: sink.sources,
        skipped: sink.skipped,
    })
}

/// Where the format readers put sources and bad lines.
pub(crate) struct Sink<'a> {
    pub(crate) file: &'a str,
    skip: bool,
    pub(crate) sources: Vec<Source>,
    skipped: Vec<SkippedLine>,
}

impl Sink<'_> {
    /// A bad line: an error, or a skipped line when skipping was asked for.
    pub(crate) fn bad(&mut self, line: usize, message: String) -> Result<(), CatalogueError> {
        if self.skip {
            self.skipped.push(SkippedLine { line, message });
            Ok(())
        } else {
            Err(CatalogueError::Line {
                file: self.file.to_string(),
                line,
                message,
            })
        }
    }

    /// An error that cannot be skipped (e.g. a CSV header).
    pub(crate) fn fatal(&self, line: usize, message: String) -> CatalogueError {
        CatalogueError::Line {
            file: self.file.to_string(),
            line,
            message,
        }
    }
}

/// A right ascension in hours ([`sexagesimal::parse`] with `separators`, 0 to 24 h) to
/// radians, or why not.
pub(crate) fn ra_hours_to_rad(text: &str, separators: &[char]) -> Result<f64, String> {
    match sexagesimal::parse(text, separators).map(Sexagesimal::value) {
        Some(h) if (0.0..24.0).contains(&h) => Ok(h * std::f64::consts::PI / 12.0),
        _ => Err(format!(
            "right ascension \"{text}\" is not hh:mm:ss within 0-24 h"
        )),
    }
}

/// A declination in degrees ([`sexagesimal::parse`] with `separators`, -90 to 90 deg) to
/// radians, or why not.
pub(crate) fn dec_deg_to_rad(text: &str, separators: &[char]) -> Result<f64, String> {
    match sexagesimal::parse(text, separators).map(Sexagesimal::value) {
        Some(d) if (-90.0..=90.0).contains(&d) => Ok(d.to_radians()),
        _ => Err(format!(
            "declination \"{text}\" is not dd:mm:ss within +-90 deg"
        )),
    }
}

/// A number, or why not.
pub(crate) fn number(text: &str, what: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{what} \"{text}\" is not a number")),
    }
}
