//! `[schedule]`: the switching cycle (section 4.1.2), the secondary calibrator's cadence in
//! bigradient runs, and the fringe-finder blocks (section 4.3).
//!
//! The cycle and its scans are checked by the stream contract's own constructors
//! ([`SwitchingSchedule::new`], [`recordings::FringeFinderBlocks::new`],
//! [`recordings::LargeAngleSlew::time_s`]); what this module adds is the key each problem is
//! reported by, and the rules that involve the rest of the file (the observation's length,
//! the bigradient solution interval).

use std::f64::consts::PI;

use recordings::SwitchingSchedule;

use super::Resolver;
use super::bigradient::Bigradient;
use crate::config::quantity::Dimension;
use crate::config::raw::RawSchedule;

/// Resolve `[schedule]` for an observation of `duration_s` (1 if refused) and, in bigradient
/// runs, the secondary calibrator's cadence.
pub(super) fn resolve(
    r: &mut Resolver,
    sc: &RawSchedule,
    duration_s: u32,
    bigradient: Option<&Bigradient>,
) -> SwitchingSchedule {
    let cycle = r.whole_seconds("schedule.cycle", &sc.cycle);
    let cal_scan = r.whole_seconds("schedule.calibrator_scan", &sc.calibrator_scan);
    let tgt_scan = r.whole_seconds("schedule.target_scan", &sc.target_scan);
    let scan_keys = [
        "schedule.cycle",
        "schedule.calibrator_scan",
        "schedule.target_scan",
    ];
    let mut schedule = match SwitchingSchedule::new(cycle, cal_scan, tgt_scan) {
        Ok(s) => s,
        Err(e) => {
            if !r.failed(&scan_keys) {
                r.fail("schedule", e);
            }
            SwitchingSchedule {
                cycle_s: 1,
                calibrator_scan_s: 1,
                target_scan_s: 1,
                slew_s: 0,
                secondary_every: 0,
                fringe_finder: None,
            }
        }
    };
    if let Some(bg) = bigradient {
        // The secondary's residual is solved over an interval that holds at least two of
        // its scans.
        let every = bg.every;
        if bg.solution_interval_s < every * cycle
            && !r.failed(&["bigradient.solution_interval", "schedule.cycle"])
        {
            r.fail(
                "bigradient.solution_interval",
                format!(
                    "\"{}\" is shorter than the {} s between two secondary-calibrator scans (secondary_every x schedule.cycle)",
                    bg.solution_interval_written,
                    every * cycle
                ),
            );
        }
        schedule = schedule.with_secondary_every(every);
    }
    if cycle > duration_s && !r.failed(&["schedule.cycle", "observation.duration"]) {
        r.fail(
            "schedule.cycle",
            format!("the {cycle}-s cycle is longer than the {duration_s}-s observation"),
        );
    }
    match fringe_finder_blocks(r, sc, cycle, duration_s) {
        Some(blocks) => schedule.with_fringe_finder(blocks),
        None => schedule,
    }
}

/// The fringe-finder blocks of `[schedule]` (section 4.3), or `None` when
/// `fringe_finder_every` is 0. Every key is checked even then, so that a wrong value never
/// waits for the day it is switched on.
fn fringe_finder_blocks(
    r: &mut Resolver,
    sc: &RawSchedule,
    cycle_s: u32,
    duration_s: u32,
) -> Option<recordings::FringeFinderBlocks> {
    let every = match u32::try_from(sc.fringe_finder_every) {
        Ok(e) => e,
        Err(_) => {
            r.fail(
                "schedule.fringe_finder_every",
                format!(
                    "{}: must be a number of switching cycles, 0 (no fringe-finder blocks) or more",
                    sc.fringe_finder_every
                ),
            );
            0
        }
    };
    let scan = fringe_finder_scan(r, sc);
    let slew_s = fringe_finder_slew_s(r, sc);
    if every == 0 {
        return None;
    }
    if scan.is_finite() && scan.round() < 1.0 {
        r.fail(
            "schedule.fringe_finder_scan",
            format!(
                "\"{}\": a fringe-finder block (fringe_finder_every = {every}) needs a scan of at least 1 s",
                sc.fringe_finder_scan
            ),
        );
        return None;
    }
    if !scan.is_finite() || scan > f64::from(u32::MAX) {
        return None;
    }
    let blocks = match recordings::FringeFinderBlocks::new(every, slew_s?, scan.round() as u32) {
        Ok(b) => b,
        Err(e) => {
            r.fail("schedule.fringe_finder_every", e);
            return None;
        }
    };
    let first_block_s = u64::from(every) * u64::from(cycle_s);
    if first_block_s >= u64::from(duration_s)
        && !r.failed(&["observation.duration", "schedule.cycle"])
    {
        r.fail(
            "schedule.fringe_finder_every",
            format!(
                "the first fringe-finder block would begin after {every} cycles ({first_block_s} s), at or after the end of the {duration_s}-s observation"
            ),
        );
        return None;
    }
    Some(blocks)
}

/// `schedule.fringe_finder_scan`, s: not negative, a whole number (NaN if unreadable).
fn fringe_finder_scan(r: &mut Resolver, sc: &RawSchedule) -> f64 {
    let scan = r.ranged(
        "schedule.fringe_finder_scan",
        &sc.fringe_finder_scan,
        Dimension::Time,
        |v| v >= 0.0,
        "must not be negative",
    );
    if scan.is_finite() && (scan - scan.round()).abs() > 1e-9 {
        r.fail(
            "schedule.fringe_finder_scan",
            format!(
                "\"{}\" must be a whole number of seconds (the simulation samples every second)",
                sc.fringe_finder_scan
            ),
        );
    }
    scan
}

/// The slew to the fringe finder and back settled, s, from `schedule.fringe_finder_separation`,
/// `_slew_rate` and `_settle` (the stream contract's [`recordings::LargeAngleSlew`]); `None`
/// if any of them was refused.
fn fringe_finder_slew_s(r: &mut Resolver, sc: &RawSchedule) -> Option<u32> {
    let separation_rad = r.ranged(
        "schedule.fringe_finder_separation",
        &sc.fringe_finder_separation,
        Dimension::Angle,
        |v| v > 0.0 && v <= PI,
        "must be more than 0 and at most 180 deg",
    );
    let rate_rad_s = r.ranged(
        "schedule.fringe_finder_slew_rate",
        &sc.fringe_finder_slew_rate,
        Dimension::AngularRate,
        |v| v > 0.0,
        "must be positive",
    );
    let settle_s = r.ranged(
        "schedule.fringe_finder_settle",
        &sc.fringe_finder_settle,
        Dimension::Time,
        |v| v >= 0.0,
        "must not be negative",
    );
    let slew = recordings::LargeAngleSlew {
        rate_rad_s,
        settle_s,
    };
    // Each input out of range is reported above by its own key; what is left for the slew
    // model to refuse is a slew longer than a day.
    let inputs_valid = separation_rad > 0.0
        && separation_rad <= PI
        && rate_rad_s.is_finite()
        && rate_rad_s > 0.0
        && settle_s.is_finite()
        && settle_s >= 0.0;
    match inputs_valid.then(|| slew.time_s(separation_rad)) {
        Some(Ok(t)) => Some(t),
        Some(Err(e)) => {
            r.fail("schedule.fringe_finder_slew_rate", e);
            None
        }
        None => None,
    }
}
