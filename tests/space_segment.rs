//! The space segment as the station stream shows it: the eclipse flag of the satellite's
//! samples changes exactly at the eclipse times found independently by bisection on the
//! shadow geometry (stations::eclipse, itself checked against skyfield), and any number of
//! orbiting antennas can be configured.

use aris::config::{Sources, load};
use recordings::Flags;
use stations::eclipse::{SunEphemeris, eclipse_intervals};
use stations::time::ObservingEpoch;

#[test]
fn the_eclipse_flag_changes_exactly_at_the_eclipse_times() {
    let (s, _) = load(&Sources::default()).expect("the default configuration is valid");
    let stations = pipeline::plan_stations(&s, &aris::interrupt::stop).expect("stations plan");
    let sat = stations.last().expect("the satellite is the last station");
    let sp = &s.space[0];
    let epoch = ObservingEpoch::parse_utc(&s.start_utc).unwrap();
    let orbit = sp.orbit.reference_orbit(&epoch, s.duration_s).unwrap();
    let end = f64::from(s.duration_s - 1);
    let intervals = eclipse_intervals(&orbit, &SunEphemeris::exact(epoch), 0.0, end, 1.0).unwrap();
    assert!(
        intervals.len() >= 2,
        "the satellite passes the shadow near each perigee: {intervals:?}"
    );
    let in_eclipse = |t: u32| sat.sample(t).los[0].flags.contains(Flags::EARTH_ECLIPSE);
    for iv in &intervals {
        // Seconds strictly inside an interval are flagged, seconds outside are not; the
        // second that straddles an entry or exit may go either way.
        let entry = iv.penumbra_entry_s.unwrap_or(0.0);
        let exit = iv.penumbra_exit_s.unwrap_or(end);
        let first = entry.ceil() as u32;
        let last = exit.floor() as u32;
        for t in first..=last.min(s.duration_s - 1) {
            assert!(
                in_eclipse(t),
                "t = {t} inside [{entry}, {exit}] is not flagged"
            );
        }
        if entry >= 1.0 {
            assert!(
                !in_eclipse(entry.floor() as u32 - 1),
                "before entry {entry}"
            );
        }
        if exit + 1.0 < end {
            assert!(!in_eclipse(exit.ceil() as u32 + 1), "after exit {exit}");
        }
        let duration = exit - entry;
        // About ten minutes around each perigee (skyfield: 660 s; docs/ARCHITECTURE.md,
        // "The standard observation's geometry").
        if iv.penumbra_entry_s.is_some() && iv.penumbra_exit_s.is_some() {
            assert!(
                (600.0..720.0).contains(&duration),
                "eclipse of {duration} s"
            );
        }
    }
    let flagged = (0..s.duration_s).filter(|&t| in_eclipse(t)).count();
    let expected: f64 = intervals
        .iter()
        .map(|iv| iv.penumbra_exit_s.unwrap_or(end) - iv.penumbra_entry_s.unwrap_or(0.0))
        .sum();
    assert!((flagged as f64 - expected).abs() <= 2.0 * intervals.len() as f64 + 1.0);
}

#[test]
fn two_orbiting_antennas_each_follow_their_own_orbit() {
    let dir = std::env::temp_dir().join(format!("aris-two-sats-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("two.toml");
    std::fs::write(
        &file,
        "[[space]]\n\n[[space]]\nname = \"SAT2\"\nsefd = \"2000 Jy\"\ninclination = \"60 deg\"\napogee_height = \"10000 km\"\n",
    )
    .unwrap();
    let (mut s, _) = load(&Sources {
        presets: &[],
        file: Some(&file),
    })
    .expect("two satellites configure");
    s.duration_s = 600;
    assert_eq!(s.space.len(), 2);
    assert_eq!(s.space[1].code, "SAT2");
    let stations = pipeline::plan_stations(&s, &aris::interrupt::stop).unwrap();
    let n = stations.len();
    let (a, b) = (stations[n - 2].sample(0), stations[n - 1].sample(0));
    let radius = |p: [f64; 3]| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    // Both start at perigee (1000 km above R_E) but on different orbits.
    assert!((radius(a.position_gcrs_m) - 7_378_137.0).abs() < 1.0);
    assert!((radius(b.position_gcrs_m) - 7_378_137.0).abs() < 1.0);
    assert!(
        radius([
            a.position_gcrs_m[0] - b.position_gcrs_m[0],
            a.position_gcrs_m[1] - b.position_gcrs_m[1],
            a.position_gcrs_m[2] - b.position_gcrs_m[2],
        ]) > 1e6
    );
    assert_eq!(stations[n - 1].info().sefd_zenith_jy, 2000.0);
    let _ = std::fs::remove_dir_all(&dir);
}
