//! Terrestrial and celestial frames: ITRS -> GCRS, station positions, (u, v, w), az/el, limb.
//!
//! # Transformation (IERS Conventions 2010, ch. 5, CIO based, IAU 2006/2000A)
//!
//! `[GCRS] = Q(t) R(t) W(t) [ITRS]`, built from SOFA routines (via `sofars`):
//! - Q: CIP X, Y and CIO locator s from `xys06a(TT)`, with the IERS celestial pole offsets dX, dY
//!   (C04 table plus [`crate::eop::EopOffsets`]) added to X and Y, then `c2ixys(X, Y, s)`;
//! - R: Earth rotation angle `era00(UT1)`;
//! - W: polar motion `pom00(x_p, y_p, s')` with s' = `sp00(TT)`;
//! - combined with `c2tcio`, which gives the GCRS -> ITRS matrix; its transpose is ITRS -> GCRS.
//!
//! This equals SOFA `c2t06a` except for the dX, dY offsets (which `c2t06a` omits; in 2007 they
//! are ~0.2 mas, i.e. ~6 mm at the Earth's surface).
//!
//! # Cost and the grid
//! `xys06a` evaluates the full IAU 2000A nutation series. Measured on this machine (release
//! build) a full [`EarthFrame::at`] takes ~60 us (`timing_report` in `tests/geometry_frames.rs`),
//! above the 20 us budget for 11 stations x 54000 s. [`FrameGrid`] therefore evaluates the
//! slowly varying inputs (X, Y, s, s', x_p, y_p, UT1, Earth barycentric state) on a coarse grid
//! (default 60 s), interpolates them linearly and recomputes the Earth rotation angle exactly
//! from the interpolated UT1 at each instant (~0.16 us per frame, ~0.1-0.15 us per station for
//! position + az/el). Measured position error vs the full evaluation: 5e-7 m at 60 s steps,
//! 5e-6 m at 600 s (test: < 1 mm).
//!
//! # Conventions
//! - Vectors are nalgebra `Vector3<f64>` in metres (positions), m/s (velocities) or unit vectors.
//! - Baseline vectors are `station 2 - station 1`. (u, v, w) has w toward the source, u east,
//!   v north (Thompson, Moran & Swenson, eq. 4.1, with the hour angle folded into GCRS axes).
//! - Azimuth is from north through east, in [0, 2 pi); elevation is above the WGS84 horizon.
//!   [`Direction::Apparent`] is the direction astropy's `AltAz` gives with `pressure = 0`
//!   (light deflection by the Sun, annual and diurnal aberration, no refraction);
//!   [`Direction::Geometric`] is the plain BCRS direction rotated into the local horizon
//!   frame, differing from the apparent one by up to ~20.5 arcsec (annual aberration).

use nalgebra::{Matrix3, Vector3};
use recordings::SPEED_OF_LIGHT_M_S;

use crate::time::{JulianDate, ObservingEpoch, TimeError, TimeScales};
use crate::vlba::GroundStation;

/// Earth equatorial radius used for the limb (m), WGS84 / IERS.
pub const EARTH_RADIUS_M: f64 = 6_378_137.0;
/// Astronomical unit (m), IAU 2012.
pub const AU_M: f64 = 149_597_870_700.0;
/// Earth rotation rate (rad per SI second of UT1): 2 pi 1.00273781191135448 / 86400 (ERA rate).
pub const EARTH_ROTATION_RATE_RAD_PER_S: f64 =
    2.0 * std::f64::consts::PI * 1.002_737_811_911_354_5 / 86_400.0;
/// Default grid step of [`FrameGrid`] (s).
pub const DEFAULT_GRID_STEP_S: f64 = 60.0;

/// Errors of the frame computations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FrameError {
    /// A time-scale or EOP problem.
    #[error(transparent)]
    Time(#[from] TimeError),
    /// A SOFA routine returned an error status.
    #[error("SOFA {routine} failed with status {status}")]
    Sofa {
        /// Routine name.
        routine: &'static str,
        /// Status code.
        status: i32,
    },
    /// The instant is outside the span of the grid.
    #[error("t = {t_s} s is outside the frame grid, which spans {start_s} s to {end_s} s")]
    OutsideGrid {
        /// Requested time.
        t_s: f64,
        /// First grid time.
        start_s: f64,
        /// Last grid time.
        end_s: f64,
    },
    /// The grid parameters are unusable.
    #[error("invalid frame grid: start {start_s} s, end {end_s} s, step {step_s} s")]
    InvalidGrid {
        /// Start time.
        start_s: f64,
        /// End time.
        end_s: f64,
        /// Step.
        step_s: f64,
    },
}

/// Which direction to a source an az/el refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Apparent: light deflection + annual and diurnal aberration, no refraction.
    Apparent,
    /// Geometric: the catalogue (BCRS) direction, no aberration or deflection.
    Geometric,
}

/// Topocentric azimuth and elevation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AzEl {
    /// Azimuth from north through east (rad, 0..2 pi).
    pub azimuth_rad: f64,
    /// Elevation above the horizon (rad).
    pub elevation_rad: f64,
}

fn matrix(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::new(
        m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
    )
}

/// Unit vector toward (RA, Dec) in the ICRS/J2000 (GCRS-aligned) axes: the contract's
/// [`recordings::geometry::source_unit_vector`] as a nalgebra vector.
#[must_use]
pub fn source_unit_vector(ra_rad: f64, dec_rad: f64) -> Vector3<f64> {
    Vector3::from(recordings::geometry::source_unit_vector(ra_rad, dec_rad))
}

/// (u, v, w) in metres of a GCRS baseline vector toward (RA, Dec): the contract's
/// [`recordings::geometry::uvw`] (the definition the correlator uses) on nalgebra vectors.
#[must_use]
pub fn uvw_m(baseline_gcrs_m: &Vector3<f64>, ra_rad: f64, dec_rad: f64) -> Vector3<f64> {
    let b = baseline_gcrs_m;
    Vector3::from(recordings::geometry::uvw([b.x, b.y, b.z], ra_rad, dec_rad))
}

/// Angle (rad) of a source direction above the Earth's limb seen from a satellite at GCRS
/// position `r_gcrs_m`: the angle between the source and the nadir minus the Earth's angular
/// radius asin(R_E/|r|), with R_E = [`EARTH_RADIUS_M`]. Positive: visible; negative: hidden.
/// For a point inside the Earth the angular radius is taken as pi/2.
#[must_use]
pub fn limb_angle_rad(r_gcrs_m: &Vector3<f64>, source_unit: &Vector3<f64>) -> f64 {
    let r = r_gcrs_m.norm();
    let earth_radius_angle = (EARTH_RADIUS_M / r).min(1.0).asin();
    let cos_from_nadir = (-r_gcrs_m.dot(source_unit) / (r * source_unit.norm())).clamp(-1.0, 1.0);
    cos_from_nadir.acos() - earth_radius_angle
}

/// The slowly varying inputs of the frame at one instant (angles in rad, SOFA conventions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientationInputs {
    /// CIP X including dX (rad).
    pub cip_x_rad: f64,
    /// CIP Y including dY (rad).
    pub cip_y_rad: f64,
    /// CIO locator s (rad).
    pub cio_s_rad: f64,
    /// TIO locator s' (rad).
    pub tio_sp_rad: f64,
    /// Polar motion x_p (rad).
    pub xp_rad: f64,
    /// Polar motion y_p (rad).
    pub yp_rad: f64,
    /// UT1 as a two-part JD.
    pub ut1: JulianDate,
    /// Earth barycentric position (m, BCRS).
    pub earth_bary_pos_m: [f64; 3],
    /// Earth barycentric velocity (m/s, BCRS).
    pub earth_bary_vel_m_per_s: [f64; 3],
    /// Earth heliocentric position (m, BCRS axes).
    pub earth_helio_pos_m: [f64; 3],
}

impl OrientationInputs {
    /// Full evaluation with SOFA: `xys06a`, `sp00` and `epv00` at TT, EOP from `ts`.
    ///
    /// # Errors
    /// [`FrameError::Sofa`] if `epv00` rejects the date.
    pub fn compute(ts: &TimeScales) -> Result<Self, FrameError> {
        let (x, y, s) = sofars::pnp::xys06a(ts.tt.jd1, ts.tt.jd2);
        let sp = sofars::pnp::sp00(ts.tt.jd1, ts.tt.jd2);
        let (helio, bary) = sofars::eph::epv00(ts.tt.jd1, ts.tt.jd2).ok_or(FrameError::Sofa {
            routine: "epv00",
            status: 1,
        })?;
        let au_per_day = AU_M / 86_400.0;
        Ok(Self {
            cip_x_rad: x + ts.eop.dx_rad,
            cip_y_rad: y + ts.eop.dy_rad,
            cio_s_rad: s,
            tio_sp_rad: sp,
            xp_rad: ts.eop.xp_rad,
            yp_rad: ts.eop.yp_rad,
            ut1: ts.ut1,
            earth_bary_pos_m: bary[0].map(|c| c * AU_M),
            earth_bary_vel_m_per_s: bary[1].map(|c| c * au_per_day),
            earth_helio_pos_m: helio[0].map(|c| c * AU_M),
        })
    }

    /// The frame matrices from these inputs (cheap: a few trigonometric calls).
    #[must_use]
    pub fn frame(&self) -> EarthFrame {
        let c2i = sofars::pnp::c2ixys(self.cip_x_rad, self.cip_y_rad, self.cio_s_rad);
        let era = sofars::erst::era00(self.ut1.jd1, self.ut1.jd2);
        let pom = sofars::pnp::pom00(self.xp_rad, self.yp_rad, self.tio_sp_rad);
        let c2t = sofars::pnp::c2tcio(&c2i, era, &pom);
        EarthFrame {
            itrs_to_gcrs: matrix(&c2t).transpose(),
            cirs_to_gcrs: matrix(&c2i).transpose(),
            era_rad: era,
            earth_bary_vel_m_per_s: Vector3::from(self.earth_bary_vel_m_per_s),
            earth_helio_pos_m: Vector3::from(self.earth_helio_pos_m),
        }
    }
}

/// The ITRS <-> GCRS relation at one instant, plus what apparent directions need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarthFrame {
    /// Rotation matrix taking ITRS vectors to GCRS (`Q R W` of IERS Conventions 2010 eq. 5.1).
    pub itrs_to_gcrs: Matrix3<f64>,
    /// Rotation matrix taking CIRS vectors to GCRS (`Q`).
    pub cirs_to_gcrs: Matrix3<f64>,
    /// Earth rotation angle (rad).
    pub era_rad: f64,
    /// Earth barycentric velocity (m/s).
    pub earth_bary_vel_m_per_s: Vector3<f64>,
    /// Earth heliocentric position (m).
    pub earth_helio_pos_m: Vector3<f64>,
}

impl EarthFrame {
    /// Full SOFA evaluation at `ts` (see the module docs; ~60 us).
    ///
    /// # Errors
    /// As [`OrientationInputs::compute`].
    pub fn at(ts: &TimeScales) -> Result<Self, FrameError> {
        Ok(OrientationInputs::compute(ts)?.frame())
    }

    /// GCRS position (m) of an ITRS position.
    #[must_use]
    pub fn to_gcrs(&self, itrs_m: &Vector3<f64>) -> Vector3<f64> {
        self.itrs_to_gcrs * itrs_m
    }

    /// GCRS velocity (m/s) of a point fixed in the ITRS: Earth rotation about the CIP at the
    /// ERA rate (polar-motion and precession rates neglected, < 1e-7 relative).
    #[must_use]
    pub fn velocity_gcrs(&self, itrs_m: &Vector3<f64>) -> Vector3<f64> {
        let r_gcrs = self.itrs_to_gcrs * itrs_m;
        let r_cirs = self.cirs_to_gcrs.transpose() * r_gcrs;
        let v_cirs = Vector3::new(-r_cirs.y, r_cirs.x, 0.0) * EARTH_ROTATION_RATE_RAD_PER_S;
        self.cirs_to_gcrs * v_cirs
    }

    /// Apparent direction (GCRS axes) of a distant source seen by an observer at GCRS position
    /// `obs_pos_m` moving with GCRS velocity `obs_vel_m_per_s`: SOFA `ldsun` (light deflection
    /// by the Sun) then `ab` (aberration with the total barycentric observer velocity), as
    /// SOFA `atciq` does after `apco`.
    #[must_use]
    pub fn apparent_direction(
        &self,
        source_unit: &Vector3<f64>,
        obs_pos_m: &Vector3<f64>,
        obs_vel_m_per_s: &Vector3<f64>,
    ) -> Vector3<f64> {
        let helio = (self.earth_helio_pos_m + obs_pos_m) / AU_M;
        let em = helio.norm();
        let eh = helio / em;
        let v = (self.earth_bary_vel_m_per_s + obs_vel_m_per_s) / SPEED_OF_LIGHT_M_S;
        let bm1 = (1.0 - v.norm_squared()).sqrt();
        let p = [source_unit.x, source_unit.y, source_unit.z];
        let deflected = sofars::astro::ldsun(p, [eh.x, eh.y, eh.z], em);
        Vector3::from(sofars::astro::ab(&deflected, &[v.x, v.y, v.z], em, bm1))
    }

    /// Azimuth and elevation of a source (GCRS unit vector) from a ground station.
    #[must_use]
    pub fn az_el(
        &self,
        station: &GroundStation,
        source_unit: &Vector3<f64>,
        direction: Direction,
    ) -> AzEl {
        let dir_gcrs = match direction {
            Direction::Geometric => *source_unit,
            Direction::Apparent => self.apparent_direction(
                source_unit,
                &self.to_gcrs(&station.itrf_m),
                &self.velocity_gcrs(&station.itrf_m),
            ),
        };
        let d = self.itrs_to_gcrs.transpose() * dir_gcrs;
        let [east, north, up] = station.enu_axes();
        let (e, n, u) = (d.dot(&east), d.dot(&north), d.dot(&up));
        AzEl {
            azimuth_rad: e.atan2(n).rem_euclid(2.0 * std::f64::consts::PI),
            elevation_rad: u.atan2(e.hypot(n)),
        }
    }
}

/// Apparent az/el the SOFA way, as an independent check of [`EarthFrame::az_el`]: `apco` (with
/// CIP X, Y from `xys06a` plus dX, dY, zero refraction) then `atciq` and `atioq`. This is SOFA
/// `atco13` with zero pressure except for the dX, dY offsets. Slow (~60 us per call).
///
/// # Errors
/// [`FrameError::Sofa`] if `epv00` rejects the date.
pub fn sofa_apparent_az_el(
    station: &GroundStation,
    ra_rad: f64,
    dec_rad: f64,
    ts: &TimeScales,
) -> Result<AzEl, FrameError> {
    let (tt1, tt2) = (ts.tt.jd1, ts.tt.jd2);
    let (ehpv, ebpv) = sofars::eph::epv00(tt1, tt2).ok_or(FrameError::Sofa {
        routine: "epv00",
        status: 1,
    })?;
    let (x, y, s) = sofars::pnp::xys06a(tt1, tt2);
    let theta = sofars::erst::era00(ts.ut1.jd1, ts.ut1.jd2);
    let sp = sofars::pnp::sp00(tt1, tt2);
    let g = &station.geodetic;
    let mut astrom = sofars::astro::IauAstrom::default();
    sofars::astro::apco(
        tt1,
        tt2,
        &ebpv,
        &ehpv[0],
        x + ts.eop.dx_rad,
        y + ts.eop.dy_rad,
        s,
        theta,
        g.longitude_rad,
        g.latitude_rad,
        g.height_m,
        ts.eop.xp_rad,
        ts.eop.yp_rad,
        sp,
        0.0,
        0.0,
        &mut astrom,
    );
    let (ri, di) = sofars::astro::atciq(ra_rad, dec_rad, 0.0, 0.0, 0.0, 0.0, &mut astrom);
    let (aob, zob, ..) = sofars::astro::atioq(ri, di, &astrom);
    Ok(AzEl {
        azimuth_rad: aob,
        elevation_rad: std::f64::consts::FRAC_PI_2 - zob,
    })
}

/// [`OrientationInputs`] sampled on a regular grid of observation time, for fast per-second
/// frames (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameGrid {
    start_s: f64,
    step_s: f64,
    nodes: Vec<OrientationInputs>,
}

impl FrameGrid {
    /// Samples the inputs every `step_s` seconds from `start_s` to (at least) `end_s` seconds
    /// after the start of `epoch`, using the embedded EOP table and the epoch's EOP offsets.
    ///
    /// # Errors
    /// [`FrameError::InvalidGrid`] for a non-positive step or `end_s < start_s`; time/EOP
    /// errors at a grid node.
    pub fn new(
        epoch: &ObservingEpoch,
        start_s: f64,
        end_s: f64,
        step_s: f64,
    ) -> Result<Self, FrameError> {
        if !(step_s > 0.0 && end_s >= start_s && start_s.is_finite() && end_s.is_finite()) {
            return Err(FrameError::InvalidGrid {
                start_s,
                end_s,
                step_s,
            });
        }
        let intervals = ((end_s - start_s) / step_s).ceil().max(1.0) as usize;
        let nodes = (0..=intervals)
            .map(|k| OrientationInputs::compute(&epoch.scales(start_s + k as f64 * step_s)?))
            .collect::<Result<Vec<_>, FrameError>>()?;
        Ok(Self {
            start_s,
            step_s,
            nodes,
        })
    }

    /// First and last time covered (s after the start of the epoch).
    #[must_use]
    pub fn span_s(&self) -> (f64, f64) {
        let n = self.nodes.len() - 1;
        (self.start_s, self.start_s + n as f64 * self.step_s)
    }

    /// Linearly interpolated inputs at `t_s` (ERA is then exact for the interpolated UT1).
    ///
    /// # Errors
    /// [`FrameError::OutsideGrid`] outside [`Self::span_s`].
    pub fn inputs(&self, t_s: f64) -> Result<OrientationInputs, FrameError> {
        let (lo, hi) = self.span_s();
        if !(t_s >= lo && t_s <= hi) {
            return Err(FrameError::OutsideGrid {
                t_s,
                start_s: lo,
                end_s: hi,
            });
        }
        let u = (t_s - self.start_s) / self.step_s;
        let k = (u.floor() as usize).min(self.nodes.len() - 2);
        let f = u - k as f64;
        let (a, b) = (&self.nodes[k], &self.nodes[k + 1]);
        let lerp = |x: f64, y: f64| x + (y - x) * f;
        let lerp3 =
            |x: &[f64; 3], y: &[f64; 3]| [lerp(x[0], y[0]), lerp(x[1], y[1]), lerp(x[2], y[2])];
        Ok(OrientationInputs {
            cip_x_rad: lerp(a.cip_x_rad, b.cip_x_rad),
            cip_y_rad: lerp(a.cip_y_rad, b.cip_y_rad),
            cio_s_rad: lerp(a.cio_s_rad, b.cio_s_rad),
            tio_sp_rad: lerp(a.tio_sp_rad, b.tio_sp_rad),
            xp_rad: lerp(a.xp_rad, b.xp_rad),
            yp_rad: lerp(a.yp_rad, b.yp_rad),
            ut1: JulianDate {
                jd1: a.ut1.jd1,
                jd2: a.ut1.jd2 + f * b.ut1.days_since(&a.ut1),
            },
            earth_bary_pos_m: lerp3(&a.earth_bary_pos_m, &b.earth_bary_pos_m),
            earth_bary_vel_m_per_s: lerp3(&a.earth_bary_vel_m_per_s, &b.earth_bary_vel_m_per_s),
            earth_helio_pos_m: lerp3(&a.earth_helio_pos_m, &b.earth_helio_pos_m),
        })
    }

    /// The frame at `t_s` from interpolated inputs (~0.5 us).
    ///
    /// # Errors
    /// As [`Self::inputs`].
    pub fn frame(&self, t_s: f64) -> Result<EarthFrame, FrameError> {
        Ok(self.inputs(t_s)?.frame())
    }
}
