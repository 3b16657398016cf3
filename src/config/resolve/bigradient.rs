//! `[bigradient]`: bigradient phase referencing (section 5.1; Doi et al. 2006), a faint
//! secondary calibrator near the target observed every few cycles in the target's slot.
//!
//! The secondary calibrator's keys are checked even when `enabled = false`, so that a wrong
//! value never waits for the day it is switched on; the cadence, the SNR floor and the
//! calibrator's frequency are checked when it is on. The rule between the cadence and the
//! switching cycle is the schedule's (`schedule.rs`), which takes the cadence.

use pipeline::settings::{BigradientSettings, SourceSettings};

use super::Resolver;
use super::sources::{offset_position, point_source};
use crate::config::quantity::Dimension;
use crate::config::raw::RawBigradient;

/// `[bigradient]`, resolved, when it is enabled: everything but where the secondary is
/// (which depends on the target) and the schedule's cadence.
pub(super) struct Bigradient {
    /// Flux density of the secondary calibrator, Jy.
    pub secondary_flux_jy: f64,
    /// Separation of the secondary from the target, rad.
    pub separation_rad: f64,
    /// Position angle of the secondary seen from the target, rad.
    pub position_angle_rad: f64,
    /// Every this many cycles the target's slot observes the secondary (2 to 1000).
    pub every: u32,
    /// Solution interval of the secondary's residual, s (1 if refused).
    pub solution_interval_s: u32,
    /// `bigradient.solution_interval` as written (for the schedule's message).
    pub solution_interval_written: String,
    /// Smallest SNR of an accepted secondary solution.
    pub min_snr: f64,
    /// Per-axis standard deviation of the secondary's a priori position error, rad.
    pub position_error_sigma_rad: f64,
}

/// Resolve `[bigradient]`: `None` when it is off (its keys are checked either way).
/// `multi_frequency` is whether the calibrator is observed at another frequency (refused
/// together with bigradient referencing).
pub(super) fn resolve(
    r: &mut Resolver,
    bg: &RawBigradient,
    multi_frequency: bool,
) -> Option<Bigradient> {
    use Dimension::*;
    let secondary_flux_jy = r.ranged(
        "bigradient.secondary_flux",
        &bg.secondary_flux,
        FluxDensity,
        |v| v > 0.0,
        "must be positive",
    );
    let separation_rad = r.ranged(
        "bigradient.secondary_separation",
        &bg.secondary_separation,
        Angle,
        |v| v > 0.0 && v <= 30f64.to_radians(),
        "must be more than 0 and at most 30 deg",
    );
    let position_angle_rad = r.quantity(
        "bigradient.secondary_position_angle",
        &bg.secondary_position_angle,
        Angle,
    );
    let solution_interval_s =
        r.whole_seconds("bigradient.solution_interval", &bg.solution_interval);
    let position_error_sigma_rad = r.ranged(
        "bigradient.secondary_position_error",
        &bg.secondary_position_error,
        Angle,
        |v| v >= 0.0,
        "must not be negative",
    );
    if !bg.enabled {
        return None;
    }
    if multi_frequency {
        r.fail(
            "bigradient.enabled",
            "bigradient phase referencing with the calibrator at another frequency (frequency.calibrator_sky_frequency) is not supported",
        );
    }
    if !(2..=1000).contains(&bg.secondary_every) {
        r.fail(
            "bigradient.secondary_every",
            format!(
                "{}: must be 2 to 1000 cycles (1 would leave no target scans)",
                bg.secondary_every
            ),
        );
    }
    if !(bg.min_snr.is_finite() && bg.min_snr >= 0.0) {
        r.fail(
            "bigradient.min_snr",
            format!("{}: must be a non-negative number", bg.min_snr),
        );
    }
    Some(Bigradient {
        secondary_flux_jy,
        separation_rad,
        position_angle_rad,
        every: bg.secondary_every.clamp(2, 1000) as u32,
        solution_interval_s,
        solution_interval_written: bg.solution_interval.clone(),
        min_snr: bg.min_snr,
        position_error_sigma_rad,
    })
}

impl Bigradient {
    /// The settings of a run, with the secondary placed from the `target`.
    pub(super) fn settings(&self, target: &SourceSettings) -> BigradientSettings {
        let (ra, dec) = offset_position(
            target.ra_rad,
            target.dec_rad,
            self.separation_rad,
            self.position_angle_rad,
        );
        BigradientSettings {
            secondary: point_source(ra, dec, self.secondary_flux_jy),
            separation_rad: self.separation_rad,
            every: self.every,
            solution_interval_s: self.solution_interval_s,
            min_snr: self.min_snr,
            position_error_sigma_rad: self.position_error_sigma_rad,
        }
    }
}
