//! Geometric delay errors: station positions, Earth orientation, calibrator position and the
//! orbit-determination (OD) error of an orbiting antenna (Asaki et al. 2007, sections 3.3, 3.5
//! and 4.1.2, table 4-1).
//!
//! # Sign convention
//! The correlator's a priori model predicts each arrival time from a priori positions and
//! directions. A delay error is `tau = true arrival - predicted arrival` (seconds). A plane wave
//! from unit direction `s` reaches a station at GCRS position `r` earlier than the geocentre by
//! `r . s / c`, so
//!
//! `tau = -(r_true . s_true - r_apriori . s_apriori) / c`.
//!
//! The geocentric reference is common to all stations and cancels on every baseline. A station
//! whose true position is 1 m closer to the source than its a priori position has
//! `tau = -1 m / c`: the wavefront arrives earlier than predicted. The total is split exactly
//! into a position part and a direction part,
//!
//! `tau = -(r_true - r_apriori) . s_true / c  -  r_apriori . (s_true - s_apriori) / c`,
//!
//! and the position part further into its causes (station position or OD, Earth orientation).
//!
//! # What is drawn, and how (table 4-1)
//! "A priori = true + error" throughout:
//! - [`StationPositionError`] (type T, per telescope per pass): an ITRF offset with east and
//!   north components N(0, sigma_h) and up N(0, sigma_v) in the station's local (WGS84) frame,
//!   sigma_h = 3 mm, sigma_v = 1 cm. The a priori ITRF position is `x_true + offset`.
//! - [`EopErrorDraw`] (type S, per pass): dX, dY, x_p, y_p each N(0, 0.3 mas) *per component*,
//!   UT1 N(0, 0.02 ms). The truth is the embedded IERS C04 table; the a priori Earth
//!   orientation is the table plus these offsets, applied through a second [`FrameGrid`] built
//!   from [`ObservingEpoch::with_offsets`], so `r_apriori = M'(t) (x_true + offset)` and station
//!   position and EOP errors enter together, as in a correlator.
//! - [`CalibratorPositionError`] (type S, per pass): an offset on the sky of N(0, 0.3 mas) *per
//!   tangent-plane axis* (east = increasing RA, north = increasing Dec). The paper gives "a
//!   standard deviation of 0.3 mas" without saying per axis or total; per axis is chosen here
//!   (the total offset then has RMS 0.3 sqrt(2) = 0.42 mas). Only the calibrator is given an
//!   a priori position error; the target's a priori position is its true position (its offset
//!   is what phase referencing measures).
//!
//! Each draw is deterministic in one `u64` seed (ChaCha8, standard normals); the caller derives
//! the seeds from the master seed with [`recordings::seeds::derive_seed`].
//!
//! # The OD error (section 4.1.2; docs/ARCHITECTURE.md, "Reading the paper")
//! The paper describes "ad hoc trigonometric functions synchronizing with the true anomaly" in
//! the radial / along-track / cross-track frame, with the root-sum-square (RSS) at apogee four
//! times that at perigee, scaled so that the RSS at apogee equals the ODDA. The choice here
//! ([`OdErrorModel::displacement_rtn_m`]) is, with nu the true anomaly,
//!
//! - magnitude `|d|(nu) = ODDA (1 - 0.6 cos nu) / 1.6`: ODDA/4 at perigee, ODDA at apogee,
//!   smooth and monotonic in between;
//! - direction `u(nu) = (cos b cos a, cos b sin a, sin b)` in (radial, along, cross), with
//!   `a = nu + pi/4` and `b = (pi/6) sin nu`: a unit vector by construction that turns once
//!   per orbit in the orbital plane and swings up to 30 deg out of it.
//!
//! The radial axis is [`KeplerOrbit::rtn_axes`]'s outward `r/|r|` (the paper's "towards
//! geocenter" differs only by the sign of that component, immaterial for an ad hoc function).
//! The a priori satellite position is `r_true + d`, so the OD delay error is `d . s / c`.
//!
//! With [`OrbitFrame::Terrestrial`] (the default: an on-board GPS receiver determines the
//! orbit in the terrestrial frame, section 3.3) the determined position is also carried to the
//! GCRS with the a priori Earth orientation, `r_apriori = M' M^T (r_true + d)`, which gives the
//! `B Delta Theta` term of eq 3-15 for the space end of a baseline. With
//! [`OrbitFrame::Celestial`] the orbit is taken as determined in the GCRS and EOP errors do not
//! touch it.

use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::eop::{EopOffsets, RAD_PER_ARCSEC};
use recordings::SPEED_OF_LIGHT_M_S;

use crate::frames::{FrameError, FrameGrid};
use crate::orbit::{KeplerOrbit, OrbitError};
use crate::time::ObservingEpoch;
use crate::vlba::GroundStation;

/// Radians per milliarcsecond.
pub const RAD_PER_MAS: f64 = RAD_PER_ARCSEC * 1e-3;

/// Errors of the geometric error model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeometricError {
    /// A frame (time, EOP, grid) problem.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// An orbit propagation problem.
    #[error(transparent)]
    Orbit(#[from] OrbitError),
}

fn normals<const N: usize>(seed: u64) -> [f64; N] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    std::array::from_fn(|_| StandardNormal.sample(&mut rng))
}

/// Standard deviations of the geometric errors (SI units). [`Default`] is table 4-1 of the
/// paper, with an ODDA of 4 cm (figure 4-5; ODDA is a type V item, 2-32 cm).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GeometricErrorConfig {
    /// Station position, east and north each (m): 3 mm.
    pub sigma_horizontal_m: f64,
    /// Station position, up (m): 1 cm.
    pub sigma_vertical_m: f64,
    /// Celestial pole offsets dX and dY, each (rad): 0.3 mas.
    pub sigma_celestial_pole_rad: f64,
    /// Polar motion x_p and y_p, each (rad): 0.3 mas.
    pub sigma_polar_motion_rad: f64,
    /// UT1 (s): 0.02 ms.
    pub sigma_ut1_s: f64,
    /// Calibrator position, per tangent-plane axis (rad): 0.3 mas.
    pub sigma_calibrator_rad: f64,
    /// OD displacement at apogee, `odda` (m).
    pub odda_m: f64,
}

impl Default for GeometricErrorConfig {
    fn default() -> Self {
        Self {
            sigma_horizontal_m: 3e-3,
            sigma_vertical_m: 1e-2,
            sigma_celestial_pole_rad: 0.3 * RAD_PER_MAS,
            sigma_polar_motion_rad: 0.3 * RAD_PER_MAS,
            sigma_ut1_s: 0.02e-3,
            sigma_calibrator_rad: 0.3 * RAD_PER_MAS,
            odda_m: 0.04,
        }
    }
}

/// The a priori position error of one ground station (type T): `a priori = true + offset`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct StationPositionError {
    /// East, north, up components (m) in the station's local frame.
    pub enu_m: [f64; 3],
    /// The same offset in ITRF axes (m).
    pub itrf_m: [f64; 3],
}

impl StationPositionError {
    /// Draws east and north N(0, `sigma_horizontal_m`) and up N(0, `sigma_vertical_m`) from
    /// `seed` and rotates them into ITRF axes with [`GroundStation::enu_axes`].
    #[must_use]
    pub fn draw(
        seed: u64,
        sigma_horizontal_m: f64,
        sigma_vertical_m: f64,
        station: &GroundStation,
    ) -> Self {
        let z: [f64; 3] = normals(seed);
        let enu_m = [
            z[0] * sigma_horizontal_m,
            z[1] * sigma_horizontal_m,
            z[2] * sigma_vertical_m,
        ];
        Self::from_enu(enu_m, station)
    }

    /// A given local offset (m, east/north/up) at `station`.
    #[must_use]
    pub fn from_enu(enu_m: [f64; 3], station: &GroundStation) -> Self {
        let [e, n, u] = station.enu_axes();
        let v = e * enu_m[0] + n * enu_m[1] + u * enu_m[2];
        Self {
            enu_m,
            itrf_m: [v.x, v.y, v.z],
        }
    }

    /// The offset in ITRF axes (m).
    #[must_use]
    pub fn itrf(&self) -> Vector3<f64> {
        Vector3::from(self.itrf_m)
    }
}

/// The per-pass Earth orientation errors (type S).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EopErrorDraw;

impl EopErrorDraw {
    /// dX, dY N(0, `sigma_celestial_pole_rad`) each, x_p, y_p N(0, `sigma_polar_motion_rad`)
    /// each, UT1 N(0, `sigma_ut1_s`), from `seed`.
    #[must_use]
    pub fn draw(
        seed: u64,
        sigma_celestial_pole_rad: f64,
        sigma_polar_motion_rad: f64,
        sigma_ut1_s: f64,
    ) -> EopOffsets {
        let z: [f64; 5] = normals(seed);
        EopOffsets {
            dx_rad: z[0] * sigma_celestial_pole_rad,
            dy_rad: z[1] * sigma_celestial_pole_rad,
            xp_rad: z[2] * sigma_polar_motion_rad,
            yp_rad: z[3] * sigma_polar_motion_rad,
            ut1_s: z[4] * sigma_ut1_s,
        }
    }
}

/// East (increasing RA) and north (increasing Dec) unit vectors of the tangent plane at
/// (RA, Dec), GCRS axes.
#[must_use]
pub fn tangent_axes(ra_rad: f64, dec_rad: f64) -> [Vector3<f64>; 2] {
    let (sa, ca) = ra_rad.sin_cos();
    let (sd, cd) = dec_rad.sin_cos();
    [
        Vector3::new(-sa, ca, 0.0),
        Vector3::new(-sd * ca, -sd * sa, cd),
    ]
}

/// The a priori position error of the calibrator (type S): `a priori = true + offset` on the
/// sky, as angles along the tangent-plane axes of [`tangent_axes`].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CalibratorPositionError {
    /// Offset toward increasing RA, as a great-circle angle (rad), i.e. `cos(Dec) dRA`.
    pub east_rad: f64,
    /// Offset toward increasing Dec (rad).
    pub north_rad: f64,
}

impl CalibratorPositionError {
    /// Draws the two offsets N(0, `sigma_rad`) each (per axis) from `seed`.
    #[must_use]
    pub fn draw(seed: u64, sigma_rad: f64) -> Self {
        let z: [f64; 2] = normals(seed);
        Self {
            east_rad: z[0] * sigma_rad,
            north_rad: z[1] * sigma_rad,
        }
    }

    /// The a priori unit vector of a source truly at (RA, Dec): the tangent-plane offset
    /// projected back onto the unit sphere (gnomonic).
    #[must_use]
    pub fn apriori_direction(&self, ra_rad: f64, dec_rad: f64) -> Vector3<f64> {
        let s = crate::frames::source_unit_vector(ra_rad, dec_rad);
        let [e, n] = tangent_axes(ra_rad, dec_rad);
        (s + e * self.east_rad + n * self.north_rad).normalize()
    }

    /// The a priori (RA, Dec) (rad) of a source truly at (RA, Dec); RA in [0, 2 pi).
    #[must_use]
    pub fn apriori_ra_dec(&self, ra_rad: f64, dec_rad: f64) -> (f64, f64) {
        let v = self.apriori_direction(ra_rad, dec_rad);
        (
            v.y.atan2(v.x).rem_euclid(2.0 * std::f64::consts::PI),
            v.z.clamp(-1.0, 1.0).asin(),
        )
    }
}

/// Delay error (s) of a position error: `-(r_true - r_apriori) . s / c`, with
/// `offset_gcrs_m = r_apriori - r_true` (so a priori = true + offset).
#[must_use]
pub fn ground_position_delay_s(offset_gcrs_m: &Vector3<f64>, s: &Vector3<f64>) -> f64 {
    offset_gcrs_m.dot(s) / SPEED_OF_LIGHT_M_S
}

/// Delay error (s) of an a priori source direction: `-r . (s_true - s_apriori) / c`, where
/// `r_gcrs_m` is the (a priori) station position.
#[must_use]
pub fn source_direction_delay_s(
    r_gcrs_m: &Vector3<f64>,
    s_true: &Vector3<f64>,
    s_apriori: &Vector3<f64>,
) -> f64 {
    -r_gcrs_m.dot(&(s_true - s_apriori)) / SPEED_OF_LIGHT_M_S
}

/// The OD displacement model of section 4.1.2 (see the module docs for the function).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OdErrorModel {
    /// OD displacement at apogee, `odda` (m): the RSS of the displacement at nu = pi.
    pub odda_m: f64,
}

impl OdErrorModel {
    /// Displacement (radial, along-track, cross-track) in m at true anomaly `nu_rad`:
    /// `ODDA (1 - 0.6 cos nu) / 1.6 (cos b cos a, cos b sin a, sin b)`, `a = nu + pi/4`,
    /// `b = (pi/6) sin nu`. RSS ODDA/4 at perigee, ODDA at apogee.
    #[must_use]
    pub fn displacement_rtn_m(&self, nu_rad: f64) -> [f64; 3] {
        let magnitude = self.odda_m * (1.0 - 0.6 * nu_rad.cos()) / 1.6;
        let a = nu_rad + std::f64::consts::FRAC_PI_4;
        let b = std::f64::consts::FRAC_PI_6 * nu_rad.sin();
        let (sa, ca) = a.sin_cos();
        let (sb, cb) = b.sin_cos();
        [magnitude * cb * ca, magnitude * cb * sa, magnitude * sb]
    }

    /// The displacement in GCRS axes (m) given the true anomaly and the RTN axes.
    #[must_use]
    pub fn displacement_from_axes(&self, nu_rad: f64, rtn: &[Vector3<f64>; 3]) -> Vector3<f64> {
        let d = self.displacement_rtn_m(nu_rad);
        rtn[0] * d[0] + rtn[1] * d[1] + rtn[2] * d[2]
    }

    /// The displacement in GCRS axes (m) of `orbit` at `t_s` (for a J2-drifting orbit pass
    /// [`crate::orbit::J2SecularOrbit::osculating_at`]`(t_s)`).
    ///
    /// # Errors
    /// As [`KeplerOrbit::true_anomaly_rad`].
    pub fn displacement_gcrs_m(
        &self,
        orbit: &KeplerOrbit,
        t_s: f64,
    ) -> Result<Vector3<f64>, OrbitError> {
        Ok(self.displacement_from_axes(orbit.true_anomaly_rad(t_s)?, &orbit.rtn_axes(t_s)?))
    }
}

/// In which frame the orbit of an orbiting antenna is determined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum OrbitFrame {
    /// In the terrestrial frame (on-board GPS): the a priori GCRS position uses the a priori
    /// Earth orientation, so EOP errors displace the satellite too.
    #[default]
    Terrestrial,
    /// In the GCRS: EOP errors do not affect the satellite.
    Celestial,
}

/// The delay errors (s) of one ground station toward one source at one second.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GroundDelays {
    /// The station position error alone: `(M' offset) . s_true / c`.
    pub station_position_s: f64,
    /// The Earth orientation error: the rest of `-(r_true - r_apriori) . s_true / c`.
    pub eop_s: f64,
    /// The a priori source direction: `-r_apriori . (s_true - s_apriori) / c`.
    pub source_direction_s: f64,
}

impl GroundDelays {
    /// Position and EOP together: `-(r_true - r_apriori) . s_true / c`.
    #[must_use]
    pub fn baseline_s(&self) -> f64 {
        self.station_position_s + self.eop_s
    }

    /// Everything: `-(r_true . s_true - r_apriori . s_apriori) / c`.
    #[must_use]
    pub fn total_s(&self) -> f64 {
        self.station_position_s + self.eop_s + self.source_direction_s
    }
}

/// The delay errors (s) of one orbiting antenna toward one source at one second.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpaceDelays {
    /// The OD displacement `d`: `d . s_true / c`.
    pub orbit_determination_s: f64,
    /// The Earth orientation error ([`OrbitFrame::Terrestrial`] only, else 0):
    /// `((M' M^T - I)(r_true + d)) . s_true / c`.
    pub eop_s: f64,
    /// The a priori source direction: `-r_apriori . (s_true - s_apriori) / c`.
    pub source_direction_s: f64,
}

impl SpaceDelays {
    /// OD and EOP together: `-(r_true - r_apriori) . s_true / c`.
    #[must_use]
    pub fn baseline_s(&self) -> f64 {
        self.orbit_determination_s + self.eop_s
    }

    /// Everything: `-(r_true . s_true - r_apriori . s_apriori) / c`.
    #[must_use]
    pub fn total_s(&self) -> f64 {
        self.orbit_determination_s + self.eop_s + self.source_direction_s
    }
}

/// The per-pass geometric errors of an array: the EOP draw with the true and a priori Earth
/// orientation grids, the calibrator offset and the OD model. Station offsets are per station
/// and passed to [`Self::ground_delay_s`].
#[derive(Debug, Clone, PartialEq)]
pub struct GeometricErrors {
    /// The EOP errors (a priori = table + these).
    pub eop: EopOffsets,
    /// The calibrator position error.
    pub calibrator: CalibratorPositionError,
    /// The OD error model.
    pub od: OdErrorModel,
    /// The frame in which the orbit is determined.
    pub orbit_frame: OrbitFrame,
    true_frames: FrameGrid,
    apriori_frames: FrameGrid,
}

impl GeometricErrors {
    /// Builds the true grid from `epoch` as given (normally zero offsets: the table is the
    /// truth) and the a priori grid from `epoch` with `eop` added to its offsets, both sampled
    /// every `step_s` from `start_s` to `end_s` (as [`FrameGrid::new`]).
    ///
    /// # Errors
    /// As [`FrameGrid::new`].
    pub fn new(
        epoch: &ObservingEpoch,
        span_s: (f64, f64),
        step_s: f64,
        eop: EopOffsets,
        calibrator: CalibratorPositionError,
        od: OdErrorModel,
    ) -> Result<Self, GeometricError> {
        let t = epoch.offsets();
        let apriori_epoch = epoch.with_offsets(EopOffsets {
            dx_rad: t.dx_rad + eop.dx_rad,
            dy_rad: t.dy_rad + eop.dy_rad,
            xp_rad: t.xp_rad + eop.xp_rad,
            yp_rad: t.yp_rad + eop.yp_rad,
            ut1_s: t.ut1_s + eop.ut1_s,
        });
        Ok(Self {
            eop,
            calibrator,
            od,
            orbit_frame: OrbitFrame::default(),
            true_frames: FrameGrid::new(epoch, span_s.0, span_s.1, step_s)?,
            apriori_frames: FrameGrid::new(&apriori_epoch, span_s.0, span_s.1, step_s)?,
        })
    }

    /// Draws the per-pass errors from `cfg` (EOP from `eop_seed`, calibrator from
    /// `calibrator_seed`) and builds the grids as [`Self::new`].
    ///
    /// # Errors
    /// As [`FrameGrid::new`].
    pub fn draw(
        cfg: &GeometricErrorConfig,
        eop_seed: u64,
        calibrator_seed: u64,
        epoch: &ObservingEpoch,
        span_s: (f64, f64),
        step_s: f64,
    ) -> Result<Self, GeometricError> {
        let eop = EopErrorDraw::draw(
            eop_seed,
            cfg.sigma_celestial_pole_rad,
            cfg.sigma_polar_motion_rad,
            cfg.sigma_ut1_s,
        );
        let calibrator = CalibratorPositionError::draw(calibrator_seed, cfg.sigma_calibrator_rad);
        Self::new(
            epoch,
            span_s,
            step_s,
            eop,
            calibrator,
            OdErrorModel { odda_m: cfg.odda_m },
        )
    }

    /// The same errors with another orbit frame.
    #[must_use]
    pub fn with_orbit_frame(self, orbit_frame: OrbitFrame) -> Self {
        Self {
            orbit_frame,
            ..self
        }
    }

    /// The true Earth orientation grid.
    #[must_use]
    pub fn true_frames(&self) -> &FrameGrid {
        &self.true_frames
    }

    /// The a priori Earth orientation grid (table plus [`Self::eop`]).
    #[must_use]
    pub fn apriori_frames(&self) -> &FrameGrid {
        &self.apriori_frames
    }

    /// A priori GCRS position (m) of a point truly at ITRF `itrf_true_m` with a priori ITRF
    /// offset `offset_itrf_m`: `M'(t) (x + offset)`.
    ///
    /// # Errors
    /// [`FrameError::OutsideGrid`] outside the grids.
    pub fn apriori_ground_gcrs_m(
        &self,
        t_s: f64,
        itrf_true_m: &Vector3<f64>,
        offset_itrf_m: &Vector3<f64>,
    ) -> Result<Vector3<f64>, GeometricError> {
        Ok(self
            .apriori_frames
            .frame(t_s)?
            .to_gcrs(&(itrf_true_m + offset_itrf_m)))
    }

    /// Delay errors of a point truly at ITRF `itrf_true_m` (true GCRS position
    /// `r_true_gcrs_m`, e.g. from the array's own grid) whose a priori ITRF position is
    /// `itrf_true_m + offset_itrf_m`, toward a source truly at `s_true` and a priori at
    /// `s_apriori`.
    ///
    /// # Errors
    /// [`FrameError::OutsideGrid`] outside the grids.
    pub fn ground_delay_itrf_s(
        &self,
        t_s: f64,
        itrf_true_m: &Vector3<f64>,
        offset_itrf_m: &Vector3<f64>,
        r_true_gcrs_m: &Vector3<f64>,
        s_true: &Vector3<f64>,
        s_apriori: &Vector3<f64>,
    ) -> Result<GroundDelays, GeometricError> {
        let m_apriori = self.apriori_frames.frame(t_s)?.itrs_to_gcrs;
        Ok(Self::ground_delay_itrf_with(
            &m_apriori,
            itrf_true_m,
            offset_itrf_m,
            r_true_gcrs_m,
            s_true,
            s_apriori,
        ))
    }

    /// [`Self::ground_delay_itrf_s`] with the a priori ITRS-to-GCRS matrix of that second given
    /// (the array works it out once per second for all its stations and sources).
    pub(crate) fn ground_delay_itrf_with(
        m_apriori: &Matrix3<f64>,
        itrf_true_m: &Vector3<f64>,
        offset_itrf_m: &Vector3<f64>,
        r_true_gcrs_m: &Vector3<f64>,
        s_true: &Vector3<f64>,
        s_apriori: &Vector3<f64>,
    ) -> GroundDelays {
        let r_apriori = m_apriori * (itrf_true_m + offset_itrf_m);
        let baseline_s = ground_position_delay_s(&(r_apriori - r_true_gcrs_m), s_true);
        let station_position_s = ground_position_delay_s(&(m_apriori * offset_itrf_m), s_true);
        GroundDelays {
            station_position_s,
            eop_s: baseline_s - station_position_s,
            source_direction_s: source_direction_delay_s(&r_apriori, s_true, s_apriori),
        }
    }

    /// [`Self::ground_delay_itrf_s`] for a ground station and its drawn position error.
    ///
    /// # Errors
    /// [`FrameError::OutsideGrid`] outside the grids.
    pub fn ground_delay_s(
        &self,
        t_s: f64,
        station: &GroundStation,
        offset: &StationPositionError,
        r_true_gcrs_m: &Vector3<f64>,
        s_true: &Vector3<f64>,
        s_apriori: &Vector3<f64>,
    ) -> Result<GroundDelays, GeometricError> {
        self.ground_delay_itrf_s(
            t_s,
            &station.itrf_m,
            &offset.itrf(),
            r_true_gcrs_m,
            s_true,
            s_apriori,
        )
    }

    /// `M'(t) M(t)^T - I`: the GCRS displacement per metre of a point fixed in the ITRF due to
    /// the EOP errors.
    ///
    /// # Errors
    /// [`FrameError::OutsideGrid`] outside the grids.
    pub fn eop_rotation_error(&self, t_s: f64) -> Result<Matrix3<f64>, GeometricError> {
        let m = self.true_frames.frame(t_s)?.itrs_to_gcrs;
        let m_apriori = self.apriori_frames.frame(t_s)?.itrs_to_gcrs;
        Ok(Self::eop_rotation_error_from(&m, &m_apriori))
    }

    /// [`Self::eop_rotation_error`] from the true and a priori ITRS-to-GCRS matrices.
    pub(crate) fn eop_rotation_error_from(
        m: &Matrix3<f64>,
        m_apriori: &Matrix3<f64>,
    ) -> Matrix3<f64> {
        m_apriori * m.transpose() - Matrix3::identity()
    }

    /// Delay errors of an orbiting antenna truly at `r_true_gcrs_m` on `orbit` (for a
    /// J2-drifting orbit pass its osculating orbit at `t_s`), toward a source truly at
    /// `s_true` and a priori at `s_apriori`. A priori position: `r_true + d` (celestial) or
    /// `M' M^T (r_true + d)` (terrestrial), `d` from [`OdErrorModel::displacement_gcrs_m`].
    ///
    /// # Errors
    /// Orbit propagation or [`FrameError::OutsideGrid`].
    pub fn space_delay_s(
        &self,
        t_s: f64,
        orbit: &KeplerOrbit,
        r_true_gcrs_m: &Vector3<f64>,
        s_true: &Vector3<f64>,
        s_apriori: &Vector3<f64>,
    ) -> Result<SpaceDelays, GeometricError> {
        self.space_delay_with(t_s, orbit, r_true_gcrs_m, s_true, s_apriori, || {
            self.eop_rotation_error(t_s)
        })
    }

    /// [`Self::space_delay_s`] with [`Self::eop_rotation_error`] at `t_s` from
    /// `eop_rotation` (called only when the terrestrial a priori orbit has EOP errors).
    pub(crate) fn space_delay_with(
        &self,
        t_s: f64,
        orbit: &KeplerOrbit,
        r_true_gcrs_m: &Vector3<f64>,
        s_true: &Vector3<f64>,
        s_apriori: &Vector3<f64>,
        eop_rotation: impl FnOnce() -> Result<Matrix3<f64>, GeometricError>,
    ) -> Result<SpaceDelays, GeometricError> {
        let d = self.od.displacement_gcrs_m(orbit, t_s)?;
        let determined = r_true_gcrs_m + d;
        // Without EOP errors the two grids are the same and the shift is zero, exactly (not
        // the round-off of M' M^T - I).
        let eop_shift = match self.orbit_frame {
            OrbitFrame::Terrestrial if self.eop != EopOffsets::default() => {
                eop_rotation()? * determined
            }
            _ => Vector3::zeros(),
        };
        let r_apriori = determined + eop_shift;
        Ok(SpaceDelays {
            orbit_determination_s: ground_position_delay_s(&d, s_true),
            eop_s: ground_position_delay_s(&eop_shift, s_true),
            source_direction_s: source_direction_delay_s(&r_apriori, s_true, s_apriori),
        })
    }
}
