//! The switching schedule (section 2): calibrator scan, slew, target scan, slew, repeated
//! every switching cycle T_swt from the observation start. Part of the contract because
//! [`crate::CalSolution::cycle`] and the calibrator's interpolation (eq 4-5) refer to it.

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
}

impl SwitchingSchedule {
    /// The cycle and scans; the two slews share what is left of the cycle equally.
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
        })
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

    /// The cycle that second `t` belongs to.
    pub fn cycle_of(&self, t_s: u32) -> u32 {
        t_s / self.cycle_s
    }

    /// First second of the target scan within a cycle.
    pub fn target_offset_s(&self) -> u32 {
        self.calibrator_scan_s + self.slew_s
    }

    /// What the antennas do at second `t`.
    pub fn pointing(&self, t_s: u32) -> Pointing {
        let o = t_s % self.cycle_s;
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
        let s = n * self.cycle_s;
        s..s + self.calibrator_scan_s
    }

    /// The seconds of the second slot of cycle `n`: the target's scan, or the secondary
    /// calibrator's when [`SwitchingSchedule::slot_source`] says so.
    pub fn target_scan(&self, n: u32) -> std::ops::Range<u32> {
        let s = n * self.cycle_s + self.target_offset_s();
        s..s + self.target_scan_s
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
