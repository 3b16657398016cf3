//! `[observation]`: when the observation starts, how long it lasts, and the master seed.

use super::Resolver;
use crate::config::raw::RawObservation;

/// `[observation]`, resolved.
pub(super) struct Observation {
    /// Start, UTC, as written (ISO 8601).
    pub start_utc: String,
    /// Length, whole seconds (1 if `observation.duration` was refused).
    pub duration_s: u32,
    /// Master seed.
    pub seed: u64,
}

/// Resolve `[observation]`: a readable start within the Earth-orientation series the
/// stations use, and a whole number of seconds.
pub(super) fn resolve(r: &mut Resolver, o: &RawObservation) -> Observation {
    let epoch = match stations::time::ObservingEpoch::parse_utc(&o.start) {
        Ok(e) => Some(e),
        Err(e) => {
            r.fail("observation.start", e.to_string());
            None
        }
    };
    let duration_s = r.whole_seconds("observation.duration", &o.duration);
    if let Some(epoch) = epoch {
        eop_coverage(r, &epoch);
    }
    Observation {
        start_utc: o.start.clone(),
        duration_s,
        seed: o.seed,
    }
}

/// The observation must start within the Earth-orientation series the stations use
/// (`stations::eop::EopTable::embedded`: IERS C04 from 1990, then Bulletin A and its
/// predictions; past them the last prediction is held, so any later date is accepted).
fn eop_coverage(r: &mut Resolver, epoch: &stations::time::ObservingEpoch) {
    let table = match stations::eop::EopTable::embedded() {
        Ok(t) => t,
        Err(e) => {
            r.fail("observation.start", e.to_string());
            return;
        }
    };
    let (first, _) = table.mjd_range();
    match epoch.utc(0.0).map(|jd| jd.mjd()) {
        Ok(start) if start < first => r.fail(
            "observation.start",
            format!(
                "the observation starts at MJD {start:.1} ({}), before the Earth-orientation series (IERS EOP C04), which begins at MJD {first} ({})",
                date_of_mjd(start),
                date_of_mjd(first)
            ),
        ),
        Ok(_) => {}
        Err(e) => r.fail("observation.start", e.to_string()),
    }
}

/// The calendar date (UTC) of a modified Julian date, "2037-01-01".
fn date_of_mjd(mjd: f64) -> String {
    let epoch = hifitime::Epoch::from_mjd_utc(mjd);
    let (y, m, d, ..) = epoch.to_gregorian_utc();
    format!("{y:04}-{m:02}-{d:02}")
}
