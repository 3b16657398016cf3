//! From the settings to the stages: the stage crates' configurations
//! ([`array_config`], [`correlator_config`]), the planned array ([`plan_array`]: every
//! station planned in parallel by [`plan_station_range`], the planner runs and sweeps share),
//! the run header ([`run_header`]) and the recording's time origin ([`epoch_unix_ns`]).
//! Planning is done once, before samples flow (docs/ARCHITECTURE.md, "Plan once, then run").

use std::ops::Range;
use std::time::Instant;

use anyhow::{Context, Result, anyhow};
use rayon::prelude::*;

use correlator::{CorrelatorConfig, SourceField};
use recordings::{RunHeader, SourceInfo, SourceRole};
use stations::array::{ArrayConfig, ArrayPlan, Station};

use crate::settings::Settings;

/// Asked between units of work (each station planned): `Err` stops the work with that error
/// (the binary's is its interrupt check: Ctrl-C or SIGTERM), `Ok` lets it go on.
pub type Stop<'a> = &'a (dyn Fn() -> Result<()> + Sync);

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
        ground: s.ground_specs(),
        space: s.space.clone(),
        troposphere: s.troposphere.enabled.then_some(s.troposphere.screen),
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
pub fn plan_stations(s: &Settings, stop: Stop) -> Result<Vec<Station>> {
    Ok(plan_array(s, stop)?.stations)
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

/// Plan the array and every station (in parallel, [`plan_station_range`]); `stop` is asked
/// before each station.
pub fn plan_array(s: &Settings, stop: Stop) -> Result<PlannedArray> {
    let plan = ArrayPlan::new(&array_config(s)).context("planning the array")?;
    let stations = plan_station_range(&plan, 0..plan.len(), stop)?;
    Ok(PlannedArray {
        stations,
        shared_draws: plan.static_draws(),
        calibrator_error_rad: plan.calibrator_position_error_rad(),
    })
}

/// Plan the stations `indices` of `plan` in parallel on the current rayon thread pool (a
/// sweep's workers, or the global pool in a run: the screens are the costly part), asking
/// `stop` before each station. This is the one station planner: runs ([`plan_array`]) and
/// sweeps (the binary's `src/sweep/reuse.rs`, which also plans the orbiting antennas of a
/// shared array again per ODDA) both call it.
///
/// The stations come back in the order of `indices`, whichever thread planned which, so the
/// result does not depend on the number of threads. Every station is planned even when one
/// fails; then the first failure in index order is returned, as "planning station {i}" with
/// its cause. A stop (an `Err` from `stop`, before or after the planning) comes first.
pub fn plan_station_range(
    plan: &ArrayPlan,
    indices: Range<usize>,
    stop: Stop,
) -> Result<Vec<Station>> {
    let planned: Vec<Result<Station>> = indices
        .into_par_iter()
        .map(|i| {
            stop()?;
            plan.station(i)
                .with_context(|| format!("planning station {i}"))
        })
        .collect();
    stop()?;
    planned.into_iter().collect()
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
        // Every workspace member shares the workspace version, so this is `aris`'s too.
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
        eop_series: eop_series(s),
    }
}

/// The Earth-orientation series the observation's dates fall in, joined by ", then ";
/// `None` for the IERS C04 alone (the run header then says nothing, as before the series
/// was continued).
pub fn eop_series(s: &Settings) -> Option<String> {
    use stations::eop::{EopSource, EopTable};
    let epoch = stations::time::ObservingEpoch::parse_utc(&s.start_utc).ok()?;
    let start = epoch.utc(0.0).ok()?.mjd();
    let end = epoch.utc(f64::from(s.duration_s)).ok()?.mjd();
    let sources = EopTable::embedded().ok()?.sources_between(start, end);
    if sources.iter().all(|&src| src == EopSource::C04) {
        return None;
    }
    Some(
        sources
            .iter()
            .map(|src| src.describe())
            .collect::<Vec<_>>()
            .join(", then "),
    )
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
pub fn plan(s: &Settings, config_toml: &str, stop: Stop) -> Result<Planned> {
    let t0 = Instant::now();
    let PlannedArray {
        stations,
        shared_draws,
        ..
    } = plan_array(s, stop)?;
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
