//! Niell (1996) mapping functions against check values computed from Niell's tables 3 and 4
//! (JGR 101(B2), 3227-3246), the coefficients RTKLIB's `nmf()` uses.

use stations::niell::{hydrostatic_mapping, wet_mapping};

#[test]
fn niell_check_values() {
    // (latitude deg, height m, DOY, elevation deg, m_h, m_w), README §2 "Check values".
    let cases = [
        (45.0, 0.0, 28.0, 90.0, 1.000000, 1.000000),
        (45.0, 0.0, 28.0, 30.0, 1.992807, 1.996544),
        (45.0, 0.0, 28.0, 10.0, 5.555763, 5.657127),
        (45.0, 0.0, 28.0, 5.0, 10.151762, 10.750884),
        (45.0, 0.0, 28.0, 3.0, 14.699039, 16.416701),
        (-30.0, 1000.0, 200.0, 10.0, 5.554004, 5.659496),
        (-30.0, 1000.0, 200.0, 5.0, 10.140572, 10.767598),
    ];
    for (lat, h, doy, el, mh, mw) in cases {
        let (lat, el) = (f64::to_radians(lat), f64::to_radians(el));
        let w = wet_mapping(el, lat);
        let hy = hydrostatic_mapping(el, lat, h, doy);
        // The table is printed to 6 decimals: 1e-5 covers the rounding (0.5e-6) with margin.
        assert!(
            (w - mw).abs() < 1e-5,
            "m_w({el}, {lat}) = {w}, expected {mw}"
        );
        assert!(
            (hy - mh).abs() < 1e-5,
            "m_h({el}, {lat}) = {hy}, expected {mh}"
        );
    }
}

#[test]
fn wet_mapping_holds_end_coefficients_and_is_symmetric() {
    let el = 7f64.to_radians();
    assert_eq!(
        wet_mapping(el, 5f64.to_radians()),
        wet_mapping(el, 15f64.to_radians())
    );
    assert_eq!(
        wet_mapping(el, 80f64.to_radians()),
        wet_mapping(el, 75f64.to_radians())
    );
    assert_eq!(
        wet_mapping(el, -40f64.to_radians()),
        wet_mapping(el, 40f64.to_radians())
    );
}
