//! The equations of section 3, one function each, in SI units.
//!
//! Every function returns an RMS phase in **radians**, including the paper's
//! approximations, whose printed forms are in degrees (they are converted here
//! so that a full equation and its approximation can be compared directly).
//! Angles are in radians, lengths in metres, times in seconds, frequencies in
//! hertz, electron columns in electrons m^-2, flux densities in W m^-2 Hz^-1
//! for [`eq_3_17_thermal`] and in Jy where a function name says `jy`.
//!
//! All functions are for **one terrestrial line of sight**, i.e. for a space
//! baseline (section 3 is written for a space baseline). How a ground baseline
//! combines two lines of sight is decided in [`crate::compute`].

use crate::constants::{BOLTZMANN, DEG, JANSKY, KAPPA, MAS, SPEED_OF_LIGHT_M_S, TECU};

/// `sec x`.
fn sec(x: f64) -> f64 {
    1.0 / x.cos()
}

/// Eq 3-5: residual phase due to the dynamic troposphere for a space baseline,
///
/// `sigma = 2 pi nu C_n sqrt(1.4 H_s) sqrt(sec Z_g) / c * (v_w T_swt / 2 + H_w dtheta sec Z_g)^(5/6)`.
///
/// `c_n` is the zenith structure coefficient C_n in m^-1/3 (`C_w x 1e-7`),
/// `h_s` the water-vapour scale height, `h_w` the screen height, `v_w` the
/// screen speed, `t_swt` the switching cycle time, `dtheta` the separation
/// angle and `z_g` the zenith angle at the ground.
#[allow(clippy::too_many_arguments)] // symbol for symbol as in the paper
pub fn eq_3_5_dynamic_troposphere(
    nu: f64,
    c_n: f64,
    h_s: f64,
    h_w: f64,
    v_w: f64,
    t_swt: f64,
    dtheta: f64,
    z_g: f64,
) -> f64 {
    2.0 * std::f64::consts::PI * nu * c_n * (1.4 * h_s).sqrt() * sec(z_g).sqrt()
        / SPEED_OF_LIGHT_M_S
        * (v_w * t_swt / 2.0 + h_w * dtheta * sec(z_g)).powf(5.0 / 6.0)
}

/// Eq 3-7: the paper's approximation of eq 3-5 for `H_s = H_w = 1 km`,
/// `v_w = 10 m/s`,
///
/// ```text
/// sigma [deg] = 27 C_w (nu/43 GHz) (sec Z_g / sec 45)^(1/2)
/// [ (T_swt/60 s) + 0.16 (sec Z_g / sec 45) (dtheta / 2 deg) ]^(5/6)
/// ```
///
/// returned in radians. `c_w` is the dimensionless C_w (1, 2, 4 for good,
/// typical, poor).
pub fn eq_3_7_dynamic_troposphere_approx(
    nu: f64,
    c_w: f64,
    t_swt: f64,
    dtheta: f64,
    z_g: f64,
) -> f64 {
    let s = sec(z_g) / sec(45.0 * DEG);
    let deg = 27.0
        * c_w
        * (nu / 43e9)
        * s.sqrt()
        * (t_swt / 60.0 + 0.16 * s * (dtheta / (2.0 * DEG))).powf(5.0 / 6.0);
    deg * DEG
}

/// Eq 3-9: zenith angle `Z = arcsin(R_E / (R_E + H) sin Z_g)` of the ray at
/// height `h` above a spherical Earth of radius `r_e`.
pub fn eq_3_9_zenith_angle_at_height(z_g: f64, h: f64, r_e: f64) -> f64 {
    (r_e / (r_e + h) * z_g.sin()).asin()
}

/// Eq 3-8 (with eq 3-9 for `Z_i`): residual phase due to the dynamic
/// ionosphere for a space baseline,
///
/// `sigma = 2 pi kappa C_i sqrt(sec Z_i) / (c nu) * (v_i T_swt / 2 + H_i dtheta sec Z_i)^(5/6)`.
///
/// `c_i` is the zenith TEC structure coefficient in electrons m^-2 m^-5/6
/// (1.6e-5 TECU m^-5/6 = 1.6e11), `kappa` = 40.3 m^3 s^-2.
#[allow(clippy::too_many_arguments)] // symbol for symbol as in the paper
pub fn eq_3_8_dynamic_ionosphere(
    nu: f64,
    c_i: f64,
    v_i: f64,
    h_i: f64,
    t_swt: f64,
    dtheta: f64,
    z_g: f64,
    r_e: f64,
) -> f64 {
    let z_i = eq_3_9_zenith_angle_at_height(z_g, h_i, r_e);
    2.0 * std::f64::consts::PI * KAPPA * c_i * sec(z_i).sqrt() / (SPEED_OF_LIGHT_M_S * nu)
        * (v_i * t_swt / 2.0 + h_i * dtheta * sec(z_i)).powf(5.0 / 6.0)
}

/// Eq 3-10: the paper's approximation of eq 3-8 for the 50-percentile
/// condition (`C_i = 1.6e-5 TECU m^-5/6`, `v_i = 100 m/s`, `H_i = 300 km`),
///
/// ```text
/// sigma [deg] = 0.46 (sec Z_i / sec 43)^(1/2) (nu/43 GHz)^-1
/// [ 0.21 (T_swt/60 s) + (sec Z_i / sec 43) (dtheta / 2 deg) ]^(5/6)
/// ```
///
/// returned in radians and scaled linearly by `C_i / 1.6e-5 TECU m^-5/6`
/// (eq 3-8 is linear in C_i; the printed form is at the 50-percentile value).
/// `z_i` is the zenith angle at `H_i` (eq 3-9).
///
/// Discrepancy: at the paper's conditions this is 0.75x eq 3-8 (2.7 deg
/// against 3.6 deg at 8.4 GHz); table 3-1 (4 deg) follows eq 3-8, not eq 3-10.
pub fn eq_3_10_dynamic_ionosphere_approx(
    nu: f64,
    c_i: f64,
    t_swt: f64,
    dtheta: f64,
    z_i: f64,
) -> f64 {
    let s = sec(z_i) / sec(43.0 * DEG);
    let scale = c_i / (1.6e-5 * TECU);
    let deg = 0.46
        * scale
        * s.sqrt()
        * (nu / 43e9).recip()
        * (0.21 * (t_swt / 60.0) + s * (dtheta / (2.0 * DEG))).powf(5.0 / 6.0);
    deg * DEG
}

/// Eq 3-11: residual phase due to a tropospheric zenith excess-path error
/// `delta_l_z` for a space baseline,
///
/// `sigma = 2 pi nu Delta l_z Delta Z_g sec Z_g tan Z_g / c`,
///
/// with `delta_z_g` the difference of zenith angles of target and calibrator
/// (the paper takes `Delta Z_g ~ dtheta`).
pub fn eq_3_11_static_troposphere(nu: f64, delta_l_z: f64, delta_z_g: f64, z_g: f64) -> f64 {
    2.0 * std::f64::consts::PI * nu * delta_l_z * delta_z_g * sec(z_g) * z_g.tan()
        / SPEED_OF_LIGHT_M_S
}

/// Eq 3-12: the paper's approximation of eq 3-11,
///
/// ```text
/// sigma [deg] = 76 (nu/43 GHz) (Delta l_z / 3 cm) (dtheta / 2 deg)
/// (cos Z_g / cos 45)^-1 (tan Z_g / tan 45)
/// ```
///
/// returned in radians.
pub fn eq_3_12_static_troposphere_approx(nu: f64, delta_l_z: f64, dtheta: f64, z_g: f64) -> f64 {
    let deg = 76.0
        * (nu / 43e9)
        * (delta_l_z / 0.03)
        * (dtheta / (2.0 * DEG))
        * ((45.0 * DEG).cos() / z_g.cos())
        * (z_g.tan() / (45.0 * DEG).tan());
    deg * DEG
}

/// Eq 3-13: residual phase due to a VTEC error `delta_i_v` (electrons m^-2)
/// for a space baseline,
///
/// `sigma = 2 pi kappa Delta I_v Delta Z_F sec Z_F tan Z_F / (c nu)`,
///
/// with `z_f` the zenith angle at the height of the electron-density peak
/// (eq 3-9 with H = 450 km) and `delta_z_f` the target-calibrator difference
/// of that zenith angle (the paper takes `Delta Z_F ~ dtheta`).
pub fn eq_3_13_static_ionosphere(nu: f64, delta_i_v: f64, delta_z_f: f64, z_f: f64) -> f64 {
    2.0 * std::f64::consts::PI * KAPPA * delta_i_v * delta_z_f * sec(z_f) * z_f.tan()
        / (SPEED_OF_LIGHT_M_S * nu)
}

/// Eq 3-14: the paper's approximation of eq 3-13,
///
/// ```text
/// sigma [deg] = 2.7 (nu/43 GHz)^-1 (Delta I_v / 6 TECU) (dtheta / 2 deg)
/// (cos Z_F / cos 41)^-1 (tan Z_F / tan 41)
/// ```
///
/// returned in radians. It agrees with eq 3-13 to 0.6 %; table 3-1
/// (25/9/5 deg) is about 1.8x both.
pub fn eq_3_14_static_ionosphere_approx(nu: f64, delta_i_v: f64, dtheta: f64, z_f: f64) -> f64 {
    let deg = 2.7
        * (nu / 43e9).recip()
        * (delta_i_v / (6.0 * TECU))
        * (dtheta / (2.0 * DEG))
        * ((41.0 * DEG).cos() / z_f.cos())
        * (z_f.tan() / (41.0 * DEG).tan());
    deg * DEG
}

/// Eq 3-15: residual phase due to baseline errors for a space baseline,
///
/// `sigma = sqrt(2) pi nu dtheta / c * sqrt(Delta P_TRT^2 + Delta P_SRT^2 + B^2 Delta Theta^2)`,
///
/// with the station position error `delta_p_trt`, the orbit-determination
/// error `delta_p_srt`, the projected baseline length `b` and the EOP error
/// `delta_theta_eop` (radians).
pub fn eq_3_15_baseline(
    nu: f64,
    dtheta: f64,
    delta_p_trt: f64,
    delta_p_srt: f64,
    b: f64,
    delta_theta_eop: f64,
) -> f64 {
    std::f64::consts::SQRT_2 * std::f64::consts::PI * nu * dtheta / SPEED_OF_LIGHT_M_S
        * (delta_p_trt.powi(2) + delta_p_srt.powi(2) + (b * delta_theta_eop).powi(2)).sqrt()
}

/// Eq 3-16: the paper's approximation of eq 3-15,
///
/// ```text
/// sigma [deg] = 13 (nu/43 GHz) (dtheta / 2 deg) [ (Delta P_TRT / 1 cm)^2
/// + (Delta P_SRT / 1 cm)^2 + 5.9 (B / 25000 km)^2 (Delta Theta / 0.2 mas)^2 ]^(1/2)
/// ```
///
/// returned in radians. The constant 13 is eq 3-15's 12.745 rounded up (+2.0 %).
pub fn eq_3_16_baseline_approx(
    nu: f64,
    dtheta: f64,
    delta_p_trt: f64,
    delta_p_srt: f64,
    b: f64,
    delta_theta_eop: f64,
) -> f64 {
    let deg = 13.0
        * (nu / 43e9)
        * (dtheta / (2.0 * DEG))
        * ((delta_p_trt / 0.01).powi(2)
            + (delta_p_srt / 0.01).powi(2)
            + 5.9 * (b / 25_000e3).powi(2) * (delta_theta_eop / (0.2 * MAS)).powi(2))
        .sqrt();
    deg * DEG
}

/// Eq 3-19: residual phase due to a calibrator position error `delta_s_c`
/// (radians), `sigma = sqrt(2) pi nu dtheta B Delta s^c / c`.
pub fn eq_3_19_calibrator_position(nu: f64, dtheta: f64, b: f64, delta_s_c: f64) -> f64 {
    std::f64::consts::SQRT_2 * std::f64::consts::PI * nu * dtheta * b * delta_s_c
        / SPEED_OF_LIGHT_M_S
}

/// Eq 3-20: the paper's approximation of eq 3-19,
///
/// `sigma [deg] = 46 (nu/43 GHz) (dtheta / 2 deg) (B / 25000 km) (Delta s^c / 0.3 mas)`,
///
/// returned in radians.
pub fn eq_3_20_calibrator_position_approx(nu: f64, dtheta: f64, b: f64, delta_s_c: f64) -> f64 {
    let deg =
        46.0 * (nu / 43e9) * (dtheta / (2.0 * DEG)) * (b / 25_000e3) * (delta_s_c / (0.3 * MAS));
    deg * DEG
}

/// `SEFD = 2 k T_sys / A_e`, in Jy, for a system temperature in K and an
/// effective aperture in m^2 (the identity used to go from eq 3-17 to 3-18).
pub fn sefd_jy(t_sys: f64, a_e: f64) -> f64 {
    2.0 * BOLTZMANN * t_sys / a_e / JANSKY
}

/// Eq 3-17: thermal phase noise of phase referencing on one baseline,
///
/// `sigma = sqrt(2) k T_sys / (eta A_e sqrt(dnu)) * sqrt(1/(S_t^2 T_t) + 1/(2 S_c^2 T_c))`,
///
/// where `t_sys` (K) and `a_e` (m^2) are the geometric means over the two
/// telescopes, flux densities `s_t`, `s_c` are in W m^-2 Hz^-1 and the
/// scan lengths `t_t`, `t_c` in s.
#[allow(clippy::too_many_arguments)] // symbol for symbol as in the paper
pub fn eq_3_17_thermal(
    eta: f64,
    dnu: f64,
    t_sys: f64,
    a_e: f64,
    s_t: f64,
    t_t: f64,
    s_c: f64,
    t_c: f64,
) -> f64 {
    std::f64::consts::SQRT_2 * BOLTZMANN * t_sys / (eta * a_e * dnu.sqrt())
        * (1.0 / (s_t * s_t * t_t) + 1.0 / (2.0 * s_c * s_c * t_c)).sqrt()
}

/// Eq 3-17 written with the geometric-mean SEFD (`sqrt(2) k T/A_e = SEFD/sqrt(2)`),
/// split into its target part and its calibrator part, both in radians:
/// returns `(target, calibrator)`, and eq 3-17 is `hypot(target, calibrator)`.
///
/// `target = SEFD / (sqrt(2) eta S_t sqrt(dnu T_t)) = 1 / SNR_t` and
/// `calibrator = SEFD / (2 eta S_c sqrt(dnu T_c)) = 1 / (sqrt(2) SNR_c)`, with
/// the single-scan SNR of [`single_scan_snr`]: the calibrator noise is that
/// of one scan divided by sqrt(2) because two neighbouring scans are
/// interpolated.
pub fn eq_3_17_thermal_parts_jy(
    eta: f64,
    dnu: f64,
    sefd_mean_jy: f64,
    s_t_jy: f64,
    t_t: f64,
    s_c_jy: f64,
    t_c: f64,
) -> (f64, f64) {
    let k = sefd_mean_jy / (std::f64::consts::SQRT_2 * eta * dnu.sqrt());
    (k / (s_t_jy * t_t.sqrt()), k / (s_c_jy * (2.0 * t_c).sqrt()))
}

/// Eq 3-18: the paper's approximation of eq 3-17 for two-bit sampling,
///
/// ```text
/// sigma = 1.6e-5 (dnu / 256 MHz)^(-1/2) [ (T_t / 10 s)^-1 (SEFD/S_t)^2
/// + (2 T_c / 10 s)^-1 (SEFD/S_c)^2 ]^(1/2)
/// ```
///
/// returned in **radians**. Discrepancy: the paper labels eq 3-18 `[deg]`,
/// but its coefficient is radians: eq 3-17 gives
/// `1 / (sqrt(2) eta sqrt(256 MHz x 10 s)) = 1.64e-5 / (eta/0.85)` rad
/// (1.59e-5 rad for eta = 0.88). Read as degrees it would be 57x too small.
pub fn eq_3_18_thermal_approx(
    dnu: f64,
    sefd_mean_jy: f64,
    s_t_jy: f64,
    t_t: f64,
    s_c_jy: f64,
    t_c: f64,
) -> f64 {
    1.6e-5
        * (dnu / 256e6).powf(-0.5)
        * ((t_t / 10.0).recip() * (sefd_mean_jy / s_t_jy).powi(2)
            + (2.0 * t_c / 10.0).recip() * (sefd_mean_jy / s_c_jy).powi(2))
        .sqrt()
}

/// Signal-to-noise ratio of one scan (section 4.3),
/// `SNR = eta (S / SEFD) sqrt(2 dnu T)`: 8.6 for S/SEFD = 1e-4, 256 MHz,
/// eta = 0.85 and T = 20 s.
pub fn single_scan_snr(eta: f64, s_over_sefd: f64, dnu: f64, t: f64) -> f64 {
    eta * s_over_sefd * (2.0 * dnu * t).sqrt()
}

/// Expected coherence of a visibility with Gaussian phase noise of RMS
/// `sigma` radians, `exp(-sigma^2 / 2)` (section 4.2.1; 0.61 at 1 rad).
pub fn coherence(sigma: f64) -> f64 {
    (-sigma * sigma / 2.0).exp()
}
