//! Earth eclipses of an orbiting antenna (Asaki et al. 2007, section 4.1.5, condition 1:
//! phase referencing is suspended during partial and total Earth eclipses).
//!
//! # Sun position
//! The geocentric Sun is the Earth's heliocentric position from SOFA `epv00` (via `sofars`),
//! negated: a geometric position (no light time, no aberration) in BCRS axes, which are the
//! GCRS axes. `epv00`'s documented accuracy is a few km in position (max 4.6 km over
//! 1900-2100), i.e. ~3e-8 rad in direction; against skyfield + JPL DE421 it agrees to
//! < 0.001 deg (test `space_eclipse.rs`). [`SunEphemeris::exact`] evaluates `epv00` at each
//! call (a few microseconds); [`SunEphemeris::from_grid`] reads the same quantity from a
//! [`FrameGrid`], where it is interpolated linearly between nodes (60 s: chord error ~3 m,
//! negligible); [`sun_gcrs_from_frame`] takes it from an [`EarthFrame`] already at hand.
//! The aberration of the Sun (~20 arcsec) would move a shadow edge by < 1 km at VSOP-2
//! perigee (< 0.1 s) and is ignored, as in Montenbruck & Gill.
//!
//! # Shadow
//! Conical model with penumbra, Montenbruck & Gill (2000), *Satellite Orbits*, section 3.4.2,
//! eqs 3.85-3.87, with R_sun = 696000 km and
//! R_E = 6378.137 km: apparent radii a (Sun) and b (Earth) and apparent separation c seen from
//! the satellite give the illumination fraction nu in [0, 1].

use nalgebra::Vector3;

use crate::frames::{AU_M, EARTH_RADIUS_M, EarthFrame, FrameError, FrameGrid};
use crate::orbit::{KeplerOrbit, OrbitError};
use crate::time::ObservingEpoch;

/// Solar radius used for the shadow (m): 696000 km, the value of Montenbruck & Gill (2000)
/// (section 3.4.2; the IAU 2015 nominal value is 695700 km).
pub const SUN_RADIUS_M: f64 = 696_000e3;

/// Earth radius used for the shadow (m): 6378.137 km (= [`EARTH_RADIUS_M`]).
pub const SHADOW_EARTH_RADIUS_M: f64 = EARTH_RADIUS_M;

/// Errors of the eclipse computations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EclipseError {
    /// The frame grid does not cover the instant, or SOFA failed.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// Orbit propagation failed.
    #[error(transparent)]
    Orbit(#[from] OrbitError),
    /// SOFA `epv00` rejected the date.
    #[error("SOFA epv00 rejected TT = {tt_jd} (t = {t_s} s)")]
    Ephemeris {
        /// Observation time (s).
        t_s: f64,
        /// TT Julian date.
        tt_jd: f64,
    },
    /// Unusable scan parameters.
    #[error("invalid eclipse scan: start {start_s} s, end {end_s} s, step {step_s} s")]
    InvalidScan {
        /// Start (s).
        start_s: f64,
        /// End (s).
        end_s: f64,
        /// Step (s).
        step_s: f64,
    },
}

/// Geocentric Sun position (m, GCRS axes) from a frame: minus the Earth's heliocentric
/// position (SOFA `epv00`, see the module docs).
#[must_use]
pub fn sun_gcrs_from_frame(frame: &EarthFrame) -> Vector3<f64> {
    -frame.earth_helio_pos_m
}

#[derive(Debug, Clone, PartialEq)]
enum SunSource {
    Exact(ObservingEpoch),
    Grid(FrameGrid),
}

/// The geocentric Sun for one observation (module docs: SOFA `epv00`, geometric, GCRS axes).
#[derive(Debug, Clone, PartialEq)]
pub struct SunEphemeris {
    source: SunSource,
}

impl SunEphemeris {
    /// Evaluates SOFA `epv00` at TT of each instant of `epoch` (any `t_s`, also negative).
    #[must_use]
    pub fn exact(epoch: ObservingEpoch) -> Self {
        Self {
            source: SunSource::Exact(epoch),
        }
    }

    /// Reads the interpolated `epv00` Earth position of a frame grid (only within its span).
    #[must_use]
    pub fn from_grid(grid: FrameGrid) -> Self {
        Self {
            source: SunSource::Grid(grid),
        }
    }

    /// Geocentric Sun position (m, GCRS axes) at `t_s` seconds after the start.
    ///
    /// # Errors
    /// [`EclipseError::Frame`] outside the grid's span; [`EclipseError::Ephemeris`] if `epv00`
    /// rejects the date.
    pub fn sun_gcrs_m(&self, t_s: f64) -> Result<Vector3<f64>, EclipseError> {
        match &self.source {
            SunSource::Exact(epoch) => {
                let tt = epoch.tt(t_s);
                let (helio, _) =
                    sofars::eph::epv00(tt.jd1, tt.jd2).ok_or(EclipseError::Ephemeris {
                        t_s,
                        tt_jd: tt.jd1 + tt.jd2,
                    })?;
                Ok(-Vector3::from(helio[0]) * AU_M)
            }
            SunSource::Grid(grid) => {
                let p = grid.inputs(t_s)?.earth_helio_pos_m;
                Ok(-Vector3::from(p))
            }
        }
    }
}

/// Where a satellite is with respect to the Earth's shadow (Montenbruck & Gill 2000, 3.4.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShadowState {
    /// Full sunlight (nu = 1).
    Sunlit,
    /// Partial eclipse: part of the solar disc hidden by the Earth.
    Penumbra,
    /// Total eclipse (nu = 0).
    Umbra,
    /// The Earth's disc lies inside the Sun's (nu = 1 - b^2/a^2; not reachable near the Earth).
    Annular,
}

/// The apparent geometry of Sun and Earth seen from a satellite (Montenbruck & Gill 2000,
/// eq 3.85-3.86): apparent radii and separation, in rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowGeometry {
    /// Apparent Sun radius a = asin(R_sun / |r_sun - r|).
    pub sun_radius_rad: f64,
    /// Apparent Earth radius b = asin(R_E / |r|) (pi/2 inside the Earth).
    pub earth_radius_rad: f64,
    /// Apparent separation c of the two centres.
    pub separation_rad: f64,
}

impl ShadowGeometry {
    /// The geometry for a satellite at `r_sat_gcrs_m` with the Sun at `r_sun_gcrs_m`.
    #[must_use]
    pub fn new(r_sat_gcrs_m: &Vector3<f64>, r_sun_gcrs_m: &Vector3<f64>) -> Self {
        let to_sun = r_sun_gcrs_m - r_sat_gcrs_m;
        let (rn, dn) = (r_sat_gcrs_m.norm(), to_sun.norm());
        let a = (SUN_RADIUS_M / dn).min(1.0).asin();
        let b = (SHADOW_EARTH_RADIUS_M / rn).min(1.0).asin();
        let c = (-r_sat_gcrs_m.dot(&to_sun) / (rn * dn))
            .clamp(-1.0, 1.0)
            .acos();
        Self {
            sun_radius_rad: a,
            earth_radius_rad: b,
            separation_rad: c,
        }
    }

    /// Which region (eq 3.87's cases): sunlit if c >= a + b, umbra if c < b - a, annular if
    /// c < a - b, penumbra otherwise.
    #[must_use]
    pub fn state(&self) -> ShadowState {
        let (a, b, c) = (
            self.sun_radius_rad,
            self.earth_radius_rad,
            self.separation_rad,
        );
        if c >= a + b {
            ShadowState::Sunlit
        } else if c < b - a {
            ShadowState::Umbra
        } else if c < a - b {
            ShadowState::Annular
        } else {
            ShadowState::Penumbra
        }
    }

    /// Illumination fraction nu in [0, 1] (Montenbruck & Gill eq 3.87): 1 - A / (pi a^2) in
    /// the penumbra, with A the area of the Sun's disc hidden by the Earth's.
    #[must_use]
    pub fn illumination(&self) -> f64 {
        let (a, b, c) = (
            self.sun_radius_rad,
            self.earth_radius_rad,
            self.separation_rad,
        );
        match self.state() {
            ShadowState::Sunlit => 1.0,
            ShadowState::Umbra => 0.0,
            ShadowState::Annular => 1.0 - (b * b) / (a * a),
            ShadowState::Penumbra => {
                let x = (c * c + a * a - b * b) / (2.0 * c);
                let y = (a * a - x * x).max(0.0).sqrt();
                let area = a * a * (x / a).clamp(-1.0, 1.0).acos()
                    + b * b * ((c - x) / b).clamp(-1.0, 1.0).acos()
                    - c * y;
                (1.0 - area / (std::f64::consts::PI * a * a)).clamp(0.0, 1.0)
            }
        }
    }
}

/// Illumination fraction nu in [0, 1] of a satellite at GCRS position `r_sat_gcrs_m` with the
/// Sun at `r_sun_gcrs_m` (conical shadow, Montenbruck & Gill 2000 eqs 3.85-3.87).
#[must_use]
pub fn illumination(r_sat_gcrs_m: &Vector3<f64>, r_sun_gcrs_m: &Vector3<f64>) -> f64 {
    ShadowGeometry::new(r_sat_gcrs_m, r_sun_gcrs_m).illumination()
}

/// [`recordings::Flags::EARTH_ECLIPSE`] if the satellite is in partial or total eclipse
/// (nu < 1; section 4.1.5 condition 1 suspends observing in both), else no flag.
#[must_use]
pub fn eclipse_flags(
    r_sat_gcrs_m: &Vector3<f64>,
    r_sun_gcrs_m: &Vector3<f64>,
) -> recordings::Flags {
    match ShadowGeometry::new(r_sat_gcrs_m, r_sun_gcrs_m).state() {
        ShadowState::Sunlit => recordings::Flags::NONE,
        _ => recordings::Flags::EARTH_ECLIPSE,
    }
}

/// One passage through the Earth's shadow, times in seconds after the start of the epoch.
/// `None` where the event lies outside the scanned span (or, for the umbra, does not happen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EclipseInterval {
    /// Entry into the penumbra (start of the partial eclipse).
    pub penumbra_entry_s: Option<f64>,
    /// Entry into the umbra.
    pub umbra_entry_s: Option<f64>,
    /// Exit from the umbra.
    pub umbra_exit_s: Option<f64>,
    /// Exit from the penumbra (end of the eclipse).
    pub penumbra_exit_s: Option<f64>,
}

impl EclipseInterval {
    /// Duration from penumbra entry to exit (s), when both are known.
    #[must_use]
    pub fn duration_s(&self) -> Option<f64> {
        Some(self.penumbra_exit_s? - self.penumbra_entry_s?)
    }

    /// Duration of the umbra (s), when both its entry and exit are known.
    #[must_use]
    pub fn umbra_duration_s(&self) -> Option<f64> {
        Some(self.umbra_exit_s? - self.umbra_entry_s?)
    }
}

/// Bisection tolerance of [`eclipse_intervals`] (s).
pub const ECLIPSE_TIME_TOLERANCE_S: f64 = 1e-3;

/// Scans `orbit` from `start_s` to `end_s` every `step_s` seconds (1 s resolves the shortest
/// VSOP-2 penumbra crossing, ~10 s) and returns the eclipse passages, each entry and exit
/// refined by bisection to [`ECLIPSE_TIME_TOLERANCE_S`] (conical shadow, Montenbruck & Gill
/// 2000 eqs 3.85-3.87; Sun from `sun`).
///
/// # Errors
/// [`EclipseError::InvalidScan`] for a non-positive step or `end_s <= start_s`; orbit and Sun
/// errors at any scanned instant.
pub fn eclipse_intervals(
    orbit: &KeplerOrbit,
    sun: &SunEphemeris,
    start_s: f64,
    end_s: f64,
    step_s: f64,
) -> Result<Vec<EclipseInterval>, EclipseError> {
    if !(step_s > 0.0 && end_s > start_s && start_s.is_finite() && end_s.is_finite()) {
        return Err(EclipseError::InvalidScan {
            start_s,
            end_s,
            step_s,
        });
    }
    let state_at = |t: f64| -> Result<ShadowState, EclipseError> {
        let r = orbit.state(t)?.position_m;
        Ok(ShadowGeometry::new(&r, &sun.sun_gcrs_m(t)?).state())
    };
    let in_shadow = |s: ShadowState| s != ShadowState::Sunlit;
    let in_umbra = |s: ShadowState| s == ShadowState::Umbra;
    // bisection on predicate p between t0 (p = p0) and t1 (p = !p0)
    let refine = |p: &dyn Fn(ShadowState) -> bool, mut t0: f64, mut t1: f64| {
        let p0 = p(state_at(t0)?);
        while t1 - t0 > ECLIPSE_TIME_TOLERANCE_S {
            let tm = 0.5 * (t0 + t1);
            if p(state_at(tm)?) == p0 {
                t0 = tm;
            } else {
                t1 = tm;
            }
        }
        Ok::<f64, EclipseError>(0.5 * (t0 + t1))
    };
    let mut out = Vec::new();
    let mut t_prev = start_s;
    let mut s_prev = state_at(start_s)?;
    let mut current = in_shadow(s_prev).then_some(EclipseInterval {
        penumbra_entry_s: None,
        umbra_entry_s: None,
        umbra_exit_s: None,
        penumbra_exit_s: None,
    });
    let steps = ((end_s - start_s) / step_s).ceil() as usize;
    for k in 1..=steps {
        let t = (start_s + k as f64 * step_s).min(end_s);
        let s = state_at(t)?;
        if in_shadow(s) && !in_shadow(s_prev) {
            current = Some(EclipseInterval {
                penumbra_entry_s: Some(refine(&in_shadow, t_prev, t)?),
                umbra_entry_s: None,
                umbra_exit_s: None,
                penumbra_exit_s: None,
            });
        }
        if let Some(iv) = current.as_mut() {
            if in_umbra(s) && !in_umbra(s_prev) {
                iv.umbra_entry_s = Some(refine(&in_umbra, t_prev, t)?);
            }
            if !in_umbra(s) && in_umbra(s_prev) {
                iv.umbra_exit_s = Some(refine(&in_umbra, t_prev, t)?);
            }
        }
        if !in_shadow(s)
            && in_shadow(s_prev)
            && let Some(mut iv) = current.take()
        {
            iv.penumbra_exit_s = Some(refine(&in_shadow, t_prev, t)?);
            out.push(iv);
        }
        t_prev = t;
        s_prev = s;
    }
    if let Some(iv) = current {
        out.push(iv);
    }
    Ok(out)
}
