//! Keplerian (two-body) orbits in the inertial, GCRS-aligned frame.
//!
//! Algorithm (Vallado, *Fundamentals of Astrodynamics and Applications*, algorithms KEPLER and
//! COE2RV): mean anomaly M = n (t - T_p), Kepler's
//! equation E - e sin E = M by Newton iteration, perifocal position and velocity, rotated to the
//! inertial frame by Q = R3(-RAAN) R1(-i) R3(-omega). Times are seconds on the observation's time
//! axis (the same `t_s` as [`crate::time::ObservingEpoch`]); the perigee time is on that axis too.

use nalgebra::{Matrix3, Vector3};

use crate::frames::EARTH_RADIUS_M;

/// Earth's gravitational parameter (m^3/s^2): 398600.4418 km^3/s^2.
pub const MU_EARTH_M3_PER_S2: f64 = 398_600.441_8e9;

/// Errors of orbit construction and propagation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OrbitError {
    /// Perigee height above apogee height.
    #[error("perigee height {perigee_height_m} m is above apogee height {apogee_height_m} m")]
    PerigeeAboveApogee {
        /// Perigee height (m).
        perigee_height_m: f64,
        /// Apogee height (m).
        apogee_height_m: f64,
    },
    /// Perigee height not above the Earth's surface.
    #[error(
        "perigee height {perigee_height_m} m is not above the Earth's surface (R_E = 6378.137 km)"
    )]
    PerigeeInsideEarth {
        /// Perigee height (m).
        perigee_height_m: f64,
    },
    /// Eccentricity outside [0, 1) or a non-finite value.
    #[error("eccentricity {eccentricity} is not in [0, 1) (elliptic orbits only)")]
    BadEccentricity {
        /// The eccentricity.
        eccentricity: f64,
    },
    /// Semi-major axis not positive.
    #[error("semi-major axis {semi_major_axis_m} m is not positive")]
    BadSemiMajorAxis {
        /// The semi-major axis (m).
        semi_major_axis_m: f64,
    },
    /// An angle or time was not finite.
    #[error("orbital element `{name}` = {value} is not finite")]
    NotFinite {
        /// Element name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A two-line element set (its parse, its propagation or its age).
    #[error(transparent)]
    Tle(#[from] crate::tle::TleError),
    /// A CCSDS OEM ephemeris (its file, line and problem).
    #[error(transparent)]
    Oem(#[from] crate::oem::OemError),
    /// Newton's method did not converge.
    #[error(
        "Kepler's equation did not converge for M = {mean_anomaly_rad} rad, e = {eccentricity}"
    )]
    NoConvergence {
        /// Mean anomaly (rad).
        mean_anomaly_rad: f64,
        /// Eccentricity.
        eccentricity: f64,
    },
}

/// Classical orbital elements of an elliptic orbit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KeplerElements {
    /// Semi-major axis a (m).
    pub semi_major_axis_m: f64,
    /// Eccentricity e, 0 <= e < 1.
    pub eccentricity: f64,
    /// Inclination i (rad).
    pub inclination_rad: f64,
    /// Right ascension of the ascending node (rad).
    pub raan_rad: f64,
    /// Argument of perigee omega (rad).
    pub arg_perigee_rad: f64,
    /// Time of perigee passage T_p (s on the observation time axis).
    pub perigee_time_s: f64,
}

/// Position and velocity in the inertial frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateVector {
    /// Position (m).
    pub position_m: Vector3<f64>,
    /// Velocity (m/s).
    pub velocity_m_per_s: Vector3<f64>,
}

/// Solves Kepler's equation E - e sin E = M for E by Newton iteration (Vallado algorithm 2),
/// starting from E = M (E = pi for e > 0.8), to |dE| < 1e-14 rad.
///
/// # Errors
/// [`OrbitError::BadEccentricity`] outside [0, 1); [`OrbitError::NoConvergence`] after 50
/// iterations (not expected for elliptic orbits).
pub fn solve_kepler(mean_anomaly_rad: f64, eccentricity: f64) -> Result<f64, OrbitError> {
    if !(0.0..1.0).contains(&eccentricity) {
        return Err(OrbitError::BadEccentricity { eccentricity });
    }
    let m = mean_anomaly_rad.rem_euclid(2.0 * std::f64::consts::PI);
    let mut e_anom = if eccentricity > 0.8 {
        std::f64::consts::PI
    } else {
        m
    };
    for _ in 0..50 {
        let (s, c) = e_anom.sin_cos();
        let step = (e_anom - eccentricity * s - m) / (1.0 - eccentricity * c);
        e_anom -= step;
        if step.abs() < 1e-14 {
            return Ok(e_anom);
        }
    }
    Err(OrbitError::NoConvergence {
        mean_anomaly_rad,
        eccentricity,
    })
}

/// Mean anomaly (rad) for true anomaly `nu_rad` and eccentricity `e` (elliptic).
#[must_use]
pub fn mean_anomaly_from_true(nu_rad: f64, e: f64) -> f64 {
    let ecc_anom = 2.0 * (((1.0 - e) / (1.0 + e)).sqrt() * (nu_rad / 2.0).tan()).atan();
    ecc_anom - e * ecc_anom.sin()
}

/// A two-body elliptic orbit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeplerOrbit {
    elements: KeplerElements,
    mu_m3_per_s2: f64,
    perifocal_to_inertial: Matrix3<f64>,
}

impl KeplerOrbit {
    /// An orbit from classical elements and gravitational parameter `mu_m3_per_s2`.
    ///
    /// # Errors
    /// [`OrbitError::BadSemiMajorAxis`], [`OrbitError::BadEccentricity`], [`OrbitError::NotFinite`].
    pub fn from_elements(elements: KeplerElements, mu_m3_per_s2: f64) -> Result<Self, OrbitError> {
        let el = elements;
        for (name, value) in [
            ("inclination", el.inclination_rad),
            ("raan", el.raan_rad),
            ("arg_perigee", el.arg_perigee_rad),
            ("perigee_time", el.perigee_time_s),
            ("mu", mu_m3_per_s2),
        ] {
            if !value.is_finite() {
                return Err(OrbitError::NotFinite { name, value });
            }
        }
        if !(el.semi_major_axis_m > 0.0 && el.semi_major_axis_m.is_finite()) {
            return Err(OrbitError::BadSemiMajorAxis {
                semi_major_axis_m: el.semi_major_axis_m,
            });
        }
        if !(0.0..1.0).contains(&el.eccentricity) {
            return Err(OrbitError::BadEccentricity {
                eccentricity: el.eccentricity,
            });
        }
        let (so, co) = el.raan_rad.sin_cos();
        let (sw, cw) = el.arg_perigee_rad.sin_cos();
        let (si, ci) = el.inclination_rad.sin_cos();
        let q = Matrix3::new(
            co * cw - so * sw * ci,
            -co * sw - so * cw * ci,
            so * si,
            so * cw + co * sw * ci,
            -so * sw + co * cw * ci,
            -co * si,
            sw * si,
            cw * si,
            ci,
        );
        Ok(Self {
            elements,
            mu_m3_per_s2,
            perifocal_to_inertial: q,
        })
    }

    /// An Earth orbit (mu = [`MU_EARTH_M3_PER_S2`]) from apogee and perigee heights above
    /// R_E = 6378.137 km: a = R_E + (h_a + h_p)/2, e = (h_a - h_p)/(2a).
    ///
    /// # Errors
    /// [`OrbitError::PerigeeInsideEarth`] if h_p <= 0, [`OrbitError::PerigeeAboveApogee`] if
    /// h_p > h_a, and the errors of [`Self::from_elements`].
    pub fn from_heights(
        inclination_rad: f64,
        raan_rad: f64,
        arg_perigee_rad: f64,
        apogee_height_m: f64,
        perigee_height_m: f64,
        perigee_time_s: f64,
    ) -> Result<Self, OrbitError> {
        if perigee_height_m.is_nan() || perigee_height_m <= 0.0 {
            return Err(OrbitError::PerigeeInsideEarth { perigee_height_m });
        }
        if perigee_height_m > apogee_height_m || apogee_height_m.is_nan() {
            return Err(OrbitError::PerigeeAboveApogee {
                perigee_height_m,
                apogee_height_m,
            });
        }
        let r_a = EARTH_RADIUS_M + apogee_height_m;
        let r_p = EARTH_RADIUS_M + perigee_height_m;
        let a = 0.5 * (r_a + r_p);
        Self::from_elements(
            KeplerElements {
                semi_major_axis_m: a,
                eccentricity: (r_a - r_p) / (r_a + r_p),
                inclination_rad,
                raan_rad,
                arg_perigee_rad,
                perigee_time_s,
            },
            MU_EARTH_M3_PER_S2,
        )
    }

    /// The VSOP-2 orbit of table 4-2 of Asaki et al. (2007): i = 31 deg, RAAN = 180 deg,
    /// argument of perigee = -90 deg, apogee height 25000 km, perigee height 1000 km, perigee
    /// passage at `perigee_time_s`.
    ///
    /// # Panics
    /// Only if `perigee_time_s` is not finite (a contract violation).
    #[must_use]
    pub fn vsop2(perigee_time_s: f64) -> Self {
        let deg = std::f64::consts::PI / 180.0;
        Self::from_heights(
            31.0 * deg,
            180.0 * deg,
            -90.0 * deg,
            25_000e3,
            1_000e3,
            perigee_time_s,
        )
        .expect("the VSOP-2 elements are valid; perigee_time_s must be finite")
    }

    /// The elements.
    #[must_use]
    pub fn elements(&self) -> &KeplerElements {
        &self.elements
    }

    /// Mean motion n = sqrt(mu / a^3) (rad/s).
    #[must_use]
    pub fn mean_motion_rad_per_s(&self) -> f64 {
        (self.mu_m3_per_s2 / self.elements.semi_major_axis_m.powi(3)).sqrt()
    }

    /// Orbital period 2 pi sqrt(a^3 / mu) (s).
    #[must_use]
    pub fn period_s(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.mean_motion_rad_per_s()
    }

    /// Perigee radius a (1 - e) (m).
    #[must_use]
    pub fn perigee_radius_m(&self) -> f64 {
        self.elements.semi_major_axis_m * (1.0 - self.elements.eccentricity)
    }

    /// Apogee radius a (1 + e) (m).
    #[must_use]
    pub fn apogee_radius_m(&self) -> f64 {
        self.elements.semi_major_axis_m * (1.0 + self.elements.eccentricity)
    }

    /// Eccentric anomaly E (rad, in [0, 2 pi)) at time `t_s`.
    ///
    /// # Errors
    /// [`OrbitError::NoConvergence`] (not expected).
    pub fn eccentric_anomaly_rad(&self, t_s: f64) -> Result<f64, OrbitError> {
        let m = self.mean_motion_rad_per_s() * (t_s - self.elements.perigee_time_s);
        solve_kepler(m, self.elements.eccentricity)
    }

    /// True anomaly nu (rad, in (-pi, pi]) at `t_s`: 2 atan2(sqrt(1+e) sin(E/2), sqrt(1-e) cos(E/2)).
    ///
    /// # Errors
    /// As [`Self::eccentric_anomaly_rad`].
    pub fn true_anomaly_rad(&self, t_s: f64) -> Result<f64, OrbitError> {
        let e = self.elements.eccentricity;
        let ea = self.eccentric_anomaly_rad(t_s)?;
        let nu =
            2.0 * ((1.0 + e).sqrt() * (ea / 2.0).sin()).atan2((1.0 - e).sqrt() * (ea / 2.0).cos());
        Ok(
            (nu + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI,
        )
    }

    /// Inertial position and velocity at `t_s` (Vallado COE2RV with E from KEPLER).
    ///
    /// # Errors
    /// As [`Self::eccentric_anomaly_rad`].
    pub fn state(&self, t_s: f64) -> Result<StateVector, OrbitError> {
        let a = self.elements.semi_major_axis_m;
        let e = self.elements.eccentricity;
        let ea = self.eccentric_anomaly_rad(t_s)?;
        let (s, c) = ea.sin_cos();
        let root = (1.0 - e * e).sqrt();
        let r = a * (1.0 - e * c);
        let pos_pf = Vector3::new(a * (c - e), a * root * s, 0.0);
        let vel_pf = Vector3::new(-s, root * c, 0.0) * ((self.mu_m3_per_s2 * a).sqrt() / r);
        Ok(StateVector {
            position_m: self.perifocal_to_inertial * pos_pf,
            velocity_m_per_s: self.perifocal_to_inertial * vel_pf,
        })
    }

    /// Radial, along-track and cross-track unit vectors at `t_s` (RSW/RTN frame: R = r/|r|,
    /// C = (r x v)/|r x v|, A = C x R, so A is along the velocity at perigee and apogee).
    ///
    /// # Errors
    /// As [`Self::eccentric_anomaly_rad`].
    pub fn rtn_axes(&self, t_s: f64) -> Result<[Vector3<f64>; 3], OrbitError> {
        let sv = self.state(t_s)?;
        let radial = sv.position_m.normalize();
        let cross = sv.position_m.cross(&sv.velocity_m_per_s).normalize();
        let along = cross.cross(&radial);
        Ok([radial, along, cross])
    }
}

impl KeplerOrbit {
    /// The osculating two-body orbit through the state `sv` at `t_s` (Vallado,
    /// *Fundamentals of Astrodynamics and Applications*, algorithm 9, RV2COE): the orbit whose
    /// [`Self::state`] at `t_s` is `sv` (to rounding). Used for the orbit-determination model of
    /// an orbit given as a TLE or an ephemeris, which needs a true anomaly and RTN axes. Where
    /// an element is undefined the convention is: a circular orbit (e < 1e-11) has its perigee
    /// at the node, an equatorial one (sin i < 1e-11) its node on the x axis.
    ///
    /// # Errors
    /// [`OrbitError::NotFinite`] for a non-finite state; [`OrbitError::BadEccentricity`] for a
    /// state that is not on an elliptic orbit (escape speed or above).
    pub fn osculating(sv: &StateVector, t_s: f64, mu_m3_per_s2: f64) -> Result<Self, OrbitError> {
        let (r, v) = (sv.position_m, sv.velocity_m_per_s);
        for (name, value) in [
            ("position", r.norm()),
            ("velocity", v.norm()),
            ("time", t_s),
        ] {
            if !value.is_finite() {
                return Err(OrbitError::NotFinite { name, value });
            }
        }
        let h = r.cross(&v);
        let rn = r.norm();
        let e_vec = v.cross(&h) / mu_m3_per_s2 - r / rn;
        let e = e_vec.norm();
        let energy = 0.5 * v.norm_squared() - mu_m3_per_s2 / rn;
        if energy >= 0.0 || e >= 1.0 {
            return Err(OrbitError::BadEccentricity { eccentricity: e });
        }
        let a = -mu_m3_per_s2 / (2.0 * energy);
        let inclination = (h.z / h.norm()).clamp(-1.0, 1.0).acos();
        let node = Vector3::new(-h.y, h.x, 0.0);
        let equatorial = node.norm() < 1e-11 * h.norm();
        let node_unit = if equatorial {
            Vector3::x()
        } else {
            node.normalize()
        };
        let raan = node_unit.y.atan2(node_unit.x);
        // Angles in the orbital plane, measured from the node toward the motion.
        let in_plane = h.normalize().cross(&node_unit);
        let angle = |w: &Vector3<f64>| w.dot(&in_plane).atan2(w.dot(&node_unit));
        let argument_of_latitude = angle(&r);
        let arg_perigee = if e < 1e-11 { 0.0 } else { angle(&e_vec) };
        let nu = argument_of_latitude - arg_perigee;
        let n = (mu_m3_per_s2 / a.powi(3)).sqrt();
        let ecc = e.min(1.0 - f64::EPSILON);
        let mean_anomaly = mean_anomaly_from_true(nu, ecc);
        Self::from_elements(
            KeplerElements {
                semi_major_axis_m: a,
                eccentricity: ecc,
                inclination_rad: inclination,
                raan_rad: raan,
                arg_perigee_rad: arg_perigee,
                perigee_time_s: t_s - mean_anomaly / n,
            },
            mu_m3_per_s2,
        )
    }
}

/// Earth's J2 zonal coefficient (unnormalised), EGM-96 / Vallado table D-1: 0.0010826267.
pub const J2_EARTH: f64 = 0.001_082_626_7;

/// Secular J2 rates of an orbit (Vallado, *Fundamentals of Astrodynamics and Applications*,
/// 4th ed., eqs 9-41 and 9-42), with k = (3/2) n J2 (R_E / p)^2 and p = a (1 - e^2):
/// dRAAN/dt = -k cos i, domega/dt = (k/2) (4 - 5 sin^2 i), and the mean-anomaly rate
/// correction dM/dt - n = (k/2) sqrt(1 - e^2) (2 - 3 sin^2 i).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct J2Rates {
    /// Rate of the right ascension of the ascending node (rad/s).
    pub raan_rate_rad_per_s: f64,
    /// Rate of the argument of perigee (rad/s).
    pub arg_perigee_rate_rad_per_s: f64,
    /// Mean-anomaly rate minus the two-body mean motion (rad/s).
    pub mean_anomaly_rate_correction_rad_per_s: f64,
}

impl J2Rates {
    /// The rates for `orbit` with zonal coefficient `j2` and equatorial radius R_E =
    /// [`EARTH_RADIUS_M`].
    #[must_use]
    pub fn of(orbit: &KeplerOrbit, j2: f64) -> Self {
        let el = orbit.elements();
        let e2 = el.eccentricity * el.eccentricity;
        let p = el.semi_major_axis_m * (1.0 - e2);
        let k = 1.5 * orbit.mean_motion_rad_per_s() * j2 * (EARTH_RADIUS_M / p).powi(2);
        let s2 = el.inclination_rad.sin().powi(2);
        Self {
            raan_rate_rad_per_s: -k * el.inclination_rad.cos(),
            arg_perigee_rate_rad_per_s: 0.5 * k * (4.0 - 5.0 * s2),
            mean_anomaly_rate_correction_rad_per_s: 0.5 * k * (1.0 - e2).sqrt() * (2.0 - 3.0 * s2),
        }
    }
}

/// A Keplerian orbit with the secular J2 drift of [`J2Rates`] switched on (off in
/// [`KeplerOrbit`] itself): at `t_s` the RAAN and argument of perigee are the epoch values plus
/// rate x (t_s - T_p), and the mean anomaly is (n + dM correction) (t_s - T_p); the elements of
/// the wrapped orbit are the values at the perigee time T_p. Periodic J2 terms are not modelled
/// (Vallado section 9.6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct J2SecularOrbit {
    base: KeplerOrbit,
    rates: J2Rates,
}

impl KeplerOrbit {
    /// This orbit with the secular J2 drift on, J2 = [`J2_EARTH`].
    #[must_use]
    pub fn with_j2_secular(&self) -> J2SecularOrbit {
        J2SecularOrbit {
            base: *self,
            rates: J2Rates::of(self, J2_EARTH),
        }
    }
}

impl J2SecularOrbit {
    /// The rates in use.
    #[must_use]
    pub fn rates(&self) -> &J2Rates {
        &self.rates
    }

    /// The orbit without drift (elements at the perigee time).
    #[must_use]
    pub fn base(&self) -> &KeplerOrbit {
        &self.base
    }

    /// The osculating two-body orbit whose state at `t_s` equals the drifted one: RAAN and
    /// omega advanced, perigee time shifted so that n (t - T_p') = (n + dM) (t - T_p).
    ///
    /// # Errors
    /// As [`KeplerOrbit::from_elements`] (not expected for a valid base orbit).
    pub fn osculating_at(&self, t_s: f64) -> Result<KeplerOrbit, OrbitError> {
        let mut el = *self.base.elements();
        let dt = t_s - el.perigee_time_s;
        let n = self.base.mean_motion_rad_per_s();
        el.raan_rad += self.rates.raan_rate_rad_per_s * dt;
        el.arg_perigee_rad += self.rates.arg_perigee_rate_rad_per_s * dt;
        el.perigee_time_s = t_s - (n + self.rates.mean_anomaly_rate_correction_rad_per_s) * dt / n;
        KeplerOrbit::from_elements(el, self.base.mu_m3_per_s2)
    }

    /// Inertial position and velocity at `t_s` (velocity of the osculating two-body orbit; the
    /// drift's own contribution, ~1e-7 relative, is neglected).
    ///
    /// # Errors
    /// As [`Self::osculating_at`] and [`KeplerOrbit::state`].
    pub fn state(&self, t_s: f64) -> Result<StateVector, OrbitError> {
        self.osculating_at(t_s)?.state(t_s)
    }

    /// True anomaly at `t_s` (rad).
    ///
    /// # Errors
    /// As [`Self::state`].
    pub fn true_anomaly_rad(&self, t_s: f64) -> Result<f64, OrbitError> {
        self.osculating_at(t_s)?.true_anomaly_rad(t_s)
    }

    /// RTN axes at `t_s` (as [`KeplerOrbit::rtn_axes`]).
    ///
    /// # Errors
    /// As [`Self::state`].
    pub fn rtn_axes(&self, t_s: f64) -> Result<[Vector3<f64>; 3], OrbitError> {
        self.osculating_at(t_s)?.rtn_axes(t_s)
    }
}
