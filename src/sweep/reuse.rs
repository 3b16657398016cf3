//! Reuse of planning across the points of a sweep (the paper's: the same screens across
//! frequency, ODDA and `C_w`): which simulations may share one planned array ([`ArrayKey`]),
//! planning that array once ([`plan_reference`]) and deriving each simulation's stations from
//! it ([`derive_stations`]).
//!
//! Simulations whose array configurations differ only in
//! - the SEFDs and zenith opacities (the band's radiometry: the troposphere and the geometric
//!   errors are non-dispersive, the ionosphere is carried as TEC and made dispersive by the
//!   correlator),
//! - `C_w` (the screen amplitude is proportional to it, [`Station::with_troposphere_scale`]),
//! - the ODDA (it changes only the orbiting antennas),
//!
//! share one planned array: the ground antennas (geometry, screens, draws: nearly all of the
//! planning) are planned once for the first of them; the orbiting antennas once per distinct
//! ODDA ([`OrbitKey`]: their a priori orbit enters the EOP and source-direction terms to
//! second order, so scaling the OD error alone would not be exact). With power-of-two `C_w`
//! ratios (the paper's 1, 2, 4) this is bit-identical to planning each simulation; otherwise
//! identical to rounding (tests/sweeps.rs checks both).

use std::collections::BTreeMap;

use anyhow::{Context, Result, anyhow};
use rayon::prelude::*;

use recordings::SwitchingSchedule;
use stations::array::{ArrayConfig, ArrayPlan, GroundSpec, SpaceSpec, Station};
use stations::ephemeris::SpaceOrbit;
use stations::geometric_errors::GeometricErrorConfig;
use stations::geometric_errors::OrbitFrame;
use stations::ionosphere::IonosphereParams;
use stations::tracking::SpaceLink;
use stations::troposphere::TroposphereParams;

use crate::config::Settings;

/// Sweeps plan without an interrupt check (a sweep's simulations are kept as they finish;
/// `--resume` runs the rest).
const NO_STOP: pipeline::Stop<'static> = &|| Ok(());

/// What decides whether two simulations can share one planned array: the fields of their
/// array configurations ([`ArrayConfig`]) but those the shared stations are adjusted for. Two
/// simulations share one planned array when their keys are equal.
///
/// In the key, because planning depends on them and nothing adjusts a planned station for
/// them: the geometry (start, duration, switching schedule, source directions, each ground
/// antenna's code, which gives its position, and elevation limit, each orbiting antenna's
/// code, orbit, J2, eclipse and data-link settings), the screens (the troposphere's but for
/// `C_w`, the ionosphere's, the static zenith error) and the per-pass draws (the master seed,
/// the geometric-error sigmas, the secondary calibrator's position sigma).
///
/// Left out, because the shared stations are adjusted exactly for them
/// ([`derive_stations`]):
/// - every antenna's radiometry: `GroundSpec::{sefd_zenith_jy, zenith_opacity,
///   calibrator_band}`, `SpaceSpec::{sefd_jy, calibrator_sefd_jy}`
///   ([`Station::with_radiometry`]);
/// - the troposphere's `C_w` ([`Station::with_troposphere_scale`]; every other screen
///   parameter is in the key);
/// - the orbiting antennas' `odda_m`: it changes only them, and they are planned again per
///   distinct set of ODDAs ([`OrbitKey`]).
///
/// [`ArrayKey::of`] takes [`ArrayConfig`], [`GroundSpec`] and [`SpaceSpec`] apart field by
/// field with no `..`, so a field added to one of them does not compile until it is put in
/// the key or, with the reason, left out here; the parameter sets kept whole (schedule,
/// troposphere, ionosphere, geometric errors, orbit, data link) take a new field into the
/// key by themselves, the safe side. Fields are compared by value with their own
/// `PartialEq` (the nested parameter sets of the stations crate, such as the orbit and the
/// tracking network, have no order, so neither has the key): a NaN matches nothing, so a
/// simulation with one is never shared, the safe side; 0 and -0 match.
#[derive(Debug, PartialEq)]
pub struct ArrayKey {
    // The fields that differ most between simulations first (equality stops at the first
    // difference): the master seed and the source directions follow the position angle.
    seed: u64,
    sources: Vec<(f64, f64)>,
    start_utc: String,
    duration_s: u32,
    schedule: SwitchingSchedule,
    /// Per ground antenna: its code, elevation limit, own position (as text: the catalogue's
    /// when empty) and troposphere factor.
    ground: Vec<(String, f64, String, f64)>,
    space: Vec<SpaceKey>,
    /// The screen with `C_w` put to 1.
    troposphere: Option<TroposphereParams>,
    static_zenith_error_m: f64,
    ionosphere: Option<IonosphereParams>,
    geometric: GeometricErrorConfig,
    secondary_position_sigma_rad: f64,
}

/// The fields of an orbiting antenna that decide reuse (see [`ArrayKey`]).
#[derive(Debug, PartialEq)]
struct SpaceKey {
    code: String,
    orbit: SpaceOrbit,
    od_frame: OrbitFrame,
    eclipse: bool,
    link: Option<SpaceLink>,
}

impl ArrayKey {
    /// The key of an array configuration.
    pub fn of(cfg: &ArrayConfig) -> ArrayKey {
        let ArrayConfig {
            start_utc,
            duration_s,
            schedule,
            sources,
            ground,
            space,
            troposphere,
            static_zenith_error_m,
            ionosphere,
            geometric,
            seed,
            secondary_position_sigma_rad,
        } = cfg;
        ArrayKey {
            seed: *seed,
            sources: sources.clone(),
            start_utc: start_utc.clone(),
            duration_s: *duration_s,
            schedule: *schedule,
            ground: ground.iter().map(ground_key).collect(),
            space: space.iter().map(space_key).collect(),
            troposphere: troposphere.map(|t| TroposphereParams { c_w: 1.0, ..t }),
            static_zenith_error_m: *static_zenith_error_m,
            ionosphere: *ionosphere,
            geometric: *geometric,
            secondary_position_sigma_rad: *secondary_position_sigma_rad,
        }
    }
}

/// A ground antenna's part of the key: all but its radiometry.
fn ground_key(g: &GroundSpec) -> (String, f64, String, f64) {
    let GroundSpec {
        code,
        elevation_limit_rad,
        position,
        troposphere_scale,
        sefd_zenith_jy: _,
        zenith_opacity: _,
        calibrator_band: _,
    } = g;
    let position = position
        .as_ref()
        .map_or(String::new(), |p| format!("{p:?}"));
    (
        code.clone(),
        *elevation_limit_rad,
        position,
        *troposphere_scale,
    )
}

/// An orbiting antenna's part of the key: all but its radiometry and ODDA.
fn space_key(sp: &SpaceSpec) -> SpaceKey {
    let SpaceSpec {
        code,
        orbit,
        od_frame,
        eclipse,
        link,
        sefd_jy: _,
        calibrator_sefd_jy: _,
        odda_m: _,
    } = sp;
    SpaceKey {
        code: code.clone(),
        orbit: orbit.clone(),
        od_frame: *od_frame,
        eclipse: *eclipse,
        link: link.clone(),
    }
}

/// Among configurations of one [`ArrayKey`], what decides the orbiting antennas: their ODDAs,
/// in stream order, bit for bit.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct OrbitKey(Vec<u64>);

impl OrbitKey {
    /// The key of an array configuration.
    pub fn of(cfg: &ArrayConfig) -> OrbitKey {
        OrbitKey(cfg.space.iter().map(|sp| sp.odda_m.to_bits()).collect())
    }
}

/// A planned array to derive simulations from.
pub struct Reference {
    cfg: ArrayConfig,
    /// The ground antennas.
    ground: Vec<Station>,
    /// The orbiting antennas, per ODDA key.
    space: BTreeMap<OrbitKey, Vec<Station>>,
    /// The per-pass draws the array shares.
    pub shared_draws: Vec<recordings::StaticDraw>,
}

/// Plan the ground antennas of `s` and the orbiting antennas of every configuration in
/// `others` (all of the same [`ArrayKey`]), every station by the pipeline's planner.
pub fn plan_reference(s: &Settings, others: &[&Settings]) -> Result<Reference> {
    let cfg = pipeline::array_config(s);
    let plan = ArrayPlan::new(&cfg).context("planning the array")?;
    let n_ground = cfg.ground.len();
    let mut ground = pipeline::plan_station_range(&plan, 0..plan.len(), NO_STOP)?;
    let mut space = BTreeMap::new();
    space.insert(OrbitKey::of(&cfg), ground.split_off(n_ground));
    let mut wanted: BTreeMap<OrbitKey, ArrayConfig> = BTreeMap::new();
    for o in others {
        let c = pipeline::array_config(o);
        let key = OrbitKey::of(&c);
        if !space.contains_key(&key) {
            wanted.insert(key, c);
        }
    }
    let planned: Vec<Result<(OrbitKey, Vec<Station>)>> = wanted
        .into_par_iter()
        .map(|(key, c)| {
            let p = ArrayPlan::new(&c).context("planning the array")?;
            let stations = pipeline::plan_station_range(&p, n_ground..p.len(), NO_STOP)?;
            Ok((key, stations))
        })
        .collect();
    for r in planned {
        let (key, stations) = r?;
        space.insert(key, stations);
    }
    Ok(Reference {
        cfg,
        ground,
        space,
        shared_draws: plan.static_draws(),
    })
}

/// The stations of `cfg` from the reference (same [`ArrayKey`]).
pub fn derive_stations(reference: &Reference, cfg: &ArrayConfig) -> Result<Vec<Station>> {
    let scale = match (&cfg.troposphere, &reference.cfg.troposphere) {
        (Some(t), Some(t0)) => t.c_w / t0.c_w,
        _ => 1.0,
    };
    let mut out: Vec<Station> = reference
        .ground
        .iter()
        .zip(&cfg.ground)
        .map(|(st, g)| {
            let st = st
                .clone()
                .with_radiometry((g.sefd_zenith_jy, g.zenith_opacity), g.calibrator_band);
            if scale == 1.0 {
                st
            } else {
                st.with_troposphere_scale(scale)
            }
        })
        .collect();
    let space = reference
        .space
        .get(&OrbitKey::of(cfg))
        .ok_or_else(|| anyhow!("internal: no planned orbiting antennas for this configuration"))?;
    out.extend(space.iter().zip(&cfg.space).map(|(st, sp)| {
        let cal = sp.calibrator_sefd_jy.unwrap_or(sp.sefd_jy);
        st.clone().with_radiometry((sp.sefd_jy, 0.0), (cal, 0.0))
    }));
    Ok(out)
}
