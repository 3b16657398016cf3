//! Running a sweep: every simulation on every core (rayon), planning shared where it is
//! exactly equivalent, each result appended to `simulations.jsonl` as it finishes.
//!
//! The simulations still to run are grouped into work units ([`plan_units`]: those sharing
//! one planned array); [`run_unit`] runs one on the current thread pool and hands each
//! [`Outcome`] (a [`SimRecord`], or a [`SimFailure`]: a failed simulation does not stop the
//! others) to a sink; a [`Journal`] takes the outcomes into the sweep folder. [`run`] does
//! all three on this machine; `super::mpi` spreads the units over MPI ranks.
//!
//! Simulations that can share one planned array ([`super::reuse`]: the same screens across
//! frequency, ODDA and `C_w`) form one work unit, whose array is planned once (with
//! `--no-reuse`, every simulation is a unit of its own).

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{Context, Result, anyhow};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use stations::array::Station;

use crate::config::Settings;

use super::grid::{Grid, Sim};
use super::reuse::{ArrayKey, Reference, derive_stations, plan_reference};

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
    /// Worker threads, of each rank under MPI (None: RAYON_NUM_THREADS or every core it
    /// may use).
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
    /// Worker threads (over every rank).
    pub threads: usize,
    /// MPI ranks (1 on one machine).
    pub ranks: usize,
    /// Work units run (reuse groups, or single simulations without reuse).
    pub units: usize,
    /// Work units run by each rank.
    pub units_per_rank: Vec<usize>,
    /// Seconds the ranks spent, in all, waiting to be handed their next unit (the
    /// scheduling overhead; 0 on one machine).
    pub waited_s: f64,
    /// Simulations that failed, by index (their results are missing).
    pub failed: Vec<SimFailure>,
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

/// A simulation that failed, and why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimFailure {
    /// Simulation index.
    pub sim: usize,
    /// Its point, described ("band = 8.4 GHz, separation = 1 deg").
    pub point: String,
    /// The MPI rank that ran it (None on one machine).
    pub rank: Option<usize>,
    /// The cause chain.
    pub message: String,
}

impl std::fmt::Display for SimFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "simulation {} ({})", self.sim, self.point)?;
        if let Some(r) = self.rank {
            write!(f, " on rank {r}")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// What one simulation of a work unit came to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Outcome {
    /// Its figures.
    Done(SimRecord),
    /// Why it has none.
    Failed(SimFailure),
}

/// The error of a sweep some of whose simulations failed: the others' results are in
/// `simulations.jsonl`, and `--resume` reruns only the missing ones.
#[derive(Clone, Debug, thiserror::Error)]
#[error(
    "{} of {n_sims} simulations failed (the others' results are kept in {dir}/{RESULTS_LINES}; aris sweep --resume {dir} reruns only the missing ones):{}",
    failures.len(),
    failures.iter().map(|f| format!("\n  {f}")).collect::<String>()
)]
pub struct SweepFailed {
    /// The sweep folder.
    pub dir: String,
    /// Simulations in the grid.
    pub n_sims: usize,
    /// Each failure, by simulation index.
    pub failures: Vec<SimFailure>,
}

/// Test hook: `ARIS_TEST_SWEEP_FAULT=fail:<sim>` makes simulation `<sim>` fail with an
/// error; `die:<sim>` makes the process that starts it abort (a crashed MPI rank).
struct Fault {
    action: Option<(String, usize)>,
}

impl Fault {
    fn from_env() -> Self {
        let action = std::env::var("ARIS_TEST_SWEEP_FAULT").ok().and_then(|v| {
            let (what, sim) = v.split_once(':')?;
            Some((what.to_string(), sim.parse().ok()?))
        });
        Fault { action }
    }

    fn at(&self, sim: usize) -> Result<()> {
        match &self.action {
            Some((what, s)) if *s == sim && what == "fail" => {
                Err(anyhow!("injected failure (ARIS_TEST_SWEEP_FAULT)"))
            }
            Some((what, s)) if *s == sim && what == "die" => {
                eprintln!("aris: injected crash at simulation {sim} (ARIS_TEST_SWEEP_FAULT)");
                std::process::abort()
            }
            _ => Ok(()),
        }
    }
}

/// Group simulations (indices, in order) into work units: those that can share one planned
/// array (the same [`ArrayKey`]) with `reuse`, else one simulation each. A unit's first
/// simulation is the one its array is planned for, so a unit must run whole, wherever it
/// runs, for the results not to depend on how the units are spread.
pub fn plan_units(grid: &Grid, sims: &[usize], reuse: bool) -> Result<Vec<Vec<usize>>> {
    let mut units: Vec<Vec<usize>> = Vec::new();
    // The key of each unit, in the order of `units` (keys compare by value and have no
    // order, so they are looked up one by one: a sweep has few units).
    let mut keys: Vec<ArrayKey> = Vec::new();
    for &i in sims {
        if !reuse {
            units.push(vec![i]);
            continue;
        }
        let (s, _) = grid.settings(&grid.sim(i))?;
        let key = ArrayKey::of(&pipeline::array_config(&s));
        match keys.iter().position(|k| *k == key) {
            Some(u) => units[u].push(i),
            None => {
                keys.push(key);
                units.push(vec![i]);
            }
        }
    }
    Ok(units)
}

/// Run one work unit on the current rayon pool: plan its array once, then every simulation,
/// handing each outcome to `sink` as it finishes (from any worker thread). A failed
/// simulation (or a failed planning, which fails them all) is an outcome, not an error; the
/// error is only the sink's. Returns the arrays planned (1, or 0 when planning failed).
pub fn run_unit(
    grid: &Grid,
    sims: &[usize],
    sink: &(dyn Fn(Outcome) -> Result<()> + Sync),
) -> Result<usize> {
    let fault = Fault::from_env();
    let failure = |sim: &Sim, e: &anyhow::Error| {
        Outcome::Failed(SimFailure {
            sim: sim.index,
            point: grid.describe(sim.point),
            rank: None,
            message: format!("{e:#}"),
        })
    };
    let mut configs = Vec::with_capacity(sims.len());
    for &i in sims {
        let sim = grid.sim(i);
        match grid.settings(&sim) {
            Ok((s, text)) => configs.push((sim, s, text)),
            Err(e) => sink(failure(&sim, &e.into()))?,
        }
    }
    let Some((_, first, _)) = configs.first() else {
        return Ok(0);
    };
    let others: Vec<&Settings> = configs.iter().map(|(_, s, _)| s).collect();
    let reference = match plan_reference(first, &others) {
        Ok(r) => r,
        Err(e) => {
            let e = e.context("planning the array of this work unit");
            for (sim, _, _) in &configs {
                sink(failure(sim, &e))?;
            }
            return Ok(0);
        }
    };
    configs.par_iter().try_for_each(|(sim, s, text)| {
        let rec = fault.at(sim.index).and_then(|()| {
            let stations = derive_stations(&reference, &pipeline::array_config(s))?;
            measure(sim, grid, s, text, &reference, stations)
        });
        sink(match rec {
            Ok(r) => Outcome::Done(r),
            Err(e) => failure(sim, &e),
        })
    })?;
    Ok(1)
}

/// A worker thread pool of `threads` (None: RAYON_NUM_THREADS or every core).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n.max(1));
    }
    b.build().context("starting the worker threads")
}

/// `simulations.jsonl` open for appending, with the results it holds, the failures seen and
/// the progress bar: where every outcome of a run goes, whichever process computed it.
pub struct Journal {
    path: std::path::PathBuf,
    file: std::fs::File,
    records: BTreeMap<usize, SimRecord>,
    failures: Vec<SimFailure>,
    resumed: usize,
    simulated: usize,
    bar: ProgressBar,
    t0: Instant,
}

impl Journal {
    /// Read the results already in `dir` (dropping a damaged last line) and open the file
    /// for appending.
    pub fn open(grid: &Grid, dir: &Path, progress: bool) -> Result<Journal> {
        let t0 = Instant::now();
        let path = dir.join(RESULTS_LINES);
        let records = read_records(&path, grid)?;
        let bar = if progress {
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
        bar.set_position(records.len() as u64);
        bar.reset_eta();
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .with_context(|| format!("opening {}", path.display()))?;
        Ok(Journal {
            path,
            file,
            resumed: records.len(),
            records,
            failures: Vec::new(),
            simulated: 0,
            bar,
            t0,
        })
    }

    /// The simulations still to run, in index order, at most `limit` of them.
    pub fn todo(&self, grid: &Grid, limit: Option<usize>) -> Vec<usize> {
        let mut todo: Vec<usize> = (0..grid.n_sims())
            .filter(|i| !self.records.contains_key(i))
            .collect();
        if let Some(limit) = limit {
            todo.truncate(limit);
        }
        todo
    }

    /// Show what is being run.
    pub fn started(&self, what: String) {
        self.bar.set_message(what);
    }

    /// Take one outcome: append a result to the file (flushed, so a kill loses nothing
    /// that was written), or note a failure.
    pub fn take(&mut self, outcome: Outcome) -> Result<()> {
        match outcome {
            Outcome::Done(rec) => {
                let line = serde_json::to_string(&rec)?;
                writeln!(self.file, "{line}")
                    .and_then(|()| self.file.flush())
                    .with_context(|| format!("appending to {}", self.path.display()))?;
                self.records.insert(rec.sim, rec);
                self.simulated += 1;
                self.bar.inc(1);
            }
            Outcome::Failed(f) => {
                self.bar.suspend(|| eprintln!("aris: {f}"));
                self.failures.push(f);
            }
        }
        Ok(())
    }

    /// Close the run: every result (found and new) and what the run did.
    pub fn finish(mut self, spread: Spread) -> (BTreeMap<usize, SimRecord>, RunStats) {
        self.bar.finish_and_clear();
        self.failures.sort_by_key(|f| f.sim);
        let stats = RunStats {
            simulated: self.simulated,
            resumed: self.resumed,
            planned_arrays: spread.planned_arrays,
            wall_s: self.t0.elapsed().as_secs_f64(),
            threads: spread.threads,
            ranks: spread.ranks,
            units: spread.units_per_rank.iter().sum(),
            units_per_rank: spread.units_per_rank,
            waited_s: spread.waited_s,
            failed: self.failures,
        };
        (self.records, stats)
    }
}

/// How a run was spread over processes, for its [`RunStats`].
#[derive(Clone, Debug, Default)]
pub struct Spread {
    /// Arrays planned.
    pub planned_arrays: usize,
    /// Worker threads over every rank.
    pub threads: usize,
    /// MPI ranks (1 on one machine).
    pub ranks: usize,
    /// Work units run by each rank.
    pub units_per_rank: Vec<usize>,
    /// Seconds the ranks spent, in all, waiting to be handed their next unit.
    pub waited_s: f64,
}

/// Run every simulation of `grid` not yet in `dir/simulations.jsonl` on this machine,
/// appending each result; a failed simulation is reported in the stats and the others go on.
pub fn run(
    grid: &Grid,
    dir: &Path,
    opts: &RunOptions,
) -> Result<(BTreeMap<usize, SimRecord>, RunStats)> {
    let journal = Journal::open(grid, dir, opts.progress)?;
    let units = plan_units(grid, &journal.todo(grid, opts.limit), opts.reuse)?;
    let pool = thread_pool(opts.threads)?;
    let threads = pool.current_num_threads();
    let journal = Mutex::new(journal);
    let lock = || {
        journal
            .lock()
            .map_err(|_| anyhow!("a worker thread panicked"))
    };
    let planned = pool.install(|| -> Result<usize> {
        let mut planned = 0;
        for unit in &units {
            lock()?.started(grid.describe(grid.sim(unit[0]).point));
            planned += run_unit(grid, unit, &|o| lock()?.take(o))?;
        }
        Ok(planned)
    })?;
    let journal = journal
        .into_inner()
        .map_err(|_| anyhow!("a worker thread panicked"))?;
    Ok(journal.finish(Spread {
        planned_arrays: planned,
        threads,
        ranks: 1,
        units_per_rank: vec![units.len()],
        waited_s: 0.0,
    }))
}

/// Which simulations are missing.
pub fn missing(grid: &Grid, records: &BTreeMap<usize, SimRecord>) -> BTreeSet<usize> {
    (0..grid.n_sims())
        .filter(|i| !records.contains_key(i))
        .collect()
}
