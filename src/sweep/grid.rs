//! A sweep file expanded: its axes, its points (one per combination of axis levels), and its
//! simulations (one per point, position angle and seed), each with its configuration.

use crate::config::{self, ConfigError, Settings};

use super::spec::{Angles, Level, Range, RawAxis, SpecError, SweepSpec, line_of, split_quantity};

/// Seed component of the per-simulation master seeds (not one of the run's own components:
/// those are derived again from the seed this gives).
const SWEEP_SEED_COMPONENT: u64 = 0x5357_4545_5000;

/// What one level of an axis does to the configuration.
#[derive(Clone, Debug)]
enum Action {
    /// Merge these presets, then set these keys.
    Layers {
        presets: Vec<String>,
        set: Vec<(String, toml::Value)>,
    },
    /// Multiply the key's value by the factor (keeping its unit).
    Factor { key: String, factor: f64 },
}

/// One level of an axis.
#[derive(Clone, Debug)]
pub struct AxisLevel {
    /// Label, e.g. "2 cm" or "8.4 GHz".
    pub label: String,
    /// Numeric value for plots, in the axis unit.
    pub value: f64,
    action: Action,
}

/// One axis of the grid.
#[derive(Clone, Debug)]
pub struct Axis {
    /// Name, e.g. "separation".
    pub name: String,
    /// Unit of the numeric values ("" for none).
    pub unit: String,
    /// Its levels.
    pub levels: Vec<AxisLevel>,
}

/// One grid point: a level of each axis.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Point {
    /// Index in the grid (first axis outermost).
    pub index: usize,
    /// Level index per axis.
    pub levels: Vec<usize>,
}

/// One simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sim {
    /// Index over the whole sweep.
    pub index: usize,
    /// Its point.
    pub point: usize,
    /// Index of the position angle.
    pub angle: usize,
    /// Index of the seed.
    pub seed: usize,
}

/// The expanded sweep.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The sweep file.
    pub spec: SweepSpec,
    /// Where it came from (for messages).
    pub origin: String,
    /// Its text (for line numbers).
    pub text: String,
    /// Axes, outermost first.
    pub axes: Vec<Axis>,
    /// Position angles, deg.
    pub angles_deg: Vec<f64>,
    /// Points.
    pub points: Vec<Point>,
}

/// Where a problem with the sweep file is reported: the file, and its text for line numbers.
#[derive(Clone, Copy)]
struct Blame<'a> {
    origin: &'a str,
    text: &'a str,
}

impl Blame<'_> {
    /// The error `message` about `what`, at the line of the first occurrence of `needle`.
    fn at(self, needle: &str, what: &str, message: String) -> SpecError {
        SpecError::Invalid {
            origin: self.origin.to_string(),
            line: line_of(self.text, needle),
            what: what.to_string(),
            message,
        }
    }
}

/// Set `value` at the dotted `path` of `table`; the key must exist there (as in a
/// configuration file). `space.odda` sets every antenna's, `space[1].odda` one antenna's.
pub fn set_path(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), String> {
    fn walk(
        node: &mut toml::Value,
        parts: &[&str],
        value: &toml::Value,
        done: &str,
    ) -> Result<(), String> {
        let Some((first, rest)) = parts.split_first() else {
            *node = value.clone();
            return Ok(());
        };
        let (name, index) = match first.split_once('[') {
            Some((n, i)) => {
                let i = i
                    .strip_suffix(']')
                    .and_then(|i| i.parse::<usize>().ok())
                    .ok_or_else(|| {
                        format!("`{first}` in `{done}{first}`: write an index as name[0]")
                    })?;
                (n, Some(i))
            }
            None => (*first, None),
        };
        let here = format!("{done}{name}");
        let toml::Value::Table(t) = node else {
            return Err(format!("`{done}` is not a table"));
        };
        let known: Vec<String> = t.keys().cloned().collect();
        let Some(child) = t.get_mut(name) else {
            return Err(format!(
                "the configuration has no key `{here}` (known here: {})",
                known.join(", ")
            ));
        };
        match (child, index) {
            (toml::Value::Array(items), Some(i)) => {
                let n = items.len();
                let item = items
                    .get_mut(i)
                    .ok_or_else(|| format!("`{here}[{i}]`: there are {n}"))?;
                walk(item, rest, value, &format!("{here}[{i}]."))
            }
            (toml::Value::Array(items), None) if !rest.is_empty() => {
                if items.is_empty() {
                    return Err(format!(
                        "`{here}` is empty: no element to set `{}` in",
                        rest.join(".")
                    ));
                }
                for (i, item) in items.iter_mut().enumerate() {
                    walk(item, rest, value, &format!("{here}[{i}]."))?;
                }
                Ok(())
            }
            (_, Some(_)) => Err(format!("`{here}` is not an array")),
            (child, None) => walk(child, rest, value, &format!("{here}.")),
        }
    }
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("`{path}` is not a dotted key"));
    }
    let mut root = toml::Value::Table(std::mem::take(table));
    let r = walk(&mut root, &parts, &value, "");
    if let toml::Value::Table(t) = root {
        *table = t;
    }
    r
}

/// The value at a dotted path (the first antenna's for `space.x`).
fn get_path<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut node: &toml::Value = table.get(path.split('.').next()?.split('[').next()?)?;
    let parts: Vec<&str> = path.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((n, i)) => (n, i.strip_suffix(']')?.parse::<usize>().ok()),
            None => (*part, None),
        };
        if k > 0 {
            node = node.as_table()?.get(name)?;
        }
        if let toml::Value::Array(a) = node {
            node = a.get(index.unwrap_or(0))?;
        }
    }
    Some(node)
}

/// A value times `factor`, keeping its unit ("232.6 mJy" x 0.5 -> "116.3 mJy").
fn scaled(value: &toml::Value, factor: f64) -> Option<toml::Value> {
    match value {
        toml::Value::Float(v) => Some(toml::Value::Float(v * factor)),
        toml::Value::Integer(v) => Some(toml::Value::Float(*v as f64 * factor)),
        toml::Value::String(s) => {
            let (v, unit) = split_quantity(s)?;
            Some(toml::Value::String(
                format!("{} {unit}", v * factor).trim().to_string(),
            ))
        }
        _ => None,
    }
}

fn label_of(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The position angles of `[sweep]`, deg.
fn position_angles(angles: &Angles, blame: Blame) -> Result<Vec<f64>, SpecError> {
    let what = "sweep.position_angles";
    match angles {
        Angles::Count(n) if (1..=360).contains(n) => {
            Ok((0..*n).map(|k| 360.0 * k as f64 / *n as f64).collect())
        }
        Angles::Count(n) => {
            Err(blame.at("position_angles", what, format!("{n}: must be 1 to 360")))
        }
        Angles::List(list) if !list.is_empty() => list
            .iter()
            .map(|a| {
                config::quantity::parse(a, config::quantity::Dimension::Angle)
                    .map(f64::to_degrees)
                    .map_err(|e| blame.at(a, what, format!("\"{a}\": {e}")))
            })
            .collect(),
        Angles::List(_) => Err(blame.at("position_angles", what, "the list is empty".into())),
    }
}

/// Check the seeds of `[sweep]`: at least one, each a valid master seed.
fn check_seeds(seeds: &[u64], blame: Blame) -> Result<(), SpecError> {
    if seeds.is_empty() {
        return Err(blame.at("seeds", "sweep.seeds", "give at least one seed".into()));
    }
    if let Some(s) = seeds.iter().find(|s| **s > i64::MAX as u64) {
        return Err(blame.at("seeds", "sweep.seeds", format!("{s}: at most 2^63 - 1")));
    }
    Ok(())
}

/// Expand one `[[axis]]` into its levels (`earlier`: the axes before it, whose names it
/// must not repeat).
fn expand_axis(a: &RawAxis, earlier: &[Axis], blame: Blame) -> Result<Axis, SpecError> {
    let what = format!("axis \"{}\"", a.name);
    let needle = format!("\"{}\"", a.name);
    let bad = |message: &str| blame.at(&needle, &what, message.into());
    if earlier.iter().any(|x| x.name == a.name) {
        return Err(bad("two axes have this name"));
    }
    let forms = [
        a.values.is_some(),
        a.range.is_some(),
        a.factors.is_some(),
        a.level.is_some(),
    ]
    .iter()
    .filter(|x| **x)
    .count();
    if forms != 1 {
        return Err(bad("give exactly one of values, range, factors or level"));
    }
    let key = || {
        a.key
            .clone()
            .ok_or_else(|| bad("values, range and factors need a key"))
    };
    let (unit, levels) = if let Some(values) = &a.values {
        value_levels(values, &key()?)
    } else if let Some(r) = &a.range {
        range_levels(r, &key()?, &what, blame)?
    } else if let Some(factors) = &a.factors {
        (String::new(), factor_levels(factors, &key()?))
    } else {
        (
            String::new(),
            named_levels(a.level.clone().unwrap_or_default()),
        )
    };
    if levels.is_empty() {
        return Err(bad("has no levels"));
    }
    Ok(Axis {
        name: a.name.clone(),
        unit,
        levels,
    })
}

/// The unit (the first value's) and the levels of `values = [...]`, each setting `key`.
fn value_levels(values: &[toml::Value], key: &str) -> (String, Vec<AxisLevel>) {
    let number = |i: usize, v: &toml::Value| match v {
        toml::Value::String(s) => split_quantity(s).unwrap_or((i as f64, String::new())),
        toml::Value::Float(f) => (*f, String::new()),
        toml::Value::Integer(n) => (*n as f64, String::new()),
        _ => (i as f64, String::new()),
    };
    let unit = values.first().map_or(String::new(), |v| number(0, v).1);
    let levels = values
        .iter()
        .enumerate()
        .map(|(i, v)| AxisLevel {
            label: label_of(v),
            value: number(i, v).0,
            action: Action::Layers {
                presets: vec![],
                set: vec![(key.to_string(), v.clone())],
            },
        })
        .collect();
    (unit, levels)
}

/// The unit and the levels of `range = { from, to, steps, scale }`, each setting `key`.
fn range_levels(
    r: &Range,
    key: &str,
    what: &str,
    blame: Blame,
) -> Result<(String, Vec<AxisLevel>), SpecError> {
    let (Some((lo, u1)), Some((hi, u2))) = (split_quantity(&r.from), split_quantity(&r.to)) else {
        return Err(blame.at(
            &r.from,
            what,
            format!("range from \"{}\" to \"{}\": not quantities", r.from, r.to),
        ));
    };
    if u1 != u2 {
        return Err(blame.at(
            &r.from,
            what,
            format!("range ends in different units ({u1}, {u2})"),
        ));
    }
    if r.steps < 2 || r.steps > 10_000 {
        return Err(blame.at(
            "steps",
            what,
            format!("steps = {}: must be 2 to 10000", r.steps),
        ));
    }
    let log = match r.scale.as_str() {
        "log" => true,
        "linear" => false,
        s => {
            return Err(blame.at(
                "scale",
                what,
                format!("scale \"{s}\": \"log\" or \"linear\""),
            ));
        }
    };
    if log && !(lo > 0.0 && hi > 0.0) {
        return Err(blame.at(&r.from, what, "a log range needs positive ends".into()));
    }
    let levels = (0..r.steps)
        .map(|k| {
            let f = k as f64 / (r.steps - 1) as f64;
            let v = if log {
                lo * (hi / lo).powf(f)
            } else {
                lo + (hi - lo) * f
            };
            let text = format!("{v} {u1}").trim().to_string();
            AxisLevel {
                label: text.clone(),
                value: v,
                action: Action::Layers {
                    presets: vec![],
                    set: vec![(key.to_string(), toml::Value::String(text))],
                },
            }
        })
        .collect();
    Ok((u1, levels))
}

/// The levels of `factors = [...]`, each multiplying `key`'s value.
fn factor_levels(factors: &[f64], key: &str) -> Vec<AxisLevel> {
    factors
        .iter()
        .map(|f| AxisLevel {
            label: format!("x{f}"),
            value: *f,
            action: Action::Factor {
                key: key.to_string(),
                factor: *f,
            },
        })
        .collect()
}

/// The levels of `[[axis.level]]` tables (value: the level's index if not given).
fn named_levels(levels: Vec<Level>) -> Vec<AxisLevel> {
    levels
        .into_iter()
        .enumerate()
        .map(|(i, l)| AxisLevel {
            label: l.label,
            value: l.value.unwrap_or(i as f64),
            action: Action::Layers {
                presets: l.presets,
                set: l.set.into_iter().collect(),
            },
        })
        .collect()
}

/// Check that every axis a `[[plot]]` or `[[claim]]` names is one of `axes`.
fn check_axis_names(spec: &SweepSpec, axes: &[Axis], blame: Blame) -> Result<(), SpecError> {
    let unknown = |name: &str| !axes.iter().any(|a| a.name == name);
    let message = |name: &str| {
        let names: Vec<&str> = axes.iter().map(|a| a.name.as_str()).collect();
        format!("no axis \"{name}\" (axes: {})", names.join(", "))
    };
    for p in &spec.plot {
        let named = [&p.x, &p.y, &p.rows, &p.columns, &p.series];
        if let Some(name) = named.into_iter().flatten().find(|n| unknown(n)) {
            return Err(blame.at(&p.file, &format!("plot \"{}\"", p.file), message(name)));
        }
    }
    for c in &spec.claim {
        let mut named = c.r#where.keys().chain(&c.along).chain(&c.over);
        if let Some(name) = named.find(|n| unknown(n)) {
            return Err(blame.at(&c.kind, &format!("claim \"{}\"", c.kind), message(name)));
        }
    }
    Ok(())
}

/// Every combination of the axes' levels, first axis outermost (at most 10 million
/// simulations, with `per_point` of them at each point).
fn grid_points(axes: &[Axis], per_point: usize, blame: Blame) -> Result<Vec<Point>, SpecError> {
    let n_points: usize = axes.iter().map(|a| a.levels.len()).product();
    if n_points.saturating_mul(per_point) > 10_000_000 {
        return Err(blame.at(
            "[sweep]",
            "sweep",
            "more than 10 million simulations".into(),
        ));
    }
    let points = (0..n_points)
        .map(|index| {
            let mut rest = index;
            let mut levels = vec![0; axes.len()];
            for (k, a) in axes.iter().enumerate().rev() {
                levels[k] = rest % a.levels.len();
                rest /= a.levels.len();
            }
            Point { index, levels }
        })
        .collect();
    Ok(points)
}

/// Merge the configuration preset `name` into `table`.
fn merge_preset(table: &mut toml::Table, name: &str) -> Result<(), String> {
    let Some((_, _, text)) = config::PRESETS.iter().find(|(n, _, _)| *n == name) else {
        let known: Vec<&str> = config::PRESETS.iter().map(|(n, _, _)| *n).collect();
        return Err(format!(
            "unknown preset \"{name}\"; known presets: {}",
            known.join(", ")
        ));
    };
    let origin = format!("preset {name}");
    let layer = config::parse_layer(text, &origin).map_err(|e| e.to_string())?;
    config::merge(table, layer, &origin, "").map_err(|e| e.to_string())
}

impl Grid {
    /// Expand `spec` (from `origin`, with its `text` for line numbers), checking every axis
    /// and resolving the configuration of every point.
    pub fn new(spec: SweepSpec, origin: &str, text: &str) -> Result<Self, SpecError> {
        let blame = Blame { origin, text };
        let angles_deg = position_angles(&spec.sweep.position_angles, blame)?;
        check_seeds(&spec.sweep.seeds, blame)?;
        let mut axes = Vec::new();
        for a in &spec.axis {
            let axis = expand_axis(a, &axes, blame)?;
            axes.push(axis);
        }
        check_axis_names(&spec, &axes, blame)?;
        let per_point = angles_deg.len().saturating_mul(spec.sweep.seeds.len());
        let points = grid_points(&axes, per_point, blame)?;
        let grid = Grid {
            spec,
            origin: origin.to_string(),
            text: text.to_string(),
            axes,
            angles_deg,
            points,
        };
        for p in &grid.points {
            grid.settings(&Sim {
                index: 0,
                point: p.index,
                angle: 0,
                seed: 0,
            })?;
        }
        Ok(grid)
    }

    /// Number of simulations.
    pub fn n_sims(&self) -> usize {
        self.points.len() * self.angles_deg.len() * self.spec.sweep.seeds.len()
    }

    /// Simulation `index`.
    pub fn sim(&self, index: usize) -> Sim {
        let (na, ns) = (self.angles_deg.len(), self.spec.sweep.seeds.len());
        Sim {
            index,
            point: index / (na * ns),
            angle: (index / ns) % na,
            seed: index % ns,
        }
    }

    /// The labels of a point, "separation = 2 deg, band = 43 GHz".
    pub fn describe(&self, point: usize) -> String {
        self.axes
            .iter()
            .zip(&self.points[point].levels)
            .map(|(a, &l)| format!("{} = {}", a.name, a.levels[l].label))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The master seed of a simulation: from the sweep seed and the position angle only, so
    /// every point sees the same draws at the same angle (as the paper kept everything but
    /// the varied parameter fixed) and the result never depends on which thread ran it.
    pub fn master_seed(&self, sim: &Sim) -> u64 {
        let s = self.spec.sweep.seeds[sim.seed];
        recordings::seeds::derive_seed(s, SWEEP_SEED_COMPONENT, &[sim.angle as u64])
            & (i64::MAX as u64)
    }

    /// Where problems with the sweep file are reported.
    fn blame(&self) -> Blame<'_> {
        Blame {
            origin: &self.origin,
            text: &self.text,
        }
    }

    /// The configuration of a simulation: the merged TOML and the resolved settings.
    pub fn settings(&self, sim: &Sim) -> Result<(Settings, String), SpecError> {
        let point = &self.points[sim.point];
        let mut table = self.base_table()?;
        for (axis, &l) in self.axes.iter().zip(&point.levels) {
            self.apply_level(&mut table, axis, &axis.levels[l])?;
        }
        for (key, value) in self.fixed_keys(sim) {
            set_path(&mut table, key, value).map_err(|e| self.blame().at("[sweep]", "sweep", e))?;
        }
        let (s, text) = config::resolve_table(table).map_err(|e| self.resolve_error(point, &e))?;
        if s.multiview.is_some() {
            return Err(self.blame().at(
                "multiview",
                "multiview.enabled",
                "sweeps do not run the MultiView path (aris run does)".to_string(),
            ));
        }
        Ok((s, text))
    }

    /// The configuration under the axes: the built-in default, `[sweep] presets`, `[config]`.
    fn base_table(&self) -> Result<toml::Table, SpecError> {
        let presets = self.spec.sweep.presets.clone();
        let mut table = config::merged_table(&config::Sources {
            presets: &presets,
            file: None,
        })
        .map_err(|e| self.blame().at("presets", "sweep.presets", e.to_string()))?;
        let cfg_origin = format!("{} [config]", self.origin);
        config::merge(&mut table, self.spec.config.clone(), &cfg_origin, "")
            .map_err(|e| self.blame().at("[config]", "[config]", e.to_string()))?;
        Ok(table)
    }

    /// Apply one axis level to the configuration: its presets and keys, or its factor.
    fn apply_level(
        &self,
        table: &mut toml::Table,
        axis: &Axis,
        level: &AxisLevel,
    ) -> Result<(), SpecError> {
        let what = format!("axis \"{}\", level {}", axis.name, level.label);
        let bad = |needle: &str, message: String| self.blame().at(needle, &what, message);
        match &level.action {
            Action::Layers { presets, set } => {
                for name in presets {
                    merge_preset(table, name).map_err(|e| bad(name, e))?;
                }
                for (key, value) in set {
                    set_path(table, key, value.clone()).map_err(|e| bad(key, e))?;
                }
            }
            Action::Factor { key, factor } => {
                let v = get_path(table, key)
                    .ok_or_else(|| bad(key, format!("the configuration has no key `{key}`")))?;
                let v = scaled(v, *factor).ok_or_else(|| {
                    bad(key, format!("`{key}` = {v} is not a number or quantity"))
                })?;
                set_path(table, key, v).map_err(|e| bad(key, e))?;
            }
        }
        Ok(())
    }

    /// The keys the sweep itself sets over the axes: `[sweep]`'s switches, the simulation's
    /// position angle and master seed.
    fn fixed_keys(&self, sim: &Sim) -> Vec<(&'static str, toml::Value)> {
        let sw = &self.spec.sweep;
        let mut fixed: Vec<(&str, toml::Value)> = Vec::new();
        if sw.space_baselines_only {
            fixed.push(("imaging.baselines", toml::Value::String("space".into())));
        }
        if sw.no_atmospheric_systematic_errors {
            fixed.push((
                "troposphere.static_zenith_error",
                toml::Value::String("0 cm".into()),
            ));
            fixed.push(("ionosphere.static_vtec_error_tecu", toml::Value::Float(0.0)));
        }
        fixed.push((
            "sources.position_angle",
            toml::Value::String(format!("{} deg", self.angles_deg[sim.angle])),
        ));
        fixed.push((
            "observation.seed",
            toml::Value::Integer(self.master_seed(sim) as i64),
        ));
        fixed
    }

    /// A point whose configuration does not resolve, at the line of the first bad key.
    fn resolve_error(&self, point: &Point, e: &config::ConfigErrors) -> SpecError {
        let first_key = e.0.first().map(|x| match x {
            ConfigError::Type { key, .. }
            | ConfigError::Invalid { key, .. }
            | ConfigError::UnknownKey { key, .. } => key.clone(),
            _ => String::new(),
        });
        let needle = first_key
            .as_deref()
            .and_then(|k| k.rsplit('.').next())
            .unwrap_or("");
        self.blame().at(
            needle,
            &format!("point {} ({})", point.index, self.describe(point.index)),
            e.to_string().trim_end().to_string(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_path_reaches_arrays_and_refuses_unknown_keys() {
        let mut t: toml::Table = "a = 1\n[[space]]\nodda = \"4 cm\"\n[[space]]\nodda = \"1 cm\"\n"
            .parse()
            .unwrap();
        set_path(&mut t, "space.odda", toml::Value::String("8 cm".into())).unwrap();
        assert_eq!(t["space"][1]["odda"].as_str(), Some("8 cm"));
        set_path(&mut t, "space[0].odda", toml::Value::String("2 cm".into())).unwrap();
        assert_eq!(t["space"][0]["odda"].as_str(), Some("2 cm"));
        assert!(set_path(&mut t, "space.oda", toml::Value::Integer(1)).is_err());
        assert!(set_path(&mut t, "b", toml::Value::Integer(1)).is_err());
        assert_eq!(
            scaled(&toml::Value::String("200 mJy".into()), 0.5),
            Some(toml::Value::String("100 mJy".into()))
        );
    }
}
