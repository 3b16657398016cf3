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

/// The resolved settings [`load`] returns (defined in the `pipeline` crate, which the stages
/// read them from).
pub use pipeline::Settings;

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
        "evn-kvn-vera-22ghz",
        "EVN + KVN + VERA at 22 GHz from the built-in catalogue, ground only, in 2027",
        include_str!("presets/evn-kvn-vera-22ghz.toml"),
    ),
    (
        "fig4-6",
        "figure 4-6: one space baseline, 0.3 / 1 Jy, C_w = 1",
        include_str!("presets/fig4-6.toml"),
    ),
    (
        "radioastron",
        "a RadioAstron-like highly elliptical orbit (perigee 10,000 km, apogee 330,000 km) at 22 GHz",
        include_str!("presets/radioastron.toml"),
    ),
    (
        "multiview-vlba-1.6ghz",
        "MultiView at 1.6 GHz on the VLBA, a 1.2-1.8 deg calibrator triangle, the per-pass VTEC error",
        include_str!("presets/multiview-vlba-1.6ghz.toml"),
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
            writeln!(f, "  - {}", clipped(&e.to_string()))?;
        }
        Ok(())
    }
}

impl std::error::Error for ConfigErrors {}

/// Longest line of a message printed in full, bytes.
const LINE_LIMIT: usize = 400;

/// Every line of a message at most [`LINE_LIMIT`] bytes: a longer one keeps its start and its
/// end (where the reason is) around its length. The values echoed are shortened where they
/// are quoted ([`quantity::shown`]); this catches the rest (a huge key, the TOML parser's
/// echo of a huge line).
fn clipped(message: &str) -> String {
    let floor = |i: usize| {
        (0..=i)
            .rev()
            .find(|&k| message.is_char_boundary(k))
            .unwrap_or(0)
    };
    let ceil = |i: usize| {
        (i..=message.len())
            .find(|&k| message.is_char_boundary(k))
            .unwrap_or(message.len())
    };
    message
        .split('\n')
        .map(|line| {
            if line.len() <= LINE_LIMIT {
                return line.to_string();
            }
            let base = line.as_ptr() as usize - message.as_ptr() as usize;
            let head = floor(base + LINE_LIMIT / 2) - base;
            let tail = ceil(base + line.len() - LINE_LIMIT / 4) - base;
            format!(
                "{}… ({} bytes) …{}",
                &line[..head],
                line.len(),
                &line[tail..]
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

impl From<ConfigError> for ConfigErrors {
    fn from(e: ConfigError) -> Self {
        ConfigErrors(vec![e])
    }
}

/// Keys a layer may add although the default does not have them: the calibrator band of
/// multi-frequency phase referencing (section 5.1), an orbiting antenna's orbit from a TLE or
/// an ephemeris, the frame its orbit is determined in and its own tracking antennas, the
/// ground's named networks and the
/// user's own antennas (`[[ground.antenna]]`). They stay out of the default so that an
/// ordinary run's merged configuration, and so its run header, is unchanged. Array indices
/// are written `[]`.
pub const OPTIONAL_KEYS: &[&str] = &[
    // `[multiview]` is not in default.toml (so that a configuration without it keeps its
    // text): the section and every key of it.
    "multiview",
    "multiview.enabled",
    "multiview.calibrators",
    "multiview.calibrators[].separation",
    "multiview.calibrators[].position_angle",
    "multiview.calibrators[].flux",
    "multiview.cycle",
    "multiview.solution",
    "multiview.slew_rate",
    "multiview.settle",
    "multiview.max_gap",
    "multiview.max_jump",
    "multiview.calibrator_position_error",
    "frequency.calibrator_sky_frequency",
    "frequency.calibrator_bandwidth",
    "frequency.calibrator_channels",
    "ground.calibrator_sefd_zenith",
    "ground.calibrator_zenith_opacity",
    "space[].calibrator_sefd",
    "space[].orbit",
    "space[].od_frame",
    "space[].tracking_antenna",
    "space[].tracking_antenna[].code",
    "space[].tracking_antenna[].name",
    "space[].tracking_antenna[].position",
    "space[].tracking_antenna[].latitude",
    "space[].tracking_antenna[].longitude",
    "space[].tracking_antenna[].height",
    "ground.network",
    "ground.antenna",
    "ground.antenna[].code",
    "ground.antenna[].name",
    "ground.antenna[].position",
    "ground.antenna[].latitude",
    "ground.antenna[].longitude",
    "ground.antenna[].height",
    "ground.antenna[].sefd_zenith",
    "ground.antenna[].sefd_bands",
    "ground.antenna[].calibrator_sefd_zenith",
    "ground.antenna[].zenith_opacity",
    "ground.antenna[].calibrator_zenith_opacity",
    "ground.antenna[].elevation_limit",
    "ground.antenna[].c_w",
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

/// Merge `over` into `base`, refusing keys `base` does not have (see the module overview);
/// the first such key is the error.
pub(crate) fn merge(
    base: &mut toml::Table,
    over: toml::Table,
    origin: &str,
    path: &str,
) -> Result<(), ConfigError> {
    let mut unknown = Vec::new();
    merge_all(base, over, origin, path, &mut unknown);
    match unknown.into_iter().next() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Merge `over` into `base` as [`merge`] does, but skip every key `base` does not have and
/// push an error for each onto `unknown`: the rest of the layer still merges, so that every
/// problem of a file is reported at once.
fn merge_all(
    base: &mut toml::Table,
    over: toml::Table,
    origin: &str,
    path: &str,
    unknown: &mut Vec<ConfigError>,
) {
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
            unknown.push(ConfigError::UnknownKey {
                origin: origin.to_string(),
                key: full,
                hint,
            });
            continue;
        };
        match (slot, value) {
            (toml::Value::Table(b), toml::Value::Table(o)) => {
                merge_all(b, o, origin, &full, unknown)
            }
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
                        merge_all(&mut base_k, ot, origin, &format!("{full}[{k}]"), unknown);
                    }
                    merged.push(toml::Value::Table(base_k));
                }
                *b = merged;
            }
            (slot, value) => *slot = value,
        }
    }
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

/// The merged table of every layer (before meaning is given to the values); the first
/// problem is the error.
pub fn merged_table(src: &Sources) -> Result<toml::Table, ConfigError> {
    let mut unknown = Vec::new();
    let table = merged_layers(src, &mut unknown)?;
    match unknown.into_iter().next() {
        Some(e) => Err(e),
        None => Ok(table),
    }
}

/// The merged table of every layer, with each unknown key left out and pushed onto
/// `unknown`; an unreadable layer or an unknown preset is the error.
fn merged_layers(
    src: &Sources,
    unknown: &mut Vec<ConfigError>,
) -> Result<toml::Table, ConfigError> {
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
        merge_all(
            &mut table,
            parse_layer(text, &origin)?,
            &origin,
            "",
            unknown,
        );
    }
    if let Some(path) = src.file {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Read {
            path: origin.clone(),
            message: e.to_string(),
        })?;
        merge_all(
            &mut table,
            parse_layer(&text, &origin)?,
            &origin,
            "",
            unknown,
        );
    }
    Ok(table)
}

/// Read the layers and resolve them into validated settings; also return the merged TOML.
/// Every problem is reported: unknown keys, values of the wrong type and impossible values.
pub fn load(src: &Sources) -> Result<(Settings, String), ConfigErrors> {
    let mut errors = Vec::new();
    let table = merged_layers(src, &mut errors)?;
    resolve_table_after(table, errors)
}

/// Load a merged configuration given as text (a run header's, or a stage process's), over
/// the built-in default; `origin` names it in error messages.
pub fn load_text(text: &str, origin: &str) -> Result<(Settings, String), ConfigErrors> {
    let mut table = parse_layer(DEFAULT_TOML, "the built-in default")?;
    let mut errors = Vec::new();
    merge_all(
        &mut table,
        parse_layer(text, origin)?,
        origin,
        "",
        &mut errors,
    );
    resolve_table_after(table, errors)
}

pub(crate) fn resolve_table(table: toml::Table) -> Result<(Settings, String), ConfigErrors> {
    resolve_table_after(table, Vec::new())
}

/// Most values of the wrong type reported from one configuration (each costs a reading).
const MAX_TYPE_ERRORS: usize = 64;

/// Resolve the merged `table`, reporting `earlier` (the unknown keys) together with every
/// problem found here. A value of the wrong type is reported and replaced by the built-in
/// default's before reading again, so that the other values are still checked.
fn resolve_table_after(
    table: toml::Table,
    mut errors: Vec<ConfigError>,
) -> Result<(Settings, String), ConfigErrors> {
    let defaults = parse_layer(DEFAULT_TOML, "the built-in default")?;
    let mut readable = table.clone();
    let raw = loop {
        match serde_path_to_error::deserialize::<_, raw::RawConfig>(toml::Value::Table(
            readable.clone(),
        )) {
            Ok(raw) => break Some(raw),
            Err(e) => {
                // The reader's message, without the path it appends (the key says it).
                let message = e.inner().to_string();
                errors.push(ConfigError::Type {
                    key: e.path().to_string(),
                    message: message.lines().next().unwrap_or_default().to_string(),
                });
                let replaced = errors.len() < MAX_TYPE_ERRORS
                    && replace_with_default(&mut readable, &defaults, e.path());
                if !replaced {
                    break None;
                }
            }
        }
    };
    let Some(raw) = raw else {
        return Err(ConfigErrors(errors));
    };
    let settings = resolve::resolve(&raw);
    match settings {
        Ok(settings) if errors.is_empty() => {
            let text = toml::to_string(&table).map_err(|e| ConfigError::Type {
                key: String::new(),
                message: e.to_string(),
            })?;
            Ok((settings, text))
        }
        Ok(_) => Err(ConfigErrors(errors)),
        Err(more) => {
            errors.extend(more);
            Err(ConfigErrors(errors))
        }
    }
}

/// Put the built-in default's value at `path` into `table` (an optional key the default
/// lacks is removed; inside an extra `[[space]]` antenna the first one's value is taken).
/// False if the path leads nowhere, ends at an element of a list, or the value is already
/// the default's (nothing would change).
fn replace_with_default(
    table: &mut toml::Table,
    defaults: &toml::Table,
    path: &serde_path_to_error::Path,
) -> bool {
    use serde_path_to_error::Segment;
    let segments: Vec<&Segment> = path.iter().collect();
    let Some((last, parents)) = segments.split_last() else {
        return false;
    };
    let mut here = toml::Value::Table(std::mem::take(table));
    let mut default = Some(toml::Value::Table(defaults.clone()));
    let mut slot = &mut here;
    for s in parents {
        let next = match (s, slot) {
            (Segment::Map { key }, toml::Value::Table(t)) => t.get_mut(key.as_str()),
            (Segment::Seq { index }, toml::Value::Array(a)) => a.get_mut(*index),
            _ => None,
        };
        default = default.and_then(|d| step(&d, s));
        match next {
            Some(n) => slot = n,
            None => {
                *table = into_table(here);
                return false;
            }
        }
    }
    let default = default.and_then(|d| step(&d, last));
    let changed = match (last, slot) {
        (Segment::Map { key }, toml::Value::Table(t)) => match default {
            Some(d) if t.get(key.as_str()) != Some(&d) => {
                t.insert(key.clone(), d);
                true
            }
            Some(_) => false,
            None => t.remove(key.as_str()).is_some(),
        },
        // An element of a list: another element in its place could raise false problems
        // (a station listed twice); the reading stops here.
        _ => false,
    };
    *table = into_table(here);
    changed
}

/// The default's value one path segment down (an array element past the default's own
/// takes its first: extra `[[space]]` antennas are checked against the first's keys).
fn step(value: &toml::Value, segment: &serde_path_to_error::Segment) -> Option<toml::Value> {
    use serde_path_to_error::Segment;
    match (segment, value) {
        (Segment::Map { key }, toml::Value::Table(t)) => t.get(key.as_str()).cloned(),
        (Segment::Seq { index }, toml::Value::Array(a)) => {
            a.get(*index).or_else(|| a.first()).cloned()
        }
        _ => None,
    }
}

fn into_table(value: toml::Value) -> toml::Table {
    match value {
        toml::Value::Table(t) => t,
        _ => toml::Table::new(),
    }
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
