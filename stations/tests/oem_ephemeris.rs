//! A CCSDS OEM ephemeris against the orbit it was written from: a KVN file written here from
//! a Keplerian orbit (records 60 s apart, as GMAT writes them by default) is read back and
//! interpolated to every second, and must reproduce the orbit's own states within the
//! interpolation error stated in `stations::oem` (the degree-7 Hermite bound). The EME2000
//! frame is checked against the IAU 2000 frame-bias angles (IERS Conventions 2010, eq 5.21:
//! xi_0 = -16.617 mas, eta_0 = -6.819 mas, d_alpha_0 = -14.6 mas), and bad files against
//! their messages.

use std::fmt::Write;

use nalgebra::Vector3;
use stations::oem::Oem;
use stations::orbit::KeplerOrbit;
use stations::time::ObservingEpoch;

const START: &str = "2007-01-01T23:00:00 UTC";

/// A KVN OEM of `orbit` from `from_s` to `to_s` every `step_s` (s on the axis of an
/// observation starting at [`START`]), in `frame`, with positions rotated by `rotate`.
fn write_oem(
    orbit: &KeplerOrbit,
    (from_s, to_s, step_s): (f64, f64, f64),
    frame: &str,
    rotate: impl Fn(Vector3<f64>) -> Vector3<f64>,
) -> String {
    let epoch = ObservingEpoch::parse_utc(START).unwrap();
    let stamp = |t: f64| {
        let (y, mo, d, h, mi, s, ns) = epoch.instant(t).to_gregorian_utc();
        format!(
            "{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}.{:06}",
            ns / 1000
        )
    };
    let mut text = String::new();
    writeln!(text, "CCSDS_OEM_VERS = 2.0").unwrap();
    writeln!(text, "CREATION_DATE = 2026-12-17T00:00:00").unwrap();
    writeln!(text, "ORIGINATOR = ARIS-RS test").unwrap();
    writeln!(text).unwrap();
    writeln!(text, "META_START").unwrap();
    writeln!(text, "OBJECT_NAME = TESTSAT").unwrap();
    writeln!(text, "OBJECT_ID = 2007-001A").unwrap();
    writeln!(text, "CENTER_NAME = EARTH").unwrap();
    writeln!(text, "REF_FRAME = {frame}").unwrap();
    writeln!(text, "TIME_SYSTEM = UTC").unwrap();
    writeln!(text, "START_TIME = {}", stamp(from_s)).unwrap();
    writeln!(text, "STOP_TIME = {}", stamp(to_s)).unwrap();
    writeln!(text, "INTERPOLATION = HERMITE").unwrap();
    writeln!(text, "INTERPOLATION_DEGREE = 7").unwrap();
    writeln!(text, "META_STOP").unwrap();
    writeln!(text, "COMMENT written from a Keplerian orbit").unwrap();
    let mut t = from_s;
    while t <= to_s {
        let s = orbit.state(t).unwrap();
        let r = rotate(s.position_m) / 1e3;
        let v = rotate(s.velocity_m_per_s) / 1e3;
        writeln!(
            text,
            "{} {:.9} {:.9} {:.9} {:.12} {:.12} {:.12}",
            stamp(t),
            r.x,
            r.y,
            r.z,
            v.x,
            v.y,
            v.z
        )
        .unwrap();
        t += step_s;
    }
    text
}

/// Largest position and velocity error of the OEM of `orbit` (60-s records, GCRF) over the
/// seconds of `span_s`.
fn worst_error(orbit: &KeplerOrbit, span_s: u32) -> (f64, f64) {
    let text = write_oem(
        orbit,
        (-120.0, f64::from(span_s) + 120.0, 60.0),
        "GCRF",
        |v| v,
    );
    let oem = Oem::parse(&text, "test.oem").unwrap();
    let epoch = ObservingEpoch::parse_utc(START).unwrap();
    let planned = oem.plan(&epoch, span_s).unwrap();
    let (mut dr, mut dv) = (0.0f64, 0.0f64);
    for t in 0..span_s {
        let t = f64::from(t);
        let got = planned.state(t).unwrap();
        let want = orbit.state(t).unwrap();
        dr = dr.max((got.position_m - want.position_m).norm());
        dv = dv.max((got.velocity_m_per_s - want.velocity_m_per_s).norm());
    }
    (dr, dv)
}

#[test]
fn an_oem_written_from_a_kepler_orbit_reproduces_it_within_the_hermite_bound() {
    let deg = std::f64::consts::PI / 180.0;
    // VSOP-2 (table 4-2), the perigee at the start: 15 h.
    let vsop2 = KeplerOrbit::vsop2(0.0);
    // RadioAstron-like: perigee 10,000 km, apogee 330,000 km, perigee at the start: 1 day.
    let radioastron =
        KeplerOrbit::from_heights(51.4 * deg, 0.0, 0.0, 330_000e3, 10_000e3, 0.0).unwrap();
    // A 500-km circular orbit (period 94.6 min, the fastest case): 3 h.
    let low = KeplerOrbit::from_heights(51.6 * deg, 0.0, 0.0, 500e3, 500e3, 0.0).unwrap();
    for (name, orbit, span, bound_m) in [
        ("VSOP-2", vsop2, 54_000, 1e-5),
        ("RadioAstron-like", radioastron, 86_400, 1e-5),
        ("500-km circular", low, 10_800, 1e-5),
    ] {
        let (dr, dv) = worst_error(&orbit, span);
        println!("{name}: worst {dr:.2e} m, {dv:.2e} m/s");
        assert!(dr < bound_m, "{name}: {dr} m");
        assert!(dv < bound_m / 10.0, "{name}: {dv} m/s");
    }
}

#[test]
fn eme2000_states_are_turned_into_the_gcrs_by_the_frame_bias() {
    // The same numbers read as EME2000 and as GCRF differ by the frame bias B^T, a rotation
    // by the bias angles: the x axis moves by |d_alpha_0| = 14.6 mas in y and |xi_0| =
    // 16.617 mas in z (IERS Conventions 2010, eq 5.21).
    let orbit = KeplerOrbit::vsop2(0.0);
    let epoch = ObservingEpoch::parse_utc(START).unwrap();
    let read = |frame: &str| {
        let text = write_oem(&orbit, (0.0, 600.0, 60.0), frame, |v| v);
        Oem::parse(&text, "bias.oem")
            .unwrap()
            .plan(&epoch, 600)
            .unwrap()
            .state(0.0)
            .unwrap()
            .position_m
    };
    let gcrf = read("GCRF");
    let eme = read("EME2000");
    assert_eq!(read("ICRF"), gcrf, "ICRF is taken as the GCRS axes");
    // At t = 0 the VSOP-2 perigee: express the shift as angles of the x-like direction.
    let mas = std::f64::consts::PI / 180.0 / 3.6e6;
    let shift = (eme - gcrf) / gcrf.norm();
    let angle_mas = shift.norm() / mas;
    // The bias is a rotation by ~23.1 mas in total; a vector sees at most that.
    let total = (14.6f64.powi(2) + 16.617f64.powi(2) + 6.819f64.powi(2)).sqrt();
    assert!(
        angle_mas > 1.0 && angle_mas <= total + 0.05,
        "{angle_mas} mas"
    );
    // Reading (1, 0, 0) km as EME2000: components from the bias angles directly.
    let unit = write_unit_record();
    let planned = Oem::parse(&unit, "unit.oem")
        .unwrap()
        .plan(&epoch, 2)
        .unwrap();
    let r = planned.state(0.0).unwrap().position_m / 1e3;
    assert!((r.y.abs() / mas - 14.6).abs() < 0.05, "{} mas", r.y / mas);
    assert!((r.z.abs() / mas - 16.617).abs() < 0.05, "{} mas", r.z / mas);
}

/// Two records of a satellite at rest at (1, 0, 0) km in EME2000 (the interpolation of a
/// constant is the constant).
fn write_unit_record() -> String {
    "CCSDS_OEM_VERS = 1.0\nCREATION_DATE = 2026-12-17\nORIGINATOR = test\nMETA_START\n\
     OBJECT_NAME = X\nOBJECT_ID = X\nCENTER_NAME = EARTH\nREF_FRAME = EME2000\n\
     TIME_SYSTEM = UTC\nSTART_TIME = 2007-001T23:00:00\nSTOP_TIME = 2007-001T23:01:00\n\
     META_STOP\n2007-001T23:00:00 1 0 0 0 0 0\n2007-001T23:01:00.000 1 0 0 0 0 0\n"
        .to_string()
}

#[test]
fn bad_files_are_refused_by_line_with_the_reason() {
    let orbit = KeplerOrbit::vsop2(0.0);
    let good = write_oem(&orbit, (0.0, 600.0, 60.0), "GCRF", |v| v);
    let epoch = ObservingEpoch::parse_utc(START).unwrap();
    let refuse = |text: &str, line: usize, words: &[&str]| {
        let e = Oem::parse(text, "bad.oem").unwrap_err();
        assert_eq!(e.line, line, "{e}");
        let message = e.to_string();
        assert!(message.starts_with("bad.oem"), "{message}");
        for w in words {
            assert!(message.contains(w), "{w}: {message}");
        }
    };
    // An unsupported frame, centre or time system: by name, at its line.
    refuse(
        &good.replace("REF_FRAME = GCRF", "REF_FRAME = ITRF"),
        9,
        &["ITRF", "EME2000, GCRF, ICRF"],
    );
    refuse(
        &good.replace("CENTER_NAME = EARTH", "CENTER_NAME = MOON"),
        8,
        &["MOON"],
    );
    refuse(
        &good.replace("TIME_SYSTEM = UTC", "TIME_SYSTEM = UT1"),
        10,
        &["UT1"],
    );
    // A data line with a missing number (line 18 is the second record).
    let lines: Vec<&str> = good.lines().collect();
    let mut broken = lines.clone();
    let short = lines[17].rsplit_once(' ').unwrap().0.to_string();
    broken[17] = &short;
    refuse(&broken.join("\n"), 18, &["six numbers", "found 6 fields"]);
    let mut swapped = lines.clone();
    swapped.swap(17, 18);
    refuse(&swapped.join("\n"), 19, &["increase"]);
    refuse("hello\n", 1, &["KEYWORD = value"]);
    // A missing keyword: at the META_STOP that closes the block.
    refuse(
        &good.replace("TIME_SYSTEM = UTC\n", ""),
        14,
        &["no TIME_SYSTEM"],
    );
    // An observation the ephemeris does not cover: by file, with the instant.
    let e = Oem::parse(&good, "short.oem")
        .unwrap()
        .plan(&epoch, 3600)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("short.oem") && e.contains("covers no segment"),
        "{e}"
    );
}
