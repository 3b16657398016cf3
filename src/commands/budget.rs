//! `aris budget`: the analytic error budget of section 3, a calibrator trade-off
//! (`--candidate`), or the budget beside the simulation (`--compare-simulation`).

use std::path::PathBuf;

use aris::budget_cmd;

use super::{Failure, Outcome, fits, load, parse_elevation};

/// The arguments of `aris budget`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Configuration file: budget this observation instead of table 3-1.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Presets (repeatable): budget this observation instead of table 3-1.
    #[arg(long, value_name = "NAME")]
    pub preset: Vec<String>,
    /// Elevation of the ground antenna for a configured observation, deg.
    #[arg(long, default_value_t = 45.0, value_parser = parse_elevation)]
    pub elevation: f64,
    /// JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// A ground baseline (two antennas at the same elevation) instead of a space baseline.
    #[arg(long)]
    pub ground: bool,
    /// A ground baseline between two antennas of the configured array, "A-B" by code (e.g.
    /// Ef-T6): their own zenith SEFDs in the thermal term, both at `--elevation`.
    #[arg(long, value_name = "A-B")]
    pub baseline: Option<String>,
    /// Beside each term, the simulated RMS residual after phase referencing with that error
    /// alone (space baselines, sample by sample against the full equation at the sample's
    /// elevation and projected baseline).
    #[arg(long)]
    pub compare_simulation: bool,
    /// A candidate calibrator SEPARATION:FLUX (repeatable), e.g. 1.5deg:0.12Jy: rank the
    /// candidates for the configured (or table 3-1) observation.
    #[arg(long, value_name = "SEP:FLUX", value_parser = budget_cmd::parse_candidate)]
    pub candidate: Vec<budget::Candidate>,
    /// Passes per term for --compare-simulation.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub seeds: u64,
}

/// Print the budget, the trade-off or the comparison.
pub fn run(a: Args) -> Outcome {
    let configured = a.config.is_some() || !a.preset.is_empty();
    if !a.candidate.is_empty() {
        let base = if configured {
            budget_cmd::inputs_for(&load(&a.preset, &a.config)?.0, a.elevation.to_radians())
        } else {
            budget::BudgetInputs::table_3_1(43e9)
        };
        let text = budget_cmd::tradeoff(&base, &a.candidate, a.json).map_err(Failure::Input)?;
        print!("{text}");
        return Ok(());
    }
    if a.compare_simulation {
        let (settings, _) = load(&a.preset, &a.config)?;
        fits(aris::memory::check(&settings, aris::memory::Work::Stations))?;
        let rows = budget_cmd::compare_simulation(
            &settings,
            a.seeds,
            &budget_cmd::IsolatedTerm::ALL,
            true,
        )
        .map_err(Failure::Failed)?;
        print!("{}", budget_cmd::render_comparison(&rows, a.json));
        return Ok(());
    }
    let settings = if configured {
        Some(load(&a.preset, &a.config)?.0)
    } else {
        None
    };
    if a.baseline.is_some() && settings.is_none() {
        return Err(Failure::Input(anyhow::anyhow!(
            "--baseline needs a configured array (--config or --preset)"
        )));
    }
    let text = budget_cmd::render(
        settings.as_ref(),
        a.elevation.to_radians(),
        a.ground,
        a.baseline.as_deref(),
        a.json,
    )
    .map_err(Failure::Input)?;
    print!("{text}");
    Ok(())
}
