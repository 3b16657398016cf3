//! Niell (1996) mapping functions (NMF) for the tropospheric delay.
//!
//! A. E. Niell, "Global mapping functions for the atmosphere delay at radio wavelengths",
//! JGR 101(B2), 3227-3246, 1996, tables 3 and 4 (the same coefficients as RTKLIB's `nmf()`).
//! Marini/Herring continued fraction normalised to
//! 1 at zenith; coefficients interpolated linearly in |latitude| between the 15-degree nodes and
//! held constant below 15 and above 75 degrees.

/// Latitude nodes of the coefficient tables (degrees).
const LATITUDE_NODES_DEG: [f64; 5] = [15.0, 30.0, 45.0, 60.0, 75.0];

/// Wet coefficients a_w, b_w, c_w at the latitude nodes (Niell 1996 table 4).
const WET: [[f64; 5]; 3] = [
    [
        5.8021897e-4,
        5.6794847e-4,
        5.8118019e-4,
        5.9727542e-4,
        6.1641693e-4,
    ],
    [
        1.4275268e-3,
        1.5138625e-3,
        1.4572752e-3,
        1.5007428e-3,
        1.7599082e-3,
    ],
    [
        4.3472961e-2,
        4.6729510e-2,
        4.3908931e-2,
        4.4626982e-2,
        5.4736038e-2,
    ],
];

/// Hydrostatic average coefficients a, b, c (Niell 1996 table 3).
const HYD_AVG: [[f64; 5]; 3] = [
    [
        1.2769934e-3,
        1.2683230e-3,
        1.2465397e-3,
        1.2196049e-3,
        1.2045996e-3,
    ],
    [
        2.9153695e-3,
        2.9152299e-3,
        2.9288445e-3,
        2.9022565e-3,
        2.9024912e-3,
    ],
    [
        62.610505e-3,
        62.837393e-3,
        63.721774e-3,
        63.824265e-3,
        64.258455e-3,
    ],
];

/// Hydrostatic seasonal amplitudes of a, b, c (Niell 1996 table 3).
const HYD_AMP: [[f64; 5]; 3] = [
    [0.0, 1.2709626e-5, 2.6523662e-5, 3.4000452e-5, 4.1202191e-5],
    [0.0, 2.1414979e-5, 3.0160779e-5, 7.2562722e-5, 11.723375e-5],
    [0.0, 9.0128400e-5, 4.3497037e-5, 84.795348e-5, 170.37206e-5],
];

/// Height-correction coefficients a_ht, b_ht, c_ht (Niell 1996 eq. 6).
const HEIGHT: [f64; 3] = [2.53e-5, 5.49e-3, 1.14e-3];

/// Marini continued fraction normalised to 1 at zenith:
/// m = [1 + a/(1 + b/(1 + c))] / [sin e + a/(sin e + b/(sin e + c))].
#[must_use]
pub fn marini(elevation_rad: f64, a: f64, b: f64, c: f64) -> f64 {
    let s = elevation_rad.sin();
    (1.0 + a / (1.0 + b / (1.0 + c))) / (s + a / (s + b / (s + c)))
}

fn interpolate(table: &[f64; 5], abs_latitude_deg: f64) -> f64 {
    let x = abs_latitude_deg.clamp(LATITUDE_NODES_DEG[0], LATITUDE_NODES_DEG[4]);
    let i = (((x - 15.0) / 15.0).floor() as usize).min(3);
    let f = (x - LATITUDE_NODES_DEG[i]) / 15.0;
    table[i] + (table[i + 1] - table[i]) * f
}

/// Niell wet mapping function m_w(elevation, latitude) (latitude sign ignored).
#[must_use]
pub fn wet_mapping(elevation_rad: f64, latitude_rad: f64) -> f64 {
    let lat = latitude_rad.to_degrees().abs();
    marini(
        elevation_rad,
        interpolate(&WET[0], lat),
        interpolate(&WET[1], lat),
        interpolate(&WET[2], lat),
    )
}

/// Niell hydrostatic mapping function m_h(elevation, latitude, height, day of year), with the
/// seasonal term p_avg - p_amp cos(2 pi (DOY - 28)/365.25) (half a year added in the southern
/// hemisphere) and the height correction [1/sin e - m(e; a_ht, b_ht, c_ht)] H_km.
#[must_use]
pub fn hydrostatic_mapping(
    elevation_rad: f64,
    latitude_rad: f64,
    height_m: f64,
    day_of_year: f64,
) -> f64 {
    let lat = latitude_rad.to_degrees().abs();
    let mut phase = (day_of_year - 28.0) / 365.25;
    if latitude_rad < 0.0 {
        phase += 0.5;
    }
    let season = (2.0 * std::f64::consts::PI * phase).cos();
    let coef = |k: usize| interpolate(&HYD_AVG[k], lat) - interpolate(&HYD_AMP[k], lat) * season;
    let m = marini(elevation_rad, coef(0), coef(1), coef(2));
    let dm = 1.0 / elevation_rad.sin() - marini(elevation_rad, HEIGHT[0], HEIGHT[1], HEIGHT[2]);
    m + dm * height_m * 1e-3
}
