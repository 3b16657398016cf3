//! The switching schedule (section 2): calibrator scan, slew, target scan, slew, repeated
//! every switching cycle T_swt from the observation start. Part of the contract because
//! [`crate::CalSolution::cycle`] and the calibrator's interpolation (eq 4-5) refer to it.
//!
//! Optionally, fringe-finder blocks are interleaved (section 4.3: "frequent fringe-finder
//! scans interleaved in a nominal phase referencing observation", to check the system and
//! calibrate the clocks): after every E cycles, one block of B seconds = a slew to the
//! fringe finder, its scan, and the slew back. Cycle n then starts at
//!
//! ```text
//! S(n) = n T_swt + floor(n / E) B        (whole seconds)
//! ```
//!
//! and the seconds of a block belong to the cycle before it ([`SwitchingSchedule::cycle_of`]).
//! Target scans are never cut by a block; in an observation of fixed length the blocks take
//! their time from the cycles that fit, and the calibrator scans around a block are
//! T_swt + B apart instead of T_swt (the longer interpolation of eq 4-5).

use serde::{Deserialize, Serialize};

use crate::{Pointing, SourceRole};

/// A phase-referencing switching schedule in whole seconds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SwitchingSchedule {
    /// The switching cycle time T_swt, s.
    pub cycle_s: u32,
    /// Duration of each calibrator scan T^c, s.
    pub calibrator_scan_s: u32,
    /// Duration of each target scan T^t, s.
    pub target_scan_s: u32,
    /// Duration of each of the two slews per cycle, s.
    pub slew_s: u32,
    /// Bigradient phase referencing (section 5.1): every `secondary_every`-th cycle observes
    /// the secondary calibrator in the target's slot (cycles k - 1, 2k - 1, ...); 0 for none.
    #[serde(default)]
    pub secondary_every: u32,
    /// Fringe-finder blocks between cycles (section 4.3), or none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fringe_finder: Option<FringeFinderBlocks>,
}

/// Fringe-finder blocks interleaved in the switching schedule (section 4.3): after every
/// `every_cycles` switching cycles, a slew of `slew_s` to the fringe finder, a scan of
/// `scan_s` on it, and a slew of `slew_s` back to the phase-referencing pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FringeFinderBlocks {
    /// E: a block follows every E-th cycle (cycles E - 1, 2E - 1, ...), E >= 1.
    pub every_cycles: u32,
    /// Each of the two slews (to the fringe finder and back), settling included, s.
    pub slew_s: u32,
    /// The fringe-finder scan, s (>= 1).
    pub scan_s: u32,
}

impl FringeFinderBlocks {
    /// Blocks of a `scan_s` fringe-finder scan every `every_cycles` cycles, with slews of
    /// `slew_s` each way (e.g. from [`LargeAngleSlew::time_s`]). Errors name the quantity.
    pub fn new(every_cycles: u32, slew_s: u32, scan_s: u32) -> Result<Self, String> {
        if every_cycles == 0 {
            return Err("a fringe-finder block needs a period of at least 1 cycle".into());
        }
        if scan_s == 0 {
            return Err("the fringe-finder scan must last at least 1 s".into());
        }
        if slew_s
            .checked_mul(2)
            .and_then(|s| s.checked_add(scan_s))
            .is_none()
        {
            return Err(format!(
                "a fringe-finder block of two {slew_s}-s slews and a {scan_s}-s scan is too long"
            ));
        }
        Ok(FringeFinderBlocks {
            every_cycles,
            slew_s,
            scan_s,
        })
    }

    /// B, the length of one block: two slews and the scan, s.
    pub fn block_s(&self) -> u32 {
        2 * self.slew_s + self.scan_s
    }
}

/// The large-angle slew of the slowest antenna of the array, for the slews to a fringe
/// finder (section 4.3): a constant rate over the whole angle plus a settling time.
///
/// The model assumes the antenna moves at its large-angle rate from start to stop
/// (acceleration folded into the settling time) and that the slowest antenna sets the pace
/// of the whole array. For the VSOP-2 satellite the paper's desirable large-angle attitude
/// maneuvering rate is 0.1 deg/s (section 5.2: "will also be useful for fringe-finder
/// scans interleaved in a phase referencing observation"). A VLBA antenna slews 90 deg/min
/// in azimuth and 30 deg/min in elevation: 0.5 deg/s is its conservative rate, the whole
/// angle travelled in elevation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LargeAngleSlew {
    /// The slowest antenna's large-angle slew rate, rad/s (> 0).
    pub rate_rad_s: f64,
    /// Settling time after the slew before the scan can start, s (>= 0).
    pub settle_s: f64,
}

impl LargeAngleSlew {
    /// The slew over `separation_rad`, whole seconds: ceil(separation / rate + settle).
    ///
    /// Errors: a rate that is not positive, a negative settling time, a separation outside
    /// (0, pi], or a slew longer than a day.
    pub fn time_s(&self, separation_rad: f64) -> Result<u32, String> {
        if !(self.rate_rad_s.is_finite() && self.rate_rad_s > 0.0) {
            return Err(format!(
                "the slew rate {} deg/s must be positive",
                self.rate_rad_s.to_degrees()
            ));
        }
        if !(self.settle_s.is_finite() && self.settle_s >= 0.0) {
            return Err(format!(
                "the settling time {} s must not be negative",
                self.settle_s
            ));
        }
        if !(separation_rad > 0.0 && separation_rad <= std::f64::consts::PI) {
            return Err(format!(
                "the fringe-finder separation {} deg must be more than 0 and at most 180 deg",
                separation_rad.to_degrees()
            ));
        }
        let t = separation_rad / self.rate_rad_s + self.settle_s;
        // A whole second of simulated time is never cut short: round up, but not a float
        // error of a whole number (10 deg at 0.1 deg/s is 100 s, not 101 s).
        let whole = (t - 1e-9).ceil().max(0.0);
        if whole > 86_400.0 {
            return Err(format!(
                "a {:.0}-s slew ({} deg at {} deg/s) is longer than a day",
                whole,
                separation_rad.to_degrees(),
                self.rate_rad_s.to_degrees()
            ));
        }
        Ok(whole as u32)
    }
}

/// How the seconds of an observation of a given length are spent under a schedule: the
/// time cost of the fringe-finder blocks (section 4.3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ScheduleTime {
    /// Seconds on the target.
    pub target_s: u32,
    /// Seconds on the phase-referencing calibrator.
    pub calibrator_s: u32,
    /// Seconds on the secondary calibrator (bigradient phase referencing).
    pub secondary_s: u32,
    /// Seconds slewing, within the switching cycles and the blocks.
    pub slewing_s: u32,
    /// Seconds on the fringe finder.
    pub fringe_finder_s: u32,
    /// Seconds in fringe-finder blocks (their slews and scans).
    pub blocks_s: u32,
    /// Fringe-finder blocks begun within the observation.
    pub blocks: u32,
}

impl SwitchingSchedule {
    /// The cycle and scans; the two slews share what is left of the cycle equally. No
    /// fringe-finder blocks ([`SwitchingSchedule::with_fringe_finder`] adds them).
    ///
    /// Errors name the offending quantity: a scan of zero length, scans longer than the
    /// cycle, or a remainder that does not split into two whole-second slews.
    pub fn new(cycle_s: u32, calibrator_scan_s: u32, target_scan_s: u32) -> Result<Self, String> {
        if calibrator_scan_s == 0 || target_scan_s == 0 {
            return Err("scans must last at least 1 s".into());
        }
        let scans = calibrator_scan_s + target_scan_s;
        if scans > cycle_s {
            return Err(format!(
                "the calibrator and target scans ({calibrator_scan_s} s + {target_scan_s} s) do not fit in the {cycle_s}-s switching cycle"
            ));
        }
        let rest = cycle_s - scans;
        if !rest.is_multiple_of(2) {
            return Err(format!(
                "the {rest} s left for slewing in each cycle do not split into two whole-second slews"
            ));
        }
        Ok(SwitchingSchedule {
            cycle_s,
            calibrator_scan_s,
            target_scan_s,
            slew_s: rest / 2,
            secondary_every: 0,
            fringe_finder: None,
        })
    }

    /// The same schedule with fringe-finder blocks between its cycles (section 4.3).
    pub fn with_fringe_finder(mut self, blocks: FringeFinderBlocks) -> Self {
        self.fringe_finder = Some(blocks);
        self
    }

    /// This schedule with the target's slot of every `every`-th cycle given to the secondary
    /// calibrator of bigradient phase referencing (0: never).
    pub fn with_secondary_every(mut self, every: u32) -> Self {
        self.secondary_every = every;
        self
    }

    /// Which source cycle `n`'s second slot observes: the target, or every
    /// `secondary_every`-th cycle the secondary calibrator.
    pub fn slot_source(&self, n: u32) -> SourceRole {
        if self.secondary_every > 0 && n % self.secondary_every == self.secondary_every - 1 {
            SourceRole::Secondary
        } else {
            SourceRole::Target
        }
    }

    /// S(n), the first second of cycle `n`: n T_swt + floor(n / E) B.
    pub fn cycle_start_s(&self, n: u32) -> u32 {
        let blocks_before = match self.fringe_finder {
            Some(ff) => (n / ff.every_cycles) * ff.block_s(),
            None => 0,
        };
        n * self.cycle_s + blocks_before
    }

    /// Where second `t` falls within a group of E cycles and the block after them: (group,
    /// offset from the group's start). Without blocks, a group is one cycle.
    fn group(&self, t_s: u32) -> (u32, u32) {
        // In u64: a period past u32::MAX seconds (a block never reached) must not overflow.
        let period = match self.fringe_finder {
            Some(ff) => {
                u64::from(ff.every_cycles) * u64::from(self.cycle_s) + u64::from(ff.block_s())
            }
            None => u64::from(self.cycle_s),
        };
        let t = u64::from(t_s);
        // Both at most t_s, so they fit in u32.
        ((t / period) as u32, (t % period) as u32)
    }

    /// If second `t` is in a fringe-finder block: the seconds since the block began.
    pub fn fringe_finder_offset_s(&self, t_s: u32) -> Option<u32> {
        let ff = self.fringe_finder?;
        let (_, o) = self.group(t_s);
        let cycles = u64::from(ff.every_cycles) * u64::from(self.cycle_s);
        (u64::from(o) >= cycles).then(|| (u64::from(o) - cycles) as u32)
    }

    /// The cycle that second `t` belongs to; a block's seconds belong to the cycle before it.
    pub fn cycle_of(&self, t_s: u32) -> u32 {
        match self.fringe_finder {
            Some(ff) => {
                let (g, o) = self.group(t_s);
                g * ff.every_cycles + (o / self.cycle_s).min(ff.every_cycles - 1)
            }
            None => t_s / self.cycle_s,
        }
    }

    /// First second of the target scan within a cycle.
    pub fn target_offset_s(&self) -> u32 {
        self.calibrator_scan_s + self.slew_s
    }

    /// What the antennas do at second `t`: in a block, slewing, then on the fringe finder,
    /// then slewing back.
    pub fn pointing(&self, t_s: u32) -> Pointing {
        if let (Some(ff), Some(b)) = (self.fringe_finder, self.fringe_finder_offset_s(t_s)) {
            return if b >= ff.slew_s && b < ff.slew_s + ff.scan_s {
                Pointing::FringeFinder
            } else {
                Pointing::Slewing
            };
        }
        let o = t_s - self.cycle_start_s(self.cycle_of(t_s));
        if o < self.calibrator_scan_s {
            Pointing::OnSource(SourceRole::Calibrator)
        } else if o >= self.target_offset_s() && o < self.target_offset_s() + self.target_scan_s {
            Pointing::OnSource(self.slot_source(self.cycle_of(t_s)))
        } else {
            Pointing::Slewing
        }
    }

    /// The seconds of the calibrator scan of cycle `n`.
    pub fn calibrator_scan(&self, n: u32) -> std::ops::Range<u32> {
        let s = self.cycle_start_s(n);
        s..s + self.calibrator_scan_s
    }

    /// The seconds of the second slot of cycle `n`: the target's scan, or the secondary
    /// calibrator's when [`SwitchingSchedule::slot_source`] says so.
    pub fn target_scan(&self, n: u32) -> std::ops::Range<u32> {
        let s = self.cycle_start_s(n) + self.target_offset_s();
        s..s + self.target_scan_s
    }

    /// How the first `duration_s` seconds are spent (section 4.3's cost of the blocks).
    pub fn time(&self, duration_s: u32) -> ScheduleTime {
        let mut out = ScheduleTime::default();
        for t in 0..duration_s {
            match self.pointing(t) {
                Pointing::OnSource(SourceRole::Target) => out.target_s += 1,
                Pointing::OnSource(SourceRole::Calibrator) => out.calibrator_s += 1,
                Pointing::OnSource(SourceRole::Secondary) => out.secondary_s += 1,
                Pointing::FringeFinder => out.fringe_finder_s += 1,
                Pointing::Slewing => out.slewing_s += 1,
            }
            match self.fringe_finder_offset_s(t) {
                Some(0) => {
                    out.blocks += 1;
                    out.blocks_s += 1;
                }
                Some(_) => out.blocks_s += 1,
                None => {}
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_sixty_second_cycle() {
        // Section 4.2.1: 60-s cycle, 20-s scans, 10-s slews.
        let s = SwitchingSchedule::new(60, 20, 20).unwrap();
        assert_eq!(s.slew_s, 10);
        assert_eq!(s.pointing(0), Pointing::OnSource(SourceRole::Calibrator));
        assert_eq!(s.pointing(19), Pointing::OnSource(SourceRole::Calibrator));
        assert_eq!(s.pointing(20), Pointing::Slewing);
        assert_eq!(s.pointing(30), Pointing::OnSource(SourceRole::Target));
        assert_eq!(s.pointing(49), Pointing::OnSource(SourceRole::Target));
        assert_eq!(s.pointing(50), Pointing::Slewing);
        assert_eq!(s.pointing(60), Pointing::OnSource(SourceRole::Calibrator));
        assert_eq!(s.target_scan(2), 150..170);
        assert_eq!(s.calibrator_scan(3), 180..200);
    }

    /// The pointing of the paper's 60-s cycle without blocks.
    fn plain_pointing(t: u32) -> Pointing {
        SwitchingSchedule::new(60, 20, 20).unwrap().pointing(t)
    }

    /// A 60-s cycle with a block every 3 cycles: 25-s slews and a 60-s scan, B = 110 s.
    fn with_blocks() -> SwitchingSchedule {
        SwitchingSchedule::new(60, 20, 20)
            .unwrap()
            .with_fringe_finder(FringeFinderBlocks::new(3, 25, 60).unwrap())
    }

    #[test]
    fn cycles_start_where_the_blocks_push_them() {
        let s = with_blocks();
        assert_eq!(s.fringe_finder.map(|f| f.block_s()), Some(110));
        // S(n) = 60 n + 110 floor(n / 3), by hand.
        for (n, start) in [
            (0, 0),
            (1, 60),
            (2, 120),
            (3, 290),
            (5, 410),
            (6, 580),
            (7, 640),
        ] {
            assert_eq!(s.cycle_start_s(n), start, "cycle {n}");
            assert_eq!(s.calibrator_scan(n), start..start + 20, "cycle {n}");
            assert_eq!(s.target_scan(n), start + 30..start + 50, "cycle {n}");
            assert_eq!(s.cycle_of(start), n);
            assert_eq!(s.cycle_of(start + 59), n);
        }
        // The first block, [180, 290), belongs to cycle 2.
        assert_eq!(s.cycle_of(180), 2);
        assert_eq!(s.cycle_of(289), 2);
        // A period longer than any observation: no block is ever reached, nothing overflows.
        let never = SwitchingSchedule::new(60, 20, 20)
            .unwrap()
            .with_fringe_finder(FringeFinderBlocks::new(u32::MAX / 2, 25, 60).unwrap());
        assert_eq!(never.pointing(u32::MAX - 5), plain_pointing(u32::MAX - 5));
        assert_eq!(never.cycle_of(u32::MAX), u32::MAX / 60);
        // Without blocks the schedule is the old one.
        let plain = SwitchingSchedule::new(60, 20, 20).unwrap();
        assert_eq!(plain.cycle_start_s(7), 420);
        assert_eq!(plain.fringe_finder_offset_s(200), None);
    }

    #[test]
    fn pointing_at_the_block_boundaries() {
        let s = with_blocks();
        use Pointing::*;
        let cal = OnSource(SourceRole::Calibrator);
        let tgt = OnSource(SourceRole::Target);
        for (t, p) in [
            (169, tgt),
            (170, Slewing),
            (179, Slewing),
            // The block: slew 180..205, fringe finder 205..265, slew back 265..290.
            (180, Slewing),
            (204, Slewing),
            (205, FringeFinder),
            (264, FringeFinder),
            (265, Slewing),
            (289, Slewing),
            (290, cal),
            (309, cal),
            (310, Slewing),
            (320, tgt),
            (339, tgt),
            (340, Slewing),
            // The second block, [470, 580).
            (469, Slewing),
            (494, Slewing),
            (495, FringeFinder),
            (555, Slewing),
            (580, cal),
        ] {
            assert_eq!(s.pointing(t), p, "t = {t} s");
        }
        assert_eq!(s.fringe_finder_offset_s(180), Some(0));
        assert_eq!(s.fringe_finder_offset_s(289), Some(109));
        assert_eq!(s.fringe_finder_offset_s(290), None);
    }

    #[test]
    fn time_spent_over_an_observation() {
        // 600 s = two groups of 3 cycles + a block (290 s each) + 20 s of cycle 6.
        let t = with_blocks().time(600);
        assert_eq!(
            t,
            ScheduleTime {
                target_s: 6 * 20,
                calibrator_s: 7 * 20,
                secondary_s: 0,
                slewing_s: 6 * 20 + 2 * 50,
                fringe_finder_s: 2 * 60,
                blocks_s: 2 * 110,
                blocks: 2,
            }
        );
        // Without blocks: ten cycles.
        let plain = SwitchingSchedule::new(60, 20, 20).unwrap().time(600);
        assert_eq!((plain.target_s, plain.blocks, plain.blocks_s), (200, 0, 0));
    }

    #[test]
    fn large_angle_slews_by_hand() {
        let deg = std::f64::consts::PI / 180.0;
        // VSOP-2 at the paper's 0.1 deg/s: 10 deg in 100 s, plus 5 s settling.
        let sat = LargeAngleSlew {
            rate_rad_s: 0.1 * deg,
            settle_s: 5.0,
        };
        assert_eq!(sat.time_s(10.0 * deg), Ok(105));
        // Exactly 100 s is 100 s, not 101 (no float rounding up).
        let no_settle = LargeAngleSlew {
            settle_s: 0.0,
            ..sat
        };
        assert_eq!(no_settle.time_s(10.0 * deg), Ok(100));
        // VLBA in elevation, 30 deg/min: 3 deg in 6 s + 2.5 s settling = 8.5 s -> 9 s.
        let vlba = LargeAngleSlew {
            rate_rad_s: 0.5 * deg,
            settle_s: 2.5,
        };
        assert_eq!(vlba.time_s(3.0 * deg), Ok(9));
        assert!(vlba.time_s(0.0).unwrap_err().contains("separation"));
        assert!(vlba.time_s(181.0 * deg).unwrap_err().contains("180"));
        let stopped = LargeAngleSlew {
            rate_rad_s: 0.0,
            ..vlba
        };
        assert!(stopped.time_s(deg).unwrap_err().contains("rate"));
        let negative = LargeAngleSlew {
            settle_s: -1.0,
            ..vlba
        };
        assert!(negative.time_s(deg).unwrap_err().contains("settling"));
        let slow = LargeAngleSlew {
            rate_rad_s: 1e-6 * deg,
            settle_s: 0.0,
        };
        assert!(
            slow.time_s(90.0 * deg)
                .unwrap_err()
                .contains("longer than a day")
        );
    }

    #[test]
    fn impossible_blocks_are_rejected() {
        assert!(
            FringeFinderBlocks::new(0, 10, 10)
                .unwrap_err()
                .contains("period")
        );
        assert!(
            FringeFinderBlocks::new(5, 10, 0)
                .unwrap_err()
                .contains("scan")
        );
        assert!(
            FringeFinderBlocks::new(5, u32::MAX / 2, 10)
                .unwrap_err()
                .contains("too long")
        );
    }

    #[test]
    fn impossible_schedules_are_rejected() {
        assert!(
            SwitchingSchedule::new(40, 30, 20)
                .unwrap_err()
                .contains("do not fit")
        );
        assert!(
            SwitchingSchedule::new(41, 10, 10)
                .unwrap_err()
                .contains("whole-second")
        );
        assert!(SwitchingSchedule::new(40, 0, 10).is_err());
    }

    #[test]
    fn every_third_cycle_observes_the_secondary_calibrator() {
        let s = SwitchingSchedule::new(60, 20, 20)
            .unwrap()
            .with_secondary_every(3);
        let second_slot = |n: u32| s.pointing(n * 60 + 30);
        let target = Pointing::OnSource(SourceRole::Target);
        let secondary = Pointing::OnSource(SourceRole::Secondary);
        assert_eq!(
            (0..7).map(second_slot).collect::<Vec<_>>(),
            [target, target, secondary, target, target, secondary, target]
        );
        // The calibrator's slot is untouched.
        assert_eq!(
            s.pointing(2 * 60),
            Pointing::OnSource(SourceRole::Calibrator)
        );
        assert_eq!(s.pointing(2 * 60 + 25), Pointing::Slewing);
    }
}
