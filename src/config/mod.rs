//! Configuration: the annotated built-in default, presets, user files, and validation.
//!
//! A run's configuration is built in layers, each a TOML table merged over the one before:
//! the built-in default (`default.toml`, the paper's standard observation), then each
//! `--preset` in order, then the user's `--config` file. Tables merge key by key; an array
//! of tables (`[[space]]`) merges element by element; any other value replaces the one below.
//! A key that the default does not have is an error, so a typing mistake never passes
//! silently. The merged table is then read into [`raw::RawConfig`] and resolved into
//! [`Settings`] (SI units), with every impossible value reported by its key.

pub mod quantity;
pub mod raw;
pub mod resolve;

use std::path::Path;

pub use resolve::Settings;

/// The annotated built-in default configuration (printed by `aris config default`).
pub const DEFAULT_TOML: &str = include_str!("default.toml");

/// The presets: name, one-line description, overlay.
pub const PRESETS: &[(&str, &str, &str)] = &[
    (
        "22ghz",
        "the standard observation at 22 GHz",
        include_str!("presets/22ghz.toml"),
    ),
    (
        "8ghz",
        "the standard observation at 8.4 GHz",
        include_str!("presets/8ghz.toml"),
    ),
    (
        "good-troposphere",
        "C_w = 1",
        include_str!("presets/good-troposphere.toml"),
    ),
    (
        "poor-troposphere",
        "C_w = 4",
        include_str!("presets/poor-troposphere.toml"),
    ),
    (
        "cycle-40s",
        "40-s switching cycle with 10-s scans",
        include_str!("presets/cycle-40s.toml"),
    ),
    (
        "mfpr-43-22",
        "multi-frequency phase referencing: target 43 GHz, calibrator 22 GHz",
        include_str!("presets/mfpr-43-22.toml"),
    ),
    (
        "mfpr-43-8",
        "multi-frequency phase referencing: target 43 GHz, calibrator 8.4 GHz",
        include_str!("presets/mfpr-43-8.toml"),
    ),
    (
        "fig4-6",
        "figure 4-6: one space baseline, 0.3 / 1 Jy, C_w = 1",
        include_str!("presets/fig4-6.toml"),
    ),
];

/// A configuration problem. Each names where it is.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ConfigError {
    /// A file could not be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// The operating system's reason.
        message: String,
    },
    /// A file is not valid TOML.
    #[error("{origin} is not valid TOML: {message}")]
    Syntax {
        /// Which layer ("my.toml", "preset fig4-6").
        origin: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A key the configuration does not have.
    #[error("{origin}: unknown key `{key}`{hint}")]
    UnknownKey {
        /// Which layer.
        origin: String,
        /// Dotted path of the key.
        key: String,
        /// A suggestion.
        hint: String,
    },
    /// A value of the wrong type.
    #[error("`{key}`: {message}")]
    Type {
        /// Dotted path of the key.
        key: String,
        /// What was expected.
        message: String,
    },
    /// A value that is impossible or inconsistent.
    #[error("`{key}`: {message}")]
    Invalid {
        /// Dotted path of the key.
        key: String,
        /// Why.
        message: String,
    },
    /// An unknown preset name.
    #[error("unknown preset \"{name}\"; known presets: {known}")]
    UnknownPreset {
        /// The name given.
        name: String,
        /// The names available.
        known: String,
    },
}

/// All problems found in one configuration, reported together.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigErrors(pub Vec<ConfigError>);

impl std::fmt::Display for ConfigErrors {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.0.len();
        writeln!(
            f,
            "the configuration has {n} problem{}:",
            if n == 1 { "" } else { "s" }
        )?;
        for e in &self.0 {
            writeln!(f, "  - {e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ConfigErrors {}

impl From<ConfigError> for ConfigErrors {
    fn from(e: ConfigError) -> Self {
        ConfigErrors(vec![e])
    }
}

/// Keys a layer may add although the default does not have them: the calibrator band of
/// multi-frequency phase referencing (section 5.1). They stay out of the default so that an
/// ordinary run's merged configuration, and so its run header, is unchanged. Array indices
/// are written `[]`.
pub const OPTIONAL_KEYS: &[&str] = &[
    "frequency.calibrator_sky_frequency",
    "frequency.calibrator_bandwidth",
    "frequency.calibrator_channels",
    "ground.calibrator_sefd_zenith",
    "ground.calibrator_zenith_opacity",
    "space[].calibrator_sefd",
];

/// `space[3].sefd` -> `space[].sefd`.
fn without_indices(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut in_index = false;
    for c in path.chars() {
        match c {
            '[' => {
                in_index = true;
                out.push('[');
            }
            ']' => {
                in_index = false;
                out.push(']');
            }
            _ if in_index => {}
            _ => out.push(c),
        }
    }
    out
}

pub(crate) fn parse_layer(text: &str, origin: &str) -> Result<toml::Table, ConfigError> {
    text.parse::<toml::Table>()
        .map_err(|e| ConfigError::Syntax {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })
}

/// Merge `over` into `base`, refusing keys `base` does not have (see the module overview).
pub(crate) fn merge(
    base: &mut toml::Table,
    over: toml::Table,
    origin: &str,
    path: &str,
) -> Result<(), ConfigError> {
    for (key, value) in over {
        let full = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        if !base.contains_key(&key) && OPTIONAL_KEYS.contains(&without_indices(&full).as_str()) {
            base.insert(key, value);
            continue;
        }
        let Some(slot) = base.get_mut(&key) else {
            let known: Vec<&str> = base.keys().map(String::as_str).collect();
            let hint = match closest(&key, &known) {
                Some(k) => format!(
                    " (did you mean `{}`?)",
                    if path.is_empty() {
                        k.to_string()
                    } else {
                        format!("{path}.{k}")
                    }
                ),
                None => format!(" (known here: {})", known.join(", ")),
            };
            return Err(ConfigError::UnknownKey {
                origin: origin.to_string(),
                key: full,
                hint,
            });
        };
        match (slot, value) {
            (toml::Value::Table(b), toml::Value::Table(o)) => merge(b, o, origin, &full)?,
            (toml::Value::Array(b), toml::Value::Array(o))
                if b.first().is_some_and(toml::Value::is_table)
                    && o.iter().all(toml::Value::is_table) =>
            {
                // Arrays of tables: element k of the overlay merges into element k below;
                // extra elements are new antennas, checked against the first one's keys.
                let template = b
                    .first()
                    .and_then(|v| v.as_table())
                    .cloned()
                    .unwrap_or_default();
                let mut merged = Vec::new();
                for (k, ov) in o.into_iter().enumerate() {
                    let mut base_k = b
                        .get(k)
                        .and_then(|v| v.as_table())
                        .cloned()
                        .unwrap_or_else(|| template.clone());
                    if let toml::Value::Table(ot) = ov {
                        merge(&mut base_k, ot, origin, &format!("{full}[{k}]"))?;
                    }
                    merged.push(toml::Value::Table(base_k));
                }
                *b = merged;
            }
            (slot, value) => *slot = value,
        }
    }
    Ok(())
}

/// The known key nearest to `key` by edit distance, if it is close.
fn closest<'a>(key: &str, known: &[&'a str]) -> Option<&'a str> {
    fn distance(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut prev: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut cur = vec![i + 1];
            for (j, cb) in b.iter().enumerate() {
                cur.push(
                    (prev[j] + usize::from(ca != *cb))
                        .min(prev[j + 1] + 1)
                        .min(cur[j] + 1),
                );
            }
            prev = cur;
        }
        prev[b.len()]
    }
    known
        .iter()
        .map(|k| (distance(key, k), *k))
        .filter(|(d, _)| *d <= 3)
        .min()
        .map(|(_, k)| k)
}

/// Where a configuration comes from: presets in order, then an optional file.
#[derive(Clone, Debug, Default)]
pub struct Sources<'a> {
    /// Preset names, applied in order over the default.
    pub presets: &'a [String],
    /// A user file applied last.
    pub file: Option<&'a Path>,
}

/// The merged table of every layer (before meaning is given to the values).
pub fn merged_table(src: &Sources) -> Result<toml::Table, ConfigError> {
    let mut table = parse_layer(DEFAULT_TOML, "the built-in default")?;
    for name in src.presets {
        let Some((_, _, text)) = PRESETS.iter().find(|(n, _, _)| n == name) else {
            let known: Vec<&str> = PRESETS.iter().map(|(n, _, _)| *n).collect();
            return Err(ConfigError::UnknownPreset {
                name: name.clone(),
                known: known.join(", "),
            });
        };
        let origin = format!("preset {name}");
        merge(&mut table, parse_layer(text, &origin)?, &origin, "")?;
    }
    if let Some(path) = src.file {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Read {
            path: origin.clone(),
            message: e.to_string(),
        })?;
        merge(&mut table, parse_layer(&text, &origin)?, &origin, "")?;
    }
    Ok(table)
}

/// Read the layers and resolve them into validated settings; also return the merged TOML.
pub fn load(src: &Sources) -> Result<(Settings, String), ConfigErrors> {
    resolve_table(merged_table(src)?)
}

/// Load a merged configuration given as text (a run header's, or a stage process's), over
/// the built-in default; `origin` names it in error messages.
pub fn load_text(text: &str, origin: &str) -> Result<(Settings, String), ConfigErrors> {
    let mut table = parse_layer(DEFAULT_TOML, "the built-in default")?;
    merge(&mut table, parse_layer(text, origin)?, origin, "")?;
    resolve_table(table)
}

pub(crate) fn resolve_table(table: toml::Table) -> Result<(Settings, String), ConfigErrors> {
    let raw: raw::RawConfig = serde_path_to_error::deserialize(toml::Value::Table(table.clone()))
        .map_err(|e| ConfigError::Type {
        key: e.path().to_string(),
        message: e.inner().to_string(),
    })?;
    let catalogue = stations::vlba::vlba_antennas().map_err(|e| ConfigError::Invalid {
        key: "ground.stations".into(),
        message: e.to_string(),
    })?;
    let known: Vec<&str> = catalogue.iter().map(|a| a.code.as_str()).collect();
    let settings = resolve::resolve(&raw, &known).map_err(ConfigErrors)?;
    let text = toml::to_string(&table).map_err(|e| ConfigError::Type {
        key: String::new(),
        message: e.to_string(),
    })?;
    Ok((settings, text))
}

/// The merged TOML text with `observation.seed` replaced (for `--seed`), so that the run
/// header records the seed actually used.
pub fn with_seed(text: &str, seed: u64) -> String {
    match text.parse::<toml::Table>() {
        Ok(mut t) => {
            if let Some(toml::Value::Table(o)) = t.get_mut("observation") {
                o.insert("seed".into(), toml::Value::Integer(seed as i64));
            }
            toml::to_string(&t).unwrap_or_else(|_| text.to_string())
        }
        Err(_) => text.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_resolves() {
        for (name, _, _) in PRESETS {
            let presets = vec![name.to_string()];
            let r = load(&Sources {
                presets: &presets,
                file: None,
            });
            assert!(r.is_ok(), "preset {name}: {}", r.unwrap_err());
        }
    }

    #[test]
    fn the_default_is_the_papers_standard_observation() {
        let (s, _) = load(&Sources::default()).unwrap();
        assert_eq!(s.duration_s, 54000);
        assert_eq!(
            (
                s.schedule.cycle_s,
                s.schedule.calibrator_scan_s,
                s.schedule.slew_s
            ),
            (60, 20, 10)
        );
        assert_eq!(s.ground_stations.len(), 10);
        assert_eq!(s.space.len(), 1);
        assert!((s.sky_frequency_hz - 43e9).abs() < 1.0);
        // Table 4-4: target 1e-5 of sqrt(SEFD_SRT SEFD_VLBA).
        let gm = (s.space[0].sefd_jy * s.ground_sefd_zenith_jy).sqrt();
        assert!((s.target.flux_jy / gm - 1e-5).abs() < 1e-8);
        assert!((s.calibrator.flux_jy / gm - 1e-4).abs() < 1e-7);
    }

    #[test]
    fn fringe_finder_blocks_are_off_by_default_and_checked() {
        let (s, _) = load(&Sources::default()).unwrap();
        assert_eq!(s.schedule.fringe_finder, None);
        // Every 30 cycles; 10 deg at 0.1 deg/s + 5 s = 105 s each way; B = 2 x 105 + 60.
        let (s, _) = load_text("[schedule]\nfringe_finder_every = 30\n", "t.toml").unwrap();
        let ff = s.schedule.fringe_finder.expect("blocks");
        assert_eq!((ff.every_cycles, ff.slew_s, ff.scan_s), (30, 105, 60));
        assert_eq!(ff.block_s(), 270);
        // A VLBA-only array: 20 deg at 30 deg/min (40 s) + 2 s.
        let (s, _) = load_text(
            "[schedule]\nfringe_finder_every = 10\nfringe_finder_separation = \"20 deg\"\n\
             fringe_finder_slew_rate = \"30 deg/min\"\nfringe_finder_settle = \"2 s\"\n",
            "t.toml",
        )
        .unwrap();
        assert_eq!(s.schedule.fringe_finder.map(|f| f.slew_s), Some(42));
        let bad = |text: &str, key: &str, what: &str| {
            let e = load_text(text, "t.toml").unwrap_err().to_string();
            assert!(e.contains(key) && e.contains(what), "{text}: {e}");
        };
        bad(
            "[schedule]\nfringe_finder_every = 5\nfringe_finder_scan = \"0 s\"\n",
            "schedule.fringe_finder_scan",
            "at least 1 s",
        );
        bad(
            "[schedule]\nfringe_finder_every = -1\n",
            "schedule.fringe_finder_every",
            "number of switching cycles",
        );
        bad(
            "[schedule]\nfringe_finder_slew_rate = \"0 deg/s\"\n",
            "schedule.fringe_finder_slew_rate",
            "must be positive",
        );
        bad(
            "[schedule]\nfringe_finder_slew_rate = \"1 m/s\"\n",
            "schedule.fringe_finder_slew_rate",
            "an angular rate",
        );
        bad(
            "[schedule]\nfringe_finder_separation = \"0 deg\"\n",
            "schedule.fringe_finder_separation",
            "more than 0",
        );
        bad(
            "[schedule]\nfringe_finder_settle = \"-1 s\"\n",
            "schedule.fringe_finder_settle",
            "not be negative",
        );
        bad(
            "[schedule]\nfringe_finder_scan = \"1.5 s\"\n",
            "schedule.fringe_finder_scan",
            "whole number",
        );
        bad(
            "[schedule]\nfringe_finder_slew_rate = \"1e-6 deg/s\"\n",
            "schedule.fringe_finder_slew_rate",
            "longer than a day",
        );
        bad(
            "[observation]\nduration = \"1 h\"\n[schedule]\nfringe_finder_every = 60\n",
            "schedule.fringe_finder_every",
            "end of the 3600-s observation",
        );
    }

    #[test]
    fn multi_frequency_keys_are_optional_and_checked() {
        let (s, text) = load(&Sources::default()).unwrap();
        assert!(!s.multi_frequency());
        assert_eq!(s.frequency_ratio(), 1.0);
        assert!(!text.contains("calibrator_sky_frequency"));
        let presets = vec!["mfpr-43-22".to_string()];
        let (s, _) = load(&Sources {
            presets: &presets,
            file: None,
        })
        .unwrap();
        assert!(s.multi_frequency());
        assert!((s.frequency_ratio() - 43.0 / 22.0).abs() < 1e-12);
        assert_eq!(s.space[0].calibrator_sefd_jy, Some(2353.0));
        // Another frequency without the SEFDs there: both keys named.
        let e = load_text(
            "[frequency]\ncalibrator_sky_frequency = \"22 GHz\"\n",
            "t.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("ground.calibrator_sefd_zenith"), "{e}");
        assert!(e.contains("space[0].calibrator_sefd"), "{e}");
        let e = load_text(
            "[frequency]\ncalibrator_sky_frequency = \"22 m\"\ncalibrator_channels = 0\n",
            "t.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("frequency.calibrator_sky_frequency"), "{e}");
        assert!(e.contains("frequency.calibrator_channels"), "{e}");
        // A typing mistake is still an unknown key.
        let e = load_text(
            "[frequency]\ncalibrator_sky_frequncy = \"22 GHz\"\n",
            "t.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unknown key"), "{e}");
    }
}
