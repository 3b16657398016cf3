//! Thermal noise against the radiometer equation (Asaki et al. 2007, section 3.6 eqs 3-17 and
//! 3-18, section 4.1.3, and section 4.2.1: "The expected signal-to-noise ratios for a single
//! calibrator scan of 20 and 10 seconds are 8.6 and 6.0").
//!
//! A calibrator of S = 1e-4 of the space baselines' geometric-mean SEFD is observed with no
//! propagation error (troposphere and static error off) and no opacity (so the SEFD does not
//! change with elevation), through the real stations -> correlator -> calibrator stages. The
//! vector average of a calibrator scan of T seconds over the band dnu is then S plus complex
//! Gaussian noise whose real and imaginary parts each have the RMS SEFD / (eta sqrt(2 dnu T))
//! (the 1-s, per-channel noise of section 4.1.3 averaged over T dnu), so the scan's SNR is
//! eta (S / SEFD) sqrt(2 dnu T): 8.60 for 20 s and 6.08 for 10 s at 256 MHz with eta = 0.85.

use aris::config::{Settings, Sources, load};
use calibrator::Calibrator;
use correlator::{Correlator, CorrelatorConfig, SourceField, SourceModel};
use recordings::{CalSolution, StationKind, SwitchingSchedule};

/// Seeds pooled per schedule: with 6 h of the ten space baselines each gives ~3100 complete
/// 20-s scans or ~4700 10-s scans.
const SEEDS: u64 = 4;

fn settings(schedule: SwitchingSchedule, hours: u32) -> Settings {
    let (mut s, _) = load(&Sources {
        presets: &[],
        file: None,
    })
    .expect("the default configuration is valid");
    s.duration_s = hours * 3600;
    s.schedule = schedule;
    s.troposphere.enabled = false;
    s.troposphere.static_zenith_error_m = 0.0;
    s.without_geometric_errors();
    s.ionosphere = None;
    s.zenith_opacity = 0.0;
    s.thermal_noise = true;
    assert_eq!(s.space.len(), 1, "the default array has one satellite");
    // S / SEFD = 1e-4 on the space baselines (table 4-4).
    s.calibrator.flux_jy = 1e-4 * (s.space[0].sefd_jy * s.ground_sefd_zenith_jy).sqrt();
    s.calibrator.model = SourceModel::point(s.calibrator.flux_jy);
    // The paper's band and coherence factor (section 4.2.1; eq 3-17's eta).
    assert_eq!(s.bandwidth_hz, 256e6);
    assert_eq!(s.eta, 0.85);
    s
}

/// The calibrator-scan solutions of every space baseline that used the whole scan.
fn space_solutions(s: &Settings) -> Vec<CalSolution> {
    let stations = pipeline::plan_stations(s, &aris::interrupt::stop).expect("the stations plan");
    let space: Vec<bool> = stations
        .iter()
        .map(|st| st.info().kind == StationKind::Space)
        .collect();
    // The source models of the configuration, as the pipeline's correlator has them.
    let fields = [&s.target, &s.calibrator].map(|src| SourceField {
        ra_rad: src.ra_rad,
        dec_rad: src.dec_rad,
        model: src.model.clone(),
    });
    let mut correlator = Correlator::new(CorrelatorConfig {
        n_stations: stations.len(),
        channel_frequencies_hz: s.channel_frequencies_hz(),
        channel_width_hz: s.channel_width_hz(),
        reference_frequency_hz: s.sky_frequency_hz,
        eta: s.eta,
        integration_s: 1.0,
        sources: fields.to_vec(),
        seed: s.seed,
        thermal_noise: true,
        calibrator_band: None,
    })
    .expect("the correlator configuration is valid");
    let mut calibrator = Calibrator::new(s.schedule);
    let sefd_space_baseline = (s.space[0].sefd_jy * s.ground_sefd_zenith_jy).sqrt();
    let mut solutions = Vec::new();
    for t in 0..s.duration_s {
        for st in &stations {
            for f in correlator.process(st.sample(t)).expect("a valid stream") {
                let is_space =
                    space[usize::from(f.baseline[0])] || space[usize::from(f.baseline[1])];
                if is_space {
                    // The noise of section 4.1.3 from the SEFDs at zero opacity.
                    let sigma = sefd_space_baseline / (s.eta * (2.0 * s.channel_width_hz()).sqrt());
                    assert!((f.sigma_jy / sigma - 1.0).abs() < 1e-12, "{}", f.sigma_jy);
                }
                solutions.extend(
                    calibrator
                        .process(f)
                        .expect("a valid fringe stream")
                        .solutions,
                );
            }
        }
    }
    correlator.finish().expect("every second complete");
    solutions.extend(calibrator.finish().solutions);
    solutions.retain(|c| {
        (space[usize::from(c.baseline[0])] || space[usize::from(c.baseline[1])])
            && c.n_samples == s.schedule.calibrator_scan_s
    });
    solutions
}

/// The measured SNR of the scan vector averages, and its 1-sigma statistical error.
///
/// Estimator: with V = A exp(j phi) the scan average (CalSolution amplitude and phase), the
/// noise variance per component is sigma^2 = sum[(Re V - S)^2 + (Im V)^2] / (2N) over N scans
/// (S known: the true flux), and SNR = S / sigma. Its 2N squared Gaussian terms give
/// sigma^2 a relative standard deviation sqrt(2 / 2N) = 1/sqrt(N), hence the SNR one of
/// 1 / (2 sqrt N). The real and imaginary parts are also checked separately, and the mean of
/// Re V against S (a coherence loss or a phase error would pull it down).
struct Measured {
    snr: f64,
    rel_error: f64,
    snr_re: f64,
    snr_im: f64,
    mean_re_over_s: f64,
    n: usize,
}

fn measure(solutions: &[CalSolution], flux: f64) -> Measured {
    let n = solutions.len();
    let (mut re2, mut im2, mut re) = (0.0, 0.0, 0.0);
    for c in solutions {
        let v = recordings::Complex::from_polar(c.amplitude_jy, c.phase_rad);
        re2 += (v.re - flux).powi(2);
        im2 += v.im * v.im;
        re += v.re;
    }
    let nf = n as f64;
    Measured {
        snr: flux / ((re2 + im2) / (2.0 * nf)).sqrt(),
        rel_error: 1.0 / (2.0 * nf.sqrt()),
        snr_re: flux / (re2 / nf).sqrt(),
        snr_im: flux / (im2 / nf).sqrt(),
        mean_re_over_s: re / nf / flux,
        n,
    }
}

fn check(cycle: u32, scan: u32, hours: u32, paper: f64) {
    let s = settings(
        SwitchingSchedule::new(cycle, scan, scan).expect("a valid schedule"),
        hours,
    );
    let flux = s.calibrator.flux_jy;
    let sefd = (s.space[0].sefd_jy * s.ground_sefd_zenith_jy).sqrt();
    let formula = s.eta * flux / sefd * (2.0 * s.bandwidth_hz * f64::from(scan)).sqrt();
    // Four independent noise realizations (seeds) of the same observation, pooled.
    let mut solutions = Vec::new();
    for seed in 1..=SEEDS {
        let mut s = s.clone();
        s.seed = seed;
        solutions.extend(space_solutions(&s));
    }
    let m = measure(&solutions, flux);
    println!(
        "{cycle}-s cycle, {scan}-s scans: {} scans, SNR {:.3} +- {:.3} (Re {:.3}, Im {:.3}), formula {formula:.3}, paper {paper}; mean Re/S {:.4}; measured/formula {:.4}, measured/paper {:.4}",
        m.n,
        m.snr,
        m.snr * m.rel_error,
        m.snr_re,
        m.snr_im,
        m.mean_re_over_s,
        m.snr / formula,
        m.snr / paper
    );
    // Against the radiometer equation: 4 statistical sigma (~1.8 % for 20 s, ~1.5 % for
    // 10 s with the scans pooled here), tighter than the required 5 %: the noise is Gaussian
    // by construction, so nothing but the sampling error separates the measurement from the
    // formula.
    let tol = 4.0 * m.rel_error;
    assert!(tol <= 0.05, "only {} scans: tolerance {tol}", m.n);
    assert!(
        (m.snr / formula - 1.0).abs() < tol,
        "SNR {} vs eta (S/SEFD) sqrt(2 dnu T) = {formula}",
        m.snr
    );
    // Each component alone has 1/sqrt(2N) relative error on its variance, twice the pooled
    // estimator's SNR error: the noise is circular.
    for (name, v) in [("Re", m.snr_re), ("Im", m.snr_im)] {
        assert!(
            (v / formula - 1.0).abs() < 4.0 * 2f64.sqrt() * m.rel_error,
            "{name}: SNR {v} vs {formula}"
        );
    }
    // The scan average is unbiased: its mean is S to within 4 sigma / sqrt(N) of the noise.
    let mean_tol = 4.0 / formula / (m.n as f64).sqrt();
    assert!(
        (m.mean_re_over_s - 1.0).abs() < mean_tol,
        "mean Re V / S = {}",
        m.mean_re_over_s
    );
    // Against the paper's quoted value: the required 5 %. The paper rounds (8.60 -> 8.6; 6.08
    // quoted as 6.0, 1.4 % low), which with the statistical error above fits in 5 %.
    assert!(
        (m.snr / paper - 1.0).abs() < 0.05,
        "SNR {} vs the paper's {paper}",
        m.snr
    );
}

#[test]
fn twenty_second_calibrator_scans_have_snr_8_6() {
    check(60, 20, 6, 8.6);
}

#[test]
fn ten_second_calibrator_scans_have_snr_6_0() {
    check(40, 10, 6, 6.0);
}
