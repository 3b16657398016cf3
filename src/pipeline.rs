//! The one-process pipeline: every stage on its own thread, connected by bounded crossbeam
//! channels (back-pressure, no loss), in the order of docs/ARCHITECTURE.md, "Message flow":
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

use correlator::{CorrelatorConfig, SourceField};
use imager::ImageProducts;
use recordings::wire::{CalibratedBatch, FringeBatch, SolutionBatch};
use recordings::{RunHeader, SourceInfo, SourceRole};
use stations::array::{ArrayConfig, ArrayPlan, GroundSpec, Station};
use stations::troposphere::TroposphereParams;

use crate::config::Settings;
use crate::stages::{
    CalibratorStage, CorrelatorStage, FringeTap, SampleTap, Sink, Stream, Taps, emit,
};

/// Running sums of the target fringe phase about the model phase for one baseline.
#[derive(Clone, Debug, Default)]
pub struct PhaseStats {
    /// Number of 1-s target fringes.
    pub n: u64,
    /// Sum of squared wrapped phase residuals, rad^2.
    pub sum_sq: f64,
}

impl PhaseStats {
    pub(crate) fn add(&mut self, phase: f64) {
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
    /// Seconds on the target or the calibrator (not slewing, not on a fringe finder).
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
    pub(crate) fn count(&mut self, sample: &recordings::StationSample) {
        let recordings::Pointing::OnSource(_) = sample.pointing else {
            return;
        };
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

/// The visibilities a run kept for the exchange files (`--export`): about 56 bytes per 1-s
/// fringe and channel (some 170 MB for the 15-h standard observation), kept only on demand.
#[derive(Clone, Debug, Default)]
pub struct KeptVisibilities {
    /// The target's correlator fringes, before phase referencing.
    pub target_uncalibrated: exchange::VisibilitySet,
    /// The calibrator's correlator fringes.
    pub calibrator: exchange::VisibilitySet,
    /// The target after phase referencing (flagged where no calibrator scans bracket it).
    pub target_phase_referenced: exchange::VisibilitySet,
}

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
    /// The image: phase-referenced, and in bigradient runs corrected by the secondary
    /// calibrator as well.
    pub image: ImageProducts,
    /// Bigradient runs: the same target fringes phase-referenced to the calibrator alone
    /// (ordinary phase referencing on the same sky and atmosphere), imaged the same way.
    pub primary_only: Option<ReferenceImage>,
    /// The calibrator's a priori position error (east, north), rad.
    pub calibrator_error_rad: (f64, f64),
    /// Where phase referencing moves the target's image because of it (east, north), rad:
    /// the paper's corrected phase-tracking centre (section 4.2.1).
    pub expected_shift_rad: (f64, f64),
    /// Number of target fringes flagged for want of calibrator scans.
    pub uncalibrated: u64,
    /// Wall-clock seconds of each phase.
    pub timing: BTreeMap<&'static str, f64>,
    /// Every visibility, when the run was asked to keep them (for `--export`).
    pub visibilities: Option<KeptVisibilities>,
}

/// The target imaged with ordinary phase referencing in a bigradient run.
pub struct ReferenceImage {
    /// The image.
    pub image: ImageProducts,
    /// Where the calibrator's a priori position error moves the target's image, rad.
    pub expected_shift_rad: (f64, f64),
    /// Usable phase-referenced target fringes (imaged on the baselines asked for or not).
    pub fringes: u64,
    /// Those a secondary-calibrator solution corrected; the others had no accepted
    /// solution within reach and are as in ordinary referencing.
    pub corrected_fringes: u64,
}

/// The array configuration for the stations crate.
pub fn array_config(s: &Settings) -> ArrayConfig {
    ArrayConfig {
        start_utc: s.start_utc.clone(),
        duration_s: s.duration_s,
        schedule: s.schedule,
        sources: s
            .sources()
            .iter()
            .map(|src| (src.ra_rad, src.dec_rad))
            .collect(),
        ground: s
            .ground_stations
            .iter()
            .map(|code| GroundSpec {
                code: code.clone(),
                sefd_zenith_jy: s.ground_sefd_zenith_jy,
                zenith_opacity: s.zenith_opacity,
                calibrator_band: (
                    s.calibrator_ground_sefd_zenith_jy(),
                    s.calibrator_zenith_opacity(),
                ),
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
        secondary_position_sigma_rad: s
            .bigradient
            .as_ref()
            .map_or(0.0, |b| b.position_error_sigma_rad),
    }
}

/// The source models of the correlator, from the configuration.
fn source_fields(s: &Settings) -> Vec<SourceField> {
    s.sources()
        .iter()
        .map(|src| SourceField {
            ra_rad: src.ra_rad,
            dec_rad: src.dec_rad,
            model: src.model.clone(),
        })
        .collect()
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
        calibrator_band: s.separate_calibrator_band().then(|| correlator::Band {
            channel_frequencies_hz: s.calibrator_channel_frequencies_hz(),
            channel_width_hz: s.calibrator_channel_width_hz(),
            reference_frequency_hz: s.calibrator_sky_frequency_hz(),
        }),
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
                        if i >= n || crate::interrupt::received().is_some() {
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
    crate::interrupt::check()?;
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

/// The run header of the configured observation: `stations` and `draws` come from the
/// planned stations ([`Station::info`], [`Station::static_draws`]) and the array's shared draws.
pub fn run_header(
    s: &Settings,
    config_toml: &str,
    stations: Vec<recordings::StationInfo>,
    draws: Vec<recordings::StaticDraw>,
) -> RunHeader {
    RunHeader {
        aris_version: env!("CARGO_PKG_VERSION").to_string(),
        config_toml: config_toml.to_string(),
        seed: s.seed,
        start_utc: s.start_utc.clone(),
        duration_s: s.duration_s,
        stations,
        sources: s
            .sources()
            .iter()
            .zip(SourceRole::ALL)
            .map(|(src, role)| SourceInfo {
                name: role.name().into(),
                ra_rad: src.ra_rad,
                dec_rad: src.dec_rad,
                flux_jy: src.flux_jy,
            })
            .collect(),
        channel_frequencies_hz: s.channel_frequencies_hz(),
        channel_width_hz: s.channel_width_hz(),
        static_draws: draws,
    }
}

/// The calibrator's a priori position error (east, north), rad, as the header logs it.
pub fn calibrator_error_from_header(header: &RunHeader) -> Result<(f64, f64)> {
    position_error_from_header(header, "calibrator")
}

/// The secondary calibrator's a priori position error (east, north), rad, as the run header
/// records it (bigradient runs).
pub fn secondary_error_from_header(header: &RunHeader) -> Result<(f64, f64)> {
    position_error_from_header(header, "secondary")
}

/// The drawn a priori position error `<which>_position_error_east/north` of the header.
fn position_error_from_header(header: &RunHeader, which: &str) -> Result<(f64, f64)> {
    let get = |name: &str| {
        header
            .static_draws
            .iter()
            .find(|d| d.station == "*" && d.name == name)
            .map(|d| d.value)
            .ok_or_else(|| anyhow!("the run header has no draw {name}"))
    };
    Ok((
        get(&format!("{which}_position_error_east"))?,
        get(&format!("{which}_position_error_north"))?,
    ))
}

/// The observation start as nanoseconds since 1970 (UTC), the log-time origin of recordings.
pub fn epoch_unix_ns(s: &Settings) -> Result<u64> {
    let epoch = stations::time::ObservingEpoch::parse_utc(&s.start_utc)
        .map_err(|e| anyhow!("observation start {}: {e}", s.start_utc))?;
    let unix_s = epoch.instant(0.0).to_unix_seconds();
    if !(0.0..1.8e10).contains(&unix_s) {
        return Err(anyhow!(
            "observation start {} is outside the range a recording can stamp",
            s.start_utc
        ));
    }
    Ok((unix_s * 1e9).round() as u64)
}

/// The progress bar over simulated time (hidden unless `visible`).
pub fn progress_bar(duration_s: u32, visible: bool) -> ProgressBar {
    let bar = if visible {
        ProgressBar::new(u64::from(duration_s))
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} simulating {bar:40} {pos}/{len} s of observation ({eta} left)",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// A planned run: the header and the stations, ready to stream.
pub struct Planned {
    /// The run header.
    pub header: RunHeader,
    /// The stations, in stream order.
    pub stations: Vec<Station>,
    /// Wall-clock seconds of the planning.
    pub plan_s: f64,
}

/// Plan the configured observation: every station, and the run header.
pub fn plan(s: &Settings, config_toml: &str) -> Result<Planned> {
    let t0 = Instant::now();
    let PlannedArray {
        stations,
        shared_draws,
        ..
    } = plan_array(s)?;
    let header = run_header(
        s,
        config_toml,
        stations.iter().map(Station::info).collect(),
        shared_draws
            .into_iter()
            .chain(stations.iter().flat_map(Station::static_draws))
            .collect(),
    );
    Ok(Planned {
        header,
        stations,
        plan_s: t0.elapsed().as_secs_f64(),
    })
}

/// Run the whole observation in this process (threads over crossbeam channels).
pub fn run(s: &Settings, config_toml: &str, progress: bool) -> Result<RunResult> {
    let planned = plan(s, config_toml)?;
    let mut timing = BTreeMap::new();
    timing.insert("plan_stations_s", planned.plan_s);
    stream(
        s,
        planned.header,
        Feed::Simulate(planned.stations),
        None,
        progress,
        timing,
        false,
    )
}

/// Simulate the planned `stations` in this thread, driving the same stages in the same
/// stream order as [`stream`] (so with the same result), without channels or threads: the
/// fast path of sweeps, which run many of these side by side. With `image_only` the taps
/// only image (no phase statistics, series or coverage in the result; the image is the same).
pub fn simulate_here(
    s: &Settings,
    header: RunHeader,
    stations: &[Station],
    image_only: bool,
) -> Result<RunResult> {
    let t0 = Instant::now();
    let mut taps = if image_only {
        Taps::imaging_only(s, &header)?
    } else {
        Taps::new(s, &header, false)?
    };
    let mut correlator = CorrelatorStage::new(s, header.stations.len())?;
    let mut calibrator = CalibratorStage::new(s, &header)?;
    for t in 0..s.duration_s {
        let batch: Vec<_> = stations.iter().map(|st| st.sample(t)).collect();
        for sample in &batch {
            taps.samples.add(sample);
        }
        let fringes = correlator.second(t, batch)?;
        taps.fringes.add(&fringes)?;
        let (_, calibrated) = calibrator.batch(fringes)?;
        taps.imaging.add(&calibrated)?;
    }
    correlator.finish()?;
    let (_, calibrated) = calibrator.finish(s.duration_s);
    taps.imaging.add(&calibrated)?;
    let mut timing = BTreeMap::new();
    timing.insert("stream_s", t0.elapsed().as_secs_f64());
    taps.finish(s, header, timing)
}

/// Recorded streams to run the later stages on (replay).
pub struct Recorded {
    /// Every station's samples, one `Vec` per second in station order.
    pub samples: Vec<Vec<recordings::StationSample>>,
    /// The correlator's batches: given, the correlator does not run.
    pub fringes: Option<Vec<FringeBatch>>,
    /// The calibrator's batches: given, the calibrator does not run.
    pub calibrated: Option<Vec<CalibratedBatch>>,
}

/// What feeds the stages.
pub enum Feed {
    /// Simulate the planned stations.
    Simulate(Vec<Station>),
    /// Recorded streams: the stages after the last recorded one run.
    Replay(Recorded),
}

/// Stream a run through the correlator, the calibrator and the imager, one thread each.
/// With a `sink`, every stream a stage produces here is also sent there, encoded (a
/// recorder, or a verifier), from the stage that produced it. `keep_visibilities` keeps every
/// visibility in the result, for the exchange files.
pub fn stream(
    s: &Settings,
    header: RunHeader,
    feed: Feed,
    sink: Sink,
    progress: bool,
    mut timing: BTreeMap<&'static str, f64>,
    keep_visibilities: bool,
) -> Result<RunResult> {
    let Taps {
        samples: mut sample_tap,
        fringes: mut fringe_tap,
        imaging: mut imaging_tap,
    } = Taps::new(s, &header, keep_visibilities)?;
    let n_stations = header.stations.len();
    let (stations, recorded) = match feed {
        Feed::Simulate(st) => (st, None),
        Feed::Replay(r) => (Vec::new(), Some(r)),
    };
    let (samples_in, fringes_in, calibrated_in) = match recorded {
        Some(r) => (Some(r.samples), r.fringes, r.calibrated),
        None => (None, None, None),
    };
    let mut correlator = match fringes_in {
        None => Some(CorrelatorStage::new(s, n_stations)?),
        Some(_) => None,
    };
    let mut calibrator = match calibrated_in {
        None => Some(CalibratorStage::new(s, &header)?),
        Some(_) => None,
    };
    let bar = progress_bar(s.duration_s, progress);
    let t1 = Instant::now();
    let (tx_samples, rx_samples) = bounded::<Vec<recordings::StationSample>>(256);
    let (tx_fringes, rx_fringes) = bounded::<FringeBatch>(256);
    let (tx_cal, rx_cal) = bounded::<CalibratedBatch>(256);
    let duration = s.duration_s;

    let taps = thread::scope(|scope| -> Result<_> {
        let stations = &stations;
        let bar = &bar;
        let sink_p = sink.clone();
        // Stations: every station's sample for each second, in stream order.
        let producer = scope.spawn(move || -> Result<()> {
            let send = |t: u32, batch: Vec<recordings::StationSample>| {
                if t.is_multiple_of(600) {
                    bar.set_position(u64::from(t));
                }
                tx_samples.send(batch).is_ok()
            };
            match samples_in {
                Some(recorded) => {
                    for (t, batch) in (0..).zip(recorded) {
                        if !send(t, batch) {
                            break;
                        }
                    }
                }
                None => {
                    for t in 0..duration {
                        crate::interrupt::check()?;
                        let batch: Vec<_> = stations.iter().map(|st| st.sample(t)).collect();
                        for sample in &batch {
                            emit(&sink_p, Stream::Station(sample.station), sample)?;
                        }
                        if !send(t, batch) {
                            break;
                        }
                    }
                }
            }
            Ok(())
        });
        let sink_c = sink.clone();
        let corr = scope.spawn(move || -> Result<SampleTap> {
            for (t, batch) in (0..).zip(rx_samples) {
                for sample in &batch {
                    sample_tap.add(sample);
                }
                if let Some(correlator) = correlator.as_mut() {
                    let fringes = correlator.second(t, batch)?;
                    emit(&sink_c, Stream::Fringes, &fringes)?;
                    if tx_fringes.send(fringes).is_err() {
                        return Ok(sample_tap);
                    }
                }
            }
            match correlator {
                Some(c) => c.finish()?,
                None => {
                    for batch in fringes_in.into_iter().flatten() {
                        if tx_fringes.send(batch).is_err() {
                            break;
                        }
                    }
                }
            }
            Ok(sample_tap)
        });
        let sink_k = sink.clone();
        let cal = scope.spawn(move || -> Result<FringeTap> {
            let send = |(solutions, calibrated): (SolutionBatch, CalibratedBatch)| {
                emit(&sink_k, Stream::Solutions, &solutions)?;
                emit(&sink_k, Stream::Calibrated, &calibrated)?;
                Ok::<_, anyhow::Error>(tx_cal.send(calibrated).is_ok())
            };
            for batch in rx_fringes {
                fringe_tap.add(&batch)?;
                if let Some(calibrator) = calibrator.as_mut()
                    && !send(calibrator.batch(batch)?)?
                {
                    return Ok(fringe_tap);
                }
            }
            match calibrator.as_mut() {
                Some(c) => {
                    send(c.finish(duration))?;
                }
                None => {
                    for batch in calibrated_in.into_iter().flatten() {
                        if tx_cal.send(batch).is_err() {
                            break;
                        }
                    }
                }
            }
            Ok(fringe_tap)
        });
        for batch in rx_cal {
            imaging_tap.add(&batch)?;
        }
        producer
            .join()
            .map_err(|_| anyhow!("the station stage panicked"))??;
        let samples = corr
            .join()
            .map_err(|_| anyhow!("the correlator stage panicked"))??;
        let fringes = cal
            .join()
            .map_err(|_| anyhow!("the calibrator stage panicked"))??;
        Ok(Taps {
            samples,
            fringes,
            imaging: imaging_tap,
        })
    })?;
    drop(sink);
    bar.finish_and_clear();
    timing.insert("stream_s", t1.elapsed().as_secs_f64());
    taps.finish(s, header, timing)
}
