//! Geometric error models: draw statistics, the OD function's constraints, a hand-checkable
//! sign, and the delay magnitudes against table 3-1 of Asaki et al. (2007) through the paper's
//! closed forms (eq 3-15 / 3-16 and eq 3-19 / 3-20). Run with `--nocapture` for the numbers.

use std::f64::consts::PI;

use nalgebra::Vector3;
use recordings::SPEED_OF_LIGHT_M_S;
use stations::eop::EopOffsets;
use stations::frames::{EARTH_ROTATION_RATE_RAD_PER_S, source_unit_vector};
use stations::geometric_errors::{
    CalibratorPositionError, EopErrorDraw, GeometricErrorConfig, GeometricErrors, OdErrorModel,
    OrbitFrame, RAD_PER_MAS, StationPositionError, ground_position_delay_s,
    source_direction_delay_s, tangent_axes,
};
use stations::orbit::KeplerOrbit;
use stations::time::ObservingEpoch;
use stations::vlba::GroundStation;

const START: &str = "2007-01-01T23:00:00 UTC";
const C: f64 = SPEED_OF_LIGHT_M_S;
const DEG: f64 = PI / 180.0;
/// Table 3-1's conditions: 43 GHz, 2 deg separation, 25000-km baseline.
const NU_HZ: f64 = 43e9;
const SEPARATION_RAD: f64 = 2.0 * DEG;
const BASELINE_M: f64 = 25_000e3;

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn std(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

fn seed(k: usize) -> u64 {
    0x5eed_0000_0000 + k as u64 * 7919
}

/// A synthetic station on the WGS84 surface at latitude 34 deg, longitude -107 deg.
fn station() -> GroundStation {
    let (lat, lon) = (34.0 * DEG, -107.0 * DEG);
    let xyz = sofars::coords::gd2gc(1, lon, lat, 2000.0).expect("gd2gc");
    GroundStation::from_itrf("SY", "synthetic", Vector3::from(xyz)).expect("station")
}

fn epoch() -> ObservingEpoch {
    ObservingEpoch::parse_utc(START).expect("epoch")
}

#[test]
fn station_position_offsets_have_the_configured_sigmas_per_local_axis() {
    let st = station();
    let [e, n, u] = st.enu_axes();
    let (sh, sv) = (3e-3, 1e-2);
    let n_draws = 20_000;
    let mut comps = [vec![], vec![], vec![]];
    for k in 0..n_draws {
        let d = StationPositionError::draw(seed(k), sh, sv, &st);
        let v = d.itrf();
        // Independently of `enu_m`: project the ITRF offset on the local axes.
        for (c, axis) in comps.iter_mut().zip([e, n, u]) {
            c.push(v.dot(&axis));
        }
        for (i, axis) in [e, n, u].iter().enumerate() {
            assert!((d.enu_m[i] - v.dot(axis)).abs() < 1e-15);
        }
    }
    let measured: Vec<f64> = comps.iter().map(|c| std(c)).collect();
    println!(
        "station offsets: sigma E {:.4} mm, N {:.4} mm, U {:.4} mm (configured 3, 3, 10 mm)",
        measured[0] * 1e3,
        measured[1] * 1e3,
        measured[2] * 1e3
    );
    for (m, want) in measured.iter().zip([sh, sh, sv]) {
        assert!((m / want - 1.0).abs() < 0.03, "{m} vs {want}");
    }
    for c in &comps {
        assert!(mean(c).abs() < 4.0 * std(c) / (n_draws as f64).sqrt());
    }
    // Deterministic in the seed.
    assert_eq!(
        StationPositionError::draw(42, sh, sv, &st),
        StationPositionError::draw(42, sh, sv, &st)
    );
    assert_ne!(
        StationPositionError::draw(42, sh, sv, &st),
        StationPositionError::draw(43, sh, sv, &st)
    );
}

#[test]
fn eop_draws_have_their_sigmas() {
    let cfg = GeometricErrorConfig::default();
    let n_draws = 20_000;
    let draws: Vec<EopOffsets> = (0..n_draws)
        .map(|k| {
            EopErrorDraw::draw(
                seed(k),
                cfg.sigma_celestial_pole_rad,
                cfg.sigma_polar_motion_rad,
                cfg.sigma_ut1_s,
            )
        })
        .collect();
    let cols: [(&str, Vec<f64>, f64); 5] = [
        (
            "dX",
            draws.iter().map(|d| d.dx_rad).collect(),
            0.3 * RAD_PER_MAS,
        ),
        (
            "dY",
            draws.iter().map(|d| d.dy_rad).collect(),
            0.3 * RAD_PER_MAS,
        ),
        (
            "xp",
            draws.iter().map(|d| d.xp_rad).collect(),
            0.3 * RAD_PER_MAS,
        ),
        (
            "yp",
            draws.iter().map(|d| d.yp_rad).collect(),
            0.3 * RAD_PER_MAS,
        ),
        ("UT1", draws.iter().map(|d| d.ut1_s).collect(), 0.02e-3),
    ];
    for (name, v, want) in &cols {
        let s = std(v);
        println!("EOP {name}: sigma/configured = {:.4}", s / want);
        assert!((s / want - 1.0).abs() < 0.03, "{name}: {s} vs {want}");
        assert!(mean(v).abs() < 4.0 * want / (n_draws as f64).sqrt());
    }
}

#[test]
fn calibrator_offsets_have_their_sigma_per_axis() {
    let (ra, dec) = (90.0 * DEG, 59.0 * DEG);
    let sigma = 0.3 * RAD_PER_MAS;
    let s = source_unit_vector(ra, dec);
    let [e, n] = tangent_axes(ra, dec);
    let n_draws = 20_000;
    let (mut east, mut north, mut total) = (vec![], vec![], vec![]);
    for k in 0..n_draws {
        let c = CalibratorPositionError::draw(seed(k), sigma);
        // Measured on the a priori direction itself, and via the a priori (RA, Dec).
        let a = c.apriori_direction(ra, dec);
        east.push(a.dot(&e));
        north.push(a.dot(&n));
        total.push(a.cross(&s).norm());
        let (ra_a, dec_a) = c.apriori_ra_dec(ra, dec);
        assert!(((ra_a - ra) * dec.cos() - c.east_rad).abs() < 1e-6 * sigma);
        assert!((dec_a - dec - c.north_rad).abs() < 1e-6 * sigma);
    }
    let (se, sn, st) = (std(&east) / sigma, std(&north) / sigma, rms(&total) / sigma);
    println!(
        "calibrator: sigma east {se:.4}, north {sn:.4} (x 0.3 mas per axis); RMS total offset \
         {st:.4} x 0.3 mas (sqrt 2 = 1.4142)"
    );
    assert!((se - 1.0).abs() < 0.03 && (sn - 1.0).abs() < 0.03);
    assert!((st / 2f64.sqrt() - 1.0).abs() < 0.03);
}

#[test]
fn od_rss_is_odda_at_apogee_and_a_quarter_at_perigee() {
    for odda in [0.02, 0.04, 0.32] {
        let od = OdErrorModel { odda_m: odda };
        let rss = |nu: f64| {
            let d = od.displacement_rtn_m(nu);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        };
        assert!((rss(PI) - odda).abs() < 1e-12);
        assert!((rss(-PI) - odda).abs() < 1e-12);
        assert!((rss(0.0) - odda / 4.0).abs() < 1e-12);
        assert!((rss(PI) / rss(0.0) - 4.0).abs() < 1e-12);
        // Smooth and bounded: no jumps between neighbouring anomalies, RSS within [1/4, 1].
        let mut prev = od.displacement_rtn_m(-PI);
        for k in 1..=3600 {
            let nu = -PI + 2.0 * PI * k as f64 / 3600.0;
            let d = od.displacement_rtn_m(nu);
            let step =
                ((d[0] - prev[0]).powi(2) + (d[1] - prev[1]).powi(2) + (d[2] - prev[2]).powi(2))
                    .sqrt();
            assert!(step < odda * 2.0 * PI / 3600.0 * 2.0, "jump at nu = {nu}");
            assert!(rss(nu) >= odda / 4.0 - 1e-15 && rss(nu) <= odda + 1e-15);
            prev = d;
        }
    }
    // On the VSOP-2 orbit, in GCRS axes.
    let orbit = KeplerOrbit::vsop2(0.0);
    let od = OdErrorModel { odda_m: 0.04 };
    let perigee = od.displacement_gcrs_m(&orbit, 0.0).expect("perigee");
    let apogee = od
        .displacement_gcrs_m(&orbit, orbit.period_s() / 2.0)
        .expect("apogee");
    println!(
        "OD on VSOP-2: |d| perigee {:.6} m, apogee {:.6} m, ratio {:.12}",
        perigee.norm(),
        apogee.norm(),
        apogee.norm() / perigee.norm()
    );
    assert!((apogee.norm() - 0.04).abs() < 1e-12);
    assert!((apogee.norm() / perigee.norm() - 4.0).abs() < 1e-9);
    // The RTN components come back out of the GCRS vector.
    let t = 3000.0;
    let axes = orbit.rtn_axes(t).expect("axes");
    let d = od.displacement_gcrs_m(&orbit, t).expect("d");
    let want = od.displacement_rtn_m(orbit.true_anomaly_rad(t).expect("nu"));
    for i in 0..3 {
        assert!((d.dot(&axes[i]) - want[i]).abs() < 1e-15);
    }
}

#[test]
fn a_station_truly_one_metre_nearer_the_source_has_minus_one_metre_over_c() {
    let s = source_unit_vector(1.3, 0.4);
    // a priori = true - 1 m toward s: offset (a priori - true) = -s.
    assert!((ground_position_delay_s(&(-s), &s) + 1.0 / C).abs() < 1e-24);
    // Through the aggregate, with no EOP error: the offset expressed in ITRF.
    let errors = GeometricErrors::new(
        &epoch(),
        (0.0, 60.0),
        60.0,
        EopOffsets::default(),
        CalibratorPositionError::default(),
        OdErrorModel { odda_m: 0.0 },
    )
    .expect("errors");
    let st = station();
    let m = errors
        .true_frames()
        .frame(10.0)
        .expect("frame")
        .itrs_to_gcrs;
    let offset_itrf = -(m.transpose() * s);
    let r_true = m * st.itrf_m;
    let d = errors
        .ground_delay_itrf_s(10.0, &st.itrf_m, &offset_itrf, &r_true, &s, &s)
        .expect("delays");
    println!(
        "sign test: tau = {:.6e} s, -1 m / c = {:.6e} s",
        d.total_s(),
        -1.0 / C
    );
    assert!((d.station_position_s + 1.0 / C).abs() < 1e-18);
    assert!(d.eop_s.abs() < 1e-18);
    assert_eq!(d.source_direction_s, 0.0);
    // The opposite: a priori 1 m nearer the source than the truth, the wave arrives late.
    assert!((ground_position_delay_s(&s, &s) - 1.0 / C).abs() < 1e-24);
    // No direction error, no direction delay.
    let r = Vector3::new(2e7, 1e6, 3e6);
    assert_eq!(source_direction_delay_s(&r, &s, &s), 0.0);
}

#[test]
fn totals_equal_the_definition() {
    let cfg = GeometricErrorConfig::default();
    let ep = epoch();
    let errors = GeometricErrors::draw(&cfg, 11, 12, &ep, (0.0, 3600.0), 300.0).expect("errors");
    let st = station();
    let offset = StationPositionError::draw(13, cfg.sigma_horizontal_m, cfg.sigma_vertical_m, &st);
    let (ra, dec) = (90.0 * DEG, 59.0 * DEG);
    let s_true = source_unit_vector(ra, dec);
    let s_ap = errors.calibrator.apriori_direction(ra, dec);
    let t = 1234.0;
    let r_true = errors
        .true_frames()
        .frame(t)
        .expect("f")
        .to_gcrs(&st.itrf_m);
    let r_ap = errors
        .apriori_ground_gcrs_m(t, &st.itrf_m, &offset.itrf())
        .expect("r_ap");
    let g = errors
        .ground_delay_s(t, &st, &offset, &r_true, &s_true, &s_ap)
        .expect("ground");
    // The definition subtracts two ~6e6-m products: rounding ~1e-9 m, so compare to 3 nm.
    let want = -(r_true.dot(&s_true) - r_ap.dot(&s_ap)) / C;
    assert!(
        (g.total_s() - want).abs() < 1e-17,
        "{} vs {want}",
        g.total_s()
    );
    // Space, terrestrial OD frame: r_ap = M' M^T (r + d).
    let orbit = KeplerOrbit::vsop2(0.0);
    let r_sat = orbit.state(t).expect("state").position_m;
    let d = errors.od.displacement_gcrs_m(&orbit, t).expect("d");
    let m = errors.true_frames().frame(t).expect("f").itrs_to_gcrs;
    let m_ap = errors.apriori_frames().frame(t).expect("f").itrs_to_gcrs;
    let r_sat_ap = m_ap * (m.transpose() * (r_sat + d));
    let sp = errors
        .space_delay_s(t, &orbit, &r_sat, &s_true, &s_ap)
        .expect("space");
    let want = -(r_sat.dot(&s_true) - r_sat_ap.dot(&s_ap)) / C;
    // Products of ~3e7 m: rounding ~4e-9 m, so compare to 30 nm.
    assert!(
        (sp.total_s() - want).abs() < 1e-16,
        "{} vs {want}",
        sp.total_s()
    );
    assert!(sp.eop_s != 0.0);
    let celestial = errors.clone().with_orbit_frame(OrbitFrame::Celestial);
    let sc = celestial
        .space_delay_s(t, &orbit, &r_sat, &s_true, &s_ap)
        .expect("space");
    assert_eq!(sc.eop_s, 0.0);
    assert_eq!(sc.orbit_determination_s, sp.orbit_determination_s);
    let want = -(r_sat.dot(&s_true) - (r_sat + d).dot(&s_ap)) / C;
    assert!((sc.total_s() - want).abs() < 1e-16);
}

#[test]
fn a_ut1_error_moves_an_equatorial_point_east_by_omega_r_dut1() {
    // Hand check: UT1 1 ms late in the a priori model -> ERA larger by omega * 1 ms -> the a
    // priori point lies east of the true one by R omega 1 ms = 0.4651 m at R = 6378137 m.
    let dut1 = 1e-3;
    let errors = GeometricErrors::new(
        &epoch(),
        (0.0, 60.0),
        60.0,
        EopOffsets {
            ut1_s: dut1,
            ..EopOffsets::default()
        },
        CalibratorPositionError::default(),
        OdErrorModel { odda_m: 0.0 },
    )
    .expect("errors");
    let x = Vector3::new(6_378_137.0, 0.0, 0.0);
    let m = errors.true_frames().frame(30.0).expect("f").itrs_to_gcrs;
    let east = m * Vector3::new(0.0, 1.0, 0.0);
    let d = errors
        .ground_delay_itrf_s(30.0, &x, &Vector3::zeros(), &(m * x), &east, &east)
        .expect("d");
    let want = 6_378_137.0 * EARTH_ROTATION_RATE_RAD_PER_S * dut1 / C;
    println!(
        "UT1 hand check: tau {:.6e} s, R omega dUT1 / c {:.6e} s",
        d.eop_s, want
    );
    assert!((d.eop_s / want - 1.0).abs() < 1e-4);
}

/// Eq 3-15's first term (and 3-16's 13 deg at 43 GHz, 2 deg, 1 cm): sqrt(2) pi nu dtheta dP / c.
fn paper_position_term_rad(delta_p_m: f64) -> f64 {
    2f64.sqrt() * PI * NU_HZ * SEPARATION_RAD * delta_p_m / C
}

#[test]
fn station_position_term_matches_eq_3_15() {
    // The table's conditions: elevation 45 deg; calibrator at az 0, el 45 deg; target 2 deg
    // higher. The up error projects on the separation with cos(45 deg) = 1/sqrt(2), the
    // north error with sin(45 deg): the sqrt(2) of eq 3-15 with dP^2 = sigma_v^2 + sigma_h^2.
    let cfg = GeometricErrorConfig::default();
    let errors = GeometricErrors::new(
        &epoch(),
        (0.0, 60.0),
        60.0,
        EopOffsets::default(),
        CalibratorPositionError::default(),
        OdErrorModel { odda_m: 0.0 },
    )
    .expect("errors");
    let st = station();
    let t = 20.0;
    let m = errors.true_frames().frame(t).expect("f").itrs_to_gcrs;
    let [_, n, u] = st.enu_axes();
    let dir = |el: f64| m * (n * el.cos() + u * el.sin());
    let (s_c, s_t) = (dir(45.0 * DEG), dir(45.0 * DEG + SEPARATION_RAD));
    let r_true = m * st.itrf_m;
    let phases: Vec<f64> = (0..20_000)
        .map(|k| {
            let off = StationPositionError::draw(
                seed(k),
                cfg.sigma_horizontal_m,
                cfg.sigma_vertical_m,
                &st,
            );
            let tau = |s: &Vector3<f64>| {
                errors
                    .ground_delay_s(t, &st, &off, &r_true, s, s)
                    .expect("d")
                    .baseline_s()
            };
            2.0 * PI * NU_HZ * (tau(&s_t) - tau(&s_c))
        })
        .collect();
    let measured = rms(&phases);
    let paper_1cm = paper_position_term_rad(0.01);
    let paper_rss = paper_position_term_rad(cfg.sigma_vertical_m.hypot(cfg.sigma_horizontal_m));
    println!(
        "station position, 43 GHz, 2 deg: RMS {:.2} deg; eq 3-15 with dP = 1 cm {:.2} deg \
         (eq 3-16: 13), with dP = RSS(1 cm, 3 mm) {:.2} deg",
        measured / DEG,
        paper_1cm / DEG,
        paper_rss / DEG
    );
    assert!((measured / paper_1cm - 1.0).abs() < 0.15);
    assert!((measured / paper_rss - 1.0).abs() < 0.03);
}

#[test]
fn eop_term_matches_eq_3_15_for_25000_km_and_0_2_mas() {
    // A synthetic point fixed in the ITRF at 25000 km on the equator (B of eq 3-15), the EOP
    // error split evenly over UT1 (rotation about the pole: displaces the point east), the
    // celestial pole and polar motion (tilts: displace it north), each group with rotation
    // sigma 0.2/sqrt(3) mas, so the total rotation error has RMS Delta Theta = 0.2 mas. The
    // separation runs at 45 deg between east and north, so the displacement B Delta Theta
    // projects on it with 1/sqrt(2): eq 3-15's sqrt(2) pi nu dtheta B Delta Theta / c.
    let delta_theta = 0.2 * RAD_PER_MAS;
    let sigma_rot = delta_theta / 3f64.sqrt();
    let cfg = GeometricErrorConfig {
        sigma_celestial_pole_rad: sigma_rot,
        sigma_polar_motion_rad: sigma_rot,
        sigma_ut1_s: sigma_rot / EARTH_ROTATION_RATE_RAD_PER_S,
        ..GeometricErrorConfig::default()
    };
    let ep = epoch();
    let t = 40.0;
    let x = Vector3::new(BASELINE_M, 0.0, 0.0);
    let n_draws = 3000;
    let mut phases = Vec::with_capacity(n_draws);
    let mut geometry = None;
    for k in 0..n_draws {
        let errors =
            GeometricErrors::draw(&cfg, seed(k), 0, &ep, (0.0, 60.0), 60.0).expect("errors");
        let (s_c, s_t, r_true) = *geometry.get_or_insert_with(|| {
            let m = errors.true_frames().frame(t).expect("f").itrs_to_gcrs;
            let (u, e, n) = (m * Vector3::x(), m * Vector3::y(), m * Vector3::z());
            let along = (e + n) / 2f64.sqrt();
            (
                u,
                u * SEPARATION_RAD.cos() + along * SEPARATION_RAD.sin(),
                m * x,
            )
        });
        let tau = |s: &Vector3<f64>| {
            let d = errors
                .ground_delay_itrf_s(t, &x, &Vector3::zeros(), &r_true, s, s)
                .expect("d");
            assert_eq!(d.station_position_s, 0.0);
            d.eop_s
        };
        phases.push(2.0 * PI * NU_HZ * (tau(&s_t) - tau(&s_c)));
    }
    let measured = rms(&phases);
    let paper = 2f64.sqrt() * PI * NU_HZ * SEPARATION_RAD * BASELINE_M * delta_theta / C;
    println!(
        "EOP, 43 GHz, 2 deg, B 25000 km, 0.2 mas: RMS {:.2} deg; eq 3-15 {:.2} deg \
         (eq 3-16: 13 sqrt(5.9) = {:.1})",
        measured / DEG,
        paper / DEG,
        13.0 * 5.9f64.sqrt()
    );
    assert!((measured / paper - 1.0).abs() < 0.15);
}

#[test]
fn table_4_1_eop_displacement_of_a_ground_station() {
    // Informational plus a bound: with table 4-1's sigmas (0.3 mas per pole component, 0.02 ms
    // UT1, i.e. 0.3 mas about the pole) the rotation error has RMS ~ sqrt(0.3^2 * 5) mas about
    // all axes combined; a ground station 6370 km from the geocentre moves by ~ 1-2 cm.
    let cfg = GeometricErrorConfig::default();
    let ep = epoch();
    let st = station();
    let mut disp = vec![];
    for k in 0..500 {
        let errors =
            GeometricErrors::draw(&cfg, seed(k), 0, &ep, (0.0, 60.0), 60.0).expect("errors");
        let r = errors
            .true_frames()
            .frame(0.0)
            .expect("f")
            .to_gcrs(&st.itrf_m);
        let r_ap = errors
            .apriori_ground_gcrs_m(0.0, &st.itrf_m, &Vector3::zeros())
            .expect("r_ap");
        disp.push((r_ap - r).norm());
    }
    let d = rms(&disp);
    println!(
        "table 4-1 EOP errors: RMS ground-station displacement {:.2} cm",
        d * 100.0
    );
    assert!(d > 0.5e-2 && d < 3e-2);
}

#[test]
fn calibrator_term_matches_eq_3_19() {
    // Synthetic space baseline of length B turning through a full circle in a plane that
    // contains the target direction: b(phi) = B (cos phi s_t + sin phi p), p perpendicular to
    // s_t. Phase referencing transfers the calibrator's delay error tau_c(b) = code output to
    // the target; the part a target position shift absorbs (here a sin phi term, fitted by
    // least squares per pass) is astrometry, the rest is the separation-dependent residual of
    // eq 3-19: sqrt(2) pi nu dtheta B ds / c (the sqrt 2 is the RMS of cos phi).
    let sigma = 0.3 * RAD_PER_MAS;
    let (ra, dec) = (90.0 * DEG, 59.0 * DEG);
    let s_c = source_unit_vector(ra, dec);
    let [e, n] = tangent_axes(ra, dec);
    let sep_dir = (e + n * 0.37).normalize();
    let s_t = s_c * SEPARATION_RAD.cos() + sep_dir * SEPARATION_RAD.sin();
    let p = s_t.cross(&Vector3::z()).normalize();
    let n_phi = 72;
    let phis: Vec<f64> = (0..n_phi)
        .map(|k| 2.0 * PI * k as f64 / n_phi as f64)
        .collect();
    let mut residuals = vec![];
    for k in 0..5000 {
        let cal = CalibratorPositionError::draw(seed(k), sigma);
        let s_ap = cal.apriori_direction(ra, dec);
        let phase: Vec<f64> = phis
            .iter()
            .map(|&phi| {
                let b = (s_t * phi.cos() + p * phi.sin()) * BASELINE_M;
                // The target's phase error after referencing: minus the calibrator's.
                -2.0 * PI * NU_HZ * source_direction_delay_s(&b, &s_c, &s_ap)
            })
            .collect();
        let a = phase
            .iter()
            .zip(&phis)
            .map(|(x, f)| x * f.sin())
            .sum::<f64>()
            / phis.iter().map(|f| f.sin().powi(2)).sum::<f64>();
        residuals.extend(phase.iter().zip(&phis).map(|(x, f)| x - a * f.sin()));
    }
    let measured = rms(&residuals);
    let paper = 2f64.sqrt() * PI * NU_HZ * SEPARATION_RAD * BASELINE_M * sigma / C;
    println!(
        "calibrator position, 43 GHz, 2 deg, B 25000 km, 0.3 mas per axis: residual RMS \
         {:.2} deg; eq 3-19 {:.2} deg (eq 3-20 / table 3-1: 46)",
        measured / DEG,
        paper / DEG
    );
    assert!((measured / paper - 1.0).abs() < 0.15);
}
