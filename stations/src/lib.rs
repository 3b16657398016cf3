//! Everything about one telescope and its sky.
//!
//! Geometry (time scales, Earth orientation, ground positions, orbits), the switching schedule,
//! the delay-error models and the SEFD, combined into one stream of 1-s
//! [`recordings::StationSample`]s per station.

pub mod array;
pub mod catalogue;
pub mod eclipse;
pub mod eop;
pub mod ephemeris;
pub mod frames;
pub mod geometric_errors;
pub mod ionosphere;
pub mod niell;
pub mod oem;
pub mod orbit;
pub mod time;
pub mod tle;
pub mod tracking;
pub mod troposphere;
pub mod vlba;
