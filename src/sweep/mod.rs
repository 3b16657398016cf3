//! Sweeps: grids of simulations like the paper's figures 4-9 to 4-16 (sections 4.2, 4.3).
//!
//! A sweep file ([`spec`]) names configuration keys and their values; [`grid::Grid`] expands
//! it into points (every combination of axis levels) and simulations (each point at every
//! position angle and seed, averaged as section 4.2.1 does over its 16 angles). [`exec`] runs
//! them on every core, sharing planning where that is exact ([`reuse`]), appending each result to
//! `simulations.jsonl`; with `--features mpi`, `mpi` runs one sweep over the ranks of an
//! MPI job (`mpirun -n N aris sweep ...`) to the same files ([`launch`] tells a build
//! without it that it was started under `mpirun`); [`results`] averages per point and
//! writes CSV and JSON; [`plots`] and [`report`] make the figures and the markdown page
//! beside the paper's conclusions.
//!
//! A sweep folder holds `sweep.toml` (the sweep file, so `--resume` needs nothing else),
//! `simulations.jsonl`, and once complete `results.json`, `points.csv`, `simulations.csv`,
//! `timing.json`; `aris report` adds `report.md` and the figures.

pub mod exec;
pub mod fit;
pub mod grid;
pub mod launch;
#[cfg(feature = "mpi")]
pub mod mpi;
pub mod plots;
pub mod report;
pub mod results;
pub mod reuse;
pub mod spec;

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, anyhow};

pub use exec::RunOptions;
pub use grid::Grid;
pub use spec::{SpecError, SweepSpec};

/// The sweep file kept in a sweep folder.
pub const SWEEP_FILE: &str = "sweep.toml";

/// The built-in sweeps: name, description, file.
pub const PRESETS: &[(&str, &str, &str)] = &[
    (
        "fig4-9",
        "figures 4-9 and 4-10: coherence loss and astrometric offset, 60-s cycle, all baselines (3600 simulations)",
        include_str!("presets/fig4-9.toml"),
    ),
    (
        "fig4-10",
        "the same grid as fig4-9 (its astrometric-offset plot is figure 4-10)",
        include_str!("presets/fig4-9.toml"),
    ),
    (
        "fig4-11",
        "figure 4-11: the VLBA alone against VSOP-2 + VLBA, 8.4 GHz, 60-s and 150-s cycles, beside SPRINT",
        include_str!("presets/fig4-11.toml"),
    ),
    (
        "fig4-12",
        "figure 4-12: coherence loss with the 40-s cycle, typical troposphere",
        include_str!("presets/fig4-12.toml"),
    ),
    (
        "fig4-13",
        "figure 4-13: coherence loss imaging only the space baselines",
        include_str!("presets/fig4-13.toml"),
    ),
    (
        "fig4-14",
        "figure 4-14: coherence loss with no atmospheric systematic errors",
        include_str!("presets/fig4-14.toml"),
    ),
    (
        "fig4-15",
        "figure 4-15: coherence against calibrator SNR, 60-s and 40-s cycles, all baselines, with the fit",
        include_str!("presets/fig4-15.toml"),
    ),
    (
        "fig4-16",
        "figure 4-16: as fig4-15 imaging only the space baselines",
        include_str!("presets/fig4-16.toml"),
    ),
    (
        "odda-weighting",
        "figure 4-9's ODDA question: the all-baseline coherence against the ODDA, uniform and natural weighting (8.4 GHz)",
        include_str!("presets/odda-weighting.toml"),
    ),
];

/// The text of a built-in sweep.
pub fn preset(name: &str) -> Result<&'static str, SpecError> {
    PRESETS
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, _, t)| *t)
        .ok_or_else(|| SpecError::Invalid {
            origin: "--preset".into(),
            line: String::new(),
            what: format!("\"{name}\""),
            message: format!(
                "no such sweep; built-in sweeps: {}",
                PRESETS
                    .iter()
                    .map(|(n, _, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })
}

/// Parse and expand a sweep file's text.
pub fn load_grid(text: &str, origin: &str) -> Result<Grid, SpecError> {
    Grid::new(SweepSpec::parse(text, origin)?, origin, text)
}

/// Read the sweep of a folder.
pub fn load_folder(dir: &Path) -> Result<Grid, SpecError> {
    let path = dir.join(SWEEP_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| SpecError::Read {
        path: path.display().to_string(),
        message: if e.kind() == std::io::ErrorKind::NotFound {
            "not a sweep folder (no sweep.toml); start one with aris sweep --preset or --config"
                .into()
        } else {
            e.to_string()
        },
    })?;
    load_grid(&text, &path.display().to_string())
}

/// Make a new sweep folder for `grid` (refusing one that already holds a sweep).
pub fn create_folder(dir: &Path, grid: &Grid) -> Result<(), SpecError> {
    if dir.join(SWEEP_FILE).exists() || dir.join(exec::RESULTS_LINES).exists() {
        return Err(SpecError::Invalid {
            origin: dir.display().to_string(),
            line: String::new(),
            what: "--out".into(),
            message: "already holds a sweep: continue it with --resume, or choose another --out"
                .into(),
        });
    }
    let io = |e: std::io::Error| SpecError::Read {
        path: dir.display().to_string(),
        message: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    std::fs::write(dir.join(SWEEP_FILE), &grid.text).map_err(io)
}

/// Run what is missing in a sweep folder on this machine and, once complete, write its
/// results. Returns the stats and whether the sweep is complete; an error if a simulation
/// failed ([`exec::SweepFailed`], after keeping the others' results).
pub fn run_folder(dir: &Path, grid: &Grid, opts: &RunOptions) -> Result<(exec::RunStats, bool)> {
    let (records, stats) = exec::run(grid, dir, opts)?;
    finish_folder(dir, grid, &records, stats)
}

/// After a run (on this machine or over MPI ranks): write `timing.json` and, once every
/// simulation is in, the results; fail with [`exec::SweepFailed`] if any simulation failed.
pub fn finish_folder(
    dir: &Path,
    grid: &Grid,
    records: &BTreeMap<usize, exec::SimRecord>,
    stats: exec::RunStats,
) -> Result<(exec::RunStats, bool)> {
    let complete = exec::missing(grid, records).is_empty();
    if complete {
        let r = results::aggregate(grid, records)?;
        results::write(dir, &r)?;
    }
    let timing = serde_json::json!({
        "simulated": stats.simulated,
        "resumed": stats.resumed,
        "failed": stats.failed.len(),
        "planned_arrays": stats.planned_arrays,
        "wall_s": stats.wall_s,
        "threads": stats.threads,
        "ranks": stats.ranks,
        "units": stats.units,
        "units_per_rank": stats.units_per_rank,
        "waited_for_units_s": stats.waited_s,
        "simulations_per_second_per_core": stats.simulated as f64 / stats.wall_s / stats.threads as f64,
    });
    std::fs::write(
        dir.join("timing.json"),
        serde_json::to_string_pretty(&timing)? + "\n",
    )
    .context("writing timing.json")?;
    if !stats.failed.is_empty() {
        return Err(exec::SweepFailed {
            dir: dir.display().to_string(),
            n_sims: grid.n_sims(),
            failures: stats.failed,
        }
        .into());
    }
    Ok((stats, complete))
}

/// Read a complete sweep folder's results.
pub fn read_results(dir: &Path) -> Result<results::SweepResults> {
    let path = dir.join("results.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        anyhow!(
            "cannot read {}: {e} (is the sweep complete? continue it with aris sweep --resume)",
            path.display()
        )
    })?;
    serde_json::from_str(&text)
        .with_context(|| format!("{} is not a sweep's results", path.display()))
}
