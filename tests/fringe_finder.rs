//! Fringe-finder blocks interleaved in a phase-referencing schedule (section 4.3) through the
//! whole pipeline: the time they take from the target, what that does to the image noise,
//! and what the longer calibrator gap across a block does to coherence.

use std::collections::BTreeMap;

use aris::config::{Settings, Sources, load};
use aris::threads::{self, Feed};
use pipeline::RunResult;
use recordings::{FringeFinderBlocks, LargeAngleSlew, SwitchingSchedule};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Seeds pooled for the noise ratio.
const SEEDS: u64 = 4;

/// The standard 60-s cycle (20-s scans, 10-s slews) with a block after every 10 cycles:
/// the fringe finder 10 deg away, a VLBA-only array at its elevation rate, 30 deg/min, and
/// 5 s of settling: each slew ceil(10 / 0.5 + 5) = 25 s, B = 2 x 25 + 60 = 110 s.
fn with_blocks() -> SwitchingSchedule {
    let slew = LargeAngleSlew {
        rate_rad_s: 0.5 * DEG,
        settle_s: 5.0,
    };
    let slew_s = slew.time_s(10.0 * DEG).unwrap();
    assert_eq!(slew_s, 25);
    SwitchingSchedule::new(60, 20, 20)
        .unwrap()
        .with_fringe_finder(FringeFinderBlocks::new(10, slew_s, 60).unwrap())
}

/// Six VLBA antennas from which the pair (Dec +59 deg) never sets below 0 deg elevation
/// (latitude above 31 deg), no opacity: every target second is observed by every baseline
/// with the same SEFD, so every 1-s fringe has the same noise. Only thermal noise.
fn thermal_only(schedule: SwitchingSchedule) -> Settings {
    let (mut s, _) = load(&Sources::default()).unwrap();
    s.ground_stations = ["BR", "HN", "NL", "LA", "OV", "PT"]
        .map(String::from)
        .to_vec();
    s.space.clear();
    s.elevation_limit_rad = 0.0;
    s.zenith_opacity = 0.0;
    s.sky_frequency_hz = 8.4e9;
    s.ground_sefd_zenith_jy = 307.0;
    s.duration_s = 4 * 3600;
    s.schedule = schedule;
    s.troposphere.enabled = false;
    s.troposphere.static_zenith_error_m = 0.0;
    s.ionosphere = None;
    s.without_geometric_errors();
    s.thermal_noise = true;
    assert_eq!((s.bandwidth_hz, s.channels, s.eta), (256e6, 1, 0.85));
    // A negligible target (1 uJy against ~0.1 mJy of image noise): the dirty image is the
    // noise. Natural weighting, so that every fringe weighs the same and the image noise
    // is sigma / sqrt(N). 1024 pixels of 0.8 mas: the longest baseline (~1.1e8 wavelengths)
    // stays inside the grid and a 4-h track crosses hundreds of uv cells.
    s.target.flux_jy = 1e-6;
    s.target.model = correlator::SourceModel::point(1e-6);
    s.imaging.pixels = 1024;
    s.imaging.pixel_size_rad = 0.8e-3 / 3600.0 * DEG;
    s.imaging.weighting = imager::Weighting::Natural;
    s.imaging.max_iterations = 0;
    s
}

/// Run in this process, keeping the phase-referenced visibilities.
fn run_keeping_visibilities(s: &Settings) -> RunResult {
    let planned = pipeline::plan(s, "", &aris::interrupt::stop).unwrap();
    threads::stream(
        s,
        planned.header,
        Feed::Simulate(planned.stations),
        None,
        false,
        BTreeMap::new(),
        true,
    )
    .unwrap()
}

fn rms(image: &[f64]) -> f64 {
    (image.iter().map(|x| x * x).sum::<f64>() / image.len() as f64).sqrt()
}

/// Relative standard deviation of the RMS of a noise image, from the uv cells its
/// visibilities fall in. By Parseval the image's mean square is the sum over uv cells of
/// |sum of the cell's noise|^2 (normalised); a cell holding m_c equal-noise visibilities
/// contributes m_c times an Exp(1) variable (a visibility and its Hermitian partner are one
/// complex Gaussian), so the mean square has a relative standard deviation
/// sqrt(sum m_c^2) / sum m_c, and the RMS half that.
fn rms_relative_sigma(r: &RunResult, s: &Settings) -> f64 {
    let vis = &r.visibilities.as_ref().unwrap().target_phase_referenced;
    let du = 1.0 / (s.imaging.pixels as f64 * s.imaging.pixel_size_rad);
    let to_lambda = s.sky_frequency_hz / correlator::SPEED_OF_LIGHT_M_S;
    let mut cells: BTreeMap<(i64, i64), f64> = BTreeMap::new();
    for row in vis.rows().iter().filter(|row| !row.flagged) {
        let cell = |x: f64| (x * to_lambda / du).round() as i64;
        let (a, b) = (cell(row.uvw_m[0]), cell(row.uvw_m[1]));
        // (u, v) and (-u, -v) are the same cell.
        let key = if (a, b) < (0, 0) { (-a, -b) } else { (a, b) };
        *cells.entry(key).or_default() += 1.0;
    }
    let m: f64 = cells.values().sum();
    let m2: f64 = cells.values().map(|c| c * c).sum();
    0.5 * m2.sqrt() / m
}

#[test]
fn blocks_take_target_time_and_the_image_noise_rises_as_sqrt_n() {
    // By hand, for 4 h = 14400 s. Without blocks: 240 cycles, 240 target scans of 20 s,
    // each bracketed by calibrator scans except the last (cycle 240 would start at 14400).
    let n_without = 239 * 20;
    // With blocks: groups of 10 cycles + a block, 710 s; 14400 = 20 x 710 + 200, so 200
    // cycles and 20 blocks, then cycles 200..=203 start at 14200, 14260, 14320, 14380. The
    // target scans of cycles 200..=202 are bracketed (the calibrator scan of cycle 203 is
    // [14380, 14400)); cycle 199's scan is bracketed by cycle 200's across the 20th block.
    // Target seconds 203 x 20 + the first 0 s of cycle 203's (it would start at 14410).
    let target_with = 203 * 20;
    let n_with = 203 * 20;
    let blocks_s = 20 * 110;

    let plain = thermal_only(SwitchingSchedule::new(60, 20, 20).unwrap());
    let blocked = thermal_only(with_blocks());
    let time = blocked.schedule.time(blocked.duration_s);
    assert_eq!(time.target_s, target_with);
    assert_eq!(time.blocks, 20);
    assert_eq!(time.blocks_s, blocks_s);
    let summary_without = plain.schedule.time(plain.duration_s);
    assert_eq!(summary_without.target_s, 240 * 20);

    // Pooled over seeds, to narrow the statistical tolerance.
    let runs: Vec<(RunResult, RunResult)> = (1..=SEEDS)
        .map(|seed| {
            let (mut p, mut b) = (plain.clone(), blocked.clone());
            p.seed = seed;
            b.seed = seed;
            (run_keeping_visibilities(&p), run_keeping_visibilities(&b))
        })
        .collect();
    let (r0, r1) = &runs[0];
    // Every baseline saw every bracketed target second: the fringes drop by the schedule's
    // fraction exactly.
    for (b, p) in &r1.phases {
        assert_eq!(p.fringe_after.n, n_with as u64, "{b:?} with blocks");
        assert_eq!(r0.phases[b].fringe_after.n, n_without as u64, "{b:?}");
    }
    let baselines = 15;
    assert_eq!(r1.image.n_visibilities, baselines * n_with as usize);
    assert_eq!(r0.image.n_visibilities, baselines * n_without as usize);
    // No station time went to the fringe finder in the usage counts (seconds on the pair).
    assert_eq!(
        r1.usage[0].on_source_s,
        u64::from(time.target_s + time.calibrator_s)
    );

    // The noise of the pooled images: the RMS over every seed's dirty image.
    let pooled = |pick: fn(&(RunResult, RunResult)) -> &RunResult| {
        (runs
            .iter()
            .map(|r| rms(&pick(r).image.dirty).powi(2))
            .sum::<f64>()
            / SEEDS as f64)
            .sqrt()
    };
    let (noise0, noise1) = (pooled(|r| &r.0), pooled(|r| &r.1));
    let measured = noise1 / noise0;
    let expected = (f64::from(n_without) / f64::from(n_with)).sqrt();
    // The noise images are (mostly) independent draws; the ratio's relative standard
    // deviation is at most the quadrature sum of each pooled RMS's, 1 / sqrt(SEEDS) of one
    // image's (a shared part of the noise, before the first block, only narrows it). The
    // uv cells are the same for every seed. Four of those.
    let sigma = rms_relative_sigma(r0, &plain).hypot(rms_relative_sigma(r1, &blocked))
        / (SEEDS as f64).sqrt();
    eprintln!(
        "on target {} s of {} with blocks ({:.4}), {} s without ({:.4}); imaged fringes {n_with} / {n_without}; \
         dirty-image noise {noise1:.4e} / {noise0:.4e} Jy/beam = {measured:.4} (sqrt(N ratio) {expected:.4}, \
         sigma of the ratio {sigma:.4}, {SEEDS} seeds)",
        time.target_s,
        blocked.duration_s,
        f64::from(time.target_s) / f64::from(blocked.duration_s),
        summary_without.target_s,
        f64::from(summary_without.target_s) / f64::from(plain.duration_s),
    );
    // And each against the radiometer equation (section 4.1.3): a natural-weighted image of
    // N 1-s fringes, each component of noise SEFD / (eta sqrt(2 dnu)), has the pixel noise
    // SEFD / (eta sqrt(2 dnu N)): 5.96e-5 and 6.47e-5 Jy/beam here.
    let sigma_1s = 307.0 / (0.85 * (2.0f64 * 256e6).sqrt());
    for (noise, n, single) in [
        (noise0, n_without, rms_relative_sigma(r0, &plain)),
        (noise1, n_with, rms_relative_sigma(r1, &blocked)),
    ] {
        let radiometer = sigma_1s / (f64::from(baselines as u32 * n)).sqrt();
        assert!(
            (noise / radiometer - 1.0).abs() < 4.0 * single / (SEEDS as f64).sqrt(),
            "image noise {noise} Jy/beam, radiometer equation {radiometer}"
        );
    }
    // Small enough that the ratio 1 (blocks taking no target time) is far outside.
    assert!(sigma < 0.01, "too few uv cells for the test: sigma {sigma}");
    assert!(
        (measured / expected - 1.0).abs() < 4.0 * sigma,
        "noise ratio {measured}, expected {expected} +- {sigma}"
    );
}

/// Five south-western VLBA antennas at 22 GHz with the typical troposphere (C_w = 2) and
/// nothing else: no thermal noise, no static or geometric errors, no ionosphere.
fn troposphere_only(schedule: SwitchingSchedule) -> Settings {
    let (mut s, _) = load(&Sources::default()).unwrap();
    s.ground_stations = ["FD", "KP", "LA", "PT", "OV"].map(String::from).to_vec();
    s.space.clear();
    s.start_utc = "2007-01-02T04:00:00 UTC".into();
    s.duration_s = 3600;
    s.schedule = schedule;
    s.sky_frequency_hz = 22e9;
    s.troposphere.screen.c_w = 2.0;
    s.troposphere.static_zenith_error_m = 0.0;
    s.ionosphere = None;
    s.without_geometric_errors();
    s.thermal_noise = false;
    // 0.1-mas pixels: the ~1000-km baselines' beam (~1.5 mas) well inside the image.
    s.imaging.pixel_size_rad = 0.1e-3 / 3600.0 * DEG;
    s
}

#[test]
fn the_longer_gap_across_a_block_costs_coherence() {
    // A block after every 2 cycles: a third of the target scans are interpolated across
    // 60 + 110 = 170 s instead of 60 s; same seed, so the same screens.
    let every_two = SwitchingSchedule::new(60, 20, 20)
        .unwrap()
        .with_fringe_finder(FringeFinderBlocks::new(2, 25, 60).unwrap());
    let plain = threads::run(
        &troposphere_only(SwitchingSchedule::new(60, 20, 20).unwrap()),
        "",
        false,
    )
    .unwrap();
    let s = troposphere_only(every_two);
    let blocked = threads::run(&s, "", false).unwrap();
    let coherence = |r: &RunResult| r.image.coherence(s.target.flux_jy);
    let mean_residual = |r: &RunResult| {
        r.phases
            .values()
            .map(|p| p.error_after.rms_rad())
            .sum::<f64>()
            / r.phases.len() as f64
    };
    let (c0, c1) = (coherence(&plain), coherence(&blocked));
    let (e0, e1) = (mean_residual(&plain), mean_residual(&blocked));
    eprintln!(
        "coherence without blocks {c0:.4}, with a block every 2 cycles {c1:.4}; mean RMS residual \
         error phase {:.1} / {:.1} deg",
        e0.to_degrees(),
        e1.to_degrees()
    );
    assert!(
        e1 > e0,
        "residual phase {e1} rad with blocks, {e0} rad without"
    );
    assert!(c1 < c0, "coherence {c1} with blocks, {c0} without");
}
