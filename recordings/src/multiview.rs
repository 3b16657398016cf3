//! The MultiView observing cycle (Rioja et al. 2017, AJ 153, 105; Rioja & Dodson 2020,
//! A&ARv 28, 6): the target and three or more calibrators around it observed in turn, in a
//! fixed order repeated from the observation start. Each scan is followed by the slew to the
//! next source of the order (the last one's back to the first), timed by the schedule's
//! large-angle slew model ([`LargeAngleSlew::time_s`]) over the angle between the two
//! sources; two scans of the same source in a row need no slew. So the cycle is
//!
//! ```text
//! T_cycle = sum over the order of (scan of the source + slew to the next source)
//! ```
//!
//! and each calibrator is revisited only once per `T_cycle`: more calibrators, or calibrators
//! farther apart, mean a longer cycle and a longer interpolation in time, the trade-off the
//! technique is known for.
//!
//! Where each calibrator lies is given as seen from the target: the angular distance `rho`
//! and the position angle `theta` east of north. The angle between two calibrators a and b
//! is the spherical law of cosines, `cos d = cos rho_a cos rho_b + sin rho_a sin rho_b
//! cos(theta_a - theta_b)`.

use serde::{Deserialize, Serialize};

use crate::LargeAngleSlew;

/// A source of the MultiView cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum MultiViewSource {
    /// The target.
    Target,
    /// Calibrator `k` (0-based) of the configured list; written `c<k + 1>` in a cycle.
    Calibrator(u8),
}

impl MultiViewSource {
    /// How a configuration names the source: `target`, or `c1`, `c2`, ... (1-based).
    pub fn name(self) -> String {
        match self {
            MultiViewSource::Target => "target".into(),
            MultiViewSource::Calibrator(k) => format!("c{}", u32::from(k) + 1),
        }
    }

    /// The source a configuration names (`target`, `c1` ... `c<n_calibrators>`), or why not.
    pub fn parse(name: &str, n_calibrators: usize) -> Result<Self, String> {
        if name == "target" {
            return Ok(MultiViewSource::Target);
        }
        let k = name
            .strip_prefix('c')
            .and_then(|n| n.parse::<usize>().ok())
            .filter(|&k| k >= 1 && k <= n_calibrators)
            .and_then(|k| u8::try_from(k - 1).ok());
        k.map(MultiViewSource::Calibrator).ok_or_else(|| {
            format!(
                "\"{name}\": a source of the cycle is \"target\" or one of the {n_calibrators} calibrators, \"c1\" to \"c{n_calibrators}\""
            )
        })
    }
}

/// One scan of the cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct MultiViewScan {
    /// The source observed.
    pub source: MultiViewSource,
    /// Its first second, from the start of the cycle.
    pub start_s: u32,
    /// Its length, s (>= 1).
    pub scan_s: u32,
    /// The slew after it to the next source of the order, s.
    pub slew_after_s: u32,
}

/// The MultiView cycle in whole seconds, repeated from the observation start.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct MultiViewCycle {
    /// The scans of one cycle, in order.
    pub scans: Vec<MultiViewScan>,
    /// The cycle's length, s: every scan and every slew.
    pub cycle_s: u32,
}

/// How the seconds of an observation are spent under a MultiView cycle.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct MultiViewTime {
    /// Seconds on the target.
    pub target_s: u32,
    /// Seconds on each calibrator, in the order of the list.
    pub calibrator_s: Vec<u32>,
    /// Seconds slewing.
    pub slewing_s: u32,
}

/// The angle between two sources given by (distance, position angle) from the target, rad.
pub fn angle_between_rad(a: (f64, f64), b: (f64, f64)) -> f64 {
    let c = a.0.cos() * b.0.cos() + a.0.sin() * b.0.sin() * (a.1 - b.1).cos();
    c.clamp(-1.0, 1.0).acos()
}

impl MultiViewCycle {
    /// The order in which a "round robin" visits the sources: each calibrator in turn, the
    /// target before each (`target, c1, target, c2, ..., target, cN`).
    pub fn round_robin(n_calibrators: u8) -> Vec<MultiViewSource> {
        (0..n_calibrators)
            .flat_map(|k| [MultiViewSource::Target, MultiViewSource::Calibrator(k)])
            .collect()
    }

    /// The cycle of `order`, with calibrator `k` at `calibrators[k]` = (distance, position
    /// angle) from the target, rad, target scans of `target_scan_s` and calibrator scans of
    /// `calibrator_scan_s`, and slews by `slew`.
    ///
    /// Errors name the problem: an empty order, one without the target or without a
    /// calibrator, a calibrator that is not in the list, a scan of 0 s, a slew the model
    /// refuses, or a cycle longer than a day.
    pub fn new(
        order: &[MultiViewSource],
        calibrators: &[(f64, f64)],
        target_scan_s: u32,
        calibrator_scan_s: u32,
        slew: LargeAngleSlew,
    ) -> Result<Self, String> {
        if !order.contains(&MultiViewSource::Target) {
            return Err("the cycle must observe the target".into());
        }
        if !order
            .iter()
            .any(|s| matches!(s, MultiViewSource::Calibrator(_)))
        {
            return Err("the cycle must observe a calibrator".into());
        }
        if target_scan_s == 0 || calibrator_scan_s == 0 {
            return Err("scans must last at least 1 s".into());
        }
        let place = |s: MultiViewSource| -> Result<(f64, f64), String> {
            match s {
                MultiViewSource::Target => Ok((0.0, 0.0)),
                MultiViewSource::Calibrator(k) => calibrators
                    .get(usize::from(k))
                    .copied()
                    .ok_or_else(|| format!("{} is not one of the calibrators", s.name())),
            }
        };
        let mut scans = Vec::with_capacity(order.len());
        let mut start: u64 = 0;
        for (i, &source) in order.iter().enumerate() {
            let next = order[(i + 1) % order.len()];
            let angle = angle_between_rad(place(source)?, place(next)?);
            // Two scans of one source in a row (or two sources at one place) need no slew.
            let slew_after_s = if angle > 0.0 {
                slew.time_s(angle).map_err(|e| {
                    format!("the slew from {} to {}: {e}", source.name(), next.name())
                })?
            } else {
                0
            };
            let scan_s = match source {
                MultiViewSource::Target => target_scan_s,
                MultiViewSource::Calibrator(_) => calibrator_scan_s,
            };
            scans.push(MultiViewScan {
                source,
                start_s: u32::try_from(start).unwrap_or(u32::MAX),
                scan_s,
                slew_after_s,
            });
            start += u64::from(scan_s) + u64::from(slew_after_s);
        }
        if start > 86_400 {
            return Err(format!("the {start}-s cycle is longer than a day"));
        }
        Ok(MultiViewCycle {
            scans,
            cycle_s: start as u32,
        })
    }

    /// What the antennas observe at second `t`, or `None` while slewing.
    pub fn pointing(&self, t_s: u32) -> Option<MultiViewSource> {
        let o = t_s % self.cycle_s;
        self.scans
            .iter()
            .find(|s| o >= s.start_s && o < s.start_s + s.scan_s)
            .map(|s| s.source)
    }

    /// Every scan that begins within the first `duration_s` seconds, in time order: (source,
    /// its seconds, cut at the end of the observation).
    pub fn scans_within(&self, duration_s: u32) -> Vec<(MultiViewSource, std::ops::Range<u32>)> {
        let mut out = Vec::new();
        let mut base: u64 = 0;
        while base < u64::from(duration_s) {
            for s in &self.scans {
                let a = base + u64::from(s.start_s);
                if a >= u64::from(duration_s) {
                    break;
                }
                let b = (a + u64::from(s.scan_s)).min(u64::from(duration_s));
                out.push((s.source, a as u32..b as u32));
            }
            base += u64::from(self.cycle_s);
        }
        out
    }

    /// How the first `duration_s` seconds are spent, with `n_calibrators` in the list.
    pub fn time(&self, duration_s: u32, n_calibrators: usize) -> MultiViewTime {
        let mut out = MultiViewTime {
            calibrator_s: vec![0; n_calibrators],
            ..MultiViewTime::default()
        };
        for t in 0..duration_s {
            match self.pointing(t) {
                Some(MultiViewSource::Target) => out.target_s += 1,
                Some(MultiViewSource::Calibrator(k)) => {
                    if let Some(c) = out.calibrator_s.get_mut(usize::from(k)) {
                        *c += 1;
                    }
                }
                None => out.slewing_s += 1,
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use MultiViewSource::{Calibrator as C, Target as T};

    const DEG: f64 = std::f64::consts::PI / 180.0;

    /// The issue's triangle: 1.5 deg at PA 0, 1.2 deg at 120, 1.8 deg at 240.
    fn triangle() -> Vec<(f64, f64)> {
        vec![
            (1.5 * DEG, 0.0),
            (1.2 * DEG, 120.0 * DEG),
            (1.8 * DEG, 240.0 * DEG),
        ]
    }

    fn vlba() -> LargeAngleSlew {
        LargeAngleSlew {
            rate_rad_s: 0.5 * DEG,
            settle_s: 5.0,
        }
    }

    #[test]
    fn names_parse_both_ways() {
        assert_eq!(MultiViewSource::parse("target", 3), Ok(T));
        assert_eq!(MultiViewSource::parse("c3", 3), Ok(C(2)));
        assert_eq!(C(2).name(), "c3");
        for bad in ["c0", "c4", "cal", "", "C1"] {
            let e = MultiViewSource::parse(bad, 3).unwrap_err();
            assert!(e.contains("\"c1\" to \"c3\""), "{bad}: {e}");
        }
    }

    #[test]
    fn round_robin_puts_the_target_before_each_calibrator() {
        assert_eq!(MultiViewCycle::round_robin(3), [T, C(0), T, C(1), T, C(2)]);
    }

    #[test]
    fn slews_by_hand() {
        // Target-calibrator slews: 1.5 deg at 0.5 deg/s = 3 s + 5 s settling = 8 s;
        // 1.2 deg: 2.4 + 5 -> 8 s; 1.8 deg: 3.6 + 5 -> 9 s.
        let c = MultiViewCycle::new(&MultiViewCycle::round_robin(3), &triangle(), 40, 20, vlba())
            .unwrap();
        let slews: Vec<u32> = c.scans.iter().map(|s| s.slew_after_s).collect();
        assert_eq!(slews, [8, 8, 8, 8, 9, 9]);
        assert_eq!(c.cycle_s, 3 * 40 + 3 * 20 + 50);
        assert_eq!(c.scans[1].start_s, 48);
        assert_eq!(c.pointing(0), Some(T));
        assert_eq!(c.pointing(39), Some(T));
        assert_eq!(c.pointing(40), None);
        assert_eq!(c.pointing(48), Some(C(0)));
        assert_eq!(c.pointing(c.cycle_s), Some(T));
        // Calibrator to calibrator: c1 (1.5 deg, PA 0) to c2 (1.2 deg, PA 120): by the law of
        // cosines on the sphere about 2.34 deg, 4.7 s + 5 s -> 10 s.
        let d = angle_between_rad(triangle()[0], triangle()[1]);
        assert!((d / DEG - 2.3431).abs() < 1e-3, "{}", d / DEG);
        let direct =
            MultiViewCycle::new(&[T, C(0), C(1), C(2)], &triangle(), 40, 20, vlba()).unwrap();
        assert_eq!(direct.scans[1].slew_after_s, 10);
        // A source twice in a row: no slew.
        let twice = MultiViewCycle::new(&[T, T, C(0)], &triangle(), 40, 20, vlba()).unwrap();
        assert_eq!(twice.scans[0].slew_after_s, 0);
    }

    #[test]
    fn time_and_scans_over_an_observation() {
        let c = MultiViewCycle::new(&[T, C(0), C(1), C(2)], &triangle(), 40, 20, vlba()).unwrap();
        let t = c.time(2 * c.cycle_s, 3);
        assert_eq!(t.target_s, 80);
        assert_eq!(t.calibrator_s, [40, 40, 40]);
        assert_eq!(t.slewing_s, 2 * c.cycle_s - 200);
        let scans = c.scans_within(c.cycle_s + 45);
        assert_eq!(scans.len(), 5);
        assert_eq!(scans[4], (T, c.cycle_s..c.cycle_s + 40));
        // A scan cut by the end of the observation.
        let cut = c.scans_within(10);
        assert_eq!(cut, [(T, 0..10)]);
    }

    #[test]
    fn impossible_cycles_are_refused() {
        let tri = triangle();
        assert!(
            MultiViewCycle::new(&[C(0), C(1)], &tri, 40, 20, vlba())
                .unwrap_err()
                .contains("target")
        );
        assert!(
            MultiViewCycle::new(&[T], &tri, 40, 20, vlba())
                .unwrap_err()
                .contains("calibrator")
        );
        assert!(
            MultiViewCycle::new(&[T, C(5)], &tri, 40, 20, vlba())
                .unwrap_err()
                .contains("c6")
        );
        assert!(
            MultiViewCycle::new(&[T, C(0)], &tri, 0, 20, vlba())
                .unwrap_err()
                .contains("1 s")
        );
        let stopped = LargeAngleSlew {
            rate_rad_s: 0.0,
            settle_s: 0.0,
        };
        assert!(
            MultiViewCycle::new(&[T, C(0)], &tri, 40, 20, stopped)
                .unwrap_err()
                .contains("rate")
        );
    }
}
