//! Phase referencing against hand-computable cases (eqs 4-5, 4-6): synthetic noiseless
//! fringes whose phase is a known function of time, common to target and calibrator.

use std::f64::consts::{PI, TAU};

use calibrator::{Calibrator, CalibratorOutput};
use recordings::{
    CalibratedFringe, Complex, Flags, Fringe, Pointing, SourceRole, SwitchingSchedule,
};

/// A unit-amplitude fringe of baseline (0, 1) with the given phase.
fn fringe(seq: u64, t_s: u32, source: SourceRole, phase: f64) -> Fringe {
    Fringe {
        seq,
        t_s,
        baseline: [0, 1],
        source,
        uvw_m: [0.0; 3],
        flags: Flags::NONE,
        sigma_jy: 0.0,
        model: Complex::new(1.0, 0.0),
        delay_error_s: 0.0,
        tec_error: 0.0,
        vis: [Complex::from_polar(1.0, phase)].into(),
    }
}

/// Fringes of one baseline following the schedule, with phase `phase(t)` and unit amplitude.
fn run(
    schedule: SwitchingSchedule,
    seconds: u32,
    phase: impl Fn(f64) -> f64,
    skip_cal_cycle: Option<u32>,
) -> Vec<CalibratedFringe> {
    let mut cal = Calibrator::new(schedule);
    let mut out = CalibratorOutput::default();
    let mut seq = 0;
    for t in 0..seconds {
        let Pointing::OnSource(source) = schedule.pointing(t) else {
            continue;
        };
        if source == SourceRole::Calibrator && Some(schedule.cycle_of(t)) == skip_cal_cycle {
            continue;
        }
        let f = fringe(seq, t, source, phase(f64::from(t)));
        seq += 1;
        let o = cal.process(f).expect("valid stream");
        out.calibrated.extend(o.calibrated);
    }
    out.calibrated.extend(cal.finish().calibrated);
    out.calibrated
}

fn residual(c: &CalibratedFringe) -> f64 {
    c.vis[0].arg()
}

#[test]
fn a_linear_drift_is_removed_exactly() {
    let s = SwitchingSchedule::new(60, 20, 20).unwrap();
    let out = run(s, 3600, |t| 0.3 + 0.01 * t, None);
    let good: Vec<_> = out.iter().filter(|c| c.flags.is_good()).collect();
    // 60 cycles, the last target scan lacks a following calibrator scan.
    assert_eq!(good.len(), 59 * 20);
    for c in &good {
        assert!(
            residual(c).abs() < 1e-12,
            "t = {}: residual {}",
            c.t_s,
            residual(c)
        );
    }
    assert!(
        out.iter()
            .filter(|c| !c.flags.is_good())
            .all(|c| c.flags.contains(Flags::NO_CALIBRATION))
    );
}

#[test]
fn a_drift_that_wraps_many_times_is_followed() {
    // 2.9 rad per cycle: below pi, so eq 4-5's adjustment follows it through every wrap
    // (about 46 turns over the hour).
    let s = SwitchingSchedule::new(60, 20, 20).unwrap();
    let rate = 2.9 / 60.0;
    let out = run(s, 3600, |t| -1.0 + rate * t, None);
    let good: Vec<_> = out.iter().filter(|c| c.flags.is_good()).collect();
    assert_eq!(good.len(), 59 * 20);
    assert!(
        good.iter().any(|c| c.phase_adjust_rad != 0.0),
        "the adjustment term was exercised"
    );
    for c in &good {
        assert!(
            residual(c).abs() < 1e-9,
            "t = {}: residual {}",
            c.t_s,
            residual(c)
        );
    }
}

#[test]
fn a_cycle_skip_appears_exactly_when_the_step_exceeds_pi() {
    let s = SwitchingSchedule::new(60, 20, 20).unwrap();
    for (step, skips) in [
        (0.99 * PI, false),
        (1.01 * PI, true),
        (-0.99 * PI, false),
        (-1.01 * PI, true),
    ] {
        let rate = step / 60.0;
        let out = run(s, 1200, |t| rate * t, None);
        for c in out.iter().filter(|c| c.flags.is_good()) {
            // The rule picks the branch with |step + adj| <= pi; past pi it takes
            // step - 2 pi sign(step), so the target is left with -(+-2 pi)(t - t_n) / T_swt.
            let n = s.cycle_of(c.t_s);
            let t_n = f64::from(s.calibrator_scan(n).start) + 9.5;
            let expected = if skips {
                -(step - step.signum() * TAU - step) * (f64::from(c.t_s) - t_n) / 60.0
            } else {
                0.0
            };
            let expected = expected.sin().atan2(expected.cos());
            assert!(
                (residual(c) - expected).abs() < 1e-9,
                "step {step}: t = {} residual {} expected {expected}",
                c.t_s,
                residual(c)
            );
            if skips {
                assert!(residual(c).abs() > 1.0, "a skip leaves a large residual");
            }
        }
    }
}

#[test]
fn a_missing_calibrator_scan_flags_the_target_scans_beside_it() {
    let s = SwitchingSchedule::new(60, 20, 20).unwrap();
    let out = run(s, 600, |t| 0.02 * t, Some(4));
    for c in &out {
        let n = s.cycle_of(c.t_s);
        if n == 3 || n == 4 || n == 9 {
            assert!(c.flags.contains(Flags::NO_CALIBRATION), "t = {}", c.t_s);
        } else {
            assert!(
                c.flags.is_good() && residual(c).abs() < 1e-12,
                "t = {}",
                c.t_s
            );
        }
    }
}

#[test]
fn stream_contract_violations_are_errors() {
    let s = SwitchingSchedule::new(60, 20, 20).unwrap();
    let mut cal = Calibrator::new(s);
    let f = |seq, t_s, source| fringe(seq, t_s, source, 0.0);
    assert!(cal.process(f(0, 0, SourceRole::Calibrator)).is_ok());
    assert!(matches!(
        cal.process(f(2, 1, SourceRole::Calibrator)),
        Err(calibrator::CalibratorError::SequenceGap { .. })
    ));
    assert!(matches!(
        cal.process(f(1, 25, SourceRole::Target)),
        Err(calibrator::CalibratorError::OffSchedule { .. })
    ));
}

#[test]
fn fringe_finder_blocks_are_bridged_by_the_longer_interpolation() {
    // Section 4.3's fringe-finder blocks: 60-s cycles, a 110-s block (25-s slews, 60-s scan)
    // after every third cycle. With a quadratic phase c t^2 the line of eq 4-5 through the
    // scan averages leaves c (t - t_n)(t - t_{n+1}) - c v on the target, v = (20^2 - 1) / 12
    // the variance of a 20-s scan's seconds: ~c 30 x 30 inside a group of cycles, but
    // ~c 30 x 140 on the target scan before a block, bridged by the scan after the block.
    let s = SwitchingSchedule::new(60, 20, 20)
        .unwrap()
        .with_fringe_finder(recordings::FringeFinderBlocks::new(3, 25, 60).unwrap());
    let c = 1e-6;
    let v = (20.0f64 * 20.0 - 1.0) / 12.0;
    let out = run(s, 1470, |t| c * t * t, None);
    let (mut before_block, mut inside) = (0.0f64, 0.0f64);
    let mut calibrated = 0;
    for f in out.iter().filter(|f| f.flags.is_good()) {
        let n = s.cycle_of(f.t_s);
        let t = f64::from(f.t_s);
        // Scan centres by hand: cycle n starts at 60 n + 110 floor(n / 3).
        let centre = |n: u32| f64::from(60 * n + 110 * (n / 3)) + 9.5;
        let expected = c * (t - centre(n)) * (t - centre(n + 1)) - c * v;
        assert!(
            (residual(f) - expected).abs() < 2e-5,
            "t = {t}: residual {} expected {expected}",
            residual(f)
        );
        if n % 3 == 2 {
            before_block = before_block.max(residual(f).abs());
        } else {
            inside = inside.max(residual(f).abs());
        }
        calibrated += 1;
    }
    // Cycle 14 starts at 840 + 440 = 1280; the fifth block follows it, [1340, 1450), and the
    // calibrator scan of cycle 15, [1450, 1470), ends the run: target scans 0..=14 are all
    // bracketed, 15 x 20 seconds, none lost to the blocks.
    assert_eq!(calibrated, 15 * 20);
    assert!(
        before_block > 3.0 * inside,
        "before a block {before_block} rad, inside a group {inside} rad"
    );
}
