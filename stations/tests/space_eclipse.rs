//! Earth eclipses of the VSOP-2 orbit (Asaki et al. 2007, section 4.1.5 condition 1) against
//! an independent computation with skyfield + DE421 and the script's own Kepler solver
//! (`fixtures/space_reference.json`, made by `fixtures/make_space_fixture.py`).

use nalgebra::Vector3;
use serde_json::Value;
use stations::eclipse::{
    EclipseInterval, ShadowGeometry, ShadowState, SunEphemeris, eclipse_intervals, illumination,
};
use stations::frames::FrameGrid;
use stations::orbit::KeplerOrbit;
use stations::time::ObservingEpoch;

const START: &str = "2007-01-01T23:00:00 UTC";

fn fixture() -> Value {
    serde_json::from_str(include_str!("fixtures/space_reference.json")).expect("fixture parses")
}

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::new(
        v[0].as_f64().expect("x"),
        v[1].as_f64().expect("y"),
        v[2].as_f64().expect("z"),
    )
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b)).to_degrees()
}

#[test]
fn sun_direction_matches_skyfield_de421() {
    let epoch = ObservingEpoch::parse_utc(START).expect("epoch");
    let exact = SunEphemeris::exact(epoch);
    let grid = SunEphemeris::from_grid(FrameGrid::new(&epoch, 0.0, 54_000.0, 60.0).expect("grid"));
    let mut worst_deg: f64 = 0.0;
    let mut worst_dist: f64 = 0.0;
    for s in fixture()["sun"].as_array().expect("sun") {
        let t = s["t_s"].as_f64().expect("t");
        let reference = vec3(&s["gcrs_m"]);
        let ours = exact.sun_gcrs_m(t).expect("sun");
        worst_deg = worst_deg.max(angle_deg(&ours, &reference));
        worst_dist = worst_dist.max((ours.norm() - reference.norm()).abs());
        if t <= 54_000.0 {
            let g = grid.sun_gcrs_m(t).expect("grid sun");
            assert!(
                (g - ours).norm() < 10.0,
                "grid vs exact at {t}: {} m",
                (g - ours).norm()
            );
        }
    }
    println!(
        "Sun vs skyfield/DE421: max direction difference {:.2e} deg ({:.2} mas), max distance \
         difference {:.2} km",
        worst_deg,
        worst_deg * 3.6e6,
        worst_dist / 1e3
    );
    assert!(worst_deg < 0.01, "{worst_deg} deg");
    assert!(worst_dist < 50e3, "{worst_dist} m");
}

#[test]
fn sun_matches_almanac_low_precision_check_value() {
    // The Astronomical Almanac, section C, low-precision Sun: JD 2451545.0 (TT here; 2000-01-01 11:58:55.816 UTC)
    // gives RA 281.2858 deg, Dec -23.0334 deg, R 0.983306 AU. The formula is of date and
    // includes aberration (~0.0057 deg), its own precision is 0.01 deg: tolerance 0.02 deg.
    let epoch = ObservingEpoch::parse_utc("2000-01-01T11:58:55.816 UTC").expect("epoch");
    let s = SunEphemeris::exact(epoch).sun_gcrs_m(0.0).expect("sun");
    let ra = s.y.atan2(s.x).to_degrees().rem_euclid(360.0);
    let dec = (s.z / s.norm()).asin().to_degrees();
    let r_au = s.norm() / stations::frames::AU_M;
    println!("Sun at J2000.0: RA {ra:.4} deg, Dec {dec:.4} deg, R {r_au:.6} AU");
    assert!((ra - 281.2858).abs() < 0.02, "RA {ra}");
    assert!((dec + 23.0334).abs() < 0.02, "Dec {dec}");
    assert!((r_au - 0.983306).abs() < 2e-4, "R {r_au}");
}

#[test]
fn illumination_cases_are_right() {
    let sun = Vector3::new(1.496e11, 0.0, 0.0);
    let r = 7_378e3;
    assert_eq!(illumination(&Vector3::new(r, 0.0, 0.0), &sun), 1.0);
    assert_eq!(illumination(&Vector3::new(0.0, r, 0.0), &sun), 1.0);
    assert_eq!(illumination(&Vector3::new(-r, 0.0, 0.0), &sun), 0.0);
    // walk across the shadow edge at x = -r: nu rises monotonically from 0 to 1
    let mut last = 0.0;
    let mut saw_partial = false;
    for k in 0..=1200 {
        let y = 6_250e3 + k as f64 * 250.0;
        let g = ShadowGeometry::new(&Vector3::new(-r, y, 0.0), &sun);
        let nu = g.illumination();
        assert!(
            nu >= last - 1e-12,
            "nu not monotonic at y = {y}: {nu} < {last}"
        );
        if g.state() == ShadowState::Penumbra {
            assert!((0.0..=1.0).contains(&nu));
            saw_partial |= nu > 0.05 && nu < 0.95;
        }
        last = nu;
    }
    assert!(saw_partial && last == 1.0);
}

fn check(ours: &EclipseInterval, reference: &Value) -> f64 {
    let pairs = [
        (ours.penumbra_entry_s, "penumbra_entry_s"),
        (ours.umbra_entry_s, "umbra_entry_s"),
        (ours.umbra_exit_s, "umbra_exit_s"),
        (ours.penumbra_exit_s, "penumbra_exit_s"),
    ];
    let mut worst: f64 = 0.0;
    for (value, key) in pairs {
        let ours = value.unwrap_or_else(|| panic!("{key} missing"));
        let theirs = reference[key].as_f64().expect("reference time");
        worst = worst.max((ours - theirs).abs());
    }
    worst
}

#[test]
fn eclipse_times_match_skyfield() {
    let fx = fixture();
    let span = &fx["scan_span_s"];
    let (t0, t1) = (span[0].as_f64().expect("t0"), span[1].as_f64().expect("t1"));
    let epoch = ObservingEpoch::parse_utc(START).expect("epoch");
    let orbit = KeplerOrbit::vsop2(0.0);
    let ours = eclipse_intervals(&orbit, &SunEphemeris::exact(epoch), t0, t1, 1.0).expect("scan");
    let reference = fx["eclipses"].as_array().expect("eclipses");
    assert_eq!(ours.len(), reference.len(), "{ours:?}");
    let mut worst: f64 = 0.0;
    for (o, r) in ours.iter().zip(reference) {
        let d = check(o, r);
        println!(
            "eclipse: penumbra {:10.1} .. {:10.1} s ({:6.1} s), umbra {:10.1} .. {:10.1} s \
             ({:6.1} s); max |ours - skyfield| {:.1e} s",
            o.penumbra_entry_s.unwrap_or(f64::NAN),
            o.penumbra_exit_s.unwrap_or(f64::NAN),
            o.duration_s().unwrap_or(f64::NAN),
            o.umbra_entry_s.unwrap_or(f64::NAN),
            o.umbra_exit_s.unwrap_or(f64::NAN),
            o.umbra_duration_s().unwrap_or(f64::NAN),
            d
        );
        worst = worst.max(d);
        // DESIGN: about ten minutes in the shadow around each perigee
        let dur = o.duration_s().expect("complete interval");
        assert!((540.0..780.0).contains(&dur), "duration {dur} s");
    }
    println!("eclipse times vs skyfield: max difference {worst:.1e} s");
    assert!(worst < 2.0, "{worst} s");
}

#[test]
fn grid_sun_gives_the_same_eclipses_within_the_observation() {
    let epoch = ObservingEpoch::parse_utc(START).expect("epoch");
    let orbit = KeplerOrbit::vsop2(0.0);
    let grid = FrameGrid::new(&epoch, 0.0, 54_000.0, 60.0).expect("grid");
    let g = eclipse_intervals(&orbit, &SunEphemeris::from_grid(grid), 0.0, 54_000.0, 1.0)
        .expect("scan");
    let e =
        eclipse_intervals(&orbit, &SunEphemeris::exact(epoch), 0.0, 54_000.0, 1.0).expect("scan");
    assert_eq!(g.len(), e.len());
    // the observation starts at perigee, inside the first eclipse: its entries are outside
    assert_eq!(g[0].penumbra_entry_s, None);
    assert_eq!(g[0].umbra_entry_s, None);
    for (a, b) in g.iter().zip(&e) {
        for (x, y) in [
            (a.penumbra_entry_s, b.penumbra_entry_s),
            (a.umbra_entry_s, b.umbra_entry_s),
            (a.umbra_exit_s, b.umbra_exit_s),
            (a.penumbra_exit_s, b.penumbra_exit_s),
        ] {
            assert_eq!(x.is_some(), y.is_some());
            if let (Some(x), Some(y)) = (x, y) {
                assert!((x - y).abs() < 0.01, "{x} vs {y}");
            }
        }
    }
}
