//! The correlator's fringe against hand-computed phases: eq 4-2's gains for a non-dispersive
//! delay and eq 4-1's dispersive ionospheric delay, per channel, on a noiseless point source.

use correlator::{Correlator, CorrelatorConfig, SourceField, SourceModel};
use recordings::{DelayErrors, Flags, LineOfSight, Pointing, SourceRole, StationSample};

fn sample(station: u16, delay: DelayErrors) -> StationSample {
    let los = LineOfSight {
        elevation_rad: 1.0,
        azimuth_rad: 0.0,
        sefd_jy: 1000.0,
        flags: Flags::NONE,
        delay,
    };
    StationSample {
        seq: 0,
        station,
        t_s: 0,
        pointing: Pointing::OnSource(SourceRole::Calibrator),
        position_gcrs_m: [6.4e6 * f64::from(station), 0.0, 0.0],
        los: vec![los, los],
    }
}

#[test]
fn fringe_phases_follow_eqs_4_1_and_4_2_per_channel() {
    let channels: Vec<f64> = (0..4).map(|m| 8.4e9 + f64::from(m) * 64e6).collect();
    let field = SourceField {
        ra_rad: 0.3,
        dec_rad: 0.2,
        model: SourceModel::point(1.0),
    };
    let mut c = Correlator::new(CorrelatorConfig {
        n_stations: 2,
        channel_frequencies_hz: channels.clone(),
        channel_width_hz: 64e6,
        reference_frequency_hz: 8.4e9,
        eta: 0.85,
        integration_s: 1.0,
        sources: vec![field.clone(), field],
        seed: 1,
        thermal_noise: false,
        calibrator_band: None,
    })
    .unwrap();
    // Station 0: 1e-11 s of troposphere and 1 TECU; station 1: 3e-12 s of position error.
    let d0 = DelayErrors {
        troposphere_dynamic_s: 1e-11,
        ionosphere_dynamic_tec: 1e16,
        ..Default::default()
    };
    let d1 = DelayErrors {
        station_position_s: 3e-12,
        ..Default::default()
    };
    assert!(
        c.process(sample(0, d0)).unwrap().is_empty(),
        "waits for station 1"
    );
    let fringes = c.process(sample(1, d1)).unwrap();
    assert_eq!(fringes.len(), 1);
    let f = &fringes[0];
    let (c_m_s, kappa) = (299_792_458.0, 40.3);
    for (v, nu) in f.vis.iter().zip(&channels) {
        // Hand form: -2 pi nu (tau_0 - tau_1) + 2 pi kappa (TEC_0 - TEC_1) / (c nu).
        let expected = -std::f64::consts::TAU * nu * (1e-11 - 3e-12)
            + std::f64::consts::TAU * kappa * 1e16 / (c_m_s * nu);
        let diff = (v.arg() - expected).sin().atan2((v.arg() - expected).cos());
        assert!(diff.abs() < 1e-9, "nu {nu}: {} vs {expected}", v.arg());
        assert!((v.norm() - 1.0).abs() < 1e-12);
    }
    // 1 TECU at 8.4 GHz alone advances the phase by 1.005 rad.
    let alone = std::f64::consts::TAU * kappa * 1e16 / (c_m_s * 8.4e9);
    assert!((alone - 1.0055).abs() < 1e-3, "{alone}");
    assert_eq!(f.tec_error, 1e16);
    assert!((f.delay_error_s - 7e-12).abs() < 1e-24);
}
