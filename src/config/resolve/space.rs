//! `[[space]]`: the orbiting antennas, each the station stage's own [`SpaceSpec`]: its orbit
//! (table 4-2), SEFD, orbit-determination error, and data link (section 4.1.5).
//!
//! The orbit's own checks (`stations::orbit::KeplerOrbit::from_heights`: the perigee above
//! the surface and not above the apogee) are restated here by key rather than called, since
//! they stop at the first problem; whatever this accepts, the orbit accepts (a test below
//! holds the two together). The tracking network and the blocked sector are the stations
//! crate's own ([`TrackingNetwork::vsop`], [`BlockedSector::from_deg`]).

use std::f64::consts::PI;

use stations::array::{OrbitHeights, SpaceSpec};
use stations::tracking::{BlockedSector, LinkAntennaMask, SpaceLink, TrackingNetwork};

use super::Resolver;
use crate::config::quantity::Dimension;
use crate::config::raw::RawSpace;

/// Resolve every `[[space]]` antenna; `ground` lists the ground antennas' codes (a name is
/// used once in the array), and `multi_frequency` is whether the calibrator is observed at
/// another frequency (then each antenna's SEFD there is required).
pub(super) fn resolve(
    r: &mut Resolver,
    space: &[RawSpace],
    ground: &[String],
    multi_frequency: bool,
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
        out.push(antenna(r, sp, &key, multi_frequency));
    }
    out
}

/// One orbiting antenna but its name's uniqueness; `key` names its keys.
fn antenna(
    r: &mut Resolver,
    sp: &RawSpace,
    key: &dyn Fn(&str) -> String,
    multi_frequency: bool,
) -> SpaceSpec {
    let positive = |v: f64| v > 0.0;
    let elements = orbit(r, sp, key);
    let link = space_link(r, sp, key);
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
    if elements.perigee_height_m > elements.apogee_height_m {
        r.fail(
            &key("perigee_height"),
            format!(
                "{} is above the apogee height {}",
                sp.perigee_height, sp.apogee_height
            ),
        );
    }
    SpaceSpec {
        code: sp.name.clone(),
        sefd_jy,
        calibrator_sefd_jy,
        elements,
        j2: sp.j2,
        eclipse: sp.eclipse,
        link,
        odda_m,
    }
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
fn space_link(r: &mut Resolver, sp: &RawSpace, key: &dyn Fn(&str) -> String) -> Option<SpaceLink> {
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
    if sp.tracking_stations.is_empty() {
        return None;
    }
    let network = tracking_network(r, sp, key, &limits)?;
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

/// The listed tracking stations of the VSOP network, each with its elevation limit;
/// `None` only if the network itself cannot be read.
fn tracking_network(
    r: &mut Resolver,
    sp: &RawSpace,
    key: &dyn Fn(&str) -> String,
    limits: &[f64],
) -> Option<TrackingNetwork> {
    let network = match TrackingNetwork::vsop() {
        Ok(n) => n,
        Err(e) => {
            r.fail(&key("tracking_stations"), e.to_string());
            return None;
        }
    };
    let known: Vec<String> = network
        .stations
        .iter()
        .map(|s| s.station.code.clone())
        .collect();
    let mut chosen = Vec::new();
    for (k, code) in sp.tracking_stations.iter().enumerate() {
        match network.stations.iter().find(|s| &s.station.code == code) {
            Some(s) => {
                let mut s = s.clone();
                s.elevation_limit_rad = limits.get(k).or(limits.first()).copied().unwrap_or(0.0);
                chosen.push(s);
            }
            None => r.fail(
                &format!("{}[{k}]", key("tracking_stations")),
                format!(
                    "unknown tracking station \"{code}\"; known: {}",
                    known.join(", ")
                ),
            ),
        }
    }
    Some(TrackingNetwork { stations: chosen })
}
