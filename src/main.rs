//! The `aris` command: configuration, orchestration of the stages, results and plots.
//!
//! A thin binary over the stage libraries (`stations`, `correlator`, `calibrator`,
//! `imager`) and the stream contract (`recordings`); see `README.md`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use aris::config::{self, ConfigErrors, Sources};
use aris::{budget_cmd, export, output, pipeline, report, screen_cmd};

/// An elevation in degrees, above 0 and at most 90.
fn parse_elevation(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .parse()
        .map_err(|_| format!("\"{text}\" is not a number of degrees"))?;
    if v > 0.0 && v <= 90.0 {
        Ok(v)
    } else {
        Err(format!("{v} deg: must be above 0 and at most 90"))
    }
}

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
    Run {
        /// Configuration file (TOML) applied over the built-in default and the presets.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Preset applied over the built-in default (repeatable; see `aris config presets`).
        #[arg(long, value_name = "NAME")]
        preset: Vec<String>,
        /// Results folder (replaced if it holds an earlier aris run).
        #[arg(long, value_name = "DIR", default_value = "runs/default")]
        out: PathBuf,
        /// Override the master seed of the configuration (0 to 2^63 - 1, as TOML integers).
        #[arg(long, value_parser = clap::value_parser!(u64).range(0..=i64::MAX as u64))]
        seed: Option<u64>,
        /// Print only the results folder, no summary table or progress bar.
        #[arg(long)]
        quiet: bool,
        /// Also write the visibilities and images in exchange formats into DIR/export:
        /// fitsidi, uvfits (comma-separated); FITS images come with either (or `images`).
        #[arg(long, value_name = "FORMATS", value_parser = export::ExportKinds::parse)]
        export: Option<export::ExportKinds>,
    },
    /// The analytic error budget of section 3: table 3-1 (8.4, 22, 43 GHz) by default, or
    /// the configured observation with --config / --preset.
    Budget {
        /// Configuration file: budget this observation instead of table 3-1.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Presets (repeatable): budget this observation instead of table 3-1.
        #[arg(long, value_name = "NAME")]
        preset: Vec<String>,
        /// Elevation of the ground antenna for a configured observation, deg.
        #[arg(long, default_value_t = 45.0, value_parser = parse_elevation)]
        elevation: f64,
        /// JSON instead of the table.
        #[arg(long)]
        json: bool,
        /// A ground baseline (two antennas at the same elevation) instead of a space baseline.
        #[arg(long)]
        ground: bool,
        /// Beside each term, the simulated RMS residual after phase referencing with that error
        /// alone (space baselines, sample by sample against the full equation at the sample's
        /// elevation and projected baseline).
        #[arg(long)]
        compare_simulation: bool,
        /// A candidate calibrator SEPARATION:FLUX (repeatable), e.g. 1.5deg:0.12Jy: rank the
        /// candidates for the configured (or table 3-1) observation.
        #[arg(long, value_name = "SEP:FLUX", value_parser = budget_cmd::parse_candidate)]
        candidate: Vec<budget::Candidate>,
        /// Passes per term for --compare-simulation.
        #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..=10_000))]
        seeds: u64,
    },
    /// The simulated tropospheric or ionospheric delay of one ground station toward the
    /// target: time series, Allan standard deviation and structure function (figures 4-1 and
    /// 4-4), as CSV and PNG.
    Screen {
        /// Configuration file.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Presets (repeatable).
        #[arg(long, value_name = "NAME")]
        preset: Vec<String>,
        /// Ground station code (for a space baseline, its ground antenna).
        #[arg(long, default_value = "KP")]
        station: String,
        /// Which dynamic component.
        #[arg(long, value_enum, default_value = "troposphere")]
        component: screen_cmd::Component,
        /// Output folder.
        #[arg(long, value_name = "DIR", default_value = "runs/screen")]
        out: PathBuf,
    },
    /// Print configurations.
    Config {
        #[command(subcommand)]
        what: ConfigCommand,
    },
}

#[derive(Subcommand, Debug)]
enum ConfigCommand {
    /// The annotated built-in default (the paper's standard observation), to edit.
    Default,
    /// The presets and what they change.
    Presets,
    /// The merged configuration of the given presets and file, after validation.
    Show {
        /// Configuration file.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Presets (repeatable).
        #[arg(long, value_name = "NAME")]
        preset: Vec<String>,
    },
}

/// Exit code for usage and input errors (as ripgrep and most Unix tools).
const EXIT_INPUT: u8 = 2;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Config {
            what: ConfigCommand::Default,
        } => {
            print!("{}", config::DEFAULT_TOML);
            ExitCode::SUCCESS
        }
        Command::Config {
            what: ConfigCommand::Presets,
        } => {
            for (name, about, _) in config::PRESETS {
                println!("{name:18} {about}");
            }
            ExitCode::SUCCESS
        }
        Command::Config {
            what: ConfigCommand::Show { config, preset },
        } => {
            match config::load(&Sources {
                presets: &preset,
                file: config.as_deref(),
            }) {
                Ok((_, text)) => {
                    print!("{text}");
                    ExitCode::SUCCESS
                }
                Err(e) => input_error(&e),
            }
        }
        Command::Screen {
            config,
            preset,
            station,
            component,
            out,
        } => {
            let (settings, _) = match config::load(&Sources {
                presets: &preset,
                file: config.as_deref(),
            }) {
                Ok(x) => x,
                Err(e) => return input_error(&e),
            };
            let result = screen_cmd::series(&settings, &station, component).and_then(|series| {
                screen_cmd::write(&out, &settings, &series)?;
                Ok(series)
            });
            match result {
                Ok(series) => {
                    println!(
                        "{}: {} s of delay; Allan deviation {:.2e} at 1 s; results in {}",
                        series.station,
                        series.delay_s.len(),
                        series.allan.first().map_or(f64::NAN, |a| a.1),
                        out.display()
                    );
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("aris: {e:#}");
                    ExitCode::from(EXIT_INPUT)
                }
            }
        }
        Command::Budget {
            config,
            preset,
            elevation,
            json,
            compare_simulation,
            seeds,
            candidate,
            ground,
        } => {
            if !candidate.is_empty() {
                let base = if config.is_none() && preset.is_empty() {
                    budget::BudgetInputs::table_3_1(43e9)
                } else {
                    match config::load(&Sources {
                        presets: &preset,
                        file: config.as_deref(),
                    }) {
                        Ok((s, _)) => budget_cmd::inputs_for(&s, elevation.to_radians()),
                        Err(e) => return input_error(&e),
                    }
                };
                return match budget_cmd::tradeoff(&base, &candidate, json) {
                    Ok(text) => {
                        print!("{text}");
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("aris: {e:#}");
                        ExitCode::from(EXIT_INPUT)
                    }
                };
            }
            if compare_simulation {
                let (settings, _) = match config::load(&Sources {
                    presets: &preset,
                    file: config.as_deref(),
                }) {
                    Ok(x) => x,
                    Err(e) => return input_error(&e),
                };
                return match budget_cmd::compare_simulation(
                    &settings,
                    seeds,
                    &budget_cmd::IsolatedTerm::ALL,
                    true,
                ) {
                    Ok(rows) => {
                        print!("{}", budget_cmd::render_comparison(&rows, json));
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("aris: {e:#}");
                        ExitCode::FAILURE
                    }
                };
            }
            let settings = if config.is_none() && preset.is_empty() {
                None
            } else {
                match config::load(&Sources {
                    presets: &preset,
                    file: config.as_deref(),
                }) {
                    Ok((s, _)) => Some(s),
                    Err(e) => return input_error(&e),
                }
            };
            match budget_cmd::render(settings.as_ref(), elevation.to_radians(), ground, json) {
                Ok(text) => {
                    print!("{text}");
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("aris: {e:#}");
                    ExitCode::from(EXIT_INPUT)
                }
            }
        }
        Command::Run {
            config,
            preset,
            out,
            seed,
            quiet,
            export,
        } => {
            let loaded = config::load(&Sources {
                presets: &preset,
                file: config.as_deref(),
            });
            let (mut settings, mut text) = match loaded {
                Ok(x) => x,
                Err(e) => return input_error(&e),
            };
            if let Some(seed) = seed {
                settings.seed = seed;
                text = config::with_seed(&text, seed);
            }
            if let Err(e) = output::check_destination(&out) {
                eprintln!("aris: {e}");
                return ExitCode::from(EXIT_INPUT);
            }
            let export = export.unwrap_or_default();
            let options = pipeline::RunOptions {
                keep_visibilities: export.fitsidi || export.uvfits,
            };
            match pipeline::run_with(&settings, &text, !quiet, options) {
                Ok(result) => match output::write_with(&out, &settings, &result, export) {
                    Ok(()) => {
                        if !quiet {
                            print!("{}", report::summary_text(&settings, &result));
                        }
                        println!("results in {}", out.display());
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("aris: writing the results failed: {e:#}");
                        ExitCode::FAILURE
                    }
                },
                Err(e) => {
                    eprintln!("aris: the simulation failed: {e:#}");
                    ExitCode::FAILURE
                }
            }
        }
    }
}

fn input_error(e: &ConfigErrors) -> ExitCode {
    eprint!("aris: {e}");
    ExitCode::from(EXIT_INPUT)
}
