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

/// Resolve `[observation]`: a readable start, a whole number of seconds, and both ends of
/// the observation within the Earth-orientation table the stations use.
pub(super) fn resolve(r: &mut Resolver, o: &RawObservation) -> Observation {
    let epoch = match stations::time::ObservingEpoch::parse_utc(&o.start) {
        Ok(e) => Some(e),
        Err(e) => {
            r.fail("observation.start", e.to_string());
            None
        }
    };
    let duration_s = r.whole_seconds("observation.duration", &o.duration);
    if let Some(epoch) = epoch
        && !r.failed(&["observation.duration"])
    {
        eop_coverage(r, &epoch, duration_s);
    }
    Observation {
        start_utc: o.start.clone(),
        duration_s,
        seed: o.seed,
    }
}

/// Margin past the end of the observation that the Earth orientation is also needed for,
/// s (the stations sample their frames on a grid that may reach a step beyond the end).
const EOP_MARGIN_S: f64 = 3600.0;

/// The observation must lie within the Earth-orientation table the stations use (IERS EOP
/// C04, `stations::eop::EopTable::embedded`): its start by `observation.start`, its end by
/// `observation.duration`.
fn eop_coverage(r: &mut Resolver, epoch: &stations::time::ObservingEpoch, duration_s: u32) {
    let table = match stations::eop::EopTable::embedded() {
        Ok(t) => t,
        Err(e) => {
            r.fail("observation.start", e.to_string());
            return;
        }
    };
    let (first, last) = table.mjd_range();
    let mjd = |t_s: f64| epoch.utc(t_s).map(|jd| jd.mjd());
    let table_text = format!(
        "the Earth-orientation table (IERS EOP C04), which covers MJD {first} to {last} ({} to {})",
        date_of_mjd(first),
        date_of_mjd(last)
    );
    match mjd(0.0) {
        Ok(start) if start < first || start > last => r.fail(
            "observation.start",
            format!(
                "the observation starts at MJD {start:.1} ({}), outside {table_text}",
                date_of_mjd(start)
            ),
        ),
        Ok(_) => match mjd(f64::from(duration_s) + EOP_MARGIN_S) {
            Ok(end) if end > last => r.fail(
                "observation.duration",
                format!(
                    "the observation would end at MJD {:.1}, beyond {table_text}",
                    end - EOP_MARGIN_S / 86400.0
                ),
            ),
            Ok(_) => {}
            Err(e) => r.fail("observation.duration", e.to_string()),
        },
        Err(e) => r.fail("observation.start", e.to_string()),
    }
}

/// The calendar date (UTC) of a modified Julian date, "2037-01-01".
fn date_of_mjd(mjd: f64) -> String {
    let epoch = hifitime::Epoch::from_mjd_utc(mjd);
    let (y, m, d, ..) = epoch.to_gregorian_utc();
    format!("{y:04}-{m:02}-{d:02}")
}
