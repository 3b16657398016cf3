//! `[ground]`: the ground antennas (by catalogue code), their elevation limit, zenith SEFD
//! and opacity, and in multi-frequency phase referencing the SEFD and opacity on the
//! calibrator.

use std::f64::consts::PI;

use super::Resolver;
use crate::config::quantity::Dimension;
use crate::config::raw::RawGround;

/// `[ground]`, resolved.
pub(super) struct Ground {
    /// Antenna codes, in stream order.
    pub stations: Vec<String>,
    /// Elevation limit, rad.
    pub elevation_limit_rad: f64,
    /// Zenith SEFD, Jy.
    pub sefd_zenith_jy: f64,
    /// Zenith opacity at the target's frequency.
    pub zenith_opacity: f64,
    /// Zenith SEFD on the calibrator, Jy, if `ground.calibrator_sefd_zenith` is given.
    pub calibrator_sefd_zenith_jy: Option<f64>,
    /// Zenith opacity on the calibrator, if `ground.calibrator_zenith_opacity` is given.
    pub calibrator_zenith_opacity: Option<f64>,
}

/// Resolve `[ground]`; `known` lists the codes the antenna catalogue has, and
/// `multi_frequency` is whether the calibrator is observed at another frequency (then its
/// SEFD there is required).
pub(super) fn resolve(
    r: &mut Resolver,
    g: &RawGround,
    known: &[&str],
    multi_frequency: bool,
) -> Ground {
    use Dimension::*;
    for (k, code) in g.stations.iter().enumerate() {
        if !known.contains(&code.as_str()) {
            r.fail(
                &format!("ground.stations[{k}]"),
                format!("unknown station \"{code}\"; known: {}", known.join(", ")),
            );
        }
        if g.stations[..k].contains(code) {
            r.fail(
                &format!("ground.stations[{k}]"),
                format!("station \"{code}\" is listed twice"),
            );
        }
    }
    let positive = |v: f64| v > 0.0;
    let elevation_limit_rad = r.ranged(
        "ground.elevation_limit",
        &g.elevation_limit,
        Angle,
        |v| (0.0..PI / 2.0).contains(&v),
        "must be from 0 to (less than) 90 deg",
    );
    let sefd_zenith_jy = r.ranged(
        "ground.sefd_zenith",
        &g.sefd_zenith,
        FluxDensity,
        positive,
        "must be positive",
    );
    if !(g.zenith_opacity >= 0.0 && g.zenith_opacity < 5.0) {
        r.fail(
            "ground.zenith_opacity",
            format!("{}: must be from 0 to 5", g.zenith_opacity),
        );
    }
    let calibrator_sefd_zenith_jy = match &g.calibrator_sefd_zenith {
        Some(text) => Some(r.ranged(
            "ground.calibrator_sefd_zenith",
            text,
            FluxDensity,
            positive,
            "must be positive",
        )),
        None => {
            if multi_frequency {
                r.fail(
                    "ground.calibrator_sefd_zenith",
                    "the calibrator is observed at another frequency than the target (frequency.calibrator_sky_frequency): give the ground antennas' zenith SEFD at that frequency",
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
    Ground {
        stations: g.stations.clone(),
        elevation_limit_rad,
        sefd_zenith_jy,
        zenith_opacity: g.zenith_opacity,
        calibrator_sefd_zenith_jy,
        calibrator_zenith_opacity: g.calibrator_zenith_opacity,
    }
}
