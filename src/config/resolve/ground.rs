//! `[ground]`: the ground antennas (by catalogue code or named network, and the user's own
//! `[[ground.antenna]]`), their elevation limit, zenith SEFD and opacity (one for all, or each
//! antenna's catalogue SEFD in the observing band with `sefd_zenith = "catalogue"`), and in
//! multi-frequency phase referencing the SEFD and opacity on the calibrator.

use std::f64::consts::PI;

use pipeline::GroundOverride;
use stations::catalogue::{self, CatalogueStation, SitePosition};

use super::Resolver;
use crate::config::quantity::{Dimension, parse};
use crate::config::raw::{OneOrMany, RawAntenna, RawGround};

/// The value of `sefd_zenith` (and `calibrator_sefd_zenith`) that takes each antenna's SEFD
/// from the catalogue.
const CATALOGUE: &str = "catalogue";

/// Geocentric distances a ground antenna may have, m (the Dead Sea shore to above the
/// highest observatory, with the ellipsoid's flattening).
const GROUND_RADIUS_M: std::ops::RangeInclusive<f64> = 6.345e6..=6.390e6;

/// `[ground]`, resolved.
pub(super) struct Ground {
    /// Antenna codes, in stream order.
    pub stations: Vec<String>,
    /// Elevation limit, rad.
    pub elevation_limit_rad: f64,
    /// Zenith SEFD, Jy (with per-antenna SEFDs: their geometric mean, which stands for the
    /// array where one number does).
    pub sefd_zenith_jy: f64,
    /// Zenith opacity at the target's frequency.
    pub zenith_opacity: f64,
    /// Zenith SEFD on the calibrator, Jy, if `ground.calibrator_sefd_zenith` is given.
    pub calibrator_sefd_zenith_jy: Option<f64>,
    /// Zenith opacity on the calibrator, if `ground.calibrator_zenith_opacity` is given.
    pub calibrator_zenith_opacity: Option<f64>,
    /// What antennas have of their own.
    pub overrides: Vec<GroundOverride>,
}

/// The sky frequencies the SEFDs are needed at, Hz: the target's, and the calibrator's in
/// multi-frequency phase referencing.
pub(super) struct Bands {
    pub target_hz: f64,
    pub calibrator_hz: Option<f64>,
}

/// Resolve `[ground]` at the sky frequencies `bands`.
pub(super) fn resolve(r: &mut Resolver, g: &RawGround, bands: &Bands) -> Ground {
    use Dimension::*;
    let known = match catalogue::catalogue() {
        Ok(c) => c,
        Err(e) => {
            r.fail("ground.stations", e.to_string());
            &[]
        }
    };
    let stations = station_list(r, g, known);
    let positive = |v: f64| v > 0.0;
    let elevation_limit_rad = r.ranged(
        "ground.elevation_limit",
        &g.elevation_limit,
        Angle,
        |v| (0.0..PI / 2.0).contains(&v),
        "must be from 0 to (less than) 90 deg",
    );
    let from_catalogue = g.sefd_zenith.trim() == CATALOGUE;
    let sefd_zenith_jy = if from_catalogue {
        f64::NAN
    } else {
        r.ranged(
            "ground.sefd_zenith",
            &g.sefd_zenith,
            FluxDensity,
            positive,
            "must be positive, or \"catalogue\"",
        )
    };
    if !(g.zenith_opacity >= 0.0 && g.zenith_opacity < 5.0) {
        r.fail(
            "ground.zenith_opacity",
            format!("{}: must be from 0 to 5", g.zenith_opacity),
        );
    }
    let cal_from_catalogue = g.calibrator_sefd_zenith.as_deref().map(str::trim) == Some(CATALOGUE);
    let calibrator_sefd_zenith_jy = match &g.calibrator_sefd_zenith {
        Some(_) if cal_from_catalogue => None,
        Some(text) => Some(r.ranged(
            "ground.calibrator_sefd_zenith",
            text,
            FluxDensity,
            positive,
            "must be positive, or \"catalogue\"",
        )),
        None => {
            if bands.calibrator_hz.is_some() {
                r.fail(
                    "ground.calibrator_sefd_zenith",
                    "the calibrator is observed at another frequency than the target (frequency.calibrator_sky_frequency): give the ground antennas' zenith SEFD at that frequency, or \"catalogue\"",
                );
            }
            None
        }
    };
    if let Some(cal_opacity) = g.calibrator_zenith_opacity
        && !(0.0..5.0).contains(&cal_opacity)
    {
        r.fail(
            "ground.calibrator_zenith_opacity",
            format!("{cal_opacity}: must be from 0 to 5"),
        );
    }
    let mode = SefdMode {
        target: from_catalogue,
        calibrator: cal_from_catalogue && bands.calibrator_hz.is_some(),
    };
    let overrides = overrides(r, g, known, &stations, bands, mode, elevation_limit_rad);
    let sefd_zenith_jy = if from_catalogue {
        geometric_mean(overrides.iter().filter_map(|o| o.sefd_zenith_jy))
    } else {
        sefd_zenith_jy
    };
    Ground {
        stations,
        elevation_limit_rad,
        sefd_zenith_jy,
        zenith_opacity: g.zenith_opacity,
        calibrator_sefd_zenith_jy,
        calibrator_zenith_opacity: g.calibrator_zenith_opacity,
        overrides,
    }
}

/// Which SEFDs come from the catalogue.
#[derive(Clone, Copy)]
struct SefdMode {
    target: bool,
    calibrator: bool,
}

/// The geometric mean (1 Jy for none: only reached with other problems reported).
fn geometric_mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v.ln(), n + 1));
    if n == 0 { 1.0 } else { (sum / n as f64).exp() }
}

/// The antenna codes in stream order: `ground.network`'s members if given, else
/// `ground.stations` (each entry a code or a network's name), then every
/// `[[ground.antenna]]` not listed yet. Codes are matched without regard to case and kept as
/// the catalogue writes them.
fn station_list(r: &mut Resolver, g: &RawGround, known: &[CatalogueStation]) -> Vec<String> {
    let (entries, key) = match &g.network {
        Some(n) => (n.names(), "ground.network"),
        None => (g.stations.clone(), "ground.stations"),
    };
    let mut out: Vec<String> = Vec::new();
    for (k, entry) in entries.iter().enumerate() {
        let at = match &g.network {
            Some(OneOrMany::One(_)) => key.to_string(),
            _ => format!("{key}[{k}]"),
        };
        if let Ok(Some(net)) = catalogue::network(entry) {
            for code in &net.stations {
                if !out.contains(code) {
                    out.push(code.clone());
                }
            }
            continue;
        }
        if key == "ground.network" {
            r.fail(
                &at,
                format!("unknown network \"{entry}\"; known: {}", network_names()),
            );
            continue;
        }
        let own = g.antenna.iter().find(|a| a.code == *entry);
        let code = match (
            known.iter().find(|s| s.code.eq_ignore_ascii_case(entry)),
            own,
        ) {
            (_, Some(a)) => a.code.clone(),
            (Some(s), None) => s.code.clone(),
            (None, None) => {
                r.fail(
                    &at,
                    format!(
                        "unknown station \"{entry}\": not in the catalogue ({}), not a network ({}), and no [[ground.antenna]] has this code",
                        known.iter().map(|s| s.code.as_str()).collect::<Vec<_>>().join(", "),
                        network_names()
                    ),
                );
                continue;
            }
        };
        if out.contains(&code) {
            r.fail(&at, format!("station \"{code}\" is listed twice"));
            continue;
        }
        out.push(code);
    }
    for (k, a) in g.antenna.iter().enumerate() {
        if g.antenna[..k].iter().any(|b| b.code == a.code) {
            r.fail(
                &format!("ground.antenna[{k}].code"),
                format!("antenna \"{}\" is defined twice", a.code),
            );
        } else if !out.contains(&a.code) {
            out.push(a.code.clone());
        }
    }
    out
}

fn network_names() -> String {
    catalogue::networks()
        .map(|n| {
            n.iter()
                .map(|n| n.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default()
}

/// Each antenna's own values: its `[[ground.antenna]]` entry, else (for a catalogue antenna)
/// its catalogue SEFD in the observing band when the SEFDs come from the catalogue, and its
/// elevation limit when above the array's.
fn overrides(
    r: &mut Resolver,
    g: &RawGround,
    known: &[CatalogueStation],
    stations: &[String],
    bands: &Bands,
    mode: SefdMode,
    array_limit_rad: f64,
) -> Vec<GroundOverride> {
    let mut out = Vec::new();
    for (k, code) in stations.iter().enumerate() {
        let entry = known.iter().find(|s| s.code.eq_ignore_ascii_case(code));
        let own = g.antenna.iter().position(|a| a.code == *code);
        let mut o = GroundOverride {
            code: code.clone(),
            ..GroundOverride::default()
        };
        if let Some(s) = entry {
            let at = format!("ground.stations[{k}]");
            if mode.target {
                o.sefd_zenith_jy = catalogue_sefd(r, s, bands.target_hz, &at, own.is_some());
            }
            if let (true, Some(cal_hz)) = (mode.calibrator, bands.calibrator_hz) {
                o.calibrator_sefd_zenith_jy = catalogue_sefd(r, s, cal_hz, &at, own.is_some());
            }
            if s.elevation_limit_rad > array_limit_rad {
                o.elevation_limit_rad = Some(s.elevation_limit_rad);
            }
        }
        if let Some(i) = own {
            antenna(r, &g.antenna[i], i, entry.is_some(), bands, mode, &mut o);
        }
        if o != (GroundOverride {
            code: code.clone(),
            ..GroundOverride::default()
        }) {
            out.push(o);
        }
    }
    out
}

/// The catalogue SEFD of antenna `s` at `frequency_hz`; a problem at `key` if it has no band
/// there, unless `[[ground.antenna]]` may still give one (`own`).
fn catalogue_sefd(
    r: &mut Resolver,
    s: &CatalogueStation,
    frequency_hz: f64,
    key: &str,
    own: bool,
) -> Option<f64> {
    match s.band_at(frequency_hz) {
        Some(b) => Some(b.sefd_jy),
        None if own => None,
        None => {
            let bands: Vec<String> = s
                .bands
                .iter()
                .map(|b| format!("{} cm", b.wavelength_cm))
                .collect();
            r.fail(
                key,
                format!(
                    "{} ({}) does not observe at {:.3} GHz: its catalogue bands are {}; give its SEFD in a [[ground.antenna]] or leave it out",
                    s.code,
                    s.name,
                    frequency_hz / 1e9,
                    bands.join(", ")
                ),
            );
            None
        }
    }
}

/// One `[[ground.antenna]]` (index `i`) into `o`: its name, position, SEFDs, opacities,
/// elevation limit and `C_w`; `in_catalogue` is whether it may take the catalogue's position.
fn antenna(
    r: &mut Resolver,
    a: &RawAntenna,
    i: usize,
    in_catalogue: bool,
    bands: &Bands,
    mode: SefdMode,
    o: &mut GroundOverride,
) {
    use Dimension::*;
    let key = |k: &str| format!("ground.antenna[{i}].{k}");
    o.name = a.name.clone();
    o.position = site_position(
        r,
        &key,
        SiteKeys {
            code: &a.code,
            position: &a.position,
            latitude: &a.latitude,
            longitude: &a.longitude,
            height: &a.height,
        },
        in_catalogue,
    );
    let positive = |v: f64| v > 0.0;
    let sefd_at = |r: &mut Resolver, hz: f64, single: &Option<String>, single_key: &str| match (
        single,
        &a.sefd_bands,
    ) {
        (Some(_), Some(_)) => {
            r.fail(&key(single_key), "give either this or sefd_bands, not both");
            None
        }
        (Some(text), None) => Some(r.ranged(
            &key(single_key),
            text,
            FluxDensity,
            positive,
            "must be positive",
        )),
        (None, Some(table)) => band_sefd(r, table, hz, &key("sefd_bands")),
        (None, None) => None,
    };
    if let Some(v) = sefd_at(r, bands.target_hz, &a.sefd_zenith, "sefd_zenith") {
        o.sefd_zenith_jy = Some(v);
    }
    if let Some(cal_hz) = bands.calibrator_hz
        && let Some(v) = sefd_at(
            r,
            cal_hz,
            &a.calibrator_sefd_zenith,
            "calibrator_sefd_zenith",
        )
    {
        o.calibrator_sefd_zenith_jy = Some(v);
    }
    let reported = r.failed(&[&key("sefd_zenith"), &key("sefd_bands")]);
    if mode.target && o.sefd_zenith_jy.is_none() && !reported {
        r.fail(
            &key("sefd_zenith"),
            format!(
                "antenna \"{}\" has no SEFD at the target's frequency (ground.sefd_zenith = \"catalogue\"): give sefd_zenith or sefd_bands",
                a.code
            ),
        );
    }
    let reported = r.failed(&[&key("calibrator_sefd_zenith"), &key("sefd_bands")]);
    if mode.calibrator && o.calibrator_sefd_zenith_jy.is_none() && !reported {
        r.fail(
            &key("calibrator_sefd_zenith"),
            format!(
                "antenna \"{}\" has no SEFD at the calibrator's frequency: give calibrator_sefd_zenith or sefd_bands",
                a.code
            ),
        );
    }
    for (name, value, slot) in [
        ("zenith_opacity", a.zenith_opacity, &mut o.zenith_opacity),
        (
            "calibrator_zenith_opacity",
            a.calibrator_zenith_opacity,
            &mut o.calibrator_zenith_opacity,
        ),
    ] {
        if let Some(v) = value {
            if (0.0..5.0).contains(&v) {
                *slot = Some(v);
            } else {
                r.fail(&key(name), format!("{v}: must be from 0 to 5"));
            }
        }
    }
    if let Some(text) = &a.elevation_limit {
        o.elevation_limit_rad = Some(r.ranged(
            &key("elevation_limit"),
            text,
            Angle,
            |v| (0.0..PI / 2.0).contains(&v),
            "must be from 0 to (less than) 90 deg",
        ));
    }
    if let Some(c_w) = a.c_w {
        if c_w > 0.0 && c_w.is_finite() {
            o.c_w = Some(c_w);
        } else {
            r.fail(&key("c_w"), format!("{c_w}: must be positive"));
        }
    }
}

/// The SEFD of a `sefd_bands` table at `hz`: the entry whose frequency is nearest in ratio,
/// if within 20 % (the catalogue's rule, `CatalogueStation::band_at`).
fn band_sefd(
    r: &mut Resolver,
    table: &std::collections::BTreeMap<String, String>,
    hz: f64,
    key: &str,
) -> Option<f64> {
    let mut best: Option<(f64, f64)> = None;
    for (freq, sefd) in table {
        let f = match parse(freq, Dimension::Frequency) {
            Ok(f) if f > 0.0 => f,
            _ => {
                r.fail(
                    key,
                    format!("\"{freq}\": each key must be a sky frequency, e.g. \"22 GHz\""),
                );
                continue;
            }
        };
        let s = match parse(sefd, Dimension::FluxDensity) {
            Ok(s) if s > 0.0 => s,
            _ => {
                r.fail(
                    key,
                    format!("\"{freq}\" = \"{sefd}\": must be a positive flux density"),
                );
                continue;
            }
        };
        let ratio = (hz / f).ln().abs();
        if ratio <= 1.2f64.ln() && best.is_none_or(|(b, _)| ratio < b) {
            best = Some((ratio, s));
        }
    }
    if best.is_none() && !r.failed(&[key]) {
        r.fail(key, format!("no band within 20 % of {:.3} GHz", hz / 1e9));
    }
    best.map(|(_, s)| s)
}

/// The position keys of a site as written: `position` (ITRF X, Y, Z) or `latitude`,
/// `longitude` and `height` (WGS84).
pub(super) struct SiteKeys<'a> {
    /// The antenna's code (named in messages).
    pub code: &'a str,
    /// ITRF X, Y, Z with units.
    pub position: &'a Option<Vec<String>>,
    /// WGS84 geodetic latitude.
    pub latitude: &'a Option<String>,
    /// WGS84 east longitude.
    pub longitude: &'a Option<String>,
    /// WGS84 ellipsoidal height.
    pub height: &'a Option<String>,
}

/// The position of a site (`[[ground.antenna]]` or a tracking antenna, its keys under `key`):
/// `position` (ITRF X, Y, Z) or `latitude`, `longitude` and `height` (WGS84), or none for a
/// catalogue antenna (`in_catalogue`: its catalogue position).
pub(super) fn site_position(
    r: &mut Resolver,
    key: &dyn Fn(&str) -> String,
    a: SiteKeys,
    in_catalogue: bool,
) -> Option<SitePosition> {
    use Dimension::*;
    let geodetic = [a.latitude, a.longitude, a.height];
    let xyz = match (a.position, geodetic.iter().any(|v| v.is_some())) {
        (Some(_), true) => {
            r.fail(
                &key("position"),
                "give either position or latitude, longitude and height, not both",
            );
            return None;
        }
        (None, false) => {
            if !in_catalogue {
                r.fail(&key("position"), format!("antenna \"{}\" is not in the catalogue: give its position (ITRF X, Y, Z) or latitude, longitude and height", a.code));
            }
            return None;
        }
        (Some(p), false) => {
            if p.len() != 3 {
                r.fail(&key("position"), format!("{} values: give ITRF X, Y and Z, e.g. [\"4033947.26 m\", \"486990.79 m\", \"4900431.00 m\"]", p.len()));
                return None;
            }
            let v: Vec<f64> = p
                .iter()
                .map(|t| r.quantity(&key("position"), t, Length))
                .collect();
            [v[0], v[1], v[2]]
        }
        (None, true) => {
            let (Some(lat), Some(lon), Some(h)) = (a.latitude, a.longitude, a.height) else {
                r.fail(
                    &key("latitude"),
                    "give latitude, longitude and height together",
                );
                return None;
            };
            let lat = r.ranged(
                &key("latitude"),
                lat,
                Angle,
                |v| v.abs() <= PI / 2.0,
                "must be from -90 to 90 deg",
            );
            let lon = r.quantity(&key("longitude"), lon, Angle);
            let h = r.ranged(
                &key("height"),
                h,
                Length,
                |v| (-500.0..9000.0).contains(&v),
                "must be from -500 m to 9 km (above the WGS84 ellipsoid)",
            );
            if !(lat.is_finite() && lon.is_finite() && h.is_finite()) {
                return None;
            }
            match SitePosition::from_geodetic(lon, lat, h) {
                Ok(p) => p.itrf_m(0.0).into(),
                Err(e) => {
                    r.fail(&key("latitude"), e.to_string());
                    return None;
                }
            }
        }
    };
    if !xyz.iter().all(|v| v.is_finite()) {
        return None;
    }
    let radius = (xyz[0].powi(2) + xyz[1].powi(2) + xyz[2].powi(2)).sqrt();
    if !GROUND_RADIUS_M.contains(&radius) {
        r.fail(
            &key("position"),
            format!("{:.1} km from the geocentre: a ground antenna is 6345 to 6390 km from it (ITRF metres?)", radius / 1e3),
        );
        return None;
    }
    Some(SitePosition::fixed(xyz))
}
