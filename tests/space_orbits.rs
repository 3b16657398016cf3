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

/// `aris run --preset radioastron`: a highly elliptical orbit out to ~140,000 km gives a
/// streak-shaped beam whose narrow width is set by the longest projected space baseline
/// (a Gaussian fitted to the main lobe is 0.3 to 1.2 times lambda / B_max for any
/// weighting), and an image with a coherence.
#[test]
fn the_radioastron_preset_runs_end_to_end_with_a_streak_beam() {
    let dir = scratch("radioastron");
    let out = dir.join("run");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(["run", "--quiet", "--preset", "radioastron", "--out"])
        .arg(&out)
        .output()
        .expect("the aris binary runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let image = &summary["image"];
    let (major, minor) = (
        image["beam_major_uas"].as_f64().unwrap(),
        image["beam_minor_uas"].as_f64().unwrap(),
    );
    let coherence = image["coherence"].as_f64().unwrap();
    // The longest baseline projected on the sky: the satellite's distance from the Earth's
    // centre across the line of sight, plus an Earth radius for the ground end.
    let preset = aris::config::PRESETS
        .iter()
        .find(|p| p.0 == "radioastron")
        .unwrap();
    let (s, _) = load_text(preset.2, "radioastron").unwrap();
    let stations = pipeline::plan_stations(&s, &aris::interrupt::stop).unwrap();
    let sat = stations.last().unwrap();
    let w = source_unit_vector(s.target.ra_rad, s.target.dec_rad);
    let b_max = (0..s.duration_s)
        .step_by(60)
        .map(|t| {
            let r = nalgebra::Vector3::from(sat.sample(t).position_gcrs_m);
            (r - w * r.dot(&w)).norm()
        })
        .fold(0.0f64, f64::max)
        + EARTH_RADIUS_M;
    let lambda_over_b_uas = 299_792_458.0 / s.sky_frequency_hz / b_max / 4.848_136_811e-12;
    println!(
        "beam {major:.1} x {minor:.1} uas, lambda/B_max {lambda_over_b_uas:.1} uas (B_max {:.0} km), coherence {coherence:.3}",
        b_max / 1e3
    );
    assert!(b_max > 60_000e3, "{b_max} m");
    assert!(
        (0.3..1.2).contains(&(minor / lambda_over_b_uas)),
        "{minor} uas vs {lambda_over_b_uas}"
    );
    assert!(
        major > 5.0 * minor,
        "one track of space baselines: a streak"
    );
    assert!(coherence > 0.0 && coherence <= 1.0, "{coherence}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Each satellite has its own orbit-determination model: ODDA and the frame the orbit is
/// determined in. Determined in the GCRS (`od_frame = "celestial"`), the a priori orbit is
/// untouched by the EOP errors (section 3.3), so its EOP delay term is zero; determined in the
/// terrestrial frame (the default, on-board GPS), the EOP errors move it.
#[test]
fn each_satellite_has_its_own_orbit_determination_frame() {
    let text = "[observation]\nduration = \"10 min\"\n[[space]]\n\
                [[space]]\nname = \"GCRS_OD\"\nod_frame = \"celestial\"\n";
    let (s, _) = load_text(text, "od.toml").unwrap();
    let stations = pipeline::plan_stations(&s, &aris::interrupt::stop).unwrap();
    let n = stations.len();
    let eop = |st: &stations::array::Station| {
        (0..600)
            .map(|t| st.sample(t).los[0].delay.earth_orientation_s.abs())
            .fold(0.0f64, f64::max)
    };
    assert!(
        eop(&stations[n - 2]) > 1e-13,
        "terrestrial: EOP errors move it"
    );
    assert_eq!(eop(&stations[n - 1]), 0.0, "celestial: untouched");
    let err = load_text("[[space]]\nod_frame = \"inertial\"\n", "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("space[0].od_frame"), "{err}");
}

/// The data-link flag of the satellite (the last station) in each second of `text`'s run.
fn tracking_flags(text: &str) -> Vec<bool> {
    let (s, _) = load_text(text, "tracking.toml").expect("the tracking network configures");
    let stations = pipeline::plan_stations(&s, &aris::interrupt::stop).unwrap();
    let sat = stations.last().unwrap();
    (0..s.duration_s)
        .map(|t| {
            sat.sample(t).los[0]
                .flags
                .contains(Flags::NO_TRACKING_STATION)
        })
        .collect()
}

#[test]
fn a_tracking_antenna_given_by_position_or_from_the_catalogue_tracks_like_the_station_there() {
    let network = stations::tracking::TrackingNetwork::vsop().unwrap();
    let gb = network
        .stations
        .iter()
        .find(|s| s.station.code == "USUDA_TS")
        .unwrap();
    let [x, y, z] = [
        gb.station.itrf_m.x,
        gb.station.itrf_m.y,
        gb.station.itrf_m.z,
    ];
    let head = "[[space]]\n";
    let vsop = tracking_flags(&format!("{head}tracking_stations = [\"USUDA_TS\"]\n"));
    let own = tracking_flags(&format!(
        "{head}tracking_stations = [\"MYUD\"]\n[[space.tracking_antenna]]\ncode = \"MYUD\"\n\
         position = [\"{x} m\", \"{y} m\", \"{z} m\"]\n"
    ));
    // Usuda alone leaves the satellite untracked part of the time, not all of it.
    let untracked = vsop.iter().filter(|&&f| f).count();
    assert!(
        untracked > 0 && untracked < vsop.len(),
        "{untracked} of {} s",
        vsop.len()
    );
    // The same place: the same seconds, to the bit.
    assert_eq!(own, vsop);
    // The catalogue's Usuda 64 m dish is a few hundred metres away: its rises and sets
    // differ by seconds.
    let catalogue = tracking_flags(&format!("{head}tracking_stations = [\"Ud\"]\n"));
    let differ = catalogue.iter().zip(&vsop).filter(|(a, b)| a != b).count();
    assert!(
        differ * 200 < vsop.len(),
        "{differ} of {} s differ",
        vsop.len()
    );
}
