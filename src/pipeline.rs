//! The one-process pipeline: every stage on its own thread, connected by bounded crossbeam
//! channels (back-pressure, no loss), in the order of DESIGN.md:
//!
//! ```text
//! stations --StationSample--> correlator --Fringe--> calibrator --CalibratedFringe--> imager
//! ```
//!
//! Stages are the library transformers; this module only moves messages between them and
//! taps the streams for the metrics and plots.

use std::collections::BTreeMap;
use std::thread;
use std::time::Instant;

use anyhow::{Context, Result, anyhow};
use crossbeam_channel::bounded;
use indicatif::{ProgressBar, ProgressStyle};

use calibrator::Calibrator;
use correlator::{Correlator, CorrelatorConfig, SourceField};
use imager::{ImageProducts, Imager, ImagerConfig, Visibility, Weighting};
use recordings::{CalibratedFringe, Fringe, RunHeader, SourceInfo, SourceRole, StationKind};
use stations::array::{ArrayConfig, ArrayPlan, GroundSpec, Station};
use stations::troposphere::TroposphereParams;

use crate::config::Settings;

/// Speed of light, m/s.
const C: f64 = correlator::SPEED_OF_LIGHT_M_S;

/// Running sums of the target fringe phase about the model phase for one baseline.
#[derive(Clone, Debug, Default)]
pub struct PhaseStats {
    /// Number of 1-s target fringes.
    pub n: u64,
    /// Sum of squared wrapped phase residuals, rad^2.
    pub sum_sq: f64,
}

impl PhaseStats {
    fn add(&mut self, phase: f64) {
        self.n += 1;
        self.sum_sq += phase * phase;
    }

    /// RMS phase, rad (NaN with no data).
    pub fn rms_rad(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            (self.sum_sq / self.n as f64).sqrt()
        }
    }
}

/// The four phase statistics of one baseline's target fringes.
#[derive(Clone, Debug, Default)]
pub struct BaselinePhases {
    /// Fringe phase (with thermal noise) before phase referencing.
    pub fringe_before: PhaseStats,
    /// Fringe phase after phase referencing.
    pub fringe_after: PhaseStats,
    /// Noise-free error phase -2 pi nu_0 (tau_i - tau_j) before phase referencing.
    pub error_before: PhaseStats,
    /// The same minus Phi_cal (which carries the calibrator's noise): the propagation residual.
    pub error_after: PhaseStats,
}

/// One second of a baseline's phase time series.
#[derive(Clone, Copy, Debug)]
pub struct SeriesPoint {
    /// Seconds since the start.
    pub t_s: u32,
    /// Fringe phase (thermal noise included) about the model phase, rad.
    pub fringe_rad: f64,
    /// Noise-free error phase (after phase referencing: minus Phi_cal), rad.
    pub error_rad: f64,
}

/// Time series of one baseline for the figure 4-6 style plot.
#[derive(Clone, Debug, Default)]
pub struct BaselineSeries {
    /// The target before phase referencing.
    pub target_before: Vec<SeriesPoint>,
    /// The calibrator.
    pub calibrator: Vec<SeriesPoint>,
    /// The target after phase referencing.
    pub target_after: Vec<SeriesPoint>,
}

/// One (u, v) sample of the coverage plot (figure 4-8).
#[derive(Clone, Copy, Debug)]
pub struct UvPoint {
    /// Which source.
    pub source: SourceRole,
    /// u, m.
    pub u_m: f64,
    /// v, m.
    pub v_m: f64,
    /// Whether the baseline has an orbiting antenna.
    pub space: bool,
}

/// How a station's on-source seconds were used.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct StationUsage {
    /// Seconds on source (not slewing).
    pub on_source_s: u64,
    /// Of those, seconds with no flag.
    pub usable_s: u64,
    /// Seconds flagged, by reason (a second may have several).
    pub flagged_s: BTreeMap<&'static str, u64>,
}

/// One point of an orbiting antenna's track for the figure 4-5 plot.
#[derive(Clone, Copy, Debug)]
pub struct OrbitPoint {
    /// Station index.
    pub station: u16,
    /// Seconds since the start.
    pub t_s: u32,
    /// Geocentric position projected on the (u, v) plane of the pair's centre, m.
    pub u_m: f64,
    /// As `u_m`, the v component.
    pub v_m: f64,
    /// The satellite is in Earth eclipse.
    pub eclipse: bool,
}

impl StationUsage {
    fn count(&mut self, sample: &recordings::StationSample) {
        if sample.pointing == recordings::Pointing::Slewing {
            return;
        }
        self.on_source_s += 1;
        let flags = sample.data_flags();
        if flags.is_good() {
            self.usable_s += 1;
        }
        for reason in flags.reasons() {
            *self.flagged_s.entry(reason).or_default() += 1;
        }
    }
}

/// What a run keeps beyond the figures.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Keep every visibility for the exchange files (`--export`): the uncalibrated target,
    /// the calibrator and the phase-referenced target, about 56 bytes per 1-s fringe and
    /// channel (some 170 MB for the 15-h standard observation; nothing without it).
    pub keep_visibilities: bool,
}

/// The visibilities a run kept for the exchange files ([`RunOptions::keep_visibilities`]).
#[derive(Clone, Debug, Default)]
pub struct KeptVisibilities {
    /// The target's correlator fringes, before phase referencing.
    pub target_uncalibrated: exchange::VisibilitySet,
    /// The calibrator's correlator fringes.
    pub calibrator: exchange::VisibilitySet,
    /// The target after phase referencing (flagged where no calibrator scans bracket it).
    pub target_phase_referenced: exchange::VisibilitySet,
}

/// Sampling interval of the (u, v) coverage kept for plots, s.
const UV_SAMPLE_S: u32 = 30;

/// Everything a run produces.
pub struct RunResult {
    /// The run header (also written to summary.json).
    pub header: RunHeader,
    /// Target phase statistics per baseline.
    pub phases: BTreeMap<[u16; 2], BaselinePhases>,
    /// Series of every baseline with an orbiting antenna.
    pub space_series: BTreeMap<[u16; 2], BaselineSeries>,
    /// (u, v) coverage of both sources, one sample per baseline every 30 s.
    pub uv_coverage: Vec<UvPoint>,
    /// Per station: on-source seconds and why some were flagged.
    pub usage: Vec<StationUsage>,
    /// Tracks of the orbiting antennas, one point every 30 s.
    pub orbit_tracks: Vec<OrbitPoint>,
    /// The image.
    pub image: ImageProducts,
    /// The calibrator's a priori position error (east, north), rad.
    pub calibrator_error_rad: (f64, f64),
    /// Where phase referencing moves the target's image because of it (east, north), rad:
    /// the paper's corrected phase-tracking centre (section 4.2.1).
    pub expected_shift_rad: (f64, f64),
    /// Number of target fringes flagged for want of calibrator scans.
    pub uncalibrated: u64,
    /// Wall-clock seconds of each phase.
    pub timing: BTreeMap<&'static str, f64>,
    /// Every visibility, when [`RunOptions::keep_visibilities`] asked for them.
    pub visibilities: Option<KeptVisibilities>,
}

/// Wrap a phase into (-pi, pi].
fn wrap(phi: f64) -> f64 {
    phi.sin().atan2(phi.cos())
}

/// Phase of the channel-averaged fringe relative to the model visibility, rad.
fn residual_phase(vis: &[recordings::Complex], model: recordings::Complex) -> f64 {
    let sum: recordings::Complex = vis.iter().sum();
    (sum * model.conj()).arg()
}

/// The array configuration for the stations crate.
pub fn array_config(s: &Settings) -> ArrayConfig {
    ArrayConfig {
        start_utc: s.start_utc.clone(),
        duration_s: s.duration_s,
        schedule: s.schedule,
        sources: [
            (s.target.ra_rad, s.target.dec_rad),
            (s.calibrator.ra_rad, s.calibrator.dec_rad),
        ],
        ground: s
            .ground_stations
            .iter()
            .map(|code| GroundSpec {
                code: code.clone(),
                sefd_zenith_jy: s.ground_sefd_zenith_jy,
                zenith_opacity: s.zenith_opacity,
                elevation_limit_rad: s.elevation_limit_rad,
            })
            .collect(),
        space: s.space.clone(),
        troposphere: s.troposphere.enabled.then_some(TroposphereParams {
            c_w: s.troposphere.c_w,
            scale_height_m: s.troposphere.scale_height_m,
            screen_height_m: s.troposphere.screen_height_m,
            inner_scale_m: s.troposphere.inner_scale_m,
            outer_scale_m: s.troposphere.outer_scale_m,
            wind_speed_m_s: s.troposphere.wind_speed_m_s,
            wind_toward_azimuth_rad: s.troposphere.wind_toward_rad,
            grid_spacing_m: s.troposphere.grid_spacing_m,
        }),
        static_zenith_error_m: s.troposphere.static_zenith_error_m,
        ionosphere: s.ionosphere,
        geometric: s.geometric,
        seed: s.seed,
    }
}

/// The source models of the correlator, from the configuration.
fn source_fields(s: &Settings) -> [SourceField; 2] {
    [&s.target, &s.calibrator].map(|src| SourceField {
        ra_rad: src.ra_rad,
        dec_rad: src.dec_rad,
        model: src.model.clone(),
    })
}

/// The correlator's configuration for `n_stations` stations.
pub fn correlator_config(s: &Settings, n_stations: usize) -> CorrelatorConfig {
    CorrelatorConfig {
        n_stations,
        channel_frequencies_hz: s.channel_frequencies_hz(),
        channel_width_hz: s.channel_width_hz(),
        reference_frequency_hz: s.sky_frequency_hz,
        eta: s.eta,
        integration_s: 1.0,
        sources: source_fields(s),
        seed: s.seed,
        thermal_noise: s.thermal_noise,
    }
}

/// Plan every station (in parallel: screens are the costly part).
pub fn plan_stations(s: &Settings) -> Result<Vec<Station>> {
    Ok(plan_array(s)?.stations)
}

/// The planned array: its stations and the draws they share.
pub struct PlannedArray {
    /// The stations, in stream order.
    pub stations: Vec<Station>,
    /// The per-pass draws shared by the array (EOP, calibrator position).
    pub shared_draws: Vec<recordings::StaticDraw>,
    /// The calibrator's a priori position error (east, north), rad.
    pub calibrator_error_rad: (f64, f64),
}

/// Plan the array and every station.
pub fn plan_array(s: &Settings) -> Result<PlannedArray> {
    let plan = ArrayPlan::new(&array_config(s)).context("planning the array")?;
    let n = plan.len();
    let workers = thread::available_parallelism()
        .map_or(1, |p| p.get())
        .clamp(1, n.max(1));
    // Workers take the next unplanned station until none is left (the orbiting antennas,
    // last in the list, cost differently from the ground ones); the result does not depend
    // on which worker planned which station.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut all: Vec<(usize, Result<Station>)> = thread::scope(|scope| {
        let (plan, next) = (&plan, &next);
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(move || {
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if i >= n {
                            break done;
                        }
                        done.push((i, plan.station(i).map_err(anyhow::Error::from)));
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    });
    if all.len() != n {
        return Err(anyhow!("a station-planning thread panicked"));
    }
    all.sort_by_key(|(i, _)| *i);
    let stations = all
        .into_iter()
        .map(|(i, r)| r.with_context(|| format!("planning station {i}")))
        .collect::<Result<Vec<_>>>()?;
    Ok(PlannedArray {
        stations,
        shared_draws: plan.static_draws(),
        calibrator_error_rad: plan.calibrator_position_error_rad(),
    })
}

/// Run the whole observation in this process.
pub fn run(s: &Settings, config_toml: &str, progress: bool) -> Result<RunResult> {
    run_with(s, config_toml, progress, RunOptions::default())
}

/// Run the whole observation in this process, keeping what `options` asks for.
pub fn run_with(
    s: &Settings,
    config_toml: &str,
    progress: bool,
    options: RunOptions,
) -> Result<RunResult> {
    let mut timing = BTreeMap::new();
    let t0 = Instant::now();
    let PlannedArray {
        stations,
        shared_draws,
        calibrator_error_rad,
    } = plan_array(s)?;
    timing.insert("plan_stations_s", t0.elapsed().as_secs_f64());

    let header = RunHeader {
        aris_version: env!("CARGO_PKG_VERSION").to_string(),
        config_toml: config_toml.to_string(),
        seed: s.seed,
        start_utc: s.start_utc.clone(),
        duration_s: s.duration_s,
        stations: stations.iter().map(Station::info).collect(),
        sources: [
            SourceInfo {
                name: "target".into(),
                ra_rad: s.target.ra_rad,
                dec_rad: s.target.dec_rad,
                flux_jy: s.target.flux_jy,
            },
            SourceInfo {
                name: "calibrator".into(),
                ra_rad: s.calibrator.ra_rad,
                dec_rad: s.calibrator.dec_rad,
                flux_jy: s.calibrator.flux_jy,
            },
        ],
        channel_frequencies_hz: s.channel_frequencies_hz(),
        channel_width_hz: s.channel_width_hz(),
        static_draws: shared_draws
            .into_iter()
            .chain(stations.iter().flat_map(Station::static_draws))
            .collect(),
    };
    let space: Vec<bool> = header
        .stations
        .iter()
        .map(|st| st.kind == StationKind::Space)
        .collect();

    let mut correlator = Correlator::new(correlator_config(s, stations.len()))?;
    let mut calibrator = Calibrator::new(s.schedule);
    let mut imager = Imager::new(ImagerConfig {
        pixels: s.imaging.pixels,
        pixel_size_rad: s.imaging.pixel_size_rad,
        clean_box_pixels: s.imaging.clean_box,
        loop_gain: s.imaging.loop_gain,
        max_iterations: s.imaging.max_iterations,
        threshold_jy: None,
        weighting: if s.imaging.uniform {
            Weighting::Uniform
        } else {
            Weighting::Natural
        },
    })?;

    let bar = if progress {
        ProgressBar::new(u64::from(s.duration_s))
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} simulating {bar:40} {pos}/{len} s of observation ({eta} left)",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t1 = Instant::now();
    let (tx_samples, rx_samples) = bounded::<Vec<recordings::StationSample>>(256);
    let (tx_fringes, rx_fringes) = bounded::<Vec<Fringe>>(256);
    let (tx_cal, rx_cal) = bounded::<Vec<CalibratedFringe>>(256);
    let duration = s.duration_s;
    let n_stations = stations.len();
    let centre = s.pair_centre_rad;
    let to_lambda = s.sky_frequency_hz / C;
    let nu0 = s.sky_frequency_hz;
    let keep = options.keep_visibilities;
    let n_channels = s.channels;

    let outcome = thread::scope(|scope| -> Result<_> {
        let stations = &stations;
        let bar = &bar;
        let space = &space;
        // Stations: every station's sample for each second, in stream order.
        let producer = scope.spawn(move || {
            for t in 0..duration {
                let batch: Vec<_> = stations.iter().map(|st| st.sample(t)).collect();
                if tx_samples.send(batch).is_err() {
                    return;
                }
                if t % 600 == 0 {
                    bar.set_position(u64::from(t));
                }
            }
        });
        // Correlator.
        let corr = scope.spawn(move || -> Result<(Vec<StationUsage>, Vec<OrbitPoint>)> {
            let mut usage: Vec<StationUsage> =
                (0..n_stations).map(|_| StationUsage::default()).collect();
            let mut tracks = Vec::new();
            for batch in rx_samples {
                let mut out = Vec::new();
                for sample in batch {
                    if let Some(u) = usage.get_mut(usize::from(sample.station)) {
                        u.count(&sample);
                    }
                    if sample.t_s % UV_SAMPLE_S == 0 && space[usize::from(sample.station)] {
                        let p =
                            recordings::geometry::uvw(sample.position_gcrs_m, centre.0, centre.1);
                        tracks.push(OrbitPoint {
                            station: sample.station,
                            t_s: sample.t_s,
                            u_m: p[0],
                            v_m: p[1],
                            eclipse: sample.los[0]
                                .flags
                                .contains(recordings::Flags::EARTH_ECLIPSE),
                        });
                    }
                    out.extend(correlator.process(sample)?);
                }
                if !out.is_empty() && tx_fringes.send(out).is_err() {
                    return Ok((usage, tracks));
                }
            }
            correlator.finish()?;
            Ok((usage, tracks))
        });
        // Calibrator, tapping the fringes for the "before" statistics.
        let cal = scope.spawn(move || -> Result<_> {
            let mut before: BTreeMap<[u16; 2], BaselinePhases> = BTreeMap::new();
            let mut series: BTreeMap<[u16; 2], BaselineSeries> = BTreeMap::new();
            let mut uv: Vec<UvPoint> = Vec::new();
            let mut raw = keep.then(|| {
                [
                    exchange::VisibilitySet::new(n_channels),
                    exchange::VisibilitySet::new(n_channels),
                ]
            });
            for batch in rx_fringes {
                let mut out = Vec::new();
                for f in batch {
                    let is_space =
                        space[usize::from(f.baseline[0])] || space[usize::from(f.baseline[1])];
                    let phase = residual_phase(&f.vis, f.model);
                    if f.t_s % UV_SAMPLE_S == 0 {
                        uv.push(UvPoint {
                            source: f.source,
                            u_m: f.uvw_m[0],
                            v_m: f.uvw_m[1],
                            space: is_space,
                        });
                    }
                    if f.source == SourceRole::Target {
                        let p = before.entry(f.baseline).or_default();
                        p.fringe_before.add(phase);
                        p.error_before.add(wrap(correlator::error_phase_rad(
                            f.delay_error_s,
                            f.tec_error,
                            nu0,
                        )));
                    }
                    if is_space {
                        let entry = series.entry(f.baseline).or_default();
                        let point = SeriesPoint {
                            t_s: f.t_s,
                            fringe_rad: phase,
                            error_rad: wrap(correlator::error_phase_rad(
                                f.delay_error_s,
                                f.tec_error,
                                nu0,
                            )),
                        };
                        match f.source {
                            SourceRole::Target => entry.target_before.push(point),
                            SourceRole::Calibrator => entry.calibrator.push(point),
                        }
                    }
                    if let Some(raw) = raw.as_mut() {
                        raw[f.source.index()].push_fringe(&f)?;
                    }
                    out.extend(calibrator.process(f)?.calibrated);
                }
                if !out.is_empty() && tx_cal.send(out).is_err() {
                    return Ok((before, series, uv, raw));
                }
            }
            let rest = calibrator.finish().calibrated;
            if !rest.is_empty() {
                let _ = tx_cal.send(rest);
            }
            Ok((before, series, uv, raw))
        });
        // Imager (this thread), tapping the calibrated fringes for the "after" statistics.
        let mut after: BTreeMap<[u16; 2], (PhaseStats, PhaseStats)> = BTreeMap::new();
        let mut after_series: BTreeMap<[u16; 2], Vec<SeriesPoint>> = BTreeMap::new();
        let mut uncalibrated = 0u64;
        let mut referenced = keep.then(|| exchange::VisibilitySet::new(n_channels));
        for batch in rx_cal {
            for c in batch {
                if let Some(set) = referenced.as_mut() {
                    set.push_calibrated(&c)?;
                }
                if !c.flags.is_good() {
                    uncalibrated += 1;
                    continue;
                }
                let phase = residual_phase(&c.vis, c.model);
                let a = after.entry(c.baseline).or_default();
                let error = wrap(
                    correlator::error_phase_rad(c.delay_error_s, c.tec_error, nu0)
                        - c.phase_cal_rad,
                );
                a.0.add(phase);
                a.1.add(error);
                if space[usize::from(c.baseline[0])] || space[usize::from(c.baseline[1])] {
                    after_series
                        .entry(c.baseline)
                        .or_default()
                        .push(SeriesPoint {
                            t_s: c.t_s,
                            fringe_rad: phase,
                            error_rad: error,
                        });
                }
                let weight = 1.0 / (c.sigma_jy * c.sigma_jy).max(f64::MIN_POSITIVE);
                for v in &c.vis {
                    // V does not vary across the channels (section 4.1.3): grid at nu_0.
                    imager.add(&Visibility {
                        u_lambda: c.uvw_m[0] * to_lambda,
                        v_lambda: c.uvw_m[1] * to_lambda,
                        vis: *v,
                        weight,
                    });
                }
            }
        }
        producer
            .join()
            .map_err(|_| anyhow!("the station stage panicked"))?;
        let (usage, tracks) = corr
            .join()
            .map_err(|_| anyhow!("the correlator stage panicked"))?
            .context("correlator")?;
        let (mut phases, mut series, uv, raw) = cal
            .join()
            .map_err(|_| anyhow!("the calibrator stage panicked"))?
            .context("calibrator")?;
        for (b, (fringe, error)) in after {
            let p = phases.entry(b).or_default();
            p.fringe_after = fringe;
            p.error_after = error;
        }
        for (b, s) in after_series {
            series.entry(b).or_default().target_after = s;
        }
        let kept = match (raw, referenced) {
            (Some([target_uncalibrated, calibrator]), Some(target_phase_referenced)) => {
                Some(KeptVisibilities {
                    target_uncalibrated,
                    calibrator,
                    target_phase_referenced,
                })
            }
            _ => None,
        };
        Ok((
            phases,
            series,
            uv,
            usage,
            tracks,
            uncalibrated,
            imager,
            kept,
        ))
    })?;
    bar.finish_and_clear();
    let (phases, space_series, uv_coverage, usage, orbit_tracks, uncalibrated, imager, kept) =
        outcome;
    timing.insert("stream_s", t1.elapsed().as_secs_f64());
    let t2 = Instant::now();
    let image = imager
        .finish()
        .context("imaging the phase-referenced target")?;
    timing.insert("image_s", t2.elapsed().as_secs_f64());
    timing.insert("total_s", t0.elapsed().as_secs_f64());
    Ok(RunResult {
        header,
        phases,
        space_series,
        uv_coverage,
        usage,
        orbit_tracks,
        calibrator_error_rad,
        expected_shift_rad: crate::astrometry::target_image_shift_rad(
            (s.target.ra_rad, s.target.dec_rad),
            (s.calibrator.ra_rad, s.calibrator.dec_rad),
            stations::geometric_errors::CalibratorPositionError {
                east_rad: calibrator_error_rad.0,
                north_rad: calibrator_error_rad.1,
            }
            .apriori_ra_dec(s.calibrator.ra_rad, s.calibrator.dec_rad),
        ),
        image,
        uncalibrated,
        timing,
        visibilities: kept,
    })
}
