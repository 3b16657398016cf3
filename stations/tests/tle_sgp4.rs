//! A TLE orbit against published references: SGP4 states against the verification output of
//! the reference implementation (Vallado, Crawford, Hujsak & Kelso 2006, "Revisiting
//! Spacetrack Report #3", AIAA 2006-6753; excerpt in `fixtures/sgp4_verification_excerpt.txt`),
//! and the TEME-to-GCRS chain against Vallado's worked example (Fundamentals of Astrodynamics
//! and Applications, example 3-15, also the example of the 2006 paper).

use nalgebra::Vector3;
use stations::frames::EarthFrame;
use stations::time::ObservingEpoch;
use stations::tle::{Tle, TleError, teme_to_cirs};

/// One satellite of the excerpt: its two lines and its rows (minutes, r km, v km/s).
struct Case {
    number: String,
    lines: [String; 2],
    rows: Vec<[f64; 7]>,
}

fn cases() -> Vec<Case> {
    let text = include_str!("fixtures/sgp4_verification_excerpt.txt");
    let mut out: Vec<Case> = Vec::new();
    let mut pending: Vec<String> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        if let Some(n) = line.strip_prefix("SAT ") {
            out.push(Case {
                number: n.to_string(),
                lines: [String::new(), String::new()],
                rows: Vec::new(),
            });
            pending.clear();
        } else if line.starts_with("1 ") || line.starts_with("2 ") {
            pending.push(line.to_string());
            if pending.len() == 2 {
                out.last_mut().unwrap().lines = [pending[0].clone(), pending[1].clone()];
            }
        } else {
            let v: Vec<f64> = line
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            out.last_mut().unwrap().rows.push(v.try_into().unwrap());
        }
    }
    out
}

#[test]
fn sgp4_reproduces_the_reference_implementations_verification_output() {
    let cases = cases();
    assert_eq!(cases.len(), 6, "six satellites in the excerpt");
    let (mut worst_r, mut worst_v) = (0.0f64, 0.0f64);
    for case in &cases {
        let tle = Tle::parse(&case.lines[0], &case.lines[1]).unwrap();
        assert!(case.rows.len() >= 3, "{}", case.number);
        for row in &case.rows {
            let s = tle.teme_state(row[0]).unwrap();
            let r = Vector3::new(row[1], row[2], row[3]) * 1e3;
            let v = Vector3::new(row[4], row[5], row[6]) * 1e3;
            let dr = (s.position_m - r).norm();
            let dv = (s.velocity_m_per_s - v).norm();
            worst_r = worst_r.max(dr);
            worst_v = worst_v.max(dv);
            // The output is printed to 1e-8 km and 1e-9 km/s; the ports agree to rounding
            // of the last printed digits and the compiler's floating point.
            assert!(dr < 1e-4, "{} at {} min: {dr} m", case.number, row[0]);
            assert!(dv < 2e-6, "{} at {} min: {dv} m/s", case.number, row[0]);
        }
    }
    println!("worst position {worst_r:.2e} m, velocity {worst_v:.2e} m/s");
}

#[test]
fn teme_to_gcrs_matches_vallados_worked_example() {
    // Vallado example 3-15: at 2004-04-06 07:51:28.386009 UTC the TEME state
    // r = (5094.18016210, 6127.64465950, 6380.34453270) km,
    // v = (-4.746131487, 0.785818041, 5.531931288) km/s is in the GCRF
    // r = (5102.50895790, 6123.01140070, 6378.13692820) km,
    // v = (-4.7432201570, 0.7905364970, 5.5337557270) km/s (IAU-76/FK5 with the EOP
    // corrections of that date). Our chain uses the IAU 2006/2000A matrices with the C04
    // EOP, and leaves out the equation of the equinoxes' two kinematic terms, which the
    // TEME-to-TOD step of the example also leaves out but its GAST keeps (2.6 mas at most:
    // 0.1 m at this radius); measured: 3 mm and 2e-6 m/s.
    let epoch = ObservingEpoch::parse_utc("2004-04-06T07:51:28.386009 UTC").unwrap();
    let frame = EarthFrame::at(&epoch.scales(0.0).unwrap()).unwrap();
    let m = frame.cirs_to_gcrs * teme_to_cirs(&epoch.utc(0.0).unwrap(), 0.0);
    let r = m * Vector3::new(5094.18016210, 6127.64465950, 6380.34453270);
    let v = m * Vector3::new(-4.746131487, 0.785818041, 5.531931288);
    let r_ref = Vector3::new(5102.50895790, 6123.01140070, 6378.13692820);
    let v_ref = Vector3::new(-4.7432201570, 0.7905364970, 5.5337557270);
    let dr_m = (r - r_ref).norm() * 1e3;
    let dv_m = (v - v_ref).norm() * 1e3;
    println!("position {dr_m:.3} m, velocity {dv_m:.2e} m/s off the example");
    assert!(dr_m < 0.05, "{dr_m} m");
    assert!(dv_m < 1e-4, "{dv_m} m/s");
    // Without the TEME rotation (taking TEME as CIRS) the error is ~100 m: the test sees it.
    let wrong = frame.cirs_to_gcrs * Vector3::new(5094.18016210, 6127.64465950, 6380.34453270);
    assert!((wrong - r_ref).norm() * 1e3 > 50.0);
}

#[test]
fn a_tle_far_from_the_observation_is_refused_with_the_interval() {
    let tle = Tle::parse(
        "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753",
        "2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667",
    )
    .unwrap();
    let near = ObservingEpoch::parse_utc("2000-07-05T00:00:00 UTC").unwrap();
    assert!(tle.plan(&near, 86_400.0).is_ok(), "8 days after the epoch");
    let far = ObservingEpoch::parse_utc("2000-07-11T00:00:00 UTC").unwrap();
    match tle.plan(&far, 86_400.0) {
        Err(TleError::TooOld {
            start_days,
            end_days,
            max_days,
            ..
        }) => {
            assert!((start_days - 13.21).abs() < 0.01, "{start_days}");
            assert!((end_days - 14.21).abs() < 0.01, "{end_days}");
            assert_eq!(max_days, 14.0);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_bad_checksum_or_a_broken_line_is_named() {
    // The last digit of line 1 is its checksum (mod-10 sum of the digits, '-' counting 1).
    let e = Tle::parse(
        "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4754",
        "2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("checksum") && e.contains("line 1"), "{e}");
    let e = Tle::parse(
        "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753",
        "2 00005  34.2682 348.7242",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("line 2"), "{e}");
}
