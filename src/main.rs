//! The `aris` command: the command line, dispatched to one module per subcommand
//! (`src/commands/`), each returning a typed failure that is printed here once and mapped
//! to an exit code.
//!
//! A thin binary over the stage layer (`pipeline`), the stage libraries (`stations`,
//! `correlator`, `calibrator`, `imager`) and the stream contract (`recordings`); see
//! `README.md` and docs/ARCHITECTURE.md.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use aris::live;

mod commands;

/// An allocation the system refuses ends the run with a message and without its unfinished
/// results folder, instead of an abort (`aris::memory::Guarded`).
#[global_allocator]
static ALLOCATOR: aris::memory::Guarded = aris::memory::Guarded;

/// ARIS-RS: simulate a VLBI phase-referencing observation, ground or space, second by second.
#[derive(Parser, Debug)]
#[command(name = "aris", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate an observation: stations, correlator, phase referencing, imaging.
    Run(commands::run::Args),
    /// Write a recorded run's visibilities and images in exchange formats (the imager is run
    /// again on the recorded streams).
    Export(commands::export::Args),
    /// Re-run the stages after --from on a recording's streams (and check them with --verify).
    Replay(commands::replay::Args),
    /// Describe a recording: run header, channels, message counts, time range, damage. Exits
    /// 0 when the recording is whole, 1 when it is damaged or incomplete (the description is
    /// printed either way), 2 when it cannot be read at all.
    Inspect(commands::inspect::Args),
    /// A stage of a live run (started by `aris run --live`, not by hand).
    #[command(hide = true)]
    Stage(live::StageArgs),
    /// The analytic error budget of section 3: table 3-1 (8.4, 22, 43 GHz) by default, or
    /// the configured observation with --config / --preset.
    Budget(commands::budget::Args),
    /// The simulated tropospheric or ionospheric delay of one ground station toward the
    /// target: time series, Allan standard deviation and structure function (figures 4-1 and
    /// 4-4), as CSV and PNG.
    Screen(commands::screen::Args),
    /// Calibrator availability from a real catalogue (section 5.1): the candidates around a
    /// target ranked through the section-3 budget (--target), the Monte Carlo probability of a
    /// calibrator within a separation (--probability), or the paper's table 5-1 (--table-5-1).
    /// Fluxes are eq 5-1 extrapolated from S and X band to the band and the space baseline.
    #[command(group(clap::ArgGroup::new("mode").required(true).args(["target", "probability", "table_5_1"])))]
    Calibrators(commands::calibrators::Args),
    /// Run a grid of simulations (the paper's figures 4-9 to 4-16, or a sweep file of your own)
    /// on every core, or over the ranks of `mpirun -n N aris sweep ...` in a build with
    /// `--features mpi`; results are appended as they finish, so an interrupted sweep resumes.
    Sweep(commands::sweep::Args),
    /// Figures and a markdown page (report.md) of a finished sweep, beside the paper's
    /// conclusions.
    Report(commands::report::Args),
    /// What the paper reports, run again and beside ours: runs/paper/ (or --out) gets
    /// report.md, index.html, results.json and the figures; --quick in under 3 minutes.
    Paper(commands::paper::Args),
    /// Print configurations.
    Config {
        #[command(subcommand)]
        what: commands::config::ConfigCommand,
    },
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Run(a) => commands::run::run(a),
        Command::Export(a) => commands::export::run(a),
        Command::Replay(a) => commands::replay::run(a),
        Command::Inspect(a) => commands::inspect::run(a),
        Command::Budget(a) => commands::budget::run(a),
        Command::Screen(a) => commands::screen::run(a),
        Command::Calibrators(a) => commands::calibrators::run(a),
        Command::Sweep(a) => commands::sweep::run(a),
        Command::Report(a) => commands::report::run(a),
        Command::Paper(a) => commands::paper::run(a),
        Command::Stage(args) => commands::stage::run(args),
        Command::Config { what } => commands::config::run(what),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => failure.exit(),
    }
}
