//! Multi-frequency phase referencing (section 5.1) against independent expectations.
//!
//! 1. A controlled case through the real correlator and calibrator: two stations, a
//!    non-dispersive delay drifting through several turns of phase, and a constant TEC offset
//!    dI on station 1 toward both sources. Per eqs 4-1, 4-2 the baseline (0, 1) phase at nu is
//!    phi(nu) = -2 pi nu tau + 2 pi kappa TEC_b / (c nu) with TEC_b = -dI; the calibrator's
//!    phase scaled by r = nu_t / nu_c leaves on the target
//!    phi_t - r phi_c = -2 pi kappa dI / c (1 / nu_t - nu_t / nu_c^2)
//!    (the non-dispersive part cancels exactly, whatever the number of turns).
//! 2. The pipeline on a small ground array, thermal noise off: with only non-dispersive errors
//!    the residual of 43/22-GHz referencing equals that of 43/43 GHz; with only a static
//!    ionosphere the residual grows as |1/nu_t - nu_t/nu_c^2|.

use std::f64::consts::TAU;

use aris::config::{Settings, Sources, load};
use calibrator::Calibrator;
use correlator::{Band, Correlator, CorrelatorConfig, SourceField, SourceModel};
use recordings::{DelayErrors, Flags, KAPPA, LineOfSight, StationSample, SwitchingSchedule};

const C: f64 = 299_792_458.0;

fn wrap(phi: f64) -> f64 {
    phi.sin().atan2(phi.cos())
}

/// The target residual phase of every calibrated fringe in the controlled case.
fn controlled_residuals(nu_t: f64, nu_c: f64, d_tec: f64) -> Vec<f64> {
    let schedule = SwitchingSchedule::new(60, 20, 20).unwrap();
    let field = SourceField {
        ra_rad: 0.3,
        dec_rad: 0.2,
        model: SourceModel::point(1.0),
    };
    let mut corr = Correlator::new(CorrelatorConfig {
        n_stations: 2,
        channel_frequencies_hz: vec![nu_t],
        channel_width_hz: 256e6,
        reference_frequency_hz: nu_t,
        eta: 0.85,
        integration_s: 1.0,
        sources: vec![field.clone(), field],
        seed: 1,
        thermal_noise: false,
        calibrator_band: (nu_c != nu_t).then(|| Band {
            channel_frequencies_hz: vec![nu_c],
            channel_width_hz: 256e6,
            reference_frequency_hz: nu_c,
        }),
    })
    .unwrap();
    let mut cal = Calibrator::new(schedule).with_frequency_ratio(nu_t / nu_c);
    let mut out = Vec::new();
    let duration = 1800;
    let mut seq_fringe = 0;
    for t in 0..duration {
        // A delay drift of 1.5e-13 s/s: 0.39 / 0.20 / 0.08 turn per 60-s cycle at 43 / 22 /
        // 8.4 GHz (so that the phase connects at each), 2.3 turns at 8.4 GHz over the run.
        let tau = 1.5e-13 * f64::from(t) + 1.234e-11;
        for station in 0..2u16 {
            let delay = if station == 0 {
                DelayErrors {
                    troposphere_dynamic_s: tau,
                    ..Default::default()
                }
            } else {
                DelayErrors {
                    ionosphere_static_tec: d_tec,
                    ..Default::default()
                }
            };
            let los = LineOfSight {
                elevation_rad: 1.0,
                azimuth_rad: 0.0,
                sefd_jy: 1000.0,
                flags: Flags::NONE,
                delay,
            };
            let sample = StationSample {
                seq: u64::from(t),
                station,
                t_s: t,
                pointing: schedule.pointing(t),
                position_gcrs_m: [6.4e6 * f64::from(station), 0.0, 0.0],
                los: vec![los, los],
            };
            for f in corr.process(sample).unwrap() {
                assert_eq!(f.seq, seq_fringe);
                seq_fringe += 1;
                out.extend(cal.process(f).unwrap().calibrated);
            }
        }
    }
    out.extend(cal.finish().calibrated);
    assert!(out.len() > 500, "{} calibrated fringes", out.len());
    out.iter()
        .filter(|c| c.flags.is_good())
        .map(|c| (c.vis[0] * c.model.conj()).arg())
        .collect()
}

#[test]
fn a_constant_tec_offset_leaves_the_residual_eq_4_1_predicts() {
    let nu_t = 43e9;
    let d_tec = 0.3e16; // 0.3 TECU on station 1
    for nu_c in [43e9, 22e9, 8.4e9] {
        let expected = wrap(-TAU * KAPPA * d_tec / C * (1.0 / nu_t - nu_t / (nu_c * nu_c)));
        let got = controlled_residuals(nu_t, nu_c, d_tec);
        assert!(got.len() > 500);
        for r in &got {
            assert!(
                wrap(r - expected).abs() < 1e-6,
                "nu_c {} GHz: residual {r} rad, expected {expected} rad",
                nu_c / 1e9
            );
        }
        println!(
            "43 / {:.1} GHz, dI = 0.3 TECU: residual {:.4} rad ({:.1} deg), expected {:.4} rad",
            nu_c / 1e9,
            got[0],
            got[0].to_degrees(),
            expected
        );
    }
}

#[test]
fn without_tec_the_scaled_phase_removes_the_delay_exactly() {
    for nu_c in [22e9, 8.4e9] {
        for r in controlled_residuals(43e9, nu_c, 0.0) {
            assert!(r.abs() < 1e-6, "nu_c {nu_c}: {r}");
        }
    }
}

/// A small ground array, one hour, noise and geometric errors off.
fn small(presets: &[&str]) -> Settings {
    let presets: Vec<String> = presets.iter().map(|p| p.to_string()).collect();
    let (mut s, _) = load(&Sources {
        presets: &presets,
        file: None,
    })
    .unwrap();
    s.ground_stations = ["FD", "KP", "LA", "PT", "OV"].map(String::from).to_vec();
    s.space.clear();
    s.duration_s = 3600;
    s.start_utc = "2007-01-02T04:00:00 UTC".into();
    s.thermal_noise = false;
    s.without_geometric_errors();
    s
}

/// Per-baseline RMS of the residual error phase after phase referencing, rad.
fn residual_rms(s: &Settings) -> Vec<([u16; 2], f64)> {
    let r = aris::threads::run(s, "", false).unwrap();
    r.phases
        .iter()
        .map(|(b, p)| (*b, p.error_after.rms_rad()))
        .collect()
}

#[test]
fn non_dispersive_errors_are_removed_as_well_as_by_same_frequency_referencing() {
    // A calm troposphere (C_w = 0.3), so that the 2-pi adjustment of eq 4-5 always holds at
    // 43 GHz: with C_w = 1 or 2 the 43-GHz phases of this array step by more than pi between
    // calibrator scans on some baselines, where 43/22-GHz referencing, connecting at 22 GHz,
    // does better (see the issue note).
    let tropo_only = |p: &[&str]| {
        let mut s = small(p);
        s.ionosphere = None;
        s.troposphere.screen.c_w = 0.3;
        s
    };
    let same = residual_rms(&tropo_only(&[]));
    // The calibrator at 21.5 GHz: an integer ratio r = 2, for which r (phi + 2 pi k) is
    // r phi modulo 2 pi, so that the unknown whole turns of the first calibrator phase of a
    // connected track do not matter (with a non-integer ratio they leave an offset of
    // 2 pi k (r - round r) per track: see the calibrator crate's overview).
    let mut s = tropo_only(&["mfpr-43-22"]);
    s.calibrator_band.sky_frequency_hz = Some(21.5e9);
    assert_eq!(s.frequency_ratio(), 2.0);
    let multi = residual_rms(&s);
    assert_eq!(same.len(), multi.len());
    for ((b, a), (_, m)) in same.iter().zip(&multi) {
        assert!(*a > 0.05, "{b:?}: the troposphere leaves {a} rad");
        // Not exact: the vector average of a scan (eq 4-5's Phi_n) of exp(j phi(t) / 2) is not
        // half that of exp(j phi(t)) when phi(t) curves within the scan; the difference is of
        // the order of the squared in-scan phase excursion (1e-6 rad here), far below the
        // thermal term (~0.1 rad per second on these baselines).
        assert!(
            (a - m).abs() < 1e-4,
            "{b:?}: 43/43 {a} rad, 43/21.5 {m} rad"
        );
    }
}

#[test]
fn the_ionospheric_residual_grows_as_the_frequency_ratio_predicts() {
    // Only a static ionosphere, small enough that no residual wraps: nearly equal TEC toward
    // both sources, so the residual scales as |1/nu_t - nu_t/nu_c^2| (0 at 43/43 GHz but for
    // the small difference of the two lines of sight).
    let iono_only = |p: &[&str]| {
        let mut s = small(p);
        s.troposphere.enabled = false;
        s.troposphere.static_zenith_error_m = 0.0;
        let io = s.ionosphere.as_mut().unwrap();
        io.fixed_c_i_tecu = Some(0.0);
        io.static_vtec_sigma_tecu = 0.05;
        s
    };
    let mean = |v: &[([u16; 2], f64)]| v.iter().map(|x| x.1).sum::<f64>() / v.len() as f64;
    let r43 = mean(&residual_rms(&iono_only(&[])));
    let r22 = mean(&residual_rms(&iono_only(&["mfpr-43-22"])));
    let r8 = mean(&residual_rms(&iono_only(&["mfpr-43-8"])));
    let factor = |nu_c: f64| (1.0 / 43e9 - 43e9 / (nu_c * nu_c)).abs();
    println!(
        "static ionosphere only: mean residual 43/43 {:.2} deg, 43/22 {:.2} deg, 43/8.4 {:.2} deg; 43/8.4 over 43/22 {:.2} (predicted {:.2})",
        r43.to_degrees(),
        r22.to_degrees(),
        r8.to_degrees(),
        r8 / r22,
        factor(8.4e9) / factor(22e9)
    );
    assert!(r43 < 0.2 * r22, "43/43 {r43} vs 43/22 {r22}");
    let ratio = r8 / r22;
    let predicted = factor(8.4e9) / factor(22e9);
    assert!(
        (ratio / predicted - 1.0).abs() < 0.1,
        "43/8.4 over 43/22: {ratio}, predicted {predicted}"
    );
}
