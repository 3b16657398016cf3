//! Kepler orbits against Vallado's worked examples (*Fundamentals of Astrodynamics and
//! Applications*, example 2-4) and the
//! VSOP-2 orbit of table 4-2 against its defining numbers.

use nalgebra::Vector3;
use stations::frames::{EARTH_RADIUS_M, limb_angle_rad, source_unit_vector};
use stations::orbit::{
    KeplerElements, KeplerOrbit, MU_EARTH_M3_PER_S2, OrbitError, mean_anomaly_from_true,
    solve_kepler,
};

const KM: f64 = 1e3;

fn km(v: [f64; 3]) -> Vector3<f64> {
    Vector3::from(v) * KM
}

fn rel(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn vallado_example_2_4_kepler_propagation() {
    // Elements of Vallado example 2-4 (mu = 398600.4418 km^3/s^2).
    let deg = std::f64::consts::PI / 180.0;
    let orbit = KeplerOrbit::from_elements(
        KeplerElements {
            semi_major_axis_m: 7200.470581 * KM,
            eccentricity: 0.008100117,
            inclination_rad: 98.59998936 * deg,
            raan_rad: 319.70431768 * deg,
            arg_perigee_rad: 70.87958306 * deg,
            perigee_time_s: -0.068506,
        },
        MU_EARTH_M3_PER_S2,
    )
    .expect("valid elements");
    let s0 = orbit.state(0.0).expect("state");
    let s1 = orbit.state(2400.0).expect("state");
    let r0 = km([1131.340, -2282.343, 6672.423]);
    let v0 = km([-5.64305, 4.30333, 2.42879]);
    let r1 = km([-4219.7527, 4363.0292, -3958.7666]);
    let v1 = km([3.689866, -1.916735, -6.112511]);
    eprintln!(
        "Vallado 2-4: |dr0| = {:.3e} m, |dv0| = {:.3e} m/s, |dr(2400 s)| = {:.3e} m, |dv(2400 s)| = {:.3e} m/s",
        (s0.position_m - r0).norm(),
        (s0.velocity_m_per_s - v0).norm(),
        (s1.position_m - r1).norm(),
        (s1.velocity_m_per_s - v1).norm()
    );
    // poliastro's tolerances for this case: rtol 1e-5 on r, 1e-4 on v.
    assert!(rel(&s1.position_m, &r1) < 1e-5);
    assert!(rel(&s1.velocity_m_per_s, &v1) < 1e-4);
    // README: the recipe reproduces the case to 1e-4 km and 1e-6 km/s (elements rounded to
    // ~1e-6 km and 1e-8 deg); allow 0.5 m and 1 mm/s.
    assert!((s1.position_m - r1).norm() < 0.5);
    assert!((s1.velocity_m_per_s - v1).norm() < 1e-3);
    // Initial state: published r0, v0 are rounded to 1 m and 1e-5 km/s.
    assert!((s0.position_m - r0).norm() < 1.0);
    assert!((s0.velocity_m_per_s - v0).norm() < 2e-2);
}

#[test]
fn vallado_example_2_6_coe2rv() {
    let deg = std::f64::consts::PI / 180.0;
    let (p, e) = (11067.790 * KM, 0.83285);
    let a = p / (1.0 - e * e);
    let n = (MU_EARTH_M3_PER_S2 / a.powi(3)).sqrt();
    let m = mean_anomaly_from_true(92.335 * deg, e);
    let orbit = KeplerOrbit::from_elements(
        KeplerElements {
            semi_major_axis_m: a,
            eccentricity: e,
            inclination_rad: 87.87 * deg,
            raan_rad: 227.89 * deg,
            arg_perigee_rad: 53.38 * deg,
            perigee_time_s: -m / n,
        },
        MU_EARTH_M3_PER_S2,
    )
    .expect("valid elements");
    let s = orbit.state(0.0).expect("state");
    let r = km([6525.344, 6861.535, 6449.125]);
    let v = km([4.902276, 5.533124, -1.975709]);
    let dr = (s.position_m - r).abs().max();
    let dv = (s.velocity_m_per_s - v).abs().max();
    eprintln!("Vallado 2-6: max component |dr| = {dr:.3e} m, |dv| = {dv:.3e} m/s");
    // README: published values are rounded; test r to 0.1 km and v to 2e-5 km/s.
    assert!(dr < 100.0);
    assert!(dv < 2e-2);
    let nu = orbit.true_anomaly_rad(0.0).expect("nu");
    assert!((nu - 92.335 * deg).abs() < 1e-12);
}

#[test]
fn vsop2_period_apogee_perigee_and_orbit_normal() {
    let tp = 1234.0;
    let orbit = KeplerOrbit::vsop2(tp);
    let a = EARTH_RADIUS_M + 0.5 * (25_000e3 + 1_000e3);
    let period = 2.0 * std::f64::consts::PI * (a.powi(3) / MU_EARTH_M3_PER_S2).sqrt();
    assert!((orbit.period_s() - period).abs() < 1e-9 * period);
    // Propagated positions: radius at perigee and apogee, min/max over one orbit, periodicity.
    let r_p = orbit.state(tp).expect("state").position_m.norm();
    let r_a = orbit
        .state(tp + 0.5 * period)
        .expect("state")
        .position_m
        .norm();
    assert!((r_p - (EARTH_RADIUS_M + 1_000e3)).abs() < 1e-6);
    assert!((r_a - (EARTH_RADIUS_M + 25_000e3)).abs() < 1e-6);
    let (mut r_min, mut r_max) = (f64::INFINITY, 0.0_f64);
    let normal = source_unit_vector(std::f64::consts::FRAC_PI_2, 59f64.to_radians());
    let steps = 2000;
    for k in 0..=steps {
        let t = tp + period * k as f64 / steps as f64;
        let sv = orbit.state(t).expect("state");
        let r = sv.position_m.norm();
        r_min = r_min.min(r);
        r_max = r_max.max(r);
        // Energy: v^2/2 - mu/r = -mu/(2a).
        let energy = 0.5 * sv.velocity_m_per_s.norm_squared() - MU_EARTH_M3_PER_S2 / r;
        assert!((energy + MU_EARTH_M3_PER_S2 / (2.0 * a)).abs() < 1e-6 * MU_EARTH_M3_PER_S2 / a);
        // RA 6h Dec +59 deg lies on the orbit normal, so it is never hidden
        // (docs/ARCHITECTURE.md, "The standard observation's geometry").
        let h = sv.position_m.cross(&sv.velocity_m_per_s).normalize();
        assert!((h - normal).norm() < 1e-12);
        assert!(limb_angle_rad(&sv.position_m, &normal) > 0.0);
        let [rad, along, cross] = orbit.rtn_axes(t).expect("rtn");
        assert!((rad.dot(&along)).abs() < 1e-12 && (rad.dot(&cross)).abs() < 1e-12);
        // Along-track component of v is the transverse speed |r x v| / r.
        let h_norm = sv.position_m.cross(&sv.velocity_m_per_s).norm();
        assert!((along.dot(&sv.velocity_m_per_s) - h_norm / r).abs() < 1e-9 * h_norm / r);
    }
    assert!((r_min - r_p).abs() < 1.0 && r_max <= r_a + 1e-6 && (r_a - r_max) < 200.0);
    let again = orbit.state(tp + period).expect("state").position_m;
    assert!((again - orbit.state(tp).expect("state").position_m).norm() < 1e-5);
    // Perigee in the south: omega = -90 deg with RAAN 180 deg puts it at (0, cos i, -sin i).
    let pdir = orbit.state(tp).expect("state").position_m.normalize();
    let i = 31f64.to_radians();
    assert!((pdir - Vector3::new(0.0, i.cos(), -i.sin())).norm() < 1e-12);
    assert!(orbit.true_anomaly_rad(tp).expect("nu").abs() < 1e-12);
    assert!(
        (orbit.true_anomaly_rad(tp + 0.5 * period).expect("nu").abs() - std::f64::consts::PI).abs()
            < 1e-9
    );
}

#[test]
fn kepler_solver_and_validation_errors() {
    for &e in &[0.0, 0.1, 0.5, 0.9, 0.99] {
        for k in 0..50 {
            let m = k as f64 * 0.13;
            let ea = solve_kepler(m, e).expect("converges");
            let m_back = (ea - e * ea.sin()).rem_euclid(2.0 * std::f64::consts::PI);
            assert!((m_back - m.rem_euclid(2.0 * std::f64::consts::PI)).abs() < 1e-12);
        }
    }
    assert!(matches!(
        solve_kepler(1.0, 1.0),
        Err(OrbitError::BadEccentricity { .. })
    ));
    let deg = std::f64::consts::PI / 180.0;
    let err = KeplerOrbit::from_heights(31.0 * deg, 0.0, 0.0, 1_000e3, 25_000e3, 0.0).unwrap_err();
    assert!(
        matches!(err, OrbitError::PerigeeAboveApogee { .. }),
        "{err}"
    );
    let err = KeplerOrbit::from_heights(31.0 * deg, 0.0, 0.0, 25_000e3, -10e3, 0.0).unwrap_err();
    assert!(
        matches!(err, OrbitError::PerigeeInsideEarth { .. }),
        "{err}"
    );
    let bad = KeplerElements {
        semi_major_axis_m: -1.0,
        eccentricity: 0.1,
        inclination_rad: 0.0,
        raan_rad: 0.0,
        arg_perigee_rad: 0.0,
        perigee_time_s: 0.0,
    };
    assert!(matches!(
        KeplerOrbit::from_elements(bad, MU_EARTH_M3_PER_S2),
        Err(OrbitError::BadSemiMajorAxis { .. })
    ));
}

#[test]
fn the_osculating_orbit_of_a_state_has_the_elements_it_came_from() {
    // RV2COE inverts COE2RV: the state of known elements at any time gives those elements
    // back (angles modulo 2 pi, the perigee time modulo the period).
    let deg = std::f64::consts::PI / 180.0;
    let elements = KeplerElements {
        semi_major_axis_m: 20_000e3,
        eccentricity: 0.6,
        inclination_rad: 63.4 * deg,
        raan_rad: 250.0 * deg,
        arg_perigee_rad: 270.0 * deg,
        perigee_time_s: 1234.0,
    };
    let orbit = KeplerOrbit::from_elements(elements, MU_EARTH_M3_PER_S2).unwrap();
    let wrap = |x: f64| x.rem_euclid(2.0 * std::f64::consts::PI);
    for t in [0.0, 5_000.0, 17_000.0, 40_000.0] {
        let sv = orbit.state(t).unwrap();
        let osc = KeplerOrbit::osculating(&sv, t, MU_EARTH_M3_PER_S2).unwrap();
        let e = osc.elements();
        assert!((e.semi_major_axis_m - 20_000e3).abs() < 1e-3, "{t}: {e:?}");
        assert!((e.eccentricity - 0.6).abs() < 1e-12, "{t}: {e:?}");
        assert!((e.inclination_rad - 63.4 * deg).abs() < 1e-12, "{t}: {e:?}");
        assert!((wrap(e.raan_rad) - 250.0 * deg).abs() < 1e-12, "{t}: {e:?}");
        assert!(
            (wrap(e.arg_perigee_rad) - 270.0 * deg).abs() < 1e-11,
            "{t}: {e:?}"
        );
        let period = orbit.period_s();
        let dtp = (e.perigee_time_s - 1234.0).rem_euclid(period);
        assert!(dtp.min(period - dtp) < 1e-6, "{t}: {e:?}");
        let back = osc.state(t).unwrap();
        assert!((back.position_m - sv.position_m).norm() < 1e-6);
    }
    // Escape speed is not an elliptic orbit.
    let mut fast = orbit.state(0.0).unwrap();
    fast.velocity_m_per_s *= 2.0;
    assert!(KeplerOrbit::osculating(&fast, 0.0, MU_EARTH_M3_PER_S2).is_err());
}
