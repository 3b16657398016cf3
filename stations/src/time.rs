//! The observing epoch and its time scales.
//!
//! The start of an observation is parsed with hifitime (for example
//! `"2007-01-01T23:00:00 UTC"`); leap seconds come from hifitime's table, never from code here.
//! Time within the observation is `t` SI seconds after the start (elapsed TAI). For each `t`,
//! [`ObservingEpoch::scales`] gives UTC, TT and UT1 as two-part Julian dates in the ERFA/SOFA
//! convention (`jd1 + jd2`, `jd1` = 2400000.5 + whole MJD days), ready for `sofars`; UT1 uses
//! UT1-UTC interpolated from the embedded IERS C04 table plus any [`EopOffsets`].

use hifitime::{Epoch, TimeScale, Unit};

use crate::eop::{EopError, EopOffsets, EopTable, EopValues};

/// MJD zero point as a Julian date.
pub const MJD_ZERO_JD: f64 = 2_400_000.5;

/// Errors of the time-scale functions.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TimeError {
    /// The epoch string could not be parsed by hifitime.
    #[error("cannot parse epoch {text:?}: {reason}")]
    Parse {
        /// The offending text.
        text: String,
        /// hifitime's message.
        reason: String,
    },
    /// The epoch string did not name the UTC scale.
    #[error("epoch {text:?} must be given in UTC (parsed as {scale})")]
    NotUtc {
        /// The offending text.
        text: String,
        /// The scale hifitime found.
        scale: String,
    },
    /// SOFA rejected a calendar date (status code from `dtf2d`/`utcut1`).
    #[error("SOFA rejected UTC date {year}-{month}-{day} (status {status})")]
    Sofa {
        /// Year.
        year: i32,
        /// Month.
        month: i32,
        /// Day.
        day: i32,
        /// SOFA status code.
        status: i32,
    },
    /// No Earth orientation data at this instant.
    #[error(transparent)]
    Eop(#[from] EopError),
}

/// A two-part Julian date (`jd1 + jd2` days), as taken by SOFA/ERFA routines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JulianDate {
    /// Larger part (here 2400000.5 + whole MJD days).
    pub jd1: f64,
    /// Fraction of a day.
    pub jd2: f64,
}

impl JulianDate {
    /// The date as a Modified Julian Date (loses the two-part precision).
    #[must_use]
    pub fn mjd(&self) -> f64 {
        (self.jd1 - MJD_ZERO_JD) + self.jd2
    }

    /// `self - other` in days, computed part by part.
    #[must_use]
    pub fn days_since(&self, other: &JulianDate) -> f64 {
        (self.jd1 - other.jd1) + (self.jd2 - other.jd2)
    }
}

/// The time scales and Earth orientation at one instant of the observation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeScales {
    /// Seconds after the start of the observation.
    pub t_s: f64,
    /// UTC (SOFA quasi-JD convention on leap-second days).
    pub utc: JulianDate,
    /// Terrestrial Time.
    pub tt: JulianDate,
    /// UT1 = UTC + (UT1-UTC), the latter from the EOP table plus offsets.
    pub ut1: JulianDate,
    /// Earth orientation at this instant (table values plus offsets).
    pub eop: EopValues,
}

/// The start of an observation plus the EOP offsets applied to all its instants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservingEpoch {
    start_tai: Epoch,
    offsets: EopOffsets,
}

impl ObservingEpoch {
    /// Parses an ISO-8601 UTC epoch such as `"2007-01-01T23:00:00 UTC"` (zero EOP offsets).
    ///
    /// # Errors
    /// [`TimeError::Parse`] if hifitime cannot parse it, [`TimeError::NotUtc`] if it names
    /// another time scale.
    pub fn parse_utc(text: &str) -> Result<Self, TimeError> {
        let epoch: Epoch = text
            .parse()
            .map_err(|e: hifitime::HifitimeError| TimeError::Parse {
                text: text.to_string(),
                reason: e.to_string(),
            })?;
        if epoch.time_scale != TimeScale::UTC {
            return Err(TimeError::NotUtc {
                text: text.to_string(),
                scale: format!("{}", epoch.time_scale),
            });
        }
        Ok(Self::from_epoch(epoch))
    }

    /// An observing epoch starting at `start` (any hifitime scale), zero EOP offsets.
    #[must_use]
    pub fn from_epoch(start: Epoch) -> Self {
        Self {
            start_tai: start.to_time_scale(TimeScale::TAI),
            offsets: EopOffsets::default(),
        }
    }

    /// The same epoch with additive EOP errors applied at every instant.
    #[must_use]
    pub fn with_offsets(self, offsets: EopOffsets) -> Self {
        Self { offsets, ..self }
    }

    /// The EOP offsets in use.
    #[must_use]
    pub fn offsets(&self) -> &EopOffsets {
        &self.offsets
    }

    /// The instant `t_s` SI seconds after the start, as a hifitime epoch (TAI scale).
    #[must_use]
    pub fn instant(&self, t_s: f64) -> Epoch {
        self.start_tai + t_s * Unit::Second
    }

    /// UTC of the instant `t_s` s after the start, as a SOFA two-part quasi-JD.
    ///
    /// # Errors
    /// [`TimeError::Sofa`] if `dtf2d` rejects the calendar date.
    pub fn utc(&self, t_s: f64) -> Result<JulianDate, TimeError> {
        let (year, month, day, hour, minute, second, nanos) = self.instant(t_s).to_gregorian_utc();
        let (month, day) = (i32::from(month), i32::from(day));
        let sec = f64::from(second) + f64::from(nanos) * 1e-9;
        let (jd1, jd2) = sofars::ts::dtf2d(
            "UTC",
            year,
            month,
            day,
            i32::from(hour),
            i32::from(minute),
            sec,
        )
        .map_err(|status| TimeError::Sofa {
            year,
            month,
            day,
            status,
        })?;
        // SOFA returns jd1 = JD of the day's 0h and jd2 = the fraction of that day.
        Ok(JulianDate { jd1, jd2 })
    }

    /// TT of the instant `t_s` s after the start, from hifitime (exact integer nanoseconds).
    #[must_use]
    pub fn tt(&self, t_s: f64) -> JulianDate {
        let ns = self.instant(t_s).to_mjd_tt_duration().total_nanoseconds();
        let ns_per_day: i128 = 86_400_000_000_000;
        let days = ns.div_euclid(ns_per_day);
        let rest = ns.rem_euclid(ns_per_day);
        JulianDate {
            jd1: MJD_ZERO_JD + days as f64,
            jd2: rest as f64 / ns_per_day as f64,
        }
    }

    /// All time scales and the Earth orientation (embedded C04 table plus offsets) at `t_s`.
    ///
    /// # Errors
    /// [`TimeError::Eop`] outside the EOP table, [`TimeError::Sofa`] for a date SOFA rejects.
    pub fn scales(&self, t_s: f64) -> Result<TimeScales, TimeError> {
        self.scales_with(EopTable::embedded()?, t_s)
    }

    /// As [`Self::scales`], with an explicit EOP table.
    ///
    /// # Errors
    /// As [`Self::scales`].
    pub fn scales_with(&self, table: &EopTable, t_s: f64) -> Result<TimeScales, TimeError> {
        let utc = self.utc(t_s)?;
        let eop = table.at(utc.mjd())?.with_offsets(&self.offsets);
        let (u1, u2) = sofars::ts::utcut1(utc.jd1, utc.jd2, eop.ut1_utc_s).map_err(|status| {
            let (year, month, day, ..) = self.instant(t_s).to_gregorian_utc();
            TimeError::Sofa {
                year,
                month: i32::from(month),
                day: i32::from(day),
                status,
            }
        })?;
        Ok(TimeScales {
            t_s,
            utc,
            tt: self.tt(t_s),
            ut1: JulianDate { jd1: u1, jd2: u2 },
            eop,
        })
    }
}

/// The month and day (both from 1) of day `day_of_year` (from 1) of `year` (Gregorian), or
/// `None` past the year's end: for the day-of-year dates of TLEs and CCSDS messages.
#[must_use]
pub fn month_and_day(year: i32, day_of_year: u32) -> Option<(u8, u8)> {
    let leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    let lengths = [
        31,
        if leap { 29 } else { 28 },
        31,
        30,
        31,
        30,
        31,
        31,
        30,
        31,
        30,
        31,
    ];
    let mut day = day_of_year;
    if day == 0 {
        return None;
    }
    for (m, len) in lengths.into_iter().enumerate() {
        if day <= len {
            return Some((m as u8 + 1, day as u8));
        }
        day -= len;
    }
    None
}
