//! `[multiview]`: MultiView (Rioja et al. 2017, AJ 153, 105), three or more calibrators
//! around the target observed in turn, the phase screen fitted as a plane per antenna.
//!
//! Every key is checked even when `enabled = false`, so that a wrong value never waits for
//! the day it is switched on. The cycle's scans are `[schedule]`'s target and calibrator
//! scans; its slews are timed by the stream contract's slew model
//! ([`recordings::LargeAngleSlew`], through [`MultiViewCycle::new`]), which is also what
//! refuses a cycle that cannot be observed.

use std::f64::consts::PI;

use pipeline::settings::{
    MultiViewCalibrator, MultiViewSettings, MultiViewSolution, SourceSettings,
};
use recordings::multiview::{MultiViewCycle, MultiViewSource};

use super::Resolver;
use super::sources::{offset_position, point_source};
use crate::config::quantity::Dimension;
use crate::config::raw::{RawMultiView, RawMultiViewCycle};

/// The most calibrators of one MultiView cycle.
const MAX_CALIBRATORS: usize = 16;

/// Resolve `[multiview]` for a run with this `target` and these scan lengths (from
/// `[schedule]`, s): `None` when it is off (its keys are checked either way).
/// `multi_frequency` and `bigradient` are whether those modes are on (each refused with
/// MultiView).
pub(super) fn resolve(
    r: &mut Resolver,
    mv: &RawMultiView,
    target: &SourceSettings,
    scans_s: (u32, u32),
    others: (bool, bool),
) -> Option<MultiViewSettings> {
    let calibrators = calibrators(r, mv, target);
    let order = order(r, mv, calibrators.len());
    let solution = match mv.solution.as_str() {
        "antenna" => MultiViewSolution::Antenna,
        "baseline" => MultiViewSolution::Baseline,
        other => {
            r.fail(
                "multiview.solution",
                format!(
                    "\"{other}\": must be \"antenna\" (a plane per antenna, MultiView) or \"baseline\""
                ),
            );
            MultiViewSolution::Antenna
        }
    };
    let slew = recordings::LargeAngleSlew {
        rate_rad_s: r.ranged(
            "multiview.slew_rate",
            &mv.slew_rate,
            Dimension::AngularRate,
            |v| v > 0.0,
            "must be positive",
        ),
        settle_s: r.ranged(
            "multiview.settle",
            &mv.settle,
            Dimension::Time,
            |v| v >= 0.0,
            "must not be negative",
        ),
    };
    let max_gap_s = r.ranged(
        "multiview.max_gap",
        &mv.max_gap,
        Dimension::Time,
        |v| v > 0.0,
        "must be positive",
    );
    let max_jump_rad = r.ranged(
        "multiview.max_jump",
        &mv.max_jump,
        Dimension::Angle,
        |v| v > 0.0 && v < PI,
        "must be more than 0 and less than 180 deg",
    );
    let position_error_sigma_rad = r.ranged(
        "multiview.calibrator_position_error",
        &mv.calibrator_position_error,
        Dimension::Angle,
        |v| v >= 0.0,
        "must not be negative",
    );
    let places: Vec<(f64, f64)> = calibrators
        .iter()
        .map(|c| (c.separation_rad, c.position_angle_rad))
        .collect();
    let cycle = match order {
        Some(order) if !r.failed_under("multiview.") => {
            match MultiViewCycle::new(&order, &places, scans_s.0, scans_s.1, slew) {
                Ok(c) => Some(c),
                Err(e) => {
                    r.fail("multiview.cycle", e);
                    None
                }
            }
        }
        _ => None,
    };
    let offsets: Vec<(f64, f64)> = calibrators.iter().map(|c| c.offset_rad()).collect();
    if calibrators.len() >= 3
        && !r.failed_under("multiview.calibrators")
        && calibrator::multiview::PlaneWeights::new(&offsets).is_none()
    {
        r.fail(
            "multiview.calibrators",
            "the calibrators lie on a line through the field: the plane is not determined",
        );
    }
    if !mv.enabled {
        return None;
    }
    let (multi_frequency, bigradient) = others;
    if multi_frequency {
        r.fail(
            "multiview.enabled",
            "MultiView with the calibrator at another frequency (frequency.calibrator_sky_frequency) is not supported",
        );
    }
    if bigradient {
        r.fail(
            "multiview.enabled",
            "MultiView and bigradient phase referencing (bigradient.enabled) cannot both be on",
        );
    }
    Some(MultiViewSettings {
        calibrators,
        cycle: cycle?,
        solution,
        max_gap_s,
        max_jump_rad,
        position_error_sigma_rad,
    })
}

/// `multiview.calibrators`: at least three, each placed from the target.
fn calibrators(
    r: &mut Resolver,
    mv: &RawMultiView,
    target: &SourceSettings,
) -> Vec<MultiViewCalibrator> {
    if !(3..=MAX_CALIBRATORS).contains(&mv.calibrators.len()) {
        r.fail(
            "multiview.calibrators",
            format!(
                "{} calibrators: MultiView fits a plane and needs 3 to {MAX_CALIBRATORS}",
                mv.calibrators.len()
            ),
        );
    }
    let mut out = Vec::new();
    for (k, c) in mv.calibrators.iter().enumerate().take(MAX_CALIBRATORS) {
        let key = |name: &str| format!("multiview.calibrators[{k}].{name}");
        let separation_rad = r.ranged(
            &key("separation"),
            &c.separation,
            Dimension::Angle,
            |v| v > 0.0 && v <= 30f64.to_radians(),
            "must be more than 0 and at most 30 deg",
        );
        let position_angle_rad =
            r.quantity(&key("position_angle"), &c.position_angle, Dimension::Angle);
        let flux_jy = r.ranged(
            &key("flux"),
            &c.flux,
            Dimension::FluxDensity,
            |v| v > 0.0,
            "must be positive",
        );
        let (ra, dec) = offset_position(
            target.ra_rad,
            target.dec_rad,
            separation_rad,
            position_angle_rad,
        );
        out.push(MultiViewCalibrator {
            source: point_source(ra, dec, flux_jy),
            separation_rad,
            position_angle_rad,
        });
    }
    out
}

/// `multiview.cycle`: the sources in order, or "round robin"; `None` if refused.
fn order(r: &mut Resolver, mv: &RawMultiView, n: usize) -> Option<Vec<MultiViewSource>> {
    match &mv.cycle {
        RawMultiViewCycle::Named(name) if name == "round robin" => {
            Some(MultiViewCycle::round_robin(u8::try_from(n).ok()?))
        }
        RawMultiViewCycle::Named(name) => {
            r.fail(
                "multiview.cycle",
                format!(
                    "\"{name}\": must be \"round robin\" or a list of sources such as [\"target\", \"c1\", \"target\", \"c2\"]"
                ),
            );
            None
        }
        RawMultiViewCycle::Order(names) => {
            let mut order = Vec::with_capacity(names.len());
            for (i, name) in names.iter().enumerate() {
                match MultiViewSource::parse(name, n) {
                    Ok(s) => order.push(s),
                    Err(e) => r.fail(&format!("multiview.cycle[{i}]"), e),
                }
            }
            if order.len() < names.len() {
                return None;
            }
            for k in 0..n {
                let c = MultiViewSource::Calibrator(u8::try_from(k).ok()?);
                if !order.contains(&c) {
                    r.fail(
                        "multiview.cycle",
                        format!("calibrator {} is never observed", c.name()),
                    );
                }
            }
            Some(order)
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::config::load_text;

    fn refused_by(text: &str, key: &str) -> String {
        let e = load_text(text, "t.toml").unwrap_err().to_string();
        assert!(e.contains(&format!("`{key}`")), "{text}: {e}");
        e
    }

    #[test]
    fn the_issues_configuration_resolves_with_slews_from_the_slew_model() {
        let (s, _) = load_text(
            "[multiview]\nenabled = true\n\
             cycle = [ \"target\", \"c1\", \"target\", \"c2\", \"target\", \"c3\" ]\n",
            "t.toml",
        )
        .unwrap();
        let mv = s.multiview.expect("on");
        assert_eq!(mv.calibrators.len(), 3);
        // Each slew to or from the target: 1.5, 1.2, 1.8 deg at 0.5 deg/s plus 5 s settling,
        // rounded up: 8, 8, 9 s; the default 20-s scans.
        let slews: Vec<u32> = mv.cycle.scans.iter().map(|s| s.slew_after_s).collect();
        assert_eq!(slews, [8, 8, 8, 8, 9, 9]);
        assert_eq!(mv.cycle.cycle_s, 6 * 20 + 50);
        // c2 at 1.2 deg, position angle 120 deg: east of north, so east and south.
        let (l, m) = mv.calibrators[1].offset_rad();
        assert!((l - 1.2f64.to_radians().sin() * 120f64.to_radians().sin()).abs() < 1e-15);
        assert!(l > 0.0 && m < 0.0);
        // Off by default, its keys checked all the same.
        let (s, _) = load_text("", "t.toml").unwrap();
        assert!(s.multiview.is_none());
        refused_by(
            "[multiview]\nmax_jump = \"200 deg\"\n",
            "multiview.max_jump",
        );
    }

    #[test]
    fn every_bad_value_is_reported_by_its_key() {
        let on = "[multiview]\nenabled = true\n";
        refused_by(
            &format!(
                "{on}calibrators = [ {{ separation = \"1 deg\", position_angle = \"0 deg\", flux = \"1 Jy\" }} ]\n"
            ),
            "multiview.calibrators",
        );
        refused_by(
            &format!(
                "{on}calibrators = [ {{ separation = \"1 deg\", position_angle = \"0 deg\", flux = \"1 Jy\" }}, \
             {{ separation = \"2 deg\", position_angle = \"0 deg\", flux = \"1 Jy\" }}, \
             {{ separation = \"1 deg\", position_angle = \"180 deg\", flux = \"1 Jy\" }} ]\n"
            ),
            "multiview.calibrators",
        );
        refused_by(
            &format!(
                "{on}calibrators = [ {{ separation = \"0 deg\", position_angle = \"0 deg\", flux = \"1 Jy\" }}, \
             {{ separation = \"2 deg\", position_angle = \"90 deg\", flux = \"-1 Jy\" }}, \
             {{ separation = \"1 deg\", position_angle = \"x\", flux = \"1 Jy\" }} ]\n"
            ),
            "multiview.calibrators[0].separation",
        );
        let e = refused_by(
            &format!(
                "{on}calibrators = [ {{ separation = \"1 deg\", position_angle = \"0 deg\", flux = \"1 Jy\" }}, \
             {{ separation = \"2 deg\", position_angle = \"90 deg\", flux = \"-1 Jy\" }}, \
             {{ separation = \"1 deg\", position_angle = \"x\", flux = \"1 Jy\" }} ]\n"
            ),
            "multiview.calibrators[1].flux",
        );
        assert!(e.contains("multiview.calibrators[2].position_angle"), "{e}");
        refused_by(&format!("{on}cycle = \"zigzag\"\n"), "multiview.cycle");
        refused_by(
            &format!("{on}cycle = [\"target\", \"c7\"]\n"),
            "multiview.cycle[1]",
        );
        let e = refused_by(
            &format!("{on}cycle = [\"target\", \"c1\", \"c2\"]\n"),
            "multiview.cycle",
        );
        assert!(e.contains("c3 is never observed"), "{e}");
        refused_by(
            &format!("{on}cycle = [\"c1\", \"c2\", \"c3\"]\n"),
            "multiview.cycle",
        );
        refused_by(
            &format!("{on}solution = \"triangle\"\n"),
            "multiview.solution",
        );
        refused_by(
            &format!("{on}slew_rate = \"0 deg/s\"\n"),
            "multiview.slew_rate",
        );
        refused_by(&format!("{on}settle = \"-1 s\"\n"), "multiview.settle");
        refused_by(&format!("{on}max_gap = \"0 s\"\n"), "multiview.max_gap");
        refused_by(
            &format!("{on}calibrator_position_error = \"-1 mas\"\n"),
            "multiview.calibrator_position_error",
        );
        refused_by(
            &format!("{on}[bigradient]\nenabled = true\n"),
            "multiview.enabled",
        );
        refused_by(
            &format!("{on}[observation]\nduration = \"100 s\"\n"),
            "multiview.cycle",
        );
    }
}
