//! Derivation of independent random streams from the one master seed (docs/ARCHITECTURE.md,
//! "Determinism and seeding"): every random stream is keyed by (seed, component, index...)
//! so that results never depend on thread scheduling, process count or message order.

/// Component keys, one per random stream family. New components get new numbers; existing
/// numbers never change, or old recordings would no longer replay.
pub mod component {
    /// The tropospheric phase screen of one ground station.
    pub const TROPOSPHERE_SCREEN: u64 = 1;
    /// The per-pass static zenith excess-path error of one station.
    pub const TROPOSPHERE_STATIC: u64 = 2;
    /// Thermal noise of one baseline.
    pub const THERMAL_NOISE: u64 = 3;
    /// The a priori position error of one ground station.
    pub const STATION_POSITION: u64 = 4;
    /// The per-pass Earth-orientation errors.
    pub const EARTH_ORIENTATION: u64 = 5;
    /// The per-pass calibrator position error.
    pub const CALIBRATOR_POSITION: u64 = 6;
    /// The ionosphere of one ground station (MS-TID phase, VTEC error, TEC screen).
    pub const IONOSPHERE: u64 = 7;
    /// The per-pass position error of the secondary calibrator (bigradient runs).
    pub const SECONDARY_POSITION: u64 = 8;
    /// The per-pass position error of one MultiView calibrator (index: its place in the list).
    pub const MULTIVIEW_POSITION: u64 = 9;
}

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of one random stream: `(master, component, indices...)` mixed into 64 bits.
pub fn derive_seed(master: u64, component: u64, indices: &[u64]) -> u64 {
    let mut h = mix(master ^ 0x9e37_79b9_7f4a_7c15);
    h = mix(h ^ component);
    for &i in indices {
        h = mix(h.wrapping_add(0x9e37_79b9_7f4a_7c15) ^ i);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_by_every_key() {
        let a = derive_seed(1, component::THERMAL_NOISE, &[0, 1]);
        assert_ne!(a, derive_seed(2, component::THERMAL_NOISE, &[0, 1]));
        assert_ne!(a, derive_seed(1, component::TROPOSPHERE_SCREEN, &[0, 1]));
        assert_ne!(a, derive_seed(1, component::THERMAL_NOISE, &[1, 0]));
        assert_eq!(a, derive_seed(1, component::THERMAL_NOISE, &[0, 1]));
    }
}
