//! `[geometric]`: the per-pass geometric error sigmas of table 4-1 (station positions, the
//! Earth orientation, the calibrator's position), the stations crate's own
//! [`GeometricErrorConfig`], which takes any sigma; the bounds are the configuration's.

use stations::geometric_errors::{GeometricErrorConfig, RAD_PER_MAS};

use super::Resolver;
use crate::config::quantity::Dimension;
use crate::config::raw::RawGeometric;

/// Resolve `[geometric]`: each sigma by its key (the orbit-determination error is each
/// antenna's, `space[].odda`).
pub(super) fn resolve(r: &mut Resolver, ge: &RawGeometric) -> GeometricErrorConfig {
    use Dimension::*;
    let small = |v: f64| (0.0..1.0).contains(&v);
    let mas = |v: f64| (0.0..=1e3 * RAD_PER_MAS).contains(&v);
    GeometricErrorConfig {
        sigma_horizontal_m: r.ranged(
            "geometric.station_position_horizontal",
            &ge.station_position_horizontal,
            Length,
            small,
            "must be from 0 to 1 m",
        ),
        sigma_vertical_m: r.ranged(
            "geometric.station_position_vertical",
            &ge.station_position_vertical,
            Length,
            small,
            "must be from 0 to 1 m",
        ),
        sigma_celestial_pole_rad: r.ranged(
            "geometric.celestial_pole",
            &ge.celestial_pole,
            Angle,
            mas,
            "must be from 0 to 1000 mas",
        ),
        sigma_polar_motion_rad: r.ranged(
            "geometric.polar_motion",
            &ge.polar_motion,
            Angle,
            mas,
            "must be from 0 to 1000 mas",
        ),
        sigma_ut1_s: r.ranged(
            "geometric.ut1",
            &ge.ut1,
            Time,
            |v| (0.0..=1.0).contains(&v),
            "must be from 0 to 1 s",
        ),
        sigma_calibrator_rad: r.ranged(
            "geometric.calibrator_position",
            &ge.calibrator_position,
            Angle,
            mas,
            "must be from 0 to 1000 mas",
        ),
        odda_m: 0.0,
    }
}
