//! An orbit from a two-line element set (TLE), propagated with SGP4/SDP4 and carried from the
//! TEME frame to the GCRS.
//!
//! # Propagation
//! The `sgp4` crate (a Rust port of the reference implementation of Vallado, Crawford, Hujsak
//! & Kelso 2006, "Revisiting Spacetrack Report #3", AIAA 2006-6753) parses the lines (format
//! and checksums) and propagates them. The constants are the crate's AFSPC-compatible set
//! (`Constants::from_elements_afspc_compatibility_mode`: WGS-72 and the AFSPC sidereal-time
//! and epoch expressions), which is the set the element sets are fitted with and the one of the
//! reference implementation's verification output, so the test vectors of that paper are
//! reproduced (`stations/tests/tle_sgp4.rs`).
//!
//! # Time
//! A TLE's epoch is UTC (columns 19-32 of line 1: two-digit year, 57-99 meaning 19xx, and
//! the day of the year with its fraction). The propagation time of second `t_s` of the
//! observation is the SI interval from that epoch to the instant `t_s`, in minutes (a leap
//! second between the two moves the satellite by one second of its motion, far below a TLE's
//! accuracy).
//!
//! # Frames (Vallado et al. 2006, section "Coordinate systems")
//! SGP4 gives the position and velocity in TEME, the true equator and mean equinox of date.
//! The chain used here is TEME -> PEF -> ITRS -> GCRS: `r_PEF = R3(GMST82) r_TEME` (the
//! IAU-1982 sidereal time of UT1), `r_ITRS = W r_PEF` (polar motion), and
//! `r_GCRS = Q R3(-ERA) W^T r_ITRS` with the IAU 2006/2000A CIO-based matrices of
//! [`crate::frames`]. The polar-motion matrix cancels (PEF is taken as the TIRS: they differ by
//! the TIO locator s', tens of microarcseconds), leaving
//! `r_GCRS = Q R3(GMST82 - ERA) r_TEME`, with `Q` the CIRS-to-GCRS matrix of the observation's
//! true Earth frame at that second. `GMST82 - ERA` changes by ~2e-5 rad per century of UT1, so
//! it is evaluated at UTC in place of UT1 (|UT1 - UTC| < 0.9 s: an error below 1e-14 rad). The
//! velocity takes the same rotation (the rotation's own rate, ~1e-12 rad/s, is neglected: below
//! 1e-8 m/s at the Moon's distance).
//!
//! # How far from its epoch a TLE is used
//! The error of an SGP4 prediction grows with the time from the element set's epoch: for
//! low orbits it is commonly quoted as about a kilometre at the epoch and a few kilometres a
//! day later, which is why element sets are refit daily. The limit is our choice: we refuse
//! an observation any second of which is more than [`MAX_TLE_AGE_S`] (14 days) from the epoch:
//! by then the along-track error of a low orbit is tens of kilometres, and which sources the
//! Earth hides, when the satellite is eclipsed and which tracking station sees it no longer
//! describe the satellite the TLE names.

use nalgebra::{Matrix3, Vector3};

use crate::orbit::StateVector;
use crate::time::{JulianDate, ObservingEpoch, month_and_day};

/// The largest interval between a TLE's epoch and any second of the observation, s: 14 days
/// (module docs).
pub const MAX_TLE_AGE_S: f64 = 14.0 * 86_400.0;

/// What is wrong with a TLE or its use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TleError {
    /// The lines do not parse (format or checksum), as the `sgp4` crate reports it.
    #[error("{0}")]
    Parse(String),
    /// The elements are outside what SGP4 accepts.
    #[error("the elements are not usable by SGP4: {0}")]
    Elements(String),
    /// The observation's time scales or Earth frame could not be had for the TLE's frames.
    #[error("the observation's time scales: {0}")]
    Time(String),
    /// SGP4 failed at a time (the orbit decayed or its eccentricity left [0, 1)).
    #[error("SGP4 propagation failed: {0}")]
    Propagation(String),
    /// The observation is too far from the TLE's epoch.
    #[error(
        "the observation runs from {start_days:.2} to {end_days:.2} days after the TLE epoch {epoch}; a TLE is used only within {max_days} days of its epoch (SGP4 errors grow to tens of km for low orbits by then)"
    )]
    TooOld {
        /// The TLE's epoch, UTC.
        epoch: String,
        /// Start of the observation, days after the epoch (negative: before).
        start_days: f64,
        /// End of the observation, days after the epoch.
        end_days: f64,
        /// The limit, days.
        max_days: f64,
    },
}

/// A parsed two-line element set: the two lines as given and the SGP4 constants.
#[derive(Clone, Debug)]
pub struct Tle {
    lines: [String; 2],
    constants: sgp4::Constants,
    epoch: hifitime::Epoch,
}

impl PartialEq for Tle {
    /// Two TLEs are the same if their lines are (the rest is derived from them).
    fn eq(&self, other: &Self) -> bool {
        self.lines == other.lines
    }
}

impl Tle {
    /// Parse the two lines (leading and trailing blanks ignored): format, checksums, and the
    /// elements SGP4 needs.
    ///
    /// # Errors
    /// [`TleError::Parse`] for a malformed line or a bad checksum (the message names the line
    /// and the columns), [`TleError::Elements`] for elements SGP4 refuses.
    pub fn parse(line1: &str, line2: &str) -> Result<Self, TleError> {
        let (l1, l2) = (line1.trim(), line2.trim());
        let elements = sgp4::Elements::from_tle(None, l1.as_bytes(), l2.as_bytes())
            .map_err(|e| TleError::Parse(e.to_string()))?;
        let constants = sgp4::Constants::from_elements_afspc_compatibility_mode(&elements)
            .map_err(|e| TleError::Elements(e.to_string()))?;
        let epoch = epoch_of_line1(l1)?;
        Ok(Self {
            lines: [l1.to_string(), l2.to_string()],
            constants,
            epoch,
        })
    }

    /// Position (m) and velocity (m/s) in TEME, `minutes` after the epoch.
    ///
    /// # Errors
    /// [`TleError::Propagation`].
    pub fn teme_state(&self, minutes: f64) -> Result<StateVector, TleError> {
        let p = self
            .constants
            .propagate_afspc_compatibility_mode(sgp4::MinutesSinceEpoch(minutes))
            .map_err(|e| TleError::Propagation(e.to_string()))?;
        Ok(StateVector {
            position_m: Vector3::from(p.position) * 1e3,
            velocity_m_per_s: Vector3::from(p.velocity) * 1e3,
        })
    }

    /// This TLE on the time axis of an observation starting at `epoch` and lasting
    /// `duration_s`.
    ///
    /// # Errors
    /// [`TleError::TooOld`] if a second of the observation is more than [`MAX_TLE_AGE_S`] from
    /// the TLE's epoch.
    pub fn plan(&self, epoch: &ObservingEpoch, duration_s: f64) -> Result<PlannedTle, TleError> {
        let offset_s = (epoch.instant(0.0) - self.epoch).to_seconds();
        let end_s = offset_s + duration_s;
        if offset_s.abs() > MAX_TLE_AGE_S || end_s.abs() > MAX_TLE_AGE_S {
            return Err(TleError::TooOld {
                epoch: format!("{}", self.epoch),
                start_days: offset_s / 86_400.0,
                end_days: end_s / 86_400.0,
                max_days: MAX_TLE_AGE_S / 86_400.0,
            });
        }
        let start_utc = epoch.utc(0.0).map_err(|e| TleError::Time(e.to_string()))?;
        Ok(PlannedTle {
            tle: self.clone(),
            offset_s,
            start_utc,
        })
    }
}

/// A TLE on an observation's time axis.
#[derive(Clone, Debug)]
pub struct PlannedTle {
    tle: Tle,
    /// Seconds from the TLE epoch to the observation start.
    offset_s: f64,
    /// UTC of the observation start (for GMST82 - ERA).
    start_utc: JulianDate,
}

impl PlannedTle {
    /// Position and velocity in TEME at second `t_s` of the observation.
    ///
    /// # Errors
    /// [`TleError::Propagation`].
    pub fn teme_state(&self, t_s: f64) -> Result<StateVector, TleError> {
        self.tle.teme_state((self.offset_s + t_s) / 60.0)
    }

    /// Position and velocity in GCRS at second `t_s`, given the CIRS-to-GCRS matrix `Q` of the
    /// true Earth frame at that second.
    ///
    /// # Errors
    /// [`TleError::Propagation`].
    pub fn gcrs_state(
        &self,
        t_s: f64,
        cirs_to_gcrs: &Matrix3<f64>,
    ) -> Result<StateVector, TleError> {
        let teme = self.teme_state(t_s)?;
        let m = cirs_to_gcrs * teme_to_cirs(&self.start_utc, t_s);
        Ok(StateVector {
            position_m: m * teme.position_m,
            velocity_m_per_s: m * teme.velocity_m_per_s,
        })
    }
}

/// The TEME-to-CIRS rotation `R3(GMST82 - ERA)` at `t_s` seconds after the UTC instant
/// `utc` (module docs: the angle is evaluated at UTC for UT1, and the seconds are added to the
/// day fraction).
#[must_use]
pub fn teme_to_cirs(utc: &JulianDate, t_s: f64) -> Matrix3<f64> {
    let (jd1, jd2) = (utc.jd1, utc.jd2 + t_s / 86_400.0);
    let angle = sofars::erst::gmst82(jd1, jd2) - sofars::erst::era00(jd1, jd2);
    // R3(angle) rotates the axes by `angle` (SOFA's `rz`): a direction at longitude GMST82
    // from the equinox lies at ERA from the CIO.
    let (s, c) = angle.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The epoch of line 1, columns 19-32: YYDDD.DDDDDDDD (UTC; 57-99 are 19xx).
fn epoch_of_line1(line1: &str) -> Result<hifitime::Epoch, TleError> {
    let bad = || {
        TleError::Parse(format!(
            "the epoch (columns 19-32 of line 1) of \"{line1}\""
        ))
    };
    let field = line1.get(18..32).ok_or_else(bad)?;
    let yy: i32 = field
        .get(0..2)
        .ok_or_else(bad)?
        .trim()
        .parse()
        .map_err(|_| bad())?;
    let day: f64 = field
        .get(2..)
        .ok_or_else(bad)?
        .trim()
        .parse()
        .map_err(|_| bad())?;
    let year = if yy < 57 { 2000 + yy } else { 1900 + yy };
    if !(1.0..367.0).contains(&day) {
        return Err(bad());
    }
    let (month, day_of_month) = month_and_day(year, day.floor() as u32).ok_or_else(bad)?;
    let ns_of_day = ((day - day.floor()) * 86_400e9).round() as u64;
    let midnight = hifitime::Epoch::from_gregorian_utc_at_midnight(year, month, day_of_month);
    Ok(midnight + hifitime::Duration::from_total_nanoseconds(i128::from(ns_of_day)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_epoch_field_is_read_as_a_utc_calendar_date() {
        // 08264.51782528: day 264 of 2008 (a leap year) is 20 September; 0.51782528 d is
        // 12:25:40.104192.
        let e =
            epoch_of_line1("1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927")
                .unwrap();
        let (y, m, d, h, mi, s, ns) = e.to_gregorian_utc();
        assert_eq!((y, m, d, h, mi, s), (2008, 9, 20, 12, 25, 40));
        assert!((i64::from(ns) - 104_192_000).abs() < 2_000, "{ns}");
        // 00179.78495062: 27 June 2000 (day 179 of a leap year), 18:50:19.733568.
        let e =
            epoch_of_line1("1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753")
                .unwrap();
        let (y, m, d, h, mi, s, _) = e.to_gregorian_utc();
        assert_eq!((y, m, d, h, mi, s), (2000, 6, 27, 18, 50, 19));
    }
}
