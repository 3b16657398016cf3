//! Bigradient phase referencing (section 5.1; Doi et al. 2006) against independent
//! expectations.
//!
//! 1. Geometry: with only the per-pass errors that grow with the separation (static
//!    troposphere, station positions, Earth orientation), which are close to linear in the
//!    direction over a few degrees, referencing to a calibrator at separation d_c leaves on the
//!    target e(T) - e(C), of size ~ d_c; bigradient referencing removes the secondary's
//!    residual e(S) - e(C) as well and leaves e(T) - e(S), of size ~ d_s when the secondary
//!    lies on the line from the target to the calibrator. The residual ratio is d_s / d_c.
//! 2. The issue's case: a bright calibrator far away (4 deg), a faint secondary close to the
//!    target (0.25 deg) whose single scans are below SNR 1 by the radiometer equation, so it
//!    cannot connect phases alone. Bigradient referencing must recover coherence that both
//!    ordinary referencing to the bright calibrator and ordinary referencing to the faint one
//!    lose.

use aris::config::{Settings, load_text};
use aris::report::summary;
use aris::threads::run;
use pipeline::RunResult;

/// The configuration from `toml` over the built-in default.
fn settings(toml: &str) -> (Settings, String) {
    load_text(toml, "the test configuration").unwrap()
}

fn simulate(toml: &str) -> (Settings, RunResult) {
    let (s, text) = settings(toml);
    let r = run(&s, &text, false).unwrap();
    (s, r)
}

/// Fringe-weighted RMS over the baselines of the target's error phase after referencing, rad.
fn residual_rms(r: &RunResult) -> f64 {
    let (sum, n) = r.phases.values().fold((0.0, 0u64), |(sum, n), p| {
        let rms = p.error_after.rms_rad();
        (
            sum + rms * rms * p.error_after.n as f64,
            n + p.error_after.n,
        )
    });
    (sum / n as f64).sqrt()
}

/// 8.4 GHz, 6 h, only the static troposphere and the station-position and EOP errors (no
/// screens, no ionosphere, no noise, an exactly known calibrator position), so that no
/// residual wraps; the calibrator 2 deg east of the target, the secondary 0.5 deg east.
const GEOMETRY: &str = r#"
[observation]
duration = "6 h"
[sources]
separation = "2 deg"
position_angle = "90 deg"
[frequency]
sky_frequency = "8.4 GHz"
[troposphere]
enabled = false
[ionosphere]
enabled = false
static_vtec_error_tecu = 0.0
[geometric]
calibrator_position = "0 mas"
[noise]
thermal = false
[imaging]
pixel_size = "19 uas"
[bigradient]
enabled = ENABLED
secondary_flux = "8 mJy"
secondary_separation = "0.5 deg"
secondary_position_angle = "90 deg"
secondary_every = 2
solution_interval = "10 min"
min_snr = 0.0
"#;

#[test]
fn the_bigradient_residual_scales_as_the_secondary_separation_over_the_calibrators() {
    // The static errors are per-pass draws, not screens: the same in both runs.
    let (_, ordinary) = simulate(&GEOMETRY.replace("ENABLED", "false"));
    let (s, bigradient) = simulate(&GEOMETRY.replace("ENABLED", "true"));
    let b = s.bigradient.as_ref().unwrap();
    let expected = b.separation_rad / s.separation_rad;
    assert!((expected - 0.25).abs() < 1e-12);
    let (a, g) = (residual_rms(&ordinary), residual_rms(&bigradient));
    assert!(
        a > 0.3,
        "the calibrator's residual is {a} rad: too small to test"
    );
    let ratio = g / a;
    eprintln!("residual: ordinary {a:.4} rad, bigradient {g:.4} rad, ratio {ratio:.3}");
    // The residual is not exactly linear in the direction (the mapping function curves; the
    // secondary's solutions are interpolated over 10-min intervals): 30 % tolerance. We
    // measured 0.242 (0.167 / 0.690 rad).
    assert!(
        (ratio - expected).abs() < 0.3 * expected,
        "bigradient residual {g:.4} rad / ordinary {a:.4} rad = {ratio:.3}, expected {expected}"
    );
    // The bigradient run carries the ordinary image of the same fringes beside its own; with
    // no SNR threshold every target fringe near a secondary scan is corrected.
    let primary_only = bigradient.primary_only.as_ref().unwrap();
    assert!(
        primary_only.corrected_fringes as f64 > 0.95 * primary_only.fringes as f64,
        "{} of {} corrected",
        primary_only.corrected_fringes,
        primary_only.fringes
    );
    let q_ordinary = primary_only.image.coherence(s.target.flux_jy);
    let q_bigradient = bigradient.image.coherence(s.target.flux_jy);
    assert!(
        q_bigradient > q_ordinary,
        "coherence: bigradient {q_bigradient}, ordinary {q_ordinary}"
    );
}

/// 22 GHz, 6 h, VLBA + VSOP-2, good troposphere (C_w = 1), every error on: the calibrator
/// 232.6 mJy 4 deg from the target, the secondary 8 mJy 0.25 deg from it.
const FAINT_AND_FAR: &str = r#"
[observation]
duration = "6 h"
[sources]
separation = "4 deg"
position_angle = "90 deg"
[frequency]
sky_frequency = "22 GHz"
[ground]
sefd_zenith = "888 Jy"
zenith_opacity = 0.08
[[space]]
name = "VSOP2"
sefd = "2353 Jy"
inclination = "31 deg"
raan = "180 deg"
argument_of_perigee = "-90 deg"
apogee_height = "25000 km"
perigee_height = "1000 km"
perigee_time = "0 s"
j2 = false
eclipse = true
tracking_stations = ["USUDA_TS", "GOLDS_TS", "ROBLD_TS", "TDBIN_TS", "GBANK_TS"]
tracking_elevation_limits = ["5 deg"]
link_elevation_limit = "-10 deg"
link_blocked_azimuth = ["60 deg", "120 deg"]
link_blocked_below = "30 deg"
odda = "4 cm"
[troposphere]
c_w = 1.0
[imaging]
pixel_size = "7 uas"
[bigradient]
enabled = true
secondary_flux = "8 mJy"
secondary_separation = "0.25 deg"
secondary_position_angle = "90 deg"
secondary_every = 3
solution_interval = "1 h"
min_snr = 3.0
"#;

#[test]
fn bigradient_recovers_the_coherence_a_far_bright_and_a_close_faint_calibrator_lose() {
    let (s, r) = simulate(FAINT_AND_FAR);
    let b = s.bigradient.as_ref().unwrap();
    // The secondary cannot connect phases alone: the SNR of one of its scans on the most
    // sensitive baseline (two ground antennas at the zenith), by the radiometer equation
    // (eq 3-17), is below 1.
    let scan_snr = b.secondary.flux_jy
        * s.eta
        * (2.0 * s.bandwidth_hz * f64::from(s.schedule.target_scan_s)).sqrt()
        / s.ground_sefd_zenith_jy;
    assert!(scan_snr < 1.0, "secondary scan SNR {scan_snr}");
    let sum = summary(&s, &r);
    let bigradient = &sum.image;
    let Some(ordinary) = &sum.image_calibrator_only else {
        panic!("a bigradient run reports the ordinary image beside its own");
    };
    // The secondary alone as the calibrator, ordinary referencing, every cycle: the pair
    // is built around the same centre, so the target moves by 1.9 deg; the errors are
    // drawn from the same seed.
    let alone = FAINT_AND_FAR
        .replace(
            "separation = \"4 deg\"",
            "separation = \"0.25 deg\"\ncalibrator_flux = \"8 mJy\"",
        )
        .replace(
            "[bigradient]\nenabled = true",
            "[bigradient]\nenabled = false",
        );
    let (s_alone, r_alone) = simulate(&alone);
    let alone = summary(&s_alone, &r_alone).image;
    eprintln!(
        "coherence: bigradient {:.3}, calibrator alone {:.3}, secondary alone {:.3}; astrometric offset: bigradient {:.1} uas, calibrator alone {:.1} uas, secondary alone {:.1} uas; secondary scan SNR {scan_snr:.2}",
        bigradient.coherence,
        ordinary.coherence,
        alone.coherence,
        bigradient.astrometric_offset_uas,
        ordinary.astrometric_offset_uas,
        alone.astrometric_offset_uas
    );
    // Most target fringes had a secondary solution of SNR >= 3 within reach.
    let Some([n, corrected]) = sum.bigradient_corrected_fringes else {
        panic!("a bigradient run counts the fringes it corrected");
    };
    assert!(
        corrected as f64 > 0.5 * n as f64,
        "{corrected} of {n} corrected"
    );
    // Measured: 0.567, 0.285, 0.337.
    assert!(
        bigradient.coherence > 1.5 * ordinary.coherence,
        "bigradient {} vs the calibrator alone {}",
        bigradient.coherence,
        ordinary.coherence
    );
    assert!(
        bigradient.coherence > 1.3 * alone.coherence,
        "bigradient {} vs the secondary alone {}",
        bigradient.coherence,
        alone.coherence
    );
    // And the image lands where it should: the 4-deg calibrator leaves ~30 uas (a fifth of
    // the 42-uas beam's minor axis); bigradient referencing, a few.
    assert!(
        bigradient.astrometric_offset_uas < 0.5 * ordinary.astrometric_offset_uas,
        "astrometric offset: bigradient {} uas, ordinary {} uas",
        bigradient.astrometric_offset_uas,
        ordinary.astrometric_offset_uas
    );
}

#[test]
fn bad_bigradient_settings_name_the_key() {
    let cases = [
        (
            "[bigradient]\nenabled = true\nsecondary_every = 1",
            "bigradient.secondary_every",
        ),
        (
            "[bigradient]\nenabled = true\nsecondary_every = 3\nsolution_interval = \"2 min\"",
            "bigradient.solution_interval",
        ),
        (
            "[bigradient]\nenabled = true\nsecondary_flux = \"-1 mJy\"",
            "bigradient.secondary_flux",
        ),
        (
            "[bigradient]\nenabled = true\n[frequency]\ncalibrator_sky_frequency = \"22 GHz\"\n[ground]\ncalibrator_sefd_zenith = \"888 Jy\"\n[[space]]\nname = \"VSOP2\"\nsefd = \"3766 Jy\"\ncalibrator_sefd = \"2353 Jy\"",
            "bigradient.enabled",
        ),
    ];
    for (toml, key) in cases {
        let err = match load_text(toml, "the test configuration") {
            Ok(_) => panic!("accepted: {toml}"),
            Err(e) => e.to_string(),
        };
        assert!(err.contains(key), "{toml}\n-> {err}");
    }
}
