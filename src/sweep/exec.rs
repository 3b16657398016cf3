//! Running a sweep: every simulation on every core (rayon), planning shared where it is
//! exactly equivalent, each result appended to `simulations.jsonl` as it finishes.
//!
//! Reuse across points (the paper's: the same screens across frequency, ODDA and C_w).
//! Simulations whose array configurations differ only in
//! - the SEFDs and zenith opacities (the band's radiometry: the troposphere and the geometric
//!   errors are non-dispersive, the ionosphere is carried as TEC and made dispersive by the
//!   correlator),
//! - `C_w` (the screen amplitude is proportional to it, [`Station::with_troposphere_scale`]),
//! - the ODDA (it changes only the orbiting antennas),
//!
//! share one planned array: the ground antennas (geometry, screens, draws: nearly all of the
//! planning) are planned once for the first of them; the orbiting antennas once per distinct
//! ODDA (their a priori orbit enters the EOP and source-direction terms to second order, so
//! scaling the OD error alone would not be exact). With power-of-two C_w ratios (the paper's
//! 1, 2, 4) this is bit-identical to planning each simulation; otherwise identical to
//! rounding (tests/sweeps.rs checks both).

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{Context, Result, anyhow};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use stations::array::{ArrayConfig, ArrayPlan, Station};

use crate::config::Settings;
use crate::pipeline;

use super::grid::{Grid, Sim};

/// Radians to microarcseconds.
const UAS: f64 = 180.0 / std::f64::consts::PI * 3600.0 * 1e6;

/// The file of per-simulation results, one JSON object a line.
pub const RESULTS_LINES: &str = "simulations.jsonl";

/// The figures of one simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimRecord {
    /// Simulation index.
    pub sim: usize,
    /// Point index.
    pub point: usize,
    /// Position angle, deg.
    pub position_angle_deg: f64,
    /// The simulation's master seed.
    pub seed: u64,
    /// Image coherence: restored peak / model flux (section 4.2.1).
    pub coherence: f64,
    /// Distance of the peak from where the calibrator's a priori error moves the target, uas.
    pub astrometric_offset_uas: f64,
    /// Restored peak, Jy/beam.
    pub peak_jy_per_beam: f64,
    /// RMS of the residual image, Jy/beam.
    pub residual_rms_jy_per_beam: f64,
    /// Visibilities gridded.
    pub visibilities: usize,
}

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Worker threads (None: RAYON_NUM_THREADS or every core).
    pub threads: Option<usize>,
    /// Draw a progress bar.
    pub progress: bool,
    /// Share planning across points where it is exact (see the module overview).
    pub reuse: bool,
    /// Stop after this many simulations (tests of resuming).
    pub limit: Option<usize>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            threads: None,
            progress: false,
            reuse: true,
            limit: None,
        }
    }
}

/// What a run did.
#[derive(Clone, Debug, Serialize)]
pub struct RunStats {
    /// Simulations run now.
    pub simulated: usize,
    /// Simulations found done.
    pub resumed: usize,
    /// Arrays planned.
    pub planned_arrays: usize,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
}

/// The array configuration with the radiometry and C_w put to canonical values; with
/// `odda`, the ODDAs kept (the orbiting antennas' key), else dropped (the array's key).
fn reuse_key(cfg: &ArrayConfig, odda: bool) -> String {
    let mut c = cfg.clone();
    for g in &mut c.ground {
        g.sefd_zenith_jy = 0.0;
        g.zenith_opacity = 0.0;
        g.calibrator_band = (0.0, 0.0);
    }
    for sp in &mut c.space {
        sp.sefd_jy = 0.0;
        sp.calibrator_sefd_jy = None;
        if !odda {
            sp.odda_m = 0.0;
        }
    }
    if let Some(t) = &mut c.troposphere {
        t.c_w = 1.0;
    }
    format!("{c:?}")
}

/// A planned array to derive simulations from.
struct Reference {
    cfg: ArrayConfig,
    /// The ground antennas.
    ground: Vec<Station>,
    /// The orbiting antennas, per ODDA key.
    space: BTreeMap<String, Vec<Station>>,
    shared_draws: Vec<recordings::StaticDraw>,
}

/// Plan the ground antennas of `s` and the orbiting antennas of every configuration in
/// `others` (same array key).
fn plan_reference(s: &Settings, others: &[&Settings]) -> Result<Reference> {
    let cfg = pipeline::array_config(s);
    let plan = ArrayPlan::new(&cfg).context("planning the array")?;
    let n_ground = cfg.ground.len();
    let mut stations = (0..plan.len())
        .into_par_iter()
        .map(|i| {
            plan.station(i)
                .with_context(|| format!("planning station {i}"))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut space = BTreeMap::new();
    space.insert(reuse_key(&cfg, true), stations.split_off(n_ground));
    let mut wanted: BTreeMap<String, ArrayConfig> = BTreeMap::new();
    for o in others {
        let c = pipeline::array_config(o);
        let key = reuse_key(&c, true);
        if !space.contains_key(&key) {
            wanted.insert(key, c);
        }
    }
    let planned = wanted
        .into_par_iter()
        .map(|(key, c)| -> Result<(String, Vec<Station>)> {
            let p = ArrayPlan::new(&c).context("planning the array")?;
            let st = (n_ground..p.len())
                .map(|i| {
                    p.station(i)
                        .with_context(|| format!("planning station {i}"))
                })
                .collect::<Result<Vec<_>>>()?;
            Ok((key, st))
        })
        .collect::<Result<Vec<_>>>()?;
    space.extend(planned);
    Ok(Reference {
        cfg,
        ground: stations,
        space,
        shared_draws: plan.static_draws(),
    })
}

/// The stations of `cfg` from the reference (same array key).
fn derive(reference: &Reference, cfg: &ArrayConfig) -> Result<Vec<Station>> {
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
        .get(&reuse_key(cfg, true))
        .ok_or_else(|| anyhow!("internal: no planned orbiting antennas for this configuration"))?;
    out.extend(space.iter().zip(&cfg.space).map(|(st, sp)| {
        let cal = sp.calibrator_sefd_jy.unwrap_or(sp.sefd_jy);
        st.clone().with_radiometry((sp.sefd_jy, 0.0), (cal, 0.0))
    }));
    Ok(out)
}

/// Simulate one configuration on the given stations and measure it.
fn measure(
    sim: &Sim,
    grid: &Grid,
    s: &Settings,
    text: &str,
    reference: &Reference,
    stations: Vec<Station>,
) -> Result<SimRecord> {
    let header = pipeline::run_header(
        s,
        text,
        stations.iter().map(Station::info).collect(),
        reference
            .shared_draws
            .iter()
            .cloned()
            .chain(stations.iter().flat_map(Station::static_draws))
            .collect(),
    );
    let r = pipeline::simulate_here(s, header, &stations, true)?;
    let im = &r.image;
    let (l, m) = (s.target.offset_east_rad, s.target.offset_north_rad);
    Ok(SimRecord {
        sim: sim.index,
        point: sim.point,
        position_angle_deg: grid.angles_deg[sim.angle],
        seed: s.seed,
        coherence: im.coherence(s.target.flux_jy),
        astrometric_offset_uas: im
            .offset_from(l + r.expected_shift_rad.0, m + r.expected_shift_rad.1)
            * UAS,
        peak_jy_per_beam: im.peak.flux_jy_per_beam,
        residual_rms_jy_per_beam: im.residual_rms_jy,
        visibilities: im.n_visibilities,
    })
}

/// Read the results already in `path` (a missing file is none). A damaged last line (an
/// interrupted write) is dropped and the file rewritten without it; damage elsewhere is an
/// error naming the line.
pub fn read_records(path: &Path, grid: &Grid) -> Result<BTreeMap<usize, SimRecord>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(BTreeMap::new()),
        Err(e) => return Err(anyhow!("cannot read {}: {e}", path.display())),
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut out = BTreeMap::new();
    let mut damaged_tail = false;
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<SimRecord>(line) {
            Ok(r) => {
                if r.sim >= grid.n_sims() || grid.sim(r.sim).point != r.point {
                    return Err(anyhow!(
                        "{} line {}: simulation {} (point {}) is not in this sweep's grid of {} simulations",
                        path.display(),
                        i + 1,
                        r.sim,
                        r.point,
                        grid.n_sims()
                    ));
                }
                out.entry(r.sim).or_insert(r);
            }
            Err(_) if i + 1 == lines.len() && !text.ends_with('\n') => damaged_tail = true,
            Err(e) => {
                return Err(anyhow!(
                    "{} line {}: not a simulation result: {e}",
                    path.display(),
                    i + 1
                ));
            }
        }
    }
    if damaged_tail {
        let mut keep = String::new();
        for r in out.values() {
            keep.push_str(&serde_json::to_string(r)?);
            keep.push('\n');
        }
        std::fs::write(path, keep).with_context(|| format!("rewriting {}", path.display()))?;
    }
    Ok(out)
}

/// Run every simulation of `grid` not yet in `dir/simulations.jsonl`, appending each result.
pub fn run(
    grid: &Grid,
    dir: &Path,
    opts: &RunOptions,
) -> Result<(BTreeMap<usize, SimRecord>, RunStats)> {
    let t0 = Instant::now();
    let path = dir.join(RESULTS_LINES);
    let done = read_records(&path, grid)?;
    let resumed = done.len();
    let mut todo: Vec<usize> = (0..grid.n_sims())
        .filter(|i| !done.contains_key(i))
        .collect();
    if let Some(limit) = opts.limit {
        todo.truncate(limit);
    }
    // Configurations, grouped by what planning they can share.
    let mut configs = Vec::with_capacity(todo.len());
    for &i in &todo {
        let sim = grid.sim(i);
        let (s, text) = grid.settings(&sim)?;
        configs.push((sim, s, text));
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut by_key: BTreeMap<String, usize> = BTreeMap::new();
    for (k, (_, s, _)) in configs.iter().enumerate() {
        if opts.reuse {
            let key = reuse_key(&pipeline::array_config(s), false);
            match by_key.get(&key) {
                Some(&g) => groups[g].push(k),
                None => {
                    by_key.insert(key, groups.len());
                    groups.push(vec![k]);
                }
            }
        } else {
            groups.push(vec![k]);
        }
    }
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = opts.threads {
            b = b.num_threads(n.max(1));
        }
        b.build().context("starting the worker threads")?
    };
    let threads = pool.current_num_threads();
    let bar = if opts.progress {
        ProgressBar::new(grid.n_sims() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {pos}/{len} simulations {bar:40} {per_sec} ({eta} left) {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(resumed as u64);
    bar.reset_eta();
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .with_context(|| format!("opening {}", path.display()))?;
    let sink = Mutex::new((file, BTreeMap::new()));
    let planned = std::sync::atomic::AtomicUsize::new(0);
    pool.install(|| -> Result<()> {
        for group in &groups {
            let (first_sim, first_s, _) = &configs[group[0]];
            bar.set_message(grid.describe(first_sim.point));
            let others: Vec<&Settings> = group.iter().map(|&k| &configs[k].1).collect();
            let reference = plan_reference(first_s, &others).with_context(|| {
                format!(
                    "simulation {} ({})",
                    first_sim.index,
                    grid.describe(first_sim.point)
                )
            })?;
            planned.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            group.par_iter().try_for_each(|&k| -> Result<()> {
                let (sim, s, text) = &configs[k];
                let stations = derive(&reference, &pipeline::array_config(s))?;
                let rec = measure(sim, grid, s, text, &reference, stations).with_context(|| {
                    format!("simulation {} ({})", sim.index, grid.describe(sim.point))
                })?;
                let line = serde_json::to_string(&rec)?;
                let mut guard = sink
                    .lock()
                    .map_err(|_| anyhow!("a worker thread panicked"))?;
                let (file, got) = &mut *guard;
                writeln!(file, "{line}")
                    .with_context(|| format!("appending to {}", path.display()))?;
                file.flush()?;
                got.insert(rec.sim, rec);
                bar.inc(1);
                Ok(())
            })?;
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    let (_, new) = sink
        .into_inner()
        .map_err(|_| anyhow!("a worker thread panicked"))?;
    let simulated = new.len();
    let mut all = done;
    all.extend(new);
    Ok((
        all,
        RunStats {
            simulated,
            resumed,
            planned_arrays: planned.into_inner(),
            wall_s: t0.elapsed().as_secs_f64(),
            threads,
        },
    ))
}

/// Which simulations are missing.
pub fn missing(grid: &Grid, records: &BTreeMap<usize, SimRecord>) -> BTreeSet<usize> {
    (0..grid.n_sims())
        .filter(|i| !records.contains_key(i))
        .collect()
}
