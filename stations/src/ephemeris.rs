//! Where an orbiting antenna is: the orbit of a `[[space]]` antenna from whichever source the
//! configuration gives (Keplerian elements with or without the secular J2 drift, a two-line
//! element set propagated by SGP4, or a CCSDS OEM ephemeris), planned on the observation's
//! time axis, giving the GCRS state of every second and the osculating two-body orbit the
//! orbit-determination model of section 4.1.2 needs (true anomaly and RTN axes).
//!
//! The observing constraints of section 4.1.5 (Earth blocking, eclipse, tracking station and
//! link antenna) take only the GCRS position of each second, so they apply to any of these
//! orbits alike (`stations::array`).

use std::sync::Arc;

use nalgebra::Matrix3;

use crate::array::OrbitHeights;
use crate::oem::{Oem, PlannedOem};
use crate::orbit::{J2SecularOrbit, KeplerOrbit, MU_EARTH_M3_PER_S2, OrbitError, StateVector};
use crate::time::ObservingEpoch;
use crate::tle::{PlannedTle, Tle};

/// The orbit of an orbiting antenna as configured.
#[derive(Clone, Debug, PartialEq)]
pub enum SpaceOrbit {
    /// Classical elements in the heights form of table 4-2, times on the observation axis.
    Kepler {
        /// The elements.
        elements: OrbitHeights,
        /// Add the secular J2 drift of the node, the perigee and the mean anomaly.
        j2: bool,
    },
    /// A two-line element set, propagated by SGP4 (`stations::tle`).
    Tle(Box<Tle>),
    /// A CCSDS OEM ephemeris, interpolated (`stations::oem`).
    Oem(Arc<Oem>),
}

impl SpaceOrbit {
    /// The orbit on the time axis of an observation starting at `epoch`, `duration_s` long.
    ///
    /// # Errors
    /// The elements' own errors ([`OrbitHeights::orbit`]), a TLE too far from its epoch
    /// ([`crate::tle::TleError::TooOld`]), an ephemeris that does not cover the observation.
    pub fn plan(
        &self,
        epoch: &ObservingEpoch,
        duration_s: u32,
    ) -> Result<PlannedOrbit, OrbitError> {
        Ok(match self {
            SpaceOrbit::Kepler { elements, j2 } => {
                let orbit = elements.orbit()?;
                if *j2 {
                    PlannedOrbit::J2(orbit.with_j2_secular())
                } else {
                    PlannedOrbit::TwoBody(orbit)
                }
            }
            SpaceOrbit::Tle(tle) => {
                PlannedOrbit::Tle(Box::new(tle.plan(epoch, f64::from(duration_s))?))
            }
            SpaceOrbit::Oem(oem) => PlannedOrbit::Oem(Box::new(oem.plan(epoch, duration_s)?)),
        })
    }

    /// The two-body orbit reports and exports describe the antenna by: the elements' own
    /// orbit (without the J2 drift), or the osculating orbit at the observation start.
    ///
    /// # Errors
    /// As [`Self::plan`] and [`PlannedOrbit::state_at`].
    pub fn reference_orbit(
        &self,
        epoch: &ObservingEpoch,
        duration_s: u32,
    ) -> Result<KeplerOrbit, OrbitError> {
        match self {
            SpaceOrbit::Kepler { elements, .. } => elements.orbit(),
            _ => {
                let planned = self.plan(epoch, duration_s)?;
                let state = planned.state_at(epoch, 0.0)?;
                planned.osculating(0.0, &state)
            }
        }
    }

    /// The true anomaly (rad) at each of `times_s` for reports: of the elements' two-body
    /// orbit, or of the osculating orbit at each time.
    ///
    /// # Errors
    /// As [`Self::plan`] and [`PlannedOrbit::state_at`].
    pub fn true_anomalies_rad(
        &self,
        epoch: &ObservingEpoch,
        duration_s: u32,
        times_s: &[f64],
    ) -> Result<Vec<f64>, OrbitError> {
        if let SpaceOrbit::Kepler { elements, .. } = self {
            let orbit = elements.orbit()?;
            return times_s.iter().map(|&t| orbit.true_anomaly_rad(t)).collect();
        }
        let planned = self.plan(epoch, duration_s)?;
        times_s
            .iter()
            .map(|&t| {
                let state = planned.state_at(epoch, t)?;
                planned.osculating(t, &state)?.true_anomaly_rad(t)
            })
            .collect()
    }
}

/// An orbit on an observation's time axis.
#[derive(Clone, Debug)]
pub enum PlannedOrbit {
    /// Two-body.
    TwoBody(KeplerOrbit),
    /// Two-body with the secular J2 drift.
    J2(J2SecularOrbit),
    /// SGP4 from a TLE.
    Tle(Box<PlannedTle>),
    /// An interpolated ephemeris.
    Oem(Box<PlannedOem>),
}

impl PlannedOrbit {
    /// The GCRS position and velocity at `t_s`; `cirs_to_gcrs` is the true Earth frame's
    /// CIRS-to-GCRS matrix at that second (used only by a TLE, whose TEME frame is carried
    /// to the GCRS through it).
    ///
    /// # Errors
    /// The propagation's or the interpolation's.
    pub fn state(&self, t_s: f64, cirs_to_gcrs: &Matrix3<f64>) -> Result<StateVector, OrbitError> {
        Ok(match self {
            PlannedOrbit::TwoBody(o) => o.state(t_s)?,
            PlannedOrbit::J2(o) => o.state(t_s)?,
            PlannedOrbit::Tle(o) => o.gcrs_state(t_s, cirs_to_gcrs)?,
            PlannedOrbit::Oem(o) => o.state(t_s)?,
        })
    }

    /// The osculating two-body orbit at `t_s`, whose state there is `state` (the Keplerian
    /// orbit itself, the J2 orbit's osculating orbit, or [`KeplerOrbit::osculating`] for a
    /// TLE or an ephemeris).
    ///
    /// # Errors
    /// As [`KeplerOrbit::osculating`].
    pub fn osculating(&self, t_s: f64, state: &StateVector) -> Result<KeplerOrbit, OrbitError> {
        match self {
            PlannedOrbit::TwoBody(o) => Ok(*o),
            PlannedOrbit::J2(o) => o.osculating_at(t_s),
            PlannedOrbit::Tle(_) | PlannedOrbit::Oem(_) => {
                KeplerOrbit::osculating(state, t_s, MU_EARTH_M3_PER_S2)
            }
        }
    }

    /// The GCRS state at `t_s` with the Earth frame computed here in full (for reports and
    /// exports that want one state, not the per-second planning).
    ///
    /// # Errors
    /// As [`Self::state`], and the frame's (time scales, EOP table).
    pub fn state_at(&self, epoch: &ObservingEpoch, t_s: f64) -> Result<StateVector, OrbitError> {
        let q = match self {
            PlannedOrbit::Tle(_) => {
                let scales = epoch
                    .scales(t_s)
                    .map_err(|e| crate::tle::TleError::Time(e.to_string()))?;
                crate::frames::EarthFrame::at(&scales)
                    .map_err(|e| crate::tle::TleError::Time(e.to_string()))?
                    .cirs_to_gcrs
            }
            _ => Matrix3::identity(),
        };
        self.state(t_s, &q)
    }
}
