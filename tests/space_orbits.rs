//! Orbiting antennas whose orbit is a TLE or an OEM ephemeris, through the configuration and
//! the station stage: the observing constraints of section 4.1.5 take the position from the
//! orbit whatever its source (a low orbit is hidden from its source by the Earth much of the
//! time, checked second by second against the ray-sphere geometry), an OEM written from the
//! default Keplerian orbit gives the same station samples, and satellites of different orbit
//! sources fly together.

use std::fmt::Write;
use std::path::PathBuf;

use aris::config::load_text;
use recordings::Flags;
use stations::frames::{EARTH_RADIUS_M, source_unit_vector};
use stations::time::ObservingEpoch;

/// A TLE line with its checksum recomputed (the last column: the sum of the digits of the
/// first 68 columns, a minus sign counting one, modulo 10).
fn with_checksum(line: &str) -> String {
    let body = &line[..68];
    let sum: u32 = body
        .chars()
        .map(|c| match c {
            '0'..='9' => c.to_digit(10).unwrap(),
            '-' => 1,
            _ => 0,
        })
        .sum();
    format!("{body}{}", sum % 10)
}

/// The ISS element set of 2008-09-20 (the example of the `sgp4` crate and of the TLE
/// format's usual description) with its epoch moved to `epoch` (YYDDD.DDDDDDDD): a
/// 350-km, 51.6-deg orbit at the date of the observation.
fn iss_like(epoch: &str) -> [String; 2] {
    let l1 = "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927";
    let l2 = "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537";
    let moved = format!("{}{epoch}{}", &l1[..18], &l1[32..]);
    [with_checksum(&moved), with_checksum(l2)]
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aris-orbits-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_low_orbit_from_a_tle_is_earth_blocked_where_the_geometry_says() {
    let [l1, l2] = iss_like("07001.90000000");
    let text = format!(
        "[observation]\nduration = \"3 h\"\n[[space]]\nname = \"LEO\"\n\
         orbit = {{ tle = [\"{l1}\", \"{l2}\"] }}\n"
    );
    let (s, _) = load_text(&text, "leo.toml").expect("a TLE orbit configures");
    let stations = pipeline::plan_stations(&s, &aris::interrupt::stop).unwrap();
    let sat = stations.last().unwrap();
    let target = source_unit_vector(s.target.ra_rad, s.target.dec_rad);
    let (mut blocked, mut eclipsed, mut untracked) = (0, 0, 0);
    for t in 0..s.duration_s {
        let sample = sat.sample(t);
        let r = nalgebra::Vector3::from(sample.position_gcrs_m);
        let height_km = (r.norm() - EARTH_RADIUS_M) / 1e3;
        assert!((330.0..380.0).contains(&height_km), "{t}: {height_km} km");
        // The ray from the satellite toward the source meets the Earth's sphere when the
        // source is behind the Earth (r . u < 0) and the ray passes closer to the centre
        // than R_E.
        let along = r.dot(&target);
        let miss = (r - target * along).norm();
        let hidden = along < 0.0 && miss < EARTH_RADIUS_M;
        let flags = sample.los[0].flags;
        // A second within 20 m of grazing may go either way (the limb is a sphere here too).
        if (miss - EARTH_RADIUS_M).abs() > 20.0 {
            assert_eq!(
                flags.contains(Flags::EARTH_BLOCKS_SOURCE),
                hidden,
                "{t}: miss {miss} m"
            );
        }
        blocked += usize::from(flags.contains(Flags::EARTH_BLOCKS_SOURCE));
        eclipsed += usize::from(flags.contains(Flags::EARTH_ECLIPSE));
        untracked += usize::from(flags.contains(Flags::NO_TRACKING_STATION));
    }
    let n = s.duration_s as usize;
    println!("of {n} s: blocked {blocked}, eclipsed {eclipsed}, no tracking {untracked}");
    // From 350 km the Earth covers a cone of half-angle 71 deg: a source 31 deg off the
    // orbit's plane (Dec +59, the orbit's normal at 38 deg) is hidden part of every orbit.
    assert!(blocked > n / 5 && blocked < n * 3 / 5, "{blocked} of {n}");
    assert!(
        eclipsed > n / 10,
        "a low orbit passes the shadow each orbit: {eclipsed}"
    );
    assert!(
        untracked > n / 2,
        "five stations see a low orbit rarely: {untracked}"
    );
}

/// A KVN OEM of the default orbit of `s`'s first satellite every 60 s, in EME2000 (so the
/// reader's frame bias is exercised on the way back).
fn oem_of_default_orbit(s: &aris::config::Settings) -> String {
    let epoch = ObservingEpoch::parse_utc(&s.start_utc).unwrap();
    let orbit = s.space[0]
        .orbit
        .reference_orbit(&epoch, s.duration_s)
        .unwrap();
    let (rb, _, _) = sofars::pnp::bp00(2_451_545.0, 0.0);
    let bias = nalgebra::Matrix3::from_fn(|i, j| rb[i][j]);
    let mut text = String::from(
        "CCSDS_OEM_VERS = 2.0\nCREATION_DATE = 2026-12-17T00:00:00\nORIGINATOR = test\n\
         META_START\nOBJECT_NAME = VSOP2\nOBJECT_ID = 2007-000A\nCENTER_NAME = EARTH\n\
         REF_FRAME = EME2000\nTIME_SYSTEM = UTC\nSTART_TIME = x\nSTOP_TIME = x\nMETA_STOP\n",
    );
    let mut t = -120.0;
    while t <= f64::from(s.duration_s) + 120.0 {
        let sv = orbit.state(t).unwrap();
        let (r, v) = (bias * sv.position_m / 1e3, bias * sv.velocity_m_per_s / 1e3);
        let (y, mo, d, h, mi, sec, ns) = epoch.instant(t).to_gregorian_utc();
        writeln!(
            text,
            "{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{sec:02}.{:06} {:.9} {:.9} {:.9} {:.12} {:.12} {:.12}",
            ns / 1000,
            r.x,
            r.y,
            r.z,
            v.x,
            v.y,
            v.z
        )
        .unwrap();
        t += 60.0;
    }
    text
}

#[test]
fn an_oem_of_the_default_orbit_gives_the_default_samples() {
    let (mut keplerian, _) = load_text("", "default").unwrap();
    keplerian.duration_s = 7200;
    let dir = scratch("oem");
    let file = dir.join("vsop2.oem");
    std::fs::write(&file, oem_of_default_orbit(&keplerian)).unwrap();
    let text = format!(
        "[observation]\nduration = \"2 h\"\n[[space]]\norbit = {{ oem = \"{}\" }}\n",
        file.display()
    );
    let (from_file, _) = load_text(&text, "oem.toml").expect("an OEM orbit configures");
    let a = pipeline::plan_stations(&keplerian, &aris::interrupt::stop).unwrap();
    let b = pipeline::plan_stations(&from_file, &aris::interrupt::stop).unwrap();
    let (sa, sb) = (a.last().unwrap(), b.last().unwrap());
    let mut worst = 0.0f64;
    for t in (0..7200).step_by(7) {
        let (x, y) = (sa.sample(t), sb.sample(t));
        let d: f64 = (0..3)
            .map(|k| (x.position_gcrs_m[k] - y.position_gcrs_m[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        worst = worst.max(d);
        for (p, q) in x.los.iter().zip(&y.los) {
            assert_eq!(p.flags, q.flags, "{t}");
            // The OD error follows the osculating orbit of the interpolated state: the same
            // orbit, so the same delay to far below a picosecond.
            let od = (p.delay.orbit_determination_s - q.delay.orbit_determination_s).abs();
            assert!(od < 1e-15, "{t}: {od} s");
        }
    }
    // The interpolation error of stations::oem (1e-5 m) and the file's 1e-6 m digits.
    assert!(worst < 2e-5, "{worst} m");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn satellites_of_different_orbit_sources_fly_together() {
    let [l1, l2] = iss_like("07001.90000000");
    let text = format!(
        "[observation]\nduration = \"10 min\"\n[[space]]\n\
         [[space]]\nname = \"LEO\"\nsefd = \"20000 Jy\"\ntracking_stations = [\"GBANK_TS\"]\n\
         odda = \"30 cm\"\norbit = {{ tle = [\"{l1}\", \"{l2}\"] }}\n"
    );
    let (s, _) = load_text(&text, "two.toml").unwrap();
    assert_eq!(s.space.len(), 2);
    let stations = pipeline::plan_stations(&s, &aris::interrupt::stop).unwrap();
    let n = stations.len();
    let (vsop2, leo) = (&stations[n - 2], &stations[n - 1]);
    let radius = |p: [f64; 3]| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    assert!((radius(vsop2.sample(0).position_gcrs_m) - 7_378_137.0).abs() < 1.0);
    assert!(radius(leo.sample(0).position_gcrs_m) < 6_800e3);
    assert_eq!(leo.info().sefd_zenith_jy, 20000.0);
    // Each its own OD model: the LEO's ODDA is 7.5 times VSOP-2's 4 cm.
    let od = |st: &stations::array::Station| {
        (0..600)
            .map(|t| st.sample(t).los[0].delay.orbit_determination_s.abs())
            .fold(0.0f64, f64::max)
    };
    assert!(od(leo) > 0.0 && od(vsop2) > 0.0);
    assert_eq!(s.space[1].odda_m, 0.3);
    assert_eq!(
        s.space[1].link.as_ref().unwrap().network.stations.len(),
        1,
        "its own tracking network"
    );
}
