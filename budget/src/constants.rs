//! Physical constants and unit conversions (SI).

/// Speed of light in vacuum, m/s (the value of `recordings::SPEED_OF_LIGHT_M_S`; the budget
/// does not depend on the stream contract).
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;
/// Boltzmann's constant, J/K (eq 3-17).
pub const BOLTZMANN: f64 = 1.380_649e-23;
/// Ionospheric constant kappa of eqs 3-8 and 3-13, m^3 s^-2.
pub const KAPPA: f64 = 40.3;
/// One TEC unit in electrons m^-2 (section 3.1.3: 1 TECU = 1e16 el m^-2).
pub const TECU: f64 = 1e16;
/// One jansky in W m^-2 Hz^-1.
pub const JANSKY: f64 = 1e-26;
/// One degree in radians.
pub const DEG: f64 = std::f64::consts::PI / 180.0;
/// One milliarcsecond in radians.
pub const MAS: f64 = std::f64::consts::PI / (180.0 * 3600.0 * 1000.0);
/// Earth radius R_E of eq 3-9, m. The paper gives no value; this is the mean
/// radius (6371 km). With it, eq 3-9 gives Z_i = 42.48 deg at 300 km and
/// Z_F = 41.33 deg at 450 km for Z_g = 45 deg (the paper quotes 43 and 41).
pub const EARTH_RADIUS: f64 = 6_371e3;
/// Conversion from the dimensionless C_w of eq 3-7 to C_n of eq 3-5, m^-1/3.
pub const C_W_TO_C_N: f64 = 1e-7;
