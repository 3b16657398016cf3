//! Why data are missing: a small bit set carried by every sample and fringe.

use serde::{Deserialize, Serialize};

/// A set of reasons why a sample carries no usable data. Empty means "good".
///
/// Reasons are bits so that a recording shows all of them at once (a station can be slewing
/// and below its elevation limit in the same second).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Flags(pub u16);

impl Flags {
    /// No reason: the sample is good.
    pub const NONE: Flags = Flags(0);
    /// The antenna is moving between sources (schedule slew time).
    pub const SLEWING: Flags = Flags(1 << 0);
    /// A ground antenna sees the source below its elevation limit.
    pub const BELOW_ELEVATION_LIMIT: Flags = Flags(1 << 1);
    /// An orbiting antenna's line of sight to the source is blocked by the Earth.
    pub const EARTH_BLOCKS_SOURCE: Flags = Flags(1 << 2);
    /// A fringe formed from a station sample that was itself flagged.
    pub const STATION_FLAGGED: Flags = Flags(1 << 3);
    /// A target fringe without calibrator scans on both sides of its scan (eq 4-5 needs both).
    pub const NO_CALIBRATION: Flags = Flags(1 << 4);
    /// An orbiting antenna in partial or total Earth eclipse: observing suspended for want of
    /// power (section 4.1.5, condition 1).
    pub const EARTH_ECLIPSE: Flags = Flags(1 << 5);
    /// No ground tracking station sees the satellite (section 4.1.5, condition 2).
    pub const NO_TRACKING_STATION: Flags = Flags(1 << 6);
    /// Every tracking station in view lies outside the on-board link antenna's field of view
    /// (section 4.1.5, condition 3).
    pub const LINK_ANTENNA_BLOCKED: Flags = Flags(1 << 7);
    /// The antenna is on the fringe finder of a fringe-finder block (section 4.3), not on the
    /// phase-referencing pair.
    pub const FRINGE_FINDER: Flags = Flags(1 << 8);

    /// Names of the individual reasons, in bit order, for reports and plots.
    pub const NAMES: [(Flags, &'static str); 9] = [
        (Flags::SLEWING, "slewing"),
        (Flags::BELOW_ELEVATION_LIMIT, "below elevation limit"),
        (Flags::EARTH_BLOCKS_SOURCE, "source hidden by the Earth"),
        (Flags::STATION_FLAGGED, "station flagged"),
        (Flags::NO_CALIBRATION, "no bracketing calibrator scans"),
        (Flags::EARTH_ECLIPSE, "satellite in Earth eclipse"),
        (Flags::NO_TRACKING_STATION, "no tracking station in view"),
        (
            Flags::LINK_ANTENNA_BLOCKED,
            "tracking station outside the link antenna's field of view",
        ),
        (Flags::FRINGE_FINDER, "on the fringe finder"),
    ];

    /// True when no reason is set.
    pub fn is_good(self) -> bool {
        self.0 == 0
    }

    /// True when every reason in `other` is set in `self`.
    pub fn contains(self, other: Flags) -> bool {
        self.0 & other.0 == other.0
    }

    /// Human-readable reasons, e.g. `["slewing", "below elevation limit"]`.
    pub fn reasons(self) -> Vec<&'static str> {
        Flags::NAMES
            .iter()
            .filter(|(f, _)| self.contains(*f))
            .map(|(_, n)| *n)
            .collect()
    }
}

impl std::ops::BitOr for Flags {
    type Output = Flags;
    fn bitor(self, rhs: Flags) -> Flags {
        Flags(self.0 | rhs.0)
    }
}

impl std::ops::BitOrAssign for Flags {
    fn bitor_assign(&mut self, rhs: Flags) {
        self.0 |= rhs.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_list_every_set_bit() {
        let f = Flags::SLEWING | Flags::BELOW_ELEVATION_LIMIT;
        assert!(!f.is_good());
        assert!(f.contains(Flags::SLEWING));
        assert!(!f.contains(Flags::EARTH_BLOCKS_SOURCE));
        assert_eq!(f.reasons(), vec!["slewing", "below elevation limit"]);
        assert!(Flags::NONE.is_good());
    }
}
