//! The per-second messages of the station, correlator and calibrator streams.

use serde::{Deserialize, Serialize};

use crate::{Channels, Complex, Flags};

/// One of the sources of a phase-referencing observation: the target and its calibrator, and
/// in bigradient phase referencing (section 5.1; Doi et al. 2006) a faint secondary
/// calibrator close to the target. On the wire a `uint8`: 0 target, 1 calibrator, 2 secondary
/// calibrator (the ros2msg schemas of [`crate::wire`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(into = "u8", try_from = "u8")]
pub enum SourceRole {
    /// The phase-referencing calibrator (superscript c in the paper).
    Calibrator,
    /// The target (superscript t in the paper).
    Target,
    /// The faint secondary calibrator of bigradient phase referencing, close to the target:
    /// phase-referenced to the calibrator, its long-term residual corrects the target.
    Secondary,
}

impl SourceRole {
    /// Both roles, in the order used by [`StationSample::los`]: target first.
    pub const BOTH: [SourceRole; 2] = [SourceRole::Target, SourceRole::Calibrator];

    /// The three roles of a bigradient observation, in the order of [`StationSample::los`].
    pub const ALL: [SourceRole; 3] = [
        SourceRole::Target,
        SourceRole::Calibrator,
        SourceRole::Secondary,
    ];

    /// Index into [`StationSample::los`].
    pub fn index(self) -> usize {
        match self {
            SourceRole::Target => 0,
            SourceRole::Calibrator => 1,
            SourceRole::Secondary => 2,
        }
    }

    /// Lower-case name for reports and channel names.
    pub fn name(self) -> &'static str {
        match self {
            SourceRole::Target => "target",
            SourceRole::Calibrator => "calibrator",
            SourceRole::Secondary => "secondary calibrator",
        }
    }
}

/// What a station's antenna does during one second of the switching schedule. On the wire a
/// `uint8`: 0 slewing, 1 on the target, 2 on the calibrator, 3 on the secondary calibrator,
/// 4 on the fringe finder.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(into = "u8", try_from = "u8")]
pub enum Pointing {
    /// On source, recording the given source.
    OnSource(SourceRole),
    /// Moving between sources (the switching slews, and those to and from a fringe finder);
    /// no data.
    Slewing,
    /// On the fringe finder of a fringe-finder block (section 4.3): no data of the
    /// phase-referencing pair (the fringe finder's own fringes are not simulated).
    FringeFinder,
}

/// The wire value of [`Pointing::FringeFinder`] (3 is the secondary calibrator's).
const FRINGE_FINDER_WIRE: u8 = 4;

impl From<SourceRole> for u8 {
    fn from(r: SourceRole) -> u8 {
        r.index() as u8
    }
}

impl TryFrom<u8> for SourceRole {
    type Error = String;
    fn try_from(v: u8) -> Result<Self, String> {
        match v {
            0 => Ok(SourceRole::Target),
            1 => Ok(SourceRole::Calibrator),
            2 => Ok(SourceRole::Secondary),
            _ => Err(format!(
                "source role {v}: must be 0 (target), 1 (calibrator) or 2 (secondary calibrator)"
            )),
        }
    }
}

impl From<Pointing> for u8 {
    fn from(p: Pointing) -> u8 {
        match p {
            Pointing::Slewing => 0,
            Pointing::OnSource(role) => 1 + u8::from(role),
            Pointing::FringeFinder => FRINGE_FINDER_WIRE,
        }
    }
}

impl TryFrom<u8> for Pointing {
    type Error = String;
    fn try_from(v: u8) -> Result<Self, String> {
        match v {
            0 => Ok(Pointing::Slewing),
            1..=3 => Ok(Pointing::OnSource(SourceRole::try_from(v - 1)?)),
            FRINGE_FINDER_WIRE => Ok(Pointing::FringeFinder),
            _ => Err(format!(
                "pointing {v}: must be 0 (slewing), 1 (target), 2 (calibrator), 3 (secondary calibrator) or 4 (fringe finder)"
            )),
        }
    }
}

/// The delay errors of one line of sight, each component its own field so that a recording
/// shows every one (table 3-1; the components not listed here are added by later work).
///
/// All are excess delays in seconds of the true signal path over the correlator's a priori
/// model: a positive value makes the signal arrive later than predicted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DelayErrors {
    /// Dynamic troposphere: the frozen-flow Kolmogorov screen along the line of sight
    /// (phi_dtrp of eq 2-1; statistics of eqs 3-2 to 3-5).
    pub troposphere_dynamic_s: f64,
    /// Static troposphere: the per-pass zenith excess-path error times the Niell wet
    /// mapping function (phi_strp of eq 2-1; section 4.1.1).
    pub troposphere_static_s: f64,
    /// The a priori position error of a ground antenna (phi_bl of eq 2-1, eq 3-15's
    /// Delta P_TRT; section 4.1.2).
    pub station_position_s: f64,
    /// The Earth-orientation (EOP) errors of the a priori model (phi_bl, eq 3-15's
    /// B Delta Theta; section 4.1.2).
    pub earth_orientation_s: f64,
    /// The orbit-determination error of an orbiting antenna (eq 3-15's Delta P_SRT).
    pub orbit_determination_s: f64,
    /// The a priori source position error: non-zero toward the calibrator only (phi_Delta_s
    /// of eq 2-2, eq 3-19).
    pub source_position_s: f64,
    /// Dynamic ionosphere: the slant TEC of the MS-TID and the Kolmogorov TEC screen along
    /// the line of sight, electrons m^-2 (phi_dion; section 4.1.1). Dispersive: see
    /// [`DelayErrors::dispersive_s`].
    pub ionosphere_dynamic_tec: f64,
    /// Static ionosphere: the per-pass VTEC error times sec Z_F at 450 km, electrons m^-2
    /// (phi_sion; table 4-1).
    pub ionosphere_static_tec: f64,
}

/// kappa of eq 4-1, m^3 s^-2.
pub const KAPPA: f64 = 40.3;

/// The speed of light in vacuum, m/s: the one value of the workspace's crates that share the
/// stream contract (stations, correlator, exchange and the root package use it from here),
/// dividing a path into a delay (eqs 3-5, 3-8) and a frequency into a wavelength.
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;

impl DelayErrors {
    /// The line-of-sight TEC error, electrons m^-2 (TEC_err of eq 4-1).
    pub fn tec(&self) -> f64 {
        self.ionosphere_dynamic_tec + self.ionosphere_static_tec
    }

    /// The dispersive delay at frequency `nu_hz`, tau_err2 = -kappa TEC_err / (c nu^2) (eq 4-1).
    pub fn dispersive_s(&self, nu_hz: f64) -> f64 {
        -KAPPA * self.tec() / (SPEED_OF_LIGHT_M_S * nu_hz * nu_hz)
    }

    /// The non-dispersive total, tau_err1 of eq 4-2.
    pub fn nondispersive_s(&self) -> f64 {
        self.troposphere_dynamic_s
            + self.troposphere_static_s
            + self.station_position_s
            + self.earth_orientation_s
            + self.orbit_determination_s
            + self.source_position_s
    }
}

/// A station's view of one source during one second.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LineOfSight {
    /// Elevation of the source above the local horizon (ground antennas), or above the
    /// Earth's limb as seen from the satellite (orbiting antennas), radians.
    pub elevation_rad: f64,
    /// Azimuth east of north (ground antennas; 0 for orbiting ones), radians.
    pub azimuth_rad: f64,
    /// System equivalent flux density toward this source at this elevation, Jy.
    pub sefd_jy: f64,
    /// Why this source cannot be observed now (elevation limit, Earth blocking), if at all.
    pub flags: Flags,
    /// The delay errors along this line of sight.
    pub delay: DelayErrors,
}

/// One second of one station: the `station` stream's message (docs/ARCHITECTURE.md,
/// "Message flow").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StationSample {
    /// Sequence number in this station's stream.
    pub seq: u64,
    /// Index of the station in [`crate::RunHeader::stations`].
    pub station: u16,
    /// Seconds since the observation start.
    pub t_s: u32,
    /// What the antenna does this second.
    pub pointing: Pointing,
    /// True GCRS position of the antenna's reference point, metres.
    pub position_gcrs_m: [f64; 3],
    /// Every source's line of sight, indexed by [`SourceRole::index`] (target, calibrator,
    /// and in bigradient runs the secondary calibrator), so that a recording shows the
    /// errors toward every source every second.
    pub los: Vec<LineOfSight>,
}

impl StationSample {
    /// Flags for the data recorded this second: slewing, on the fringe finder, or the pointed
    /// source's own flags ([`Flags::STATION_FLAGGED`] if the sample has no line of sight to it).
    pub fn data_flags(&self) -> Flags {
        match self.pointing {
            Pointing::Slewing => Flags::SLEWING,
            Pointing::FringeFinder => Flags::FRINGE_FINDER,
            Pointing::OnSource(role) => self
                .los
                .get(role.index())
                .map_or(Flags::STATION_FLAGGED, |l| l.flags),
        }
    }
}

/// One second of one baseline: the correlator's output (eq 4-3 plus thermal noise).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fringe {
    /// Sequence number in the fringe stream.
    pub seq: u64,
    /// Seconds since the observation start.
    pub t_s: u32,
    /// Station indices `(i, j)`, `i < j`.
    pub baseline: [u16; 2],
    /// Which source both antennas observed.
    pub source: SourceRole,
    /// Baseline (u, v, w) toward the source, metres: `r_j - r_i` projected on the basis of
    /// [`crate::geometry::uvw`] (w toward the source), the Measurement Set convention.
    pub uvw_m: [f64; 3],
    /// Why this fringe is not usable, if at all.
    pub flags: Flags,
    /// RMS of each of the real and imaginary noise components per channel, Jy (section 4.1.3).
    pub sigma_jy: f64,
    /// The error-free, noise-free source visibility V(i, j, t, nu_0) of eq 4-3, Jy.
    pub model: Complex,
    /// The baseline's non-dispersive delay error tau_err1(i) - tau_err1(j), s: the fringe's
    /// error phase at frequency nu is -2 pi nu times this (eq 4-2). Carried so that the
    /// propagation errors can be told from the thermal noise downstream.
    pub delay_error_s: f64,
    /// The baseline's TEC error TEC(i) - TEC(j), electrons m^-2: the dispersive part of the
    /// error phase is -2 pi nu times the delay of eq 4-1 of this TEC.
    pub tec_error: f64,
    /// The corrupted fringe per frequency channel, Jy (eq 4-3 plus noise).
    pub vis: Channels,
}

/// The vector-averaged calibrator phase of one baseline and one calibrator scan (the
/// overbar quantities of eq 4-5); in bigradient phase referencing also the vector-averaged
/// residual phase of the secondary calibrator over one solution interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalSolution {
    /// Sequence number in the solution stream.
    pub seq: u64,
    /// Whose solution: [`SourceRole::Calibrator`] (a calibrator scan, eq 4-5) or
    /// [`SourceRole::Secondary`] (the secondary calibrator's phase after referencing to the
    /// calibrator, averaged over a bigradient solution interval).
    pub source: SourceRole,
    /// Station indices `(i, j)`, `i < j`.
    pub baseline: [u16; 2],
    /// Index of the switching cycle the scan belongs to (for a secondary solution: the
    /// index of its bigradient solution interval).
    pub cycle: u32,
    /// Centre time of the scan (t^c_n of eq 4-5), seconds since the start.
    pub t_centre_s: f64,
    /// Phase of the vector average over time and frequency, radians in (-pi, pi].
    pub phase_rad: f64,
    /// Amplitude of the vector average, Jy.
    pub amplitude_jy: f64,
    /// Number of 1-s samples averaged.
    pub n_samples: u32,
}

/// A phase-referenced target fringe (eq 4-6): the calibrator's interpolated phase removed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibratedFringe {
    /// Sequence number in the calibrated stream.
    pub seq: u64,
    /// Seconds since the observation start.
    pub t_s: u32,
    /// Station indices `(i, j)`, `i < j`.
    pub baseline: [u16; 2],
    /// Baseline (u, v, w) toward the target, metres.
    pub uvw_m: [f64; 3],
    /// Why this fringe is not usable, if at all.
    pub flags: Flags,
    /// RMS of each noise component per channel, Jy.
    pub sigma_jy: f64,
    /// The error-free target visibility, Jy.
    pub model: Complex,
    /// The target fringe's delay error, s (as [`Fringe::delay_error_s`]).
    pub delay_error_s: f64,
    /// The target fringe's TEC error, electrons m^-2 (as [`Fringe::tec_error`]).
    pub tec_error: f64,
    /// Phi_cal(t) of eq 4-5 that was removed, radians.
    pub phase_cal_rad: f64,
    /// Phi_adj of eq 4-5 used for this interval: -2 pi, 0 or +2 pi.
    pub phase_adjust_rad: f64,
    /// Bigradient phase referencing: the secondary calibrator's interpolated long-term
    /// residual phase that was removed as well, radians (0 in ordinary phase referencing).
    pub bigradient_phase_rad: f64,
    /// The compensated fringe per channel, F' = F exp(-j (Phi_cal + bigradient phase))
    /// (eq 4-6), Jy.
    pub vis: Channels,
}
