//! The ionospheric model against the paper (Asaki et al. 2007: eqs 3-8, 3-9, 3-13, 4-1,
//! section 4.1.1, table 4-1) and the figure-4-2 anchors of our `C_i` model (docs/ARCHITECTURE.md,
//! "Reading the paper"). Expectations are hand-computed
//! values and the paper's formulas, never the code's own output.

use std::f64::consts::PI;
use std::time::Instant;

use stations::ionosphere::{
    IonosphereParams, IonosphereScreen, KAPPA_M3_S2, LocalClock, TECU, dispersive_delay_s,
    eq_3_8_phase_rms_rad, ms_tid_amplitude_tecu, structure_coefficient,
    structure_coefficient_at_latitude, zenith_at_height,
};
use stations::troposphere::{PiercePlan, SPEED_OF_LIGHT_M_S};

const DEG: f64 = PI / 180.0;

fn fixed(c_i: f64) -> IonosphereParams {
    IonosphereParams {
        fixed_c_i_tecu: Some(c_i),
        ..IonosphereParams::paper_default()
    }
}

/// A clock whose value does not matter (fixed C_i).
fn clock() -> LocalClock {
    LocalClock::from_parts(23.0, 1.0 + 23.0 / 24.0, -105.0 * DEG)
}

/// Phase (rad) of slant TEC (el m^-2) at frequency nu: 2 pi nu |tau| with tau of eq 4-1.
fn phase_rad(tec: f64, nu: f64) -> f64 {
    2.0 * PI * KAPPA_M3_S2 * tec / (SPEED_OF_LIGHT_M_S * nu)
}

#[test]
fn table_4_1_defaults() {
    let p = IonosphereParams::paper_default();
    assert_eq!(p.screen_height_m, 300e3);
    assert_eq!(p.speed_m_s, 100.0);
    assert_eq!(p.tid_wavelength_m, 200e3);
    assert_eq!(p.grid_spacing_m, 150.0);
    assert_eq!(p.inner_scale_m, 76.8e3);
    assert_eq!(p.static_vtec_sigma_tecu, 6.0);
    assert_eq!(p.static_height_m, 450e3);
    assert_eq!(p.earth_radius_m, 6371e3);
    assert_eq!(p.fixed_c_i_tecu, None);
    // From the pole toward the equator.
    assert_eq!(IonosphereParams::travel_azimuth_rad(34.0 * DEG), PI);
    assert_eq!(IonosphereParams::travel_azimuth_rad(-30.0 * DEG), 0.0);
}

/// Eq 3-9 by hand: 6371/6671 sin 45 = 0.675307, asin = 42.478 deg (the paper rounds to 43);
/// pierce distance 6371 km x (45 - 42.478) deg = 280.43 km; sec Z_F at 450 km:
/// asin(6371/6821 sin 45) = 41.335 deg, sec = 1.33180.
#[test]
fn eq_3_9_geometry_and_static_mapping() {
    let p = IonosphereParams::paper_default();
    let zi = p.screen_zenith_rad(45.0 * DEG);
    assert!((zi / DEG - 42.478).abs() < 0.001, "{}", zi / DEG);
    assert!((zenith_at_height(45.0 * DEG, 300e3, 6371e3) - zi).abs() < 1e-15);
    let (e, n) = p.pierce_offset_m(90.0 * DEG, 45.0 * DEG);
    assert!((e - 280.43e3).abs() < 20.0 && n.abs() < 1e-6, "{e} {n}");
    let (e, n) = p.pierce_offset_m(180.0 * DEG, 45.0 * DEG);
    assert!(e.abs() < 1e-6 && (n + 280.43e3).abs() < 20.0, "{e} {n}");
    assert!((1.0 / p.static_zenith_rad(45.0 * DEG).cos() - 1.33180).abs() < 1e-4);

    // Static term: the per-pass VTEC error times sec Z_F; zenith -> VTEC itself.
    let mut plan = PiercePlan::new();
    plan.push_line_of_sight(0.0, 0.0, 0.0);
    let s = IonosphereScreen::generate(&p, &plan, 40.0 * DEG, clock(), 3).unwrap();
    let v = s.static_vtec_el_m2();
    assert!(v.is_finite() && v != 0.0);
    assert!((s.static_tec(0.0) - v).abs() < 1e-9 * v.abs());
    assert!((s.static_tec(45.0 * DEG) / v - 1.33180).abs() < 1e-4);
    assert!(s.static_tec(1.7).is_nan());
    // Its spread over passes: N(0, 6 TECU).
    let n = 400;
    let var: f64 = (0..n)
        .map(|seed| {
            IonosphereScreen::generate(&fixed(1.6e-5), &plan, 40.0 * DEG, clock(), seed)
                .unwrap()
                .static_vtec_el_m2()
                .powi(2)
        })
        .sum::<f64>()
        / n as f64;
    let sigma = var.sqrt() / TECU;
    // Standard error of a sigma estimate from 400 samples: 6 / sqrt(800) = 0.21 TECU.
    assert!((sigma - 6.0).abs() < 0.7, "sigma {sigma} TECU");
}

/// Eq 4-1: 1 TECU at 1 GHz -> -40.3 x 1e16 / (c 1e18) = -1.3443e-9 s (a phase advance).
#[test]
fn dispersive_delay_eq_4_1() {
    let tau = dispersive_delay_s(TECU, 1e9);
    assert!((tau + 1.34426e-9).abs() < 1e-13, "{tau}");
    // 1/nu^2 scaling.
    assert!((dispersive_delay_s(TECU, 2e9) / tau - 0.25).abs() < 1e-12);
}

/// The C_i model: median 1.6e-5 over a year of local times, maximum 1e-4 at winter night.
#[test]
fn structure_coefficient_anchors() {
    // 0.05-h x 0.25-day grid over one year.
    let mut v = Vec::new();
    let mut best = (0.0, 0.0, 0.0);
    for i in 0..480 {
        let lt = (i as f64 + 0.5) * 0.05;
        for j in 0..1461 {
            let d = 1.0 + (j as f64 + 0.5) * 0.25;
            let c = structure_coefficient(lt, d);
            if c > best.0 {
                best = (c, lt, d);
            }
            v.push(c);
        }
    }
    v.sort_by(f64::total_cmp);
    let median = v[v.len() / 2];
    println!(
        "C_i: min {:.3e}, 10 % {:.3e}, median {median:.4e}, 90 % {:.3e}, max {:.4e} at LT {:.2} h, day {:.1}",
        v[0],
        v[v.len() / 10],
        v[9 * v.len() / 10],
        best.0,
        best.1,
        best.2
    );
    assert!((median / 1.6e-5 - 1.0).abs() < 0.01, "median {median}");
    assert!((best.0 / 1e-4 - 1.0).abs() < 1e-3, "max {}", best.0);
    // At night (22-24 h local) in northern winter (December / January).
    assert!((22.0..24.0).contains(&best.1), "peak LT {}", best.1);
    assert!(best.2 > 335.0 || best.2 < 15.0, "peak day {}", best.2);
    // Night above day, winter above summer.
    assert!(structure_coefficient(0.0, 10.0) > 3.0 * structure_coefficient(12.0, 10.0));
    assert!(structure_coefficient(23.0, 355.0) > 1.5 * structure_coefficient(23.0, 172.0));
    // Smooth and periodic: no step across midnight or the new year.
    let a = structure_coefficient(23.999_999, 100.0);
    let b = structure_coefficient(24.000_001, 100.0);
    assert!((a - b).abs() < 1e-6 * a);
    assert!((structure_coefficient(2.0, 0.5) - structure_coefficient(2.0, 365.75)).abs() < 1e-12);
    // Southern hemisphere: the season shifted by half a year.
    let south = structure_coefficient_at_latitude(23.0, 355.0 - 182.625, -30.0 * DEG);
    assert!((south - 1e-4).abs() < 1e-9);
    // MS-TID amplitude C_i / 1e-4 x 1 TECU.
    assert_eq!(ms_tid_amplitude_tecu(1e-4), 1.0);
    assert!((ms_tid_amplitude_tecu(1.6e-5) - 0.16).abs() < 1e-12);
}

/// Local time from the start epoch and the station longitude: 2007-01-01 23:00 UTC at 105 deg
/// W is 16:00 local mean time on day 1.958; C_i follows the clock.
#[test]
fn local_clock_and_c_i_in_time() {
    let start: hifitime::Epoch = "2007-01-01T23:00:00 UTC".parse().unwrap();
    let c = LocalClock::new(start, -105.0 * DEG);
    assert!((c.local_time_h(0.0) - 16.0).abs() < 1e-9);
    assert!((c.day_of_year(0.0) - (1.0 + 23.0 / 24.0)).abs() < 1e-9);
    assert!((c.local_time_h(9.0 * 3600.0) - 1.0).abs() < 1e-9);
    let mut plan = PiercePlan::new();
    plan.push_line_of_sight(0.0, 0.0, 0.0);
    let s = IonosphereScreen::generate(&IonosphereParams::paper_default(), &plan, 34.0 * DEG, c, 1)
        .unwrap();
    for t in [0.0, 7.0 * 3600.0, 15.0 * 3600.0] {
        let lt = (16.0 + t / 3600.0) % 24.0;
        let expect = structure_coefficient(lt, 1.0 + 23.0 / 24.0 + t / 86400.0);
        assert!((s.c_i_tecu(t) / expect - 1.0).abs() < 1e-9);
        assert!((s.ms_tid_amplitude_tecu(t) - expect / 1e-4).abs() < 1e-9);
    }
}

/// MS-TID: period lambda / v = 2000 s from zero crossings of a fixed line of sight, wavelength
/// 200 km from a snapshot along the meridian, southward travel, amplitude C_i / 1e-4 TECU.
#[test]
fn ms_tid_wave() {
    let c_i = 5e-5; // amplitude 0.5 TECU
    let p = fixed(c_i);
    let mut plan = PiercePlan::new();
    plan.push_line_of_sight(0.0, 0.0, 0.0);
    plan.push_line_of_sight(54_000.0, 0.0, 0.0);
    let s = IonosphereScreen::generate(&p, &plan, 38.0 * DEG, clock(), 11).unwrap();
    // Zenith: no slant factor. 15 h at 1 s.
    let x: Vec<f64> = (0..54_000)
        .map(|i| s.ms_tid_tec(i as f64, 0.0, 0.0) / TECU)
        .collect();
    let crossings = x.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
    let period = 2.0 * 54_000.0 / crossings as f64;
    assert!((period - 2000.0).abs() < 40.0, "period {period} s");
    let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    assert!((peak - 0.5).abs() < 1e-3, "peak {peak}");
    assert!((rms - 0.5 / 2f64.sqrt()).abs() < 5e-3, "rms {rms}");
    // Snapshot along the meridian: crossings every lambda / 2 = 100 km.
    let snap: Vec<f64> = (0..2000)
        .map(|i| s.ms_tid_vtec_at(100.0, 0.0, -1000e3 + i as f64 * 1000.0))
        .collect();
    let n = snap.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
    assert!(n == 20 || n == 19 || n == 21, "{n} crossings in 2000 km");
    // Southward: what the point 50 km north sees now reaches the station 500 s later; the
    // wave is constant along east-west lines.
    for t in [0.0, 123.0, 4567.0] {
        let north = s.ms_tid_vtec_at(t, 0.0, 50e3);
        let later = s.ms_tid_vtec_at(t + 500.0, 0.0, 0.0);
        assert!((north - later).abs() < 1e-6 * TECU, "{north} {later}");
        let east = s.ms_tid_vtec_at(t, 300e3, 0.0);
        assert!((east - s.ms_tid_vtec_at(t, 0.0, 0.0)).abs() < 1e-6 * TECU);
    }
    // Southern hemisphere: northward.
    let s2 = IonosphereScreen::generate(&p, &plan, -33.0 * DEG, clock(), 11).unwrap();
    let south = s2.ms_tid_vtec_at(10.0, 0.0, -50e3);
    assert!((south - s2.ms_tid_vtec_at(510.0, 0.0, 0.0)).abs() < 1e-6 * TECU);
    // Slant: sqrt(sec Z_i) on the pierce-point value.
    let (e, nn) = p.pierce_offset_m(90.0 * DEG, 60.0 * DEG);
    let zi = p.screen_zenith_rad(60.0 * DEG);
    let slant = s.ms_tid_tec(77.0, 90.0 * DEG, 60.0 * DEG);
    assert!((slant - s.ms_tid_vtec_at(77.0, e, nn) / zi.cos().sqrt()).abs() < 1e-6 * TECU);
}

/// Ensemble structure function of the Kolmogorov TEC screen along the flow (frozen flow:
/// D(v tau) from the time series of a fixed zenith line of sight over 15 h) and across it,
/// against C_i^2 min(rho, L1)^5/3. Tolerance 15 %, asserted to be at least 3 standard errors
/// of the ensemble mean (measured from the per-seed spread) at every lag.
#[test]
fn tec_screen_structure_function() {
    let c_i = 1.6e-5;
    let p = fixed(c_i);
    let spectrum = p.unit_spectrum();
    let seeds = 36u64;
    let n = 54_000usize;
    let lags_s = [20usize, 50, 100, 200, 1500, 2000, 3000];
    let cross_m = [5e3, 20e3, 200e3];
    let mut along = vec![Vec::new(); lags_s.len()];
    let mut across = vec![Vec::new(); cross_m.len()];
    for seed in 0..seeds {
        let mut plan = PiercePlan::new();
        for i in 0..n {
            plan.push_line_of_sight(i as f64, 0.0, 0.0);
            if i % 10 == 0 {
                for &c in &cross_m {
                    plan.push_offset(i as f64, c, 0.0);
                }
            }
        }
        let s = IonosphereScreen::generate_with_spectrum(
            &p,
            &spectrum,
            &plan,
            40.0 * DEG,
            clock(),
            seed,
        )
        .unwrap();
        let x: Vec<f64> = (0..n)
            .map(|i| s.turbulence_tec(i as f64, 0.0, 0.0) / TECU)
            .collect();
        for (k, &lag) in lags_s.iter().enumerate() {
            let d = (0..n - lag)
                .map(|i| (x[i + lag] - x[i]).powi(2))
                .sum::<f64>()
                / (n - lag) as f64;
            along[k].push(d);
        }
        for (k, &c) in cross_m.iter().enumerate() {
            let m = n / 10;
            let d = (0..m)
                .map(|j| {
                    let t = (10 * j) as f64;
                    (s.turbulence_vtec_at(t, c, 0.0) / TECU - x[10 * j]).powi(2)
                })
                .sum::<f64>()
                / m as f64;
            across[k].push(d);
        }
    }
    let stats = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|d| (d - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
        (m, (var / v.len() as f64).sqrt())
    };
    let tol = 0.15;
    let mut slope_pts = Vec::new();
    for (k, &lag) in lags_s.iter().enumerate() {
        let rho = p.speed_m_s * lag as f64;
        let expect = p.structure_function_tecu2(c_i, rho);
        let (m, se) = stats(&along[k]);
        println!(
            "along rho {:6.0} km: D / C_i^2 min(rho,L1)^5/3 = {:.3} +- {:.3} (standard error)",
            rho / 1e3,
            m / expect,
            se / expect
        );
        assert!(tol * expect >= 3.0 * se, "ensemble too small at {rho}");
        assert!(
            (m / expect - 1.0).abs() < tol,
            "along rho {rho}: {}",
            m / expect
        );
        if rho <= 20e3 {
            slope_pts.push((rho.ln(), m.ln()));
        }
    }
    for (k, &c) in cross_m.iter().enumerate() {
        let expect = p.structure_function_tecu2(c_i, c);
        let (m, se) = stats(&across[k]);
        println!(
            "across rho {:6.0} km: D / C_i^2 min(rho,L1)^5/3 = {:.3} +- {:.3}",
            c / 1e3,
            m / expect,
            se / expect
        );
        assert!(tol * expect >= 3.0 * se, "ensemble too small across {c}");
        assert!(
            (m / expect - 1.0).abs() < tol,
            "across rho {c}: {}",
            m / expect
        );
    }
    // Least-squares slope in log-log over 2-20 km.
    let np = slope_pts.len() as f64;
    let (mx, my) = slope_pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / np, b + p.1 / np));
    let slope = slope_pts
        .iter()
        .map(|p| (p.0 - mx) * (p.1 - my))
        .sum::<f64>()
        / slope_pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!("slope 2-20 km: {slope:.3}");
    assert!((slope - 5.0 / 3.0).abs() < 0.08, "slope {slope}");
    // Saturation: 150, 200 and 300 km agree with each other.
    let d150 = stats(&along[4]).0;
    let d300 = stats(&along[6]).0;
    assert!((d300 / d150 - 1.0).abs() < 0.15, "{d150} {d300}");
}

/// Eq 3-8 on a synthetic pair 2 deg apart at Z_g = 45 deg, T_swt = 60 s, 8.4 GHz, C_i = 1.6e-5:
/// the RMS of [TEC_target(t) - TEC_cal(t - T/2)] of the Kolmogorov screen as phase equals
/// eq 3-8 (its sqrt(D) form) within 25 %. The target is placed upwind of the calibrator along
/// the flow (azimuths 90 deg -/+ dA/2 at the same zenith angle) so that the pierce separation
/// and the flow displacement v T/2 add as in eq 3-8. The MS-TID difference adds
/// sqrt(2) A sin(pi delta / lambda) sqrt(sec Z_i) with delta the same total separation.
#[test]
fn eq_3_8_pair_two_degrees() {
    let c_i = 1.6e-5;
    let p = fixed(c_i);
    let nu = 8.4e9;
    let t_swt = 60.0;
    let zg = 45.0 * DEG;
    let theta = 2.0 * DEG;
    // Same zenith angle, azimuths differing by dA: cos theta = cos^2 Z + sin^2 Z cos dA.
    let da = ((theta.cos() - zg.cos().powi(2)) / zg.sin().powi(2)).acos();
    let (az_t, az_c) = (90.0 * DEG - da / 2.0, 90.0 * DEG + da / 2.0);
    let n = 54_000usize;
    let half = (t_swt / 2.0) as usize;
    let expect = eq_3_8_phase_rms_rad(&p, c_i, zg, t_swt, theta, nu);
    // Hand value: sec Z_i = 1.35587, rho = 3000 + 300e3 x 0.034907 x 1.35587 = 17199 m,
    // 2 pi 40.3 x 1.6e11 x 1.16442 / (c 8.4e9) x 17199^(5/6) = 0.06341 rad.
    assert!((expect - 0.06341).abs() < 0.0001, "eq 3-8 {expect}");
    let spectrum = p.unit_spectrum();
    let seeds = 4u64;
    let (mut turb, mut tid) = (0.0, 0.0);
    let mut timing = f64::INFINITY;
    for seed in 0..seeds {
        let mut plan = PiercePlan::new();
        for i in 0..n {
            plan.push_line_of_sight(i as f64, az_t, zg);
            plan.push_line_of_sight(i as f64, az_c, zg);
        }
        let t0 = Instant::now();
        let s = IonosphereScreen::generate_with_spectrum(
            &p,
            &spectrum,
            &plan,
            40.0 * DEG,
            clock(),
            seed,
        )
        .unwrap();
        let mut acc = 0.0;
        for i in 0..n {
            acc += s.dynamic_tec(i as f64, az_t, zg) + s.dynamic_tec(i as f64, az_c, zg);
        }
        timing = timing.min(t0.elapsed().as_secs_f64());
        assert!(acc.is_finite());
        for i in half..n {
            let (t, tc) = (i as f64, (i - half) as f64);
            let dt = s.turbulence_tec(t, az_t, zg) - s.turbulence_tec(tc, az_c, zg);
            let dm = s.ms_tid_tec(t, az_t, zg) - s.ms_tid_tec(tc, az_c, zg);
            turb += phase_rad(dt, nu).powi(2);
            tid += phase_rad(dm, nu).powi(2);
        }
    }
    let m = (seeds as usize * (n - half)) as f64;
    let (turb, tid) = ((turb / m).sqrt(), (tid / m).sqrt());
    // The pierce separation actually realised (spherical geometry) plus v T/2.
    let (e1, n1) = p.pierce_offset_m(az_t, zg);
    let (e2, n2) = p.pierce_offset_m(az_c, zg);
    let delta = (e1 - e2).hypot(n1 - n2) + p.speed_m_s * t_swt / 2.0;
    let sec_zi = 1.0 / p.screen_zenith_rad(zg).cos();
    let tid_expect = phase_rad(
        2f64.sqrt() * ms_tid_amplitude_tecu(c_i) * TECU * (PI * delta / p.tid_wavelength_m).sin(),
        nu,
    ) * sec_zi.sqrt();
    println!(
        "eq 3-8: {expect:.4} rad; Kolmogorov screen {turb:.4} rad ({:.3}); MS-TID {tid:.4} rad (expected {tid_expect:.4}); total {:.4} rad = {:.2} deg; separation {:.1} km",
        turb / expect,
        turb.hypot(tid),
        turb.hypot(tid) / DEG,
        delta / 1e3
    );
    println!(
        "generate + {} evaluations: {:.1} ms (best of {seeds})",
        2 * n,
        timing * 1e3
    );
    assert!((turb / expect - 1.0).abs() < 0.25, "{turb} vs {expect}");
    assert!(
        (tid / tid_expect - 1.0).abs() < 0.02,
        "{tid} vs {tid_expect}"
    );
}

#[test]
fn bad_inputs() {
    let p = IonosphereParams::paper_default();
    let mut plan = PiercePlan::new();
    assert!(IonosphereScreen::generate(&p, &plan, 0.5, clock(), 1).is_err());
    plan.push_line_of_sight(0.0, 0.0, 2.0);
    assert!(IonosphereScreen::generate(&p, &plan, 0.5, clock(), 1).is_err());
    let bad = IonosphereParams {
        speed_m_s: -1.0,
        ..p
    };
    assert!(bad.validate().is_err());
    let mut plan = PiercePlan::new();
    plan.push_line_of_sight(0.0, 0.0, 0.3);
    let s = IonosphereScreen::generate(&p, &plan, 0.5, clock(), 1).unwrap();
    assert!(s.dynamic_tec(0.0, 0.0, 0.3).is_finite());
    assert!(s.covers(0.0, 0.0, 0.3));
    assert!(s.dynamic_tec(0.0, 0.0, -0.1).is_nan());
    assert!(s.dynamic_tec(f64::NAN, 0.0, 0.1).is_nan());
}
