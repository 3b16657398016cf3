//! Ionospheric TEC errors of a ground station: the dynamic part (a Kolmogorov TEC screen
//! driven by a medium-scale travelling ionospheric disturbance, MS-TID; sections 3.1.3 and
//! 4.1.1, eqs 3-8, 3-9) and the static part (a per-pass vertical-TEC error mapped by `sec Z_F`
//! at `H_F`; section 3.2, eq 3-13), with the dispersive delay of eq 4-1.
//!
//! # Units
//! SI inside: TEC in electrons m^-2 (1 TECU = [`TECU`] = 1e16 el m^-2), metres, seconds,
//! radians. The structure coefficient `C_i` is quoted, as in the paper, in TECU m^-5/6.
//!
//! # Model
//!
//! - **Geometry** (eq 3-9): a line of sight at ground zenith angle `Z_g` meets a thin shell at
//!   height `H` at zenith angle `Z_H = asin(R_E sin Z_g / (R_E + H))`; the pierce point lies at
//!   ground distance `R_E (Z_g - Z_H)` from the station along the azimuth (spherical Earth,
//!   [`IonosphereParams::earth_radius_m`] = 6371 km, the budget crate's value). The horizontal
//!   offset (east, north) is taken in the station's tangent plane.
//! - **Kolmogorov screen** at `H_i` = 300 km: vertical TEC with structure function
//!   `D(rho) = C_i^2 rho^5/3` up to `L1` = 76.8 km and `C_i^2 L1^5/3` beyond (no transition
//!   region), generated once per station by [`crate::troposphere::TroposphereScreen`] with unit
//!   structure coefficient (`L1 == L2`, 150-m grid) and multiplied by `C_i(t)` at evaluation
//!   (`C_i` varies over hours, the screen crosses a 3-km switching scale in 30 s).
//! - **MS-TID**: a plane wave of vertical TEC `A(t) sin(2 pi (x . k - v t) / lambda + phi)`,
//!   `lambda` = 200 km, `v` = 100 m/s, `k` pointing from the pole toward the equator (azimuth
//!   180 deg at northern, 0 deg at southern station latitudes), `phi` uniform per pass and
//!   station, amplitude `A(t) = C_i(t) / 1e-4 x 1 TECU` (docs/ARCHITECTURE.md, "Reading the
//!   paper"). The Kolmogorov screen is frozen into the same flow (speed `v`, same direction):
//!   "a phase screen with Kolmogorov turbulence driven by the MS-TIDs".
//! - **Slant** dynamic TEC = (screen + wave) at the pierce point `x sqrt(sec Z_i)` (section
//!   4.1.1: the elevation dependence of the fluctuations is a factor `sqrt(sec Z_i)`; this is
//!   also the prefactor of eq 3-8).
//! - **Static** slant TEC error = `Delta VTEC sec Z_F`, `Delta VTEC ~ N(0, 6 TECU)` drawn once per
//!   pass and station (table 4-1 "type T"), `Z_F` from eq 3-9 at `H_F` = 450 km (eq 3-13).
//! - **Delay** (eq 4-1): `tau = -kappa TEC / (c nu^2)`, `kappa = 40.3 m^3 s^-2`: the ionosphere
//!   *advances* the phase (negative delay).
//!
//! # `C_i` versus local time and season ([`structure_coefficient`])
//!
//! Figure 4-2 of the paper is not reproduced in its text, so `C_i` is modelled
//! (docs/ARCHITECTURE.md, "Reading the paper") as a product of a diurnal and a seasonal
//! factor, smooth and periodic:
//!
//! ```text
//! C_i(LT, d) = C_max exp{ -a [ (1 - g(LT)) + r (1 - s(d)) ] }
//! g(LT) = exp( k_t [cos(2 pi (LT - 23 h) / 24 h) - 1] ),   k_t = (24 h / (2 pi 3 h))^2
//! s(d)  = exp( k_d [cos(2 pi (d - 355) / 365.25) - 1] ),    k_d = (365.25 / (2 pi 60 d))^2
//! C_max = 1e-4 TECU m^-5/6,  r = 0.5,  a = 1.8651
//! ```
//!
//! Assumptions: MS-TIDs "are often seen at night", so the peak is at 23 h local (mean solar)
//! time with a von Mises width of about 3 h; the season peaks at the northern winter solstice
//! (day 355, 21 December) with a width of about 60 days, the seasonal swing being half the
//! diurnal one in log C (`r = 0.5`). `a` is fixed so that the median over a year of local times
//! (0.1-h x 1-day grid) is the paper's 50-percentile value 1.6e-5; the maximum is `C_max` =
//! 1e-4 (MS-TID amplitude 1 TECU). Resulting range: 6.1e-6 (summer noon) to 1e-4 (winter
//! 23 h); 10/50/90/99 percentiles 8.3e-6 / 1.6e-5 / 5.0e-5 / 9.1e-5; winter noon 1.7e-5,
//! summer 23 h 4.5e-5. At southern station latitudes the season is shifted by half a year
//! ([`structure_coefficient_at_latitude`]). (GEONET statistics, e.g. Kotake et al. 2006, put
//! night-time MS-TIDs mostly in summer; the winter-night peak is this model's assumption, taken
//! from the paper's description of the ionospheric screen, and is open to revision.)
//!
//! # Accuracy and cost (tests in `stations/tests/ionosphere.rs`, release build)
//! - Ensemble D of the unit screen (36 passes of 15 h): along the flow 0.95-0.96 of
//!   `C_i^2 rho^5/3` at 2-20 km (log slope 1.662), 0.93-0.94 at 150-300 km (saturated);
//!   across it 1.00 / 1.02 / 0.98 at 5 / 20 / 200 km; standard errors 1-4 %. The fitted
//!   spectrum itself is within 0.3 % at 2-20 km and 1 % at 150-600 km, rounded at the corner
//!   (-14 % at `L1`, +4 % at 40 km).
//! - Eq 3-8 pair (2 deg, 45 deg, 60 s, 8.4 GHz, `C_i` = 1.6e-5): the screen gives 0.95 of
//!   eq 3-8; the MS-TID adds about as much again (`sqrt 2 A sin(pi delta / lambda)`).
//! - One station, 15 h, two lines of sight per second sweeping 86 deg of azimuth and zenith
//!   angles 6-63 deg: generate ~220 ms at the paper's 150-m grid (~130 ms at 200 m, ~105 ms at
//!   300 m), 108 000 evaluations ~24 ms; fitting [`IonosphereParams::unit_spectrum`] ~12 ms
//!   (share it). Memory is dominated by the high-band patches (~4 bytes per 150-m cell).
//!
//! # What is random
//! From one `ChaCha8Rng` seeded with the caller's `u64` (one per station and pass), in order:
//! the MS-TID phase, the static VTEC error, and the seed of the Kolmogorov screen.

use std::f64::consts::{FRAC_PI_2, PI};

use hifitime::Epoch;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use thiserror::Error;

use crate::troposphere::{
    PiercePlan, SPEED_OF_LIGHT_M_S, TroposphereError, TroposphereParams, TroposphereScreen,
    TroposphereSpectrum,
};

/// One TEC unit in electrons m^-2.
pub const TECU: f64 = 1e16;
/// The dispersion constant `kappa` (m^3 s^-2) of eqs 3-8 and 4-1.
pub const KAPPA_M3_S2: f64 = 40.3;
/// 50-percentile structure coefficient `C_i` (TECU m^-5/6) at mid-latitudes (section 3.1.3).
pub const C_I_MEDIAN_TECU: f64 = 1.6e-5;
/// Largest `C_i` (TECU m^-5/6) of the model, where the MS-TID amplitude is 1 TECU
/// (section 4.1.1; docs/ARCHITECTURE.md, "Reading the paper").
pub const C_I_MAX_TECU: f64 = 1e-4;
/// MS-TID amplitude (TECU) per unit `C_i / C_I_MAX_TECU`.
pub const MS_TID_AMPLITUDE_AT_MAX_TECU: f64 = 1.0;

/// Local time (h) of the `C_i` peak.
const PEAK_LOCAL_TIME_H: f64 = 23.0;
/// von Mises width (h) of the night-time `C_i` bump.
const WIDTH_LOCAL_TIME_H: f64 = 3.0;
/// Day of year of the `C_i` peak in the northern hemisphere (winter solstice).
const PEAK_DAY_NORTH: f64 = 355.0;
/// von Mises width (days) of the seasonal factor.
const WIDTH_DAYS: f64 = 60.0;
/// Mean tropical year (days), the period of the seasonal factor.
const YEAR_DAYS: f64 = 365.25;
/// Seasonal swing relative to the diurnal one (in log C).
const SEASON_RATIO: f64 = 0.5;
/// Depth `a` of the log-C modulation, fixed so that the median over a year of local times is
/// [`C_I_MEDIAN_TECU`] (0.1-h x 1-day grid; see the tests).
const LOG_DEPTH: f64 = 1.8651;

/// Errors of the ionospheric model.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum IonosphereError {
    /// A parameter that must be finite and positive is not.
    #[error("ionosphere parameter {name} = {value} must be finite and > 0")]
    NotPositive {
        /// Parameter name.
        name: &'static str,
        /// Value given.
        value: f64,
    },
    /// A planned line of sight has a ground zenith angle outside `[0, pi/2]` or non-finite input.
    #[error(
        "planned line of sight {index} at t = {t_s} s: zenith angle {zenith_rad} rad outside [0, pi/2] or non-finite input"
    )]
    BadLineOfSight {
        /// Index in the plan.
        index: usize,
        /// Time (s).
        t_s: f64,
        /// Ground zenith angle (rad).
        zenith_rad: f64,
    },
    /// The screen generator refused (empty plan, too large a region, ...).
    #[error("ionospheric TEC screen")]
    Screen(#[from] TroposphereError),
}

/// Parameters of the ionospheric model (table 4-1, section 4.1.1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IonosphereParams {
    /// Height `H_i` (m) of the TEC screen and the MS-TID (eq 3-8, table 4-1: 300 km).
    pub screen_height_m: f64,
    /// Speed `v_i` (m/s) of the MS-TID and of the frozen screen (table 4-1: 100 m/s), toward
    /// the equator.
    pub speed_m_s: f64,
    /// MS-TID wavelength `lambda` (m), section 4.1.1: 200 km.
    pub tid_wavelength_m: f64,
    /// Grid spacing (m) of the TEC screen, section 4.1.1: 150 m (D is right for separations
    /// >= 4 grid cells; generation cost scales as about 1/dx^2 above a fixed ~80 ms).
    pub grid_spacing_m: f64,
    /// Inner scale `L1` (m), section 4.1.1: 76.8 km; no transition region (saturated beyond).
    pub inner_scale_m: f64,
    /// Standard deviation of the per-pass vertical-TEC error (TECU), table 4-1: 6 TECU.
    pub static_vtec_sigma_tecu: f64,
    /// Height `H_F` (m) of the static mapping `sec Z_F` (eq 3-13, table 4-1: 450 km).
    pub static_height_m: f64,
    /// Earth radius `R_E` (m) of eq 3-9: 6371 km (the mean radius, as in the budget crate).
    pub earth_radius_m: f64,
    /// If set, a constant `C_i` (TECU m^-5/6) replacing [`structure_coefficient`] (e.g. the
    /// paper's 50-percentile 1.6e-5 for the table-3-1 conditions).
    pub fixed_c_i_tecu: Option<f64>,
}

impl Default for IonosphereParams {
    fn default() -> Self {
        Self::paper_default()
    }
}

impl IonosphereParams {
    /// The paper's values (table 4-1, section 4.1.1), `C_i` from local time and season.
    pub fn paper_default() -> Self {
        Self {
            screen_height_m: 300e3,
            speed_m_s: 100.0,
            tid_wavelength_m: 200e3,
            grid_spacing_m: 150.0,
            inner_scale_m: 76.8e3,
            static_vtec_sigma_tecu: 6.0,
            static_height_m: 450e3,
            earth_radius_m: 6_371e3,
            fixed_c_i_tecu: None,
        }
    }

    /// Check every field (finite and positive; `dx <= L1/16`, checked by the screen).
    pub fn validate(&self) -> Result<(), IonosphereError> {
        let positive = [
            ("screen_height_m", self.screen_height_m),
            ("speed_m_s", self.speed_m_s),
            ("tid_wavelength_m", self.tid_wavelength_m),
            ("grid_spacing_m", self.grid_spacing_m),
            ("inner_scale_m", self.inner_scale_m),
            ("static_height_m", self.static_height_m),
            ("earth_radius_m", self.earth_radius_m),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(IonosphereError::NotPositive { name, value });
            }
        }
        if !(self.static_vtec_sigma_tecu.is_finite() && self.static_vtec_sigma_tecu >= 0.0) {
            return Err(IonosphereError::NotPositive {
                name: "static_vtec_sigma_tecu (>= 0)",
                value: self.static_vtec_sigma_tecu,
            });
        }
        if let Some(c) = self.fixed_c_i_tecu
            && !(c.is_finite() && c >= 0.0)
        {
            return Err(IonosphereError::NotPositive {
                name: "fixed_c_i_tecu (>= 0)",
                value: c,
            });
        }
        Ok(())
    }

    /// Structure function of the vertical TEC (TECU^2) at separation `rho_m` for structure
    /// coefficient `c_i_tecu` (TECU m^-5/6): `C_i^2 rho^5/3` up to `L1`, `C_i^2 L1^5/3` beyond.
    pub fn structure_function_tecu2(&self, c_i_tecu: f64, rho_m: f64) -> f64 {
        c_i_tecu * c_i_tecu * rho_m.abs().min(self.inner_scale_m).powf(5.0 / 3.0)
    }

    /// Zenith angle (rad) at the screen height `H_i` of a ray at ground zenith angle `Z_g`
    /// (eq 3-9).
    pub fn screen_zenith_rad(&self, zenith_ground_rad: f64) -> f64 {
        zenith_at_height(zenith_ground_rad, self.screen_height_m, self.earth_radius_m)
    }

    /// Zenith angle (rad) at `H_F` of a ray at ground zenith angle `Z_g` (eq 3-9 at `H_F`, the
    /// `Z_F` of eq 3-13).
    pub fn static_zenith_rad(&self, zenith_ground_rad: f64) -> f64 {
        zenith_at_height(zenith_ground_rad, self.static_height_m, self.earth_radius_m)
    }

    /// Horizontal offset (east, north) in metres of the pierce point at `H_i` from the station
    /// for azimuth `A` and ground zenith angle `Z_g`: `R_E (Z_g - Z_i) (sin A, cos A)`.
    pub fn pierce_offset_m(&self, azimuth_rad: f64, zenith_ground_rad: f64) -> (f64, f64) {
        let d =
            self.earth_radius_m * (zenith_ground_rad - self.screen_zenith_rad(zenith_ground_rad));
        (d * azimuth_rad.sin(), d * azimuth_rad.cos())
    }

    /// Azimuth (rad) toward which the MS-TID and the screen travel at station latitude
    /// `latitude_rad`: from the pole toward the equator (pi, south, in the north; 0 in the
    /// south).
    pub fn travel_azimuth_rad(latitude_rad: f64) -> f64 {
        if latitude_rad >= 0.0 { PI } else { 0.0 }
    }

    /// The screen parameters handed to the generator: unit structure coefficient (the
    /// spectrum is fitted with `C^2 = 1`), `L1 == L2` (no transition), the flow of the MS-TID.
    /// `c_w`, `scale_height_m` and `screen_height_m` are not used by the generator when the
    /// spectrum is given and offsets are planned directly.
    fn screen_params(&self, latitude_rad: f64) -> TroposphereParams {
        TroposphereParams {
            c_w: 1.0,
            scale_height_m: 1.0,
            screen_height_m: self.screen_height_m,
            inner_scale_m: self.inner_scale_m,
            outer_scale_m: self.inner_scale_m,
            wind_speed_m_s: self.speed_m_s,
            wind_toward_azimuth_rad: Self::travel_azimuth_rad(latitude_rad),
            grid_spacing_m: self.grid_spacing_m,
        }
    }

    /// The unit-`C_i` spectrum of the TEC screen (`D = rho^5/3` up to `L1`, flat beyond; m^5/3).
    /// Takes a few ms; fit once and share among stations with
    /// [`IonosphereScreen::generate_with_spectrum`].
    pub fn unit_spectrum(&self) -> TroposphereSpectrum {
        TroposphereSpectrum::fit(1.0, self.inner_scale_m, self.inner_scale_m)
    }
}

/// Eq 3-9: zenith angle (rad) at height `h_m` of a ray leaving the ground at zenith angle
/// `zenith_ground_rad`, `asin(R_E sin Z_g / (R_E + h))`.
pub fn zenith_at_height(zenith_ground_rad: f64, h_m: f64, earth_radius_m: f64) -> f64 {
    (earth_radius_m / (earth_radius_m + h_m) * zenith_ground_rad.sin()).asin()
}

/// Structure coefficient `C_i` (TECU m^-5/6) at local (mean solar) time `local_time_h` (h) and
/// day of year `day_of_year` (1 = 1 January, fractional), northern hemisphere. See the module
/// documentation for the formula and its anchors (median 1.6e-5, maximum 1e-4 at 23 h on day
/// 355).
pub fn structure_coefficient(local_time_h: f64, day_of_year: f64) -> f64 {
    let von_mises = |x: f64, period: f64, width: f64| {
        let kappa = (period / (2.0 * PI * width)).powi(2);
        (kappa * ((2.0 * PI * x / period).cos() - 1.0)).exp()
    };
    let g = von_mises(local_time_h - PEAK_LOCAL_TIME_H, 24.0, WIDTH_LOCAL_TIME_H);
    let s = von_mises(day_of_year - PEAK_DAY_NORTH, YEAR_DAYS, WIDTH_DAYS);
    C_I_MAX_TECU * (-LOG_DEPTH * ((1.0 - g) + SEASON_RATIO * (1.0 - s))).exp()
}

/// [`structure_coefficient`] with the season shifted by half a year at southern latitudes.
pub fn structure_coefficient_at_latitude(
    local_time_h: f64,
    day_of_year: f64,
    latitude_rad: f64,
) -> f64 {
    let shift = if latitude_rad < 0.0 {
        0.5 * YEAR_DAYS
    } else {
        0.0
    };
    structure_coefficient(local_time_h, day_of_year - shift)
}

/// MS-TID amplitude (TECU) for structure coefficient `c_i_tecu` (TECU m^-5/6): `C_i / 1e-4 x
/// 1 TECU` (docs/ARCHITECTURE.md, "Reading the paper").
pub fn ms_tid_amplitude_tecu(c_i_tecu: f64) -> f64 {
    c_i_tecu / C_I_MAX_TECU * MS_TID_AMPLITUDE_AT_MAX_TECU
}

/// Eq 4-1: the ionospheric delay (s) of slant TEC `tec_el_m2` (electrons m^-2) at frequency
/// `frequency_hz`, `-kappa TEC / (c nu^2)` (negative: a phase advance).
pub fn dispersive_delay_s(tec_el_m2: f64, frequency_hz: f64) -> f64 {
    -KAPPA_M3_S2 * tec_el_m2 / (SPEED_OF_LIGHT_M_S * frequency_hz * frequency_hz)
}

/// Eq 3-8: residual phase error (rad) of the dynamic ionosphere after phase referencing,
/// `2 pi kappa C_i sqrt(sec Z_i) / (c nu) (v_i T_swt / 2 + H_i dtheta sec Z_i)^5/6`, with `Z_i`
/// from eq 3-9 for ground zenith angle `zenith_ground_rad`, `C_i` in TECU m^-5/6.
pub fn eq_3_8_phase_rms_rad(
    params: &IonosphereParams,
    c_i_tecu: f64,
    zenith_ground_rad: f64,
    t_swt_s: f64,
    separation_rad: f64,
    frequency_hz: f64,
) -> f64 {
    let sec_zi = 1.0 / params.screen_zenith_rad(zenith_ground_rad).cos();
    let rho = params.speed_m_s * t_swt_s / 2.0 + params.screen_height_m * separation_rad * sec_zi;
    2.0 * PI * KAPPA_M3_S2 * c_i_tecu * TECU * sec_zi.sqrt() / (SPEED_OF_LIGHT_M_S * frequency_hz)
        * rho.powf(5.0 / 6.0)
}

/// Local mean solar time and day of year at a station, from the observation start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalClock {
    /// UTC hours of day at the start.
    utc_hours_at_start: f64,
    /// Day of year (1 = 1 January 00:00 UTC, fractional) at the start.
    day_of_year_at_start: f64,
    /// East longitude (rad).
    longitude_rad: f64,
}

impl LocalClock {
    /// The clock of a station at east longitude `longitude_rad` for an observation starting at
    /// `start` (any hifitime scale; converted to UTC).
    pub fn new(start: Epoch, longitude_rad: f64) -> Self {
        let (y, mo, d, h, mi, s, ns) = start.to_gregorian_utc();
        let hours =
            f64::from(h) + f64::from(mi) / 60.0 + (f64::from(s) + f64::from(ns) * 1e-9) / 3600.0;
        let midnight = Epoch::from_gregorian_utc_at_midnight(y, mo, d);
        let jan1 = Epoch::from_gregorian_utc_at_midnight(y, 1, 1);
        let whole_days = ((midnight - jan1).to_seconds() / 86_400.0).round();
        Self::from_parts(hours, whole_days + 1.0 + hours / 24.0, longitude_rad)
    }

    /// A clock from UTC hours at the start, day of year at the start (1 = 1 January 00:00 UTC)
    /// and east longitude (rad).
    pub fn from_parts(
        utc_hours_at_start: f64,
        day_of_year_at_start: f64,
        longitude_rad: f64,
    ) -> Self {
        Self {
            utc_hours_at_start,
            day_of_year_at_start,
            longitude_rad,
        }
    }

    /// Local mean solar time (h, in `[0, 24)`) at `t_s` seconds after the start: UTC plus east
    /// longitude / 15 deg per hour.
    pub fn local_time_h(&self, t_s: f64) -> f64 {
        (self.utc_hours_at_start + t_s / 3600.0 + self.longitude_rad.to_degrees() / 15.0)
            .rem_euclid(24.0)
    }

    /// Day of year (UTC, fractional) at `t_s` seconds after the start (not wrapped: the
    /// seasonal model is periodic).
    pub fn day_of_year(&self, t_s: f64) -> f64 {
        self.day_of_year_at_start + t_s / 86_400.0
    }
}

/// One ground station's ionosphere for one simulation pass: the Kolmogorov TEC screen and the
/// MS-TID (dynamic) and the static VTEC error.
#[derive(Debug, Clone)]
pub struct IonosphereScreen {
    pass: Pass,
    /// Unit-`C_i` vertical-TEC screen (m^5/6: multiply by `C_i` in TECU m^-5/6 for TECU).
    screen: TroposphereScreen,
}

/// Everything of a station's ionosphere but the screen's values: the parameters, the clock,
/// the MS-TID and the per-pass draws.
#[derive(Debug, Clone)]
struct Pass {
    params: IonosphereParams,
    latitude_rad: f64,
    clock: LocalClock,
    /// Unit vector (east, north) of MS-TID travel.
    tid_e: f64,
    tid_n: f64,
    tid_phase_rad: f64,
    /// Per-pass vertical-TEC error (el m^-2).
    static_vtec_el_m2: f64,
}

impl Pass {
    /// Check the inputs, convert the plan to pierce offsets at `H_i`, and draw the pass (in
    /// order: the MS-TID phase, the static VTEC error, the screen's seed).
    fn draw(
        params: &IonosphereParams,
        plan: &PiercePlan,
        latitude_rad: f64,
        clock: LocalClock,
        seed: u64,
    ) -> Result<(Self, PiercePlan, u64), IonosphereError> {
        use crate::troposphere::plan::Planned;
        params.validate()?;
        if !latitude_rad.is_finite() {
            return Err(IonosphereError::NotPositive {
                name: "latitude_rad (finite)",
                value: latitude_rad,
            });
        }
        let mut offsets = PiercePlan::new();
        offsets.points.reserve_exact(plan.len());
        for (index, &(t_s, p)) in plan.points.iter().enumerate() {
            match p {
                Planned::AzZen {
                    azimuth_rad,
                    zenith_rad,
                } => {
                    if !(t_s.is_finite()
                        && azimuth_rad.is_finite()
                        && (0.0..=FRAC_PI_2).contains(&zenith_rad))
                    {
                        return Err(IonosphereError::BadLineOfSight {
                            index,
                            t_s,
                            zenith_rad,
                        });
                    }
                    let (e, n) = params.pierce_offset_m(azimuth_rad, zenith_rad);
                    offsets.push_offset(t_s, e, n);
                }
                Planned::Offset { east_m, north_m } => offsets.push_offset(t_s, east_m, north_m),
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let tid_phase_rad = 2.0 * PI * rng.random::<f64>();
        let z: f64 = StandardNormal.sample(&mut rng);
        let static_vtec_el_m2 = z * params.static_vtec_sigma_tecu * TECU;
        let screen_seed: u64 = rng.random();
        let az = IonosphereParams::travel_azimuth_rad(latitude_rad);
        let pass = Self {
            params: *params,
            latitude_rad,
            clock,
            tid_e: az.sin(),
            tid_n: az.cos(),
            tid_phase_rad,
            static_vtec_el_m2,
        };
        Ok((pass, offsets, screen_seed))
    }

    fn c_i_tecu(&self, t_s: f64) -> f64 {
        self.params.fixed_c_i_tecu.unwrap_or_else(|| {
            structure_coefficient_at_latitude(
                self.clock.local_time_h(t_s),
                self.clock.day_of_year(t_s),
                self.latitude_rad,
            )
        })
    }

    /// [`IonosphereScreen::dynamic_tec`] with the unit screen's zenith path at the pierce
    /// offset (east, north) given by `zenith_path`.
    fn dynamic_tec(
        &self,
        t_s: f64,
        azimuth_rad: f64,
        zenith_ground_rad: f64,
        zenith_path: impl Fn(f64, f64) -> f64,
    ) -> f64 {
        let c_i = self.c_i_tecu(t_s);
        let tid = ms_tid_amplitude_tecu(c_i);
        self.slant(t_s, azimuth_rad, zenith_ground_rad, |e, n| {
            let along = e * self.tid_e + n * self.tid_n;
            let arg = 2.0 * PI * (along - self.params.speed_m_s * t_s)
                / self.params.tid_wavelength_m
                + self.tid_phase_rad;
            TECU * (c_i * zenith_path(e, n) + tid * arg.sin())
        })
    }

    fn static_tec(&self, zenith_ground_rad: f64) -> f64 {
        if !(0.0..=FRAC_PI_2).contains(&zenith_ground_rad) {
            return f64::NAN;
        }
        self.static_vtec_el_m2 / self.params.static_zenith_rad(zenith_ground_rad).cos()
    }

    fn slant(
        &self,
        t_s: f64,
        azimuth_rad: f64,
        zenith_ground_rad: f64,
        vertical: impl Fn(f64, f64) -> f64,
    ) -> f64 {
        if !(t_s.is_finite()
            && azimuth_rad.is_finite()
            && (0.0..=FRAC_PI_2).contains(&zenith_ground_rad))
        {
            return f64::NAN;
        }
        let zi = self.params.screen_zenith_rad(zenith_ground_rad);
        let d = self.params.earth_radius_m * (zenith_ground_rad - zi);
        let (e, n) = (d * azimuth_rad.sin(), d * azimuth_rad.cos());
        vertical(e, n) / zi.cos().sqrt()
    }
}

/// The dynamic and static slant TEC (el m^-2) of one planned line of sight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedTec {
    /// [`IonosphereScreen::dynamic_tec`].
    pub dynamic_el_m2: f64,
    /// [`IonosphereScreen::static_tec`].
    pub static_el_m2: f64,
}

impl IonosphereScreen {
    /// Generate the station's ionosphere for the lines of sight of `plan` (times in s since
    /// the start with azimuth and *ground* zenith angle, e.g. the plan built for the
    /// troposphere; pierce offsets in the plan are taken as offsets at `H_i`). `latitude_rad`
    /// sets the travel direction and the season; `clock` gives local time and day of year.
    pub fn generate(
        params: &IonosphereParams,
        plan: &PiercePlan,
        latitude_rad: f64,
        clock: LocalClock,
        seed: u64,
    ) -> Result<Self, IonosphereError> {
        params.validate()?;
        Self::generate_with_spectrum(
            params,
            &params.unit_spectrum(),
            plan,
            latitude_rad,
            clock,
            seed,
        )
    }

    /// As [`Self::generate`] with a spectrum from [`IonosphereParams::unit_spectrum`] of the
    /// same `params` (the caller's responsibility), to fit it once for all stations.
    pub fn generate_with_spectrum(
        params: &IonosphereParams,
        spectrum: &TroposphereSpectrum,
        plan: &PiercePlan,
        latitude_rad: f64,
        clock: LocalClock,
        seed: u64,
    ) -> Result<Self, IonosphereError> {
        let (pass, offsets, screen_seed) = Pass::draw(params, plan, latitude_rad, clock, seed)?;
        let screen = TroposphereScreen::generate_with_spectrum(
            &params.screen_params(latitude_rad),
            spectrum,
            &offsets,
            screen_seed,
        )?;
        Ok(Self { pass, screen })
    }

    /// The dynamic and static slant TEC of every point of `plan`, in plan order: bit for bit
    /// [`Self::dynamic_tec`] and [`Self::static_tec`] of the ionosphere
    /// [`Self::generate_with_spectrum`] makes with the same arguments, at each planned line of
    /// sight (NaN for a planned offset, which has no zenith angle), without keeping the
    /// screen ([`TroposphereScreen::zenith_paths_at_plan`]: a fraction of its memory and time).
    pub fn tec_at_plan(
        params: &IonosphereParams,
        spectrum: &TroposphereSpectrum,
        plan: &PiercePlan,
        latitude_rad: f64,
        clock: LocalClock,
        seed: u64,
    ) -> Result<Vec<PlannedTec>, IonosphereError> {
        use crate::troposphere::plan::Planned;
        let (pass, offsets, screen_seed) = Pass::draw(params, plan, latitude_rad, clock, seed)?;
        let paths = TroposphereScreen::zenith_paths_at_plan(
            &params.screen_params(latitude_rad),
            spectrum,
            &offsets,
            screen_seed,
        )?;
        Ok(plan
            .points
            .iter()
            .zip(paths)
            .map(|(&(t_s, p), path)| match p {
                Planned::AzZen {
                    azimuth_rad,
                    zenith_rad,
                } => PlannedTec {
                    dynamic_el_m2: pass.dynamic_tec(t_s, azimuth_rad, zenith_rad, |_, _| path),
                    static_el_m2: pass.static_tec(zenith_rad),
                },
                Planned::Offset { .. } => PlannedTec {
                    dynamic_el_m2: f64::NAN,
                    static_el_m2: f64::NAN,
                },
            })
            .collect())
    }

    /// The parameters.
    pub fn params(&self) -> &IonosphereParams {
        &self.pass.params
    }

    /// The station's local clock.
    pub fn clock(&self) -> &LocalClock {
        &self.pass.clock
    }

    /// Structure coefficient `C_i` (TECU m^-5/6) at `t_s` s after the start: the fixed value
    /// if set, else [`structure_coefficient_at_latitude`] at the station's local time.
    pub fn c_i_tecu(&self, t_s: f64) -> f64 {
        self.pass.c_i_tecu(t_s)
    }

    /// MS-TID amplitude (TECU) at `t_s`: `C_i(t) / 1e-4 x 1 TECU`.
    pub fn ms_tid_amplitude_tecu(&self, t_s: f64) -> f64 {
        ms_tid_amplitude_tecu(self.c_i_tecu(t_s))
    }

    /// The per-pass MS-TID phase (rad).
    pub fn ms_tid_phase_rad(&self) -> f64 {
        self.pass.tid_phase_rad
    }

    /// Vertical TEC (el m^-2) of the Kolmogorov screen at pierce offset (east, north) metres
    /// from the station at `t_s`.
    pub fn turbulence_vtec_at(&self, t_s: f64, east_m: f64, north_m: f64) -> f64 {
        self.c_i_tecu(t_s) * TECU * self.screen.zenith_path_m(t_s, east_m, north_m)
    }

    /// Vertical TEC (el m^-2) of the MS-TID at pierce offset (east, north) at `t_s`.
    pub fn ms_tid_vtec_at(&self, t_s: f64, east_m: f64, north_m: f64) -> f64 {
        let p = &self.pass;
        let along = east_m * p.tid_e + north_m * p.tid_n;
        let arg = 2.0 * PI * (along - p.params.speed_m_s * t_s) / p.params.tid_wavelength_m
            + p.tid_phase_rad;
        self.ms_tid_amplitude_tecu(t_s) * TECU * arg.sin()
    }

    /// Slant dynamic TEC (el m^-2) of the Kolmogorov screen alone.
    pub fn turbulence_tec(&self, t_s: f64, azimuth_rad: f64, zenith_ground_rad: f64) -> f64 {
        self.pass
            .slant(t_s, azimuth_rad, zenith_ground_rad, |e, n| {
                self.turbulence_vtec_at(t_s, e, n)
            })
    }

    /// Slant dynamic TEC (el m^-2) of the MS-TID alone.
    pub fn ms_tid_tec(&self, t_s: f64, azimuth_rad: f64, zenith_ground_rad: f64) -> f64 {
        self.pass
            .slant(t_s, azimuth_rad, zenith_ground_rad, |e, n| {
                self.ms_tid_vtec_at(t_s, e, n)
            })
    }

    /// Slant dynamic TEC (el m^-2) of a line of sight at azimuth and ground zenith angle (rad)
    /// at `t_s`: (screen + MS-TID) at the pierce point at `H_i` times `sqrt(sec Z_i)`. NaN for a
    /// zenith angle outside `[0, pi/2]` or non-finite input.
    pub fn dynamic_tec(&self, t_s: f64, azimuth_rad: f64, zenith_ground_rad: f64) -> f64 {
        self.pass
            .dynamic_tec(t_s, azimuth_rad, zenith_ground_rad, |e, n| {
                self.screen.zenith_path_m(t_s, e, n)
            })
    }

    /// Static slant TEC error (el m^-2) at ground zenith angle `Z_g`: the per-pass VTEC error
    /// times `sec Z_F` at `H_F` (eq 3-13 geometry).
    pub fn static_tec(&self, zenith_ground_rad: f64) -> f64 {
        self.pass.static_tec(zenith_ground_rad)
    }

    /// The per-pass vertical-TEC error (el m^-2).
    pub fn static_vtec_el_m2(&self) -> f64 {
        self.pass.static_vtec_el_m2
    }

    /// Total slant TEC error (el m^-2): [`Self::dynamic_tec`] + [`Self::static_tec`].
    pub fn total_tec(&self, t_s: f64, azimuth_rad: f64, zenith_ground_rad: f64) -> f64 {
        self.dynamic_tec(t_s, azimuth_rad, zenith_ground_rad) + self.static_tec(zenith_ground_rad)
    }

    /// True if the pierce point of this line of sight lies in the planned region of the screen.
    pub fn covers(&self, t_s: f64, azimuth_rad: f64, zenith_ground_rad: f64) -> bool {
        if !(0.0..=FRAC_PI_2).contains(&zenith_ground_rad) {
            return false;
        }
        let (e, n) = self
            .pass
            .params
            .pierce_offset_m(azimuth_rad, zenith_ground_rad);
        self.screen.covers(t_s, e, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plan-only evaluation gives the generated ionosphere's dynamic and static TEC at the
    /// planned lines of sight bit for bit (`C_i` varying with local time).
    #[test]
    fn tec_at_plan_matches_the_generated_ionosphere() {
        let p = IonosphereParams::paper_default();
        let spectrum = p.unit_spectrum();
        let clock = LocalClock::from_parts(20.0, 355.8, -1.8);
        let lat = 0.6;
        let mut plan = PiercePlan::new();
        for i in 0..7200 {
            let t = i as f64;
            plan.push_line_of_sight(t, 1.0 + 2e-4 * t, 0.9 - 5e-5 * t);
            plan.push_line_of_sight(t, 1.04 + 2e-4 * t, 0.93 - 5e-5 * t);
        }
        let full = IonosphereScreen::generate_with_spectrum(&p, &spectrum, &plan, lat, clock, 3)
            .expect("generate");
        let got = IonosphereScreen::tec_at_plan(&p, &spectrum, &plan, lat, clock, 3).expect("plan");
        assert_eq!(got.len(), plan.len());
        for (&(t, pt), g) in plan.points.iter().zip(&got) {
            let crate::troposphere::plan::Planned::AzZen {
                azimuth_rad,
                zenith_rad,
            } = pt
            else {
                unreachable!("lines of sight only")
            };
            let dynamic = full.dynamic_tec(t, azimuth_rad, zenith_rad);
            assert_eq!(g.dynamic_el_m2.to_bits(), dynamic.to_bits(), "t = {t}");
            assert_eq!(
                g.static_el_m2.to_bits(),
                full.static_tec(zenith_rad).to_bits()
            );
        }
    }
}
