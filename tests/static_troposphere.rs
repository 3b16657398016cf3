//! The static tropospheric error of the station stream against eq 3-11 (table 3-1's row
//! phi_strp): for each pass, the target-minus-calibrator static phase at ~45 deg elevation
//! equals 2 pi nu dl_z dZ sec Z tan Z / c with that pass's drawn zenith error dl_z (logged in
//! the run header) and the pair's actual zenith-angle difference dZ (the paper takes
//! dZ ~ dtheta); the simulation maps with Niell's wet function, whose slope at 45 deg is close
//! to sec Z's. Over the ensemble the draws have the configured 3-cm sigma.

use aris::config::{Sources, load};
use recordings::SourceRole;

#[test]
fn static_troposphere_matches_eq_3_11_at_45_deg() {
    let (mut s, _) = load(&Sources::default()).unwrap();
    s.duration_s = 15 * 3600;
    s.troposphere.enabled = false;
    s.ionosphere = None;
    s.without_geometric_errors();
    s.ground_stations = vec!["KP".into()];
    let nu = s.sky_frequency_hz;
    let c = correlator::SPEED_OF_LIGHT_M_S;
    let (mut draws_sq, mut n, mut worst, mut worst_sec) = (0.0, 0u32, 0.0f64, 0.0f64);
    let mut per_3cm = 0.0;
    for seed in 1..=60u64 {
        s.seed = seed;
        let stations = pipeline::plan_stations(&s, &aris::interrupt::stop).unwrap();
        let kp = &stations[0];
        // The second at which the target passes closest to 45 deg elevation.
        let off45 = |t: u32| (kp.sample(t).los[0].elevation_rad - 45f64.to_radians()).abs();
        let best = (0..s.duration_s)
            .min_by(|&a, &b| off45(a).total_cmp(&off45(b)))
            .unwrap();
        let smp = kp.sample(best);
        let t = smp.los[SourceRole::Target.index()];
        let cal = smp.los[SourceRole::Calibrator.index()];
        let phase = std::f64::consts::TAU
            * nu
            * (t.delay.troposphere_static_s - cal.delay.troposphere_static_s);
        let z = std::f64::consts::FRAC_PI_2 - t.elevation_rad;
        let dz = cal.elevation_rad - t.elevation_rad;
        let dl_z = kp.static_draws()[0].value;
        // Eq 3-11 for this pass, signed: d(sec Z)/dZ = sec Z tan Z times the zenith-angle
        // difference Z_t - Z_c = el_c - el_t.
        let eq_3_11 = std::f64::consts::TAU * nu * dl_z * dz / z.cos() * z.tan() / c;
        worst = worst.max((phase / eq_3_11 - 1.0).abs());
        // The same with the exact sec Z difference instead of its first-order expansion
        // (the paper's mapping approximation, section 3.2), leaving only Niell vs sec Z.
        let z_c = std::f64::consts::FRAC_PI_2 - cal.elevation_rad;
        let secant = std::f64::consts::TAU * nu * dl_z * (1.0 / z.cos() - 1.0 / z_c.cos()) / c;
        worst_sec = worst_sec.max((phase / secant - 1.0).abs());
        per_3cm = (eq_3_11 / dl_z * 0.03).abs();
        draws_sq += dl_z * dl_z;
        n += 1;
    }
    // Niell's wet mapping against sec Z at 45 deg: within 3 %. Eq 3-11 is the first-order
    // expansion; for dZ ~ 0.02 rad the second-order term (sec Z)'' / (sec Z)' dZ / 2 = 3 dZ / 2
    // adds ~3 %, so 8 % against it.
    assert!(
        worst_sec < 0.03,
        "per-pass ratio to the sec Z difference off by {worst_sec}"
    );
    assert!(worst < 0.08, "per-pass ratio to eq 3-11 off by {worst}");
    // The draws have the configured sigma (60 passes: 9 % relative standard error; 3 sigma).
    let sigma = (draws_sq / f64::from(n)).sqrt();
    assert!(
        (sigma / s.troposphere.static_zenith_error_m - 1.0).abs() < 0.27,
        "sigma {sigma}"
    );
    // Table 3-1's 78 deg at 43 GHz is for 3 cm and dZ = 2 deg; the phase for 3 cm at this
    // pair's actual dZ goes in the note.
    println!(
        "static troposphere at 45 deg: worst per-pass deviation from eq 3-11 {:.2} %, from the sec Z difference {:.2} %, {:.1} deg for 3 cm, draws sigma {:.2} cm",
        100.0 * worst,
        100.0 * worst_sec,
        per_3cm.to_degrees(),
        sigma * 100.0
    );
}
