//! `[[space]]`: the orbiting antennas, each the station stage's own [`SpaceSpec`]: its orbit
//! (table 4-2's Keplerian elements, or `orbit = { tle = [...] }`, `{ tle_file = "..." }`,
//! `{ oem = "..." }`), SEFD, orbit-determination error, and data link (section 4.1.5).
//!
//! A TLE or an ephemeris is read, parsed and planned on the observation here, so that a bad
//! line, a TLE too far from the observation or an ephemeris that does not cover it is
//! reported by `space[k].orbit.…` before anything runs; files are read relative to the
//! current directory. With `orbit` given, the Keplerian keys and `j2` are not used.
//!
//! The orbit's own checks (`stations::orbit::KeplerOrbit::from_heights`: the perigee above
//! the surface and not above the apogee) are restated here by key rather than called, since
//! they stop at the first problem; whatever this accepts, the orbit accepts (a test below
//! holds the two together). The tracking network and the blocked sector are the stations
//! crate's own ([`TrackingNetwork::vsop`], [`BlockedSector::from_deg`]).

use std::f64::consts::PI;

use stations::array::{OrbitHeights, SpaceSpec};
use stations::catalogue;
use stations::ephemeris::SpaceOrbit;
use stations::geometric_errors::OrbitFrame;
use stations::oem::Oem;
use stations::time::ObservingEpoch;
use stations::tle::Tle;
use stations::tracking::{
    BlockedSector, LinkAntennaMask, SpaceLink, TrackingNetwork, TrackingStation,
};
use stations::vlba::GroundStation;

use super::ground::{SiteKeys, site_position};

use super::Resolver;
use super::observation::Observation;
use crate::config::quantity::Dimension;
use crate::config::raw::{RawOrbit, RawSpace};

/// Resolve every `[[space]]` antenna; `ground` lists the ground antennas' codes (a name is
/// used once in the array), `multi_frequency` is whether the calibrator is observed at
/// another frequency (then each antenna's SEFD there is required), and `observation` is
/// when the orbit must be known.
pub(super) fn resolve(
    r: &mut Resolver,
    space: &[RawSpace],
    ground: &[String],
    multi_frequency: bool,
    observation: &Observation,
) -> Vec<SpaceSpec> {
    let mut out = Vec::new();
    for (k, sp) in space.iter().enumerate() {
        let key = |name: &str| format!("space[{k}].{name}");
        if sp.name.trim().is_empty()
            || ground.contains(&sp.name)
            || space[..k].iter().any(|o| o.name == sp.name)
        {
            r.fail(
                &key("name"),
                format!(
                    "\"{}\" must be a non-empty name used by no other station",
                    sp.name
                ),
            );
        }
        out.push(antenna(r, sp, &key, multi_frequency, observation));
    }
    out
}

/// One orbiting antenna but its name's uniqueness; `key` names its keys.
fn antenna(
    r: &mut Resolver,
    sp: &RawSpace,
    key: &dyn Fn(&str) -> String,
    multi_frequency: bool,
    observation: &Observation,
) -> SpaceSpec {
    let positive = |v: f64| v > 0.0;
    let orbit = match &sp.orbit {
        None => {
            let elements = orbit(r, sp, key);
            if elements.perigee_height_m > elements.apogee_height_m {
                r.fail(
                    &key("perigee_height"),
                    format!(
                        "{} is above the apogee height {}",
                        sp.perigee_height, sp.apogee_height
                    ),
                );
            }
            SpaceOrbit::Kepler {
                elements,
                j2: sp.j2,
            }
        }
        Some(given) => orbit_source(r, given, key, observation),
    };
    let link = space_link(r, sp, key, observation);
    let sefd_jy = r.ranged(
        &key("sefd"),
        &sp.sefd,
        Dimension::FluxDensity,
        positive,
        "must be positive",
    );
    let calibrator_sefd_jy = match &sp.calibrator_sefd {
        Some(text) => Some(r.ranged(
            &key("calibrator_sefd"),
            text,
            Dimension::FluxDensity,
            positive,
            "must be positive",
        )),
        None => {
            if multi_frequency {
                r.fail(
                    &key("calibrator_sefd"),
                    "the calibrator is observed at another frequency than the target (frequency.calibrator_sky_frequency): give this antenna's SEFD at that frequency",
                );
            }
            None
        }
    };
    let odda_m = r.ranged(
        &key("odda"),
        &sp.odda,
        Dimension::Length,
        |v| (0.0..=1000.0).contains(&v),
        "must be from 0 to 1000 m",
    );
    let od_frame = match sp.od_frame.as_deref() {
        None | Some("terrestrial") => OrbitFrame::Terrestrial,
        Some("celestial") => OrbitFrame::Celestial,
        Some(other) => {
            r.fail(
                &key("od_frame"),
                format!("\"{other}\" must be \"terrestrial\" or \"celestial\""),
            );
            OrbitFrame::Terrestrial
        }
    };
    SpaceSpec {
        code: sp.name.clone(),
        sefd_jy,
        calibrator_sefd_jy,
        od_frame,
        orbit,
        eclipse: sp.eclipse,
        link,
        odda_m,
    }
}

/// `space[k].orbit`: a TLE (given or from a file) or an OEM ephemeris, read and planned on
/// the observation; every problem by its key. A stand-in Keplerian orbit (table 4-2's) is
/// returned with a problem reported, so that the other keys are still checked.
fn orbit_source(
    r: &mut Resolver,
    given: &RawOrbit,
    key: &dyn Fn(&str) -> String,
    observation: &Observation,
) -> SpaceOrbit {
    let stand_in = SpaceOrbit::Kepler {
        elements: OrbitHeights {
            inclination_rad: 31f64.to_radians(),
            raan_rad: PI,
            argument_of_perigee_rad: -PI / 2.0,
            apogee_height_m: 25_000e3,
            perigee_height_m: 1_000e3,
            perigee_time_s: 0.0,
        },
        j2: false,
    };
    let (name, read) = match (&given.tle, &given.tle_file, &given.oem) {
        (Some(lines), None, None) => ("orbit.tle", tle_lines(lines)),
        (None, Some(path), None) => ("orbit.tle_file", tle_file(path)),
        (None, None, Some(path)) => (
            "orbit.oem",
            Oem::read(std::path::Path::new(path))
                .map(|o| SpaceOrbit::Oem(std::sync::Arc::new(o)))
                .map_err(|e| e.to_string()),
        ),
        _ => {
            r.fail(
                &key("orbit"),
                "give exactly one of tle = [\"1 ...\", \"2 ...\"], tle_file = \"...\" or oem = \"...\"",
            );
            return stand_in;
        }
    };
    let orbit = match read {
        Ok(o) => o,
        Err(message) => {
            r.fail(&key(name), message);
            return stand_in;
        }
    };
    // The observation's own keys are reported by themselves; the orbit is then not planned.
    if let Ok(epoch) = ObservingEpoch::parse_utc(&observation.start_utc)
        && !r.failed(&["observation.start", "observation.duration"])
        && let Err(e) = orbit.plan(&epoch, observation.duration_s)
    {
        r.fail(&key(name), e.to_string());
        return stand_in;
    }
    orbit
}

/// A TLE given as its two lines.
fn tle_lines(lines: &[String]) -> Result<SpaceOrbit, String> {
    match lines {
        [l1, l2] => Tle::parse(l1, l2)
            .map(|t| SpaceOrbit::Tle(Box::new(t)))
            .map_err(|e| e.to_string()),
        _ => Err(format!(
            "a TLE is two lines, [\"1 ...\", \"2 ...\"]; {} given",
            lines.len()
        )),
    }
}

/// A TLE from a file: its two lines, or a name line and the two lines.
fn tle_file(path: &str) -> Result<SpaceOrbit, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path} cannot be read: {e}"))?;
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let pair = match lines.as_slice() {
        [l1, l2] | [_, l1, l2] => [l1.to_string(), l2.to_string()],
        _ => {
            return Err(format!(
                "{path} holds {} lines; give one TLE: two lines, or a name line and two lines",
                lines.len()
            ));
        }
    };
    tle_lines(&pair).map_err(|e| format!("{path}: {e}"))
}

/// The orbit of one antenna (table 4-2), each element by its key.
fn orbit(r: &mut Resolver, sp: &RawSpace, key: &dyn Fn(&str) -> String) -> OrbitHeights {
    use Dimension::*;
    OrbitHeights {
        inclination_rad: r.ranged(
            &key("inclination"),
            &sp.inclination,
            Angle,
            |v| (0.0..=PI).contains(&v),
            "must be 0 to 180 deg",
        ),
        raan_rad: r.quantity(&key("raan"), &sp.raan, Angle),
        argument_of_perigee_rad: r.quantity(
            &key("argument_of_perigee"),
            &sp.argument_of_perigee,
            Angle,
        ),
        apogee_height_m: r.ranged(
            &key("apogee_height"),
            &sp.apogee_height,
            Length,
            |v| v > 0.0,
            "must be positive",
        ),
        perigee_height_m: r.ranged(
            &key("perigee_height"),
            &sp.perigee_height,
            Length,
            |v| v > 0.0,
            "must be above the surface",
        ),
        perigee_time_s: r.quantity(&key("perigee_time"), &sp.perigee_time, Time),
    }
}

/// The data-link constraint of one orbiting antenna (section 4.1.5, conditions 2 and 3), or
/// `None` with no tracking station listed (its other keys are checked either way).
fn space_link(
    r: &mut Resolver,
    sp: &RawSpace,
    key: &dyn Fn(&str) -> String,
    observation: &Observation,
) -> Option<SpaceLink> {
    let limits = tracking_elevation_limits(r, sp, key);
    let link_limit = r.ranged(
        &key("link_elevation_limit"),
        &sp.link_elevation_limit,
        Dimension::Angle,
        |v| (-PI / 2.0..PI / 2.0).contains(&v),
        "must be within +-90 deg",
    );
    let below = r.ranged(
        &key("link_blocked_below"),
        &sp.link_blocked_below,
        Dimension::Angle,
        |v| (-PI / 2.0..=PI / 2.0).contains(&v),
        "must be within +-90 deg",
    );
    let azimuths: Vec<f64> = sp
        .link_blocked_azimuth
        .iter()
        .map(|a| {
            r.ranged(
                &key("link_blocked_azimuth"),
                a,
                Dimension::Angle,
                |v| (0.0..=2.0 * PI).contains(&v),
                "must be 0 to 360 deg",
            )
        })
        .collect();
    if !(azimuths.is_empty() || azimuths.len() == 2) {
        r.fail(
            &key("link_blocked_azimuth"),
            "give [start, end] of the blocked sector, or [] for none",
        );
    }
    unlisted_tracking_antennas(r, sp, key);
    if sp.tracking_stations.is_empty() {
        return None;
    }
    let network = tracking_network(r, sp, key, &limits, observation)?;
    let blocked = match azimuths.as_slice() {
        [a, b] if a.is_finite() && b.is_finite() && below.is_finite() => {
            match BlockedSector::from_deg(a.to_degrees(), b.to_degrees(), -90.0, below.to_degrees())
            {
                Ok(sector) => vec![sector],
                Err(e) => {
                    r.fail(&key("link_blocked_azimuth"), e.to_string());
                    Vec::new()
                }
            }
        }
        _ => Vec::new(),
    };
    Some(SpaceLink {
        network,
        mask: LinkAntennaMask {
            elevation_limit_rad: link_limit,
            blocked,
        },
    })
}

/// One elevation limit per listed tracking station, rad (a single value applies to all).
fn tracking_elevation_limits(
    r: &mut Resolver,
    sp: &RawSpace,
    key: &dyn Fn(&str) -> String,
) -> Vec<f64> {
    let limits: Vec<f64> = sp
        .tracking_elevation_limits
        .iter()
        .enumerate()
        .map(|(k, text)| {
            r.ranged(
                &format!("{}[{k}]", key("tracking_elevation_limits")),
                text,
                Dimension::Angle,
                |v| (0.0..PI / 2.0).contains(&v),
                "must be from 0 to (less than) 90 deg",
            )
        })
        .collect();
    if !(limits.len() == 1 || limits.len() == sp.tracking_stations.len()) {
        r.fail(
            &key("tracking_elevation_limits"),
            format!(
                "give one limit for all tracking stations or one per station ({} listed, {} limits)",
                sp.tracking_stations.len(),
                limits.len()
            ),
        );
    }
    limits
}

/// The listed tracking stations, each with its elevation limit: a code of the VSOP network,
/// of one of `space[k].tracking_antenna` (the user's own, by position) or of the ground
/// catalogue (its position at the observation's start); `None` only if the VSOP network itself
/// cannot be read.
fn tracking_network(
    r: &mut Resolver,
    sp: &RawSpace,
    key: &dyn Fn(&str) -> String,
    limits: &[f64],
    observation: &Observation,
) -> Option<TrackingNetwork> {
    let network = match TrackingNetwork::vsop() {
        Ok(n) => n,
        Err(e) => {
            r.fail(&key("tracking_stations"), e.to_string());
            return None;
        }
    };
    let own = own_tracking_antennas(r, sp, key);
    // Catalogue positions move with the plates: taken at the start (0 if it was refused).
    let mjd = ObservingEpoch::parse_utc(&observation.start_utc)
        .ok()
        .and_then(|e| e.utc(0.0).ok())
        .map_or(0.0, |t| t.mjd());
    let mut chosen = Vec::new();
    for (k, code) in sp.tracking_stations.iter().enumerate() {
        let item = format!("{}[{k}]", key("tracking_stations"));
        let found = match network.stations.iter().find(|s| &s.station.code == code) {
            Some(s) => Ok(Some(s.station.clone())),
            None => match own.iter().find(|(c, _)| c == code) {
                Some((_, site)) => Ok(site.clone()),
                None => catalogue_site(code, mjd),
            },
        };
        let site = match found {
            Ok(Some(site)) => site,
            // An own antenna whose position was refused (reported by its own key).
            Ok(None) => continue,
            Err(message) => {
                let known: Vec<&str> = network
                    .stations
                    .iter()
                    .map(|s| s.station.code.as_str())
                    .collect();
                r.fail(
                    &item,
                    format!(
                        "unknown tracking station \"{code}\" ({message}); known: {}, any antenna of the ground catalogue, or one of space[].tracking_antenna",
                        known.join(", ")
                    ),
                );
                continue;
            }
        };
        chosen.push(TrackingStation {
            station: site,
            elevation_limit_rad: limits.get(k).or(limits.first()).copied().unwrap_or(0.0),
        });
    }
    Some(TrackingNetwork { stations: chosen })
}

/// Every `space[k].tracking_antenna` must be listed in `tracking_stations` (which gives the
/// order and the elevation limits): one that is not is refused by its code's key.
fn unlisted_tracking_antennas(r: &mut Resolver, sp: &RawSpace, key: &dyn Fn(&str) -> String) {
    for (i, t) in sp.tracking_antenna.iter().enumerate() {
        if !sp.tracking_stations.contains(&t.code) {
            r.fail(
                &format!("{}[{i}].code", key("tracking_antenna")),
                format!(
                    "\"{}\" is not listed in tracking_stations (list it there, with its elevation limit)",
                    t.code
                ),
            );
        }
    }
}

/// `space[k].tracking_antenna`: each code with its site (`None` where its position was
/// refused, by its key).
fn own_tracking_antennas(
    r: &mut Resolver,
    sp: &RawSpace,
    key: &dyn Fn(&str) -> String,
) -> Vec<(String, Option<GroundStation>)> {
    sp.tracking_antenna
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let prefix = format!("{}[{i}]", key("tracking_antenna"));
            let sub = |k: &str| format!("{prefix}.{k}");
            let keys = SiteKeys {
                code: &t.code,
                position: &t.position,
                latitude: &t.latitude,
                longitude: &t.longitude,
                height: &t.height,
            };
            let site = site_position(r, &sub, keys, false).and_then(|p| {
                let name = t.name.as_deref().unwrap_or(&t.code);
                match p.at_mjd(&t.code, name, 0.0) {
                    Ok(g) => Some(g),
                    Err(e) => {
                        r.fail(&sub("position"), e.to_string());
                        None
                    }
                }
            });
            (t.code.clone(), site)
        })
        .collect()
}

/// The ground catalogue's antenna `code` at UTC MJD `mjd`, or why there is none.
fn catalogue_site(code: &str, mjd: f64) -> Result<Option<GroundStation>, String> {
    match catalogue::station(code) {
        Ok(Some(entry)) => entry
            .position
            .at_mjd(&entry.code, &entry.name, mjd)
            .map(Some)
            .map_err(|e| e.to_string()),
        Ok(None) => Err("not a VSOP tracking station nor in the ground catalogue".to_string()),
        Err(e) => Err(e.to_string()),
    }
}
