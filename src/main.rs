//! The `aris` command: configuration, orchestration of the stages, results and plots.
//!
//! A thin binary over the stage libraries (`stations`, `correlator`, `calibrator`,
//! `imager`) and the stream contract (`recordings`); see `README.md`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use aris::config::quantity::{Dimension, parse as parse_quantity};
use aris::config::{self, ConfigErrors, Sources};
use aris::{budget_cmd, calibrators_cmd, export, live, output, replay, report, screen_cmd};

/// An allocation the system refuses ends the run with a message and without its unfinished
/// results folder, instead of an abort (`aris::memory::Guarded`).
#[global_allocator]
static ALLOCATOR: aris::memory::Guarded = aris::memory::Guarded;

/// The exit code of a run refused because its estimated memory does not fit
/// (`aris::memory`), after saying so; None if it fits.
fn too_large(result: Result<(), aris::memory::TooLarge>) -> Option<ExitCode> {
    let e = result.err()?;
    eprintln!("aris: {e}");
    Some(ExitCode::from(EXIT_INPUT))
}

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

/// A quantity with a unit, or a bare number in `unit`; positive.
fn quantity(text: &str, dimension: Dimension, unit: &str) -> Result<f64, String> {
    let t = text.trim();
    let with_unit = if t.parse::<f64>().is_ok() {
        format!("{t} {unit}")
    } else {
        t.to_string()
    };
    let v = parse_quantity(&with_unit, dimension).map_err(|e| e.to_string())?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{text}: must be positive"))
    }
}

/// A frequency, GHz if no unit is given; Hz out.
fn parse_band(text: &str) -> Result<f64, String> {
    quantity(text, Dimension::Frequency, "GHz")
}

/// An angle, deg if no unit is given; rad out.
fn parse_separation(text: &str) -> Result<f64, String> {
    let v = quantity(text, Dimension::Angle, "deg")?;
    if v <= std::f64::consts::PI {
        Ok(v)
    } else {
        Err(format!("{text}: at most 180 deg"))
    }
}

/// A flux density, Jy if no unit is given.
fn parse_flux(text: &str) -> Result<f64, String> {
    quantity(text, Dimension::FluxDensity, "Jy")
}

/// A length, km if no unit is given; m out.
fn parse_km(text: &str) -> Result<f64, String> {
    quantity(text, Dimension::Length, "km")
}

/// A declination in degrees, -90 to 90; rad out.
fn parse_declination_deg(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("\"{text}\" is not a number of degrees"))?;
    if (-90.0..=90.0).contains(&v) {
        Ok(v.to_radians())
    } else {
        Err(format!("{v} deg: a declination is within +-90"))
    }
}

/// A target "RA DEC", e.g. "06:00:00 +59:00:00" or "06h00m00s +59d00m00s"; rad out.
fn parse_target(text: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = text.split_whitespace().collect();
    let [ra, dec] = parts.as_slice() else {
        return Err(format!(
            "\"{text}\": write the target as \"RA DEC\", e.g. \"06:00:00 +59:00:00\""
        ));
    };
    Ok((
        aris::config::quantity::parse_ra(ra)?,
        aris::config::quantity::parse_dec(dec)?,
    ))
}

/// Which sky region the Monte Carlo draws targets from.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Sky {
    /// dec >= 0 (the paper's table 5-1).
    Northern,
    /// dec <= 0.
    Southern,
    /// The whole sky.
    All,
}

/// The catalogue format.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum CatalogFormat {
    /// Detect from the text.
    Auto,
    /// SCHED keyin records (the RFC as distributed for SCHED).
    Rfc,
    /// The NRAO VLBA calibrator list.
    Vlba,
    /// CSV with named columns (see --columns).
    Csv,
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
        /// Record every stream to run.mcap in the results folder.
        #[arg(long)]
        record: bool,
        /// One OS process per station, correlator, calibrator, imager and recorder, over
        /// iceoryx2 shared memory (records run.mcap).
        #[arg(long)]
        live: bool,
        /// Also write the visibilities and images in exchange formats into DIR/export:
        /// fitsidi, uvfits (comma-separated); FITS images come with either (or `images`).
        #[arg(long, value_name = "FORMATS", value_parser = export::ExportKinds::parse)]
        export: Option<export::ExportKinds>,
    },
    /// Write a recorded run's visibilities and images in exchange formats (the imager is run
    /// again on the recorded streams).
    Export {
        /// The recording (run.mcap).
        recording: PathBuf,
        /// fitsidi, uvfits, images (comma-separated).
        #[arg(long, value_name = "FORMATS", value_parser = export::ExportKinds::parse, default_value = "fitsidi,uvfits")]
        formats: export::ExportKinds,
        /// Output folder.
        #[arg(long, value_name = "DIR", default_value = "export")]
        out: PathBuf,
    },
    /// Re-run the stages after --from on a recording's streams (and check them with --verify).
    Replay {
        /// The recording (run.mcap).
        recording: PathBuf,
        /// The first stage to run again.
        #[arg(long, value_enum, default_value = "correlator")]
        from: replay::FromStage,
        /// Compare every message the replay produces with the recorded one; report the first
        /// that differs.
        #[arg(long)]
        verify: bool,
        /// Replay the readable part of a damaged or incomplete recording.
        #[arg(long)]
        readable_part: bool,
        /// Results folder of the replayed run.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// No progress bar or summary.
        #[arg(long)]
        quiet: bool,
    },
    /// Describe a recording: run header, channels, message counts, time range, damage. Exits
    /// 0 when the recording is whole, 1 when it is damaged or incomplete (the description is
    /// printed either way), 2 when it cannot be read at all.
    Inspect {
        /// The recording (run.mcap).
        recording: PathBuf,
        /// Plot one field of a station stream: /station/<CODE>/<delay|troposphere|tec|elevation|sefd>.
        #[arg(long, value_name = "TOPIC/FIELD")]
        plot: Option<String>,
        /// Where the plot goes.
        #[arg(long, value_name = "PNG", default_value = "plot.png")]
        out: PathBuf,
    },
    /// A stage of a live run (started by `aris run --live`, not by hand).
    #[command(hide = true)]
    Stage {
        #[command(flatten)]
        args: live::StageArgs,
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
    /// Calibrator availability from a real catalogue (section 5.1): the candidates around a
    /// target ranked through the section-3 budget (--target), the Monte Carlo probability of a
    /// calibrator within a separation (--probability), or the paper's table 5-1 (--table-5-1).
    /// Fluxes are eq 5-1 extrapolated from S and X band to the band and the space baseline.
    #[command(group(clap::ArgGroup::new("mode").required(true).args(["target", "probability", "table_5_1"])))]
    Calibrators {
        /// Target "RA DEC" (J2000), e.g. "06:00:00 +59:00:00": list and rank its candidates.
        #[arg(long, value_parser = parse_target, allow_hyphen_values = true)]
        target: Option<(f64, f64)>,
        /// Monte Carlo probability of a candidate within --max-sep of a random target.
        #[arg(long)]
        probability: bool,
        /// The paper's table 5-1 (8.4/22/43 GHz, 50/60/100 mJy, 5/3/2 deg) and figure 5-1.
        #[arg(long = "table-5-1")]
        table_5_1: bool,
        /// Observing band (GHz unless a unit is given), e.g. 43.
        #[arg(long, value_parser = parse_band)]
        band: Option<f64>,
        /// Maximum separation (deg unless a unit is given). Default: 5 deg with --target,
        /// table 5-1's for the band with --probability.
        #[arg(long, value_parser = parse_separation)]
        max_sep: Option<f64>,
        /// Minimum predicted flux density on the baseline (Jy unless a unit is given).
        /// Default: table 5-1's for the band with --probability, 0 with --target.
        #[arg(long, value_parser = parse_flux)]
        min_flux: Option<f64>,
        /// Projected baseline of the prediction (km unless a unit is given).
        #[arg(long, default_value = "25000", value_parser = parse_km)]
        baseline: f64,
        /// Catalogue file; default the built-in rfc_2015a.
        #[arg(long, value_name = "FILE")]
        catalog: Option<PathBuf>,
        /// Catalogue format.
        #[arg(long, value_enum, default_value = "auto")]
        format: CatalogFormat,
        /// CSV column mapping (with --format csv), e.g.
        /// "name=j2000;ra=ra_deg;dec=dec_deg;8.4GHz=X_tot@0km,X_unres@8000km"; default the
        /// columns of rfc_2015a_sx_derived.csv.
        #[arg(long, value_name = "MAPPING")]
        columns: Option<String>,
        /// Skip malformed catalogue lines (and report how many) instead of stopping.
        #[arg(long)]
        skip_bad_lines: bool,
        /// Baseline the RFC "unresolved" flux refers to (km unless a unit is given).
        #[arg(long, default_value = "8000", value_parser = parse_km)]
        unresolved_baseline: f64,
        /// Predictions that rest on a catalogue upper limit.
        #[arg(long, value_enum, default_value = "exclude")]
        limits: calibrators_cmd::LimitPolicy,
        /// Minimum single-scan calibrator SNR for a usable candidate (section 4.3).
        #[arg(long, default_value_t = 4.0)]
        min_snr: f64,
        /// Monte Carlo region.
        #[arg(long, value_enum, default_value = "northern")]
        sky: Sky,
        /// Monte Carlo region's lower declination, deg (overrides --sky).
        #[arg(long, value_parser = parse_declination_deg, allow_hyphen_values = true)]
        dec_min: Option<f64>,
        /// Monte Carlo region's upper declination, deg (overrides --sky).
        #[arg(long, value_parser = parse_declination_deg, allow_hyphen_values = true)]
        dec_max: Option<f64>,
        /// Monte Carlo targets.
        #[arg(long, default_value_t = 200_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
        trials: u64,
        /// Monte Carlo seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output folder (table CSV, sky plots).
        #[arg(long, value_name = "DIR", default_value = "runs/calibrators")]
        out: PathBuf,
    },
    /// Run a grid of simulations (the paper's figures 4-9 to 4-16, or a sweep file of your own)
    /// on every core, or over the ranks of `mpirun -n N aris sweep ...` in a build with
    /// `--features mpi`; results are appended as they finish, so an interrupted sweep resumes.
    Sweep {
        /// A built-in sweep (fig4-9, fig4-10, fig4-11, fig4-12, fig4-13, fig4-14, fig4-15,
        /// fig4-16; `aris sweep --list`).
        #[arg(long, value_name = "NAME", conflicts_with_all = ["config", "resume"])]
        preset: Option<String>,
        /// A sweep file (TOML): configuration keys and their values, position angles, seeds.
        #[arg(long, value_name = "FILE", conflicts_with = "resume")]
        config: Option<PathBuf>,
        /// The sweep folder to write.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Continue the sweep in this folder.
        #[arg(long, value_name = "DIR")]
        resume: Option<PathBuf>,
        /// Worker threads, of each rank under MPI (default: RAYON_NUM_THREADS or every core
        /// the process may use).
        #[arg(long)]
        threads: Option<usize>,
        /// Plan every simulation afresh instead of sharing planning across points.
        #[arg(long)]
        no_reuse: bool,
        /// Stop after this many simulations (resume later).
        #[arg(long)]
        limit: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// List the built-in sweeps.
        #[arg(long)]
        list: bool,
    },
    /// Figures and a markdown page (report.md) of a finished sweep, beside the paper's
    /// conclusions.
    Report {
        /// The sweep folder.
        dir: PathBuf,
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
        Command::Sweep {
            preset,
            config,
            out,
            resume,
            threads,
            no_reuse,
            limit,
            quiet,
            list,
        } => sweep_command(SweepArgs {
            preset,
            config,
            out,
            resume,
            threads,
            no_reuse,
            limit,
            quiet,
            list,
        }),
        Command::Report { dir } => match aris::sweep::report::write(&dir) {
            Ok(path) => {
                println!("{}", path.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("aris: {e:#}");
                ExitCode::from(EXIT_INPUT)
            }
        },
        Command::Calibrators {
            target,
            probability,
            table_5_1,
            band,
            max_sep,
            min_flux,
            baseline,
            catalog,
            format,
            columns,
            skip_bad_lines,
            unresolved_baseline,
            limits,
            min_snr,
            sky,
            dec_min,
            dec_max,
            trials,
            seed,
            out,
        } => {
            let default_region = match sky {
                Sky::Northern => catalogues::SkyRegion::northern(),
                Sky::Southern => catalogues::SkyRegion::southern(),
                Sky::All => catalogues::SkyRegion::all_sky(),
            };
            let region = catalogues::SkyRegion::band(
                dec_min.unwrap_or(default_region.dec_min_rad),
                dec_max.unwrap_or(default_region.dec_max_rad),
            );
            if region.solid_angle_sr() <= 0.0 {
                eprintln!("aris: the Monte Carlo region (--dec-min, --dec-max) is empty");
                return ExitCode::from(EXIT_INPUT);
            }
            let format = match (format, columns) {
                (CatalogFormat::Csv, Some(spec)) => {
                    match catalogues::csv::ColumnMap::parse(&spec) {
                        Ok(m) => Some(catalogues::Format::Csv(m)),
                        Err(e) => {
                            eprintln!("aris: --columns: {e}");
                            return ExitCode::from(EXIT_INPUT);
                        }
                    }
                }
                (CatalogFormat::Csv, None) => Some(catalogues::Format::Csv(
                    catalogues::csv::ColumnMap::rfc_derived(unresolved_baseline),
                )),
                (_, Some(_)) => {
                    eprintln!("aris: --columns needs --format csv");
                    return ExitCode::from(EXIT_INPUT);
                }
                (CatalogFormat::Auto, None) => None,
                (CatalogFormat::Rfc, None) => Some(catalogues::Format::Rfc),
                (CatalogFormat::Vlba, None) => Some(catalogues::Format::Vlba),
            };
            let choice = calibrators_cmd::CatalogueChoice {
                path: catalog,
                format,
                options: catalogues::ReadOptions {
                    skip_bad_lines,
                    rfc_unresolved_baseline_m: unresolved_baseline,
                    ..catalogues::ReadOptions::default()
                },
            };
            let t0 = std::time::Instant::now();
            let cat = match calibrators_cmd::load(&choice) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("aris: {:#}", anyhow::Error::from(e));
                    return ExitCode::from(EXIT_INPUT);
                }
            };
            println!(
                "{}: {} sources read in {:.2} s{}",
                cat.file,
                cat.sources.len(),
                t0.elapsed().as_secs_f64(),
                if skip_bad_lines {
                    format!(", {} bad lines skipped", cat.skipped.len())
                } else {
                    String::new()
                }
            );
            for s in cat.skipped.iter().take(5) {
                eprintln!("aris: skipped line {}: {}", s.line, s.message);
            }
            let result = calibrators(
                &cat,
                &CalibratorsRequest {
                    target,
                    probability,
                    table_5_1,
                    band,
                    max_sep,
                    min_flux,
                    baseline_m: baseline,
                    limits,
                    min_snr,
                    region,
                    trials,
                    seed,
                    out: &out,
                },
            );
            match result {
                Ok(text) => {
                    print!("{text}");
                    println!("results in {}", out.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("aris: {e:#}");
                    ExitCode::from(EXIT_INPUT)
                }
            }
        }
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
            if let Some(code) =
                too_large(aris::memory::check(&settings, aris::memory::Work::Stations))
            {
                return code;
            }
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
                if let Some(code) =
                    too_large(aris::memory::check(&settings, aris::memory::Work::Stations))
                {
                    return code;
                }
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
        Command::Replay {
            recording,
            from,
            verify,
            readable_part,
            out,
            quiet,
        } => run_replay(
            &recording,
            from,
            verify,
            readable_part,
            out.as_deref(),
            quiet,
        ),
        Command::Inspect {
            recording,
            plot,
            out,
        } => {
            let result = match plot {
                Some(what) => replay::plot_field(&recording, &what, &out)
                    .map(|n| (format!("{n} samples plotted to {}\n", out.display()), true)),
                None => replay::inspect(&recording).map(|i| (i.text, i.complete)),
            };
            match result {
                Ok((text, whole)) => {
                    print!("{text}");
                    if whole {
                        ExitCode::SUCCESS
                    } else {
                        ExitCode::FAILURE
                    }
                }
                Err(e) => {
                    eprintln!("aris: {e:#}");
                    ExitCode::from(EXIT_INPUT)
                }
            }
        }
        Command::Export {
            recording,
            formats,
            out,
        } => match replay::export_file(&recording, formats, &out) {
            Ok(text) => {
                print!("{text}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("aris: {e:#}");
                ExitCode::from(EXIT_INPUT)
            }
        },
        Command::Stage { args } => match live::run_stage(&args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(_) if live::was_stopped() => ExitCode::FAILURE,
            Err(e) => {
                eprintln!("aris stage {}: {e:#}", args.describe());
                ExitCode::FAILURE
            }
        },
        Command::Run {
            config,
            preset,
            out,
            seed,
            quiet,
            record,
            live: live_run,
            export,
        } => {
            if let Err(e) = aris::interrupt::install() {
                eprintln!("aris: installing the signal handlers: {e}");
                return ExitCode::FAILURE;
            }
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
            let work = aris::memory::Work::Run {
                export: export.is_some_and(|k| k.fitsidi || k.uvfits),
            };
            if let Some(code) = too_large(aris::memory::check(&settings, work)) {
                return code;
            }
            if let Err(e) = output::check_available(&out) {
                eprintln!("aris: {e:#}");
                return ExitCode::from(EXIT_INPUT);
            }
            let outcome = if live_run {
                live::run_live(&settings, &text, &out, !quiet, export.unwrap_or_default())
            } else {
                run_in_process(
                    &settings,
                    &text,
                    &out,
                    record,
                    !quiet,
                    export.unwrap_or_default(),
                )
            };
            match outcome {
                Ok(summary) => {
                    if !quiet {
                        print!("{summary}");
                    }
                    println!("results in {}", out.display());
                    ExitCode::SUCCESS
                }
                Err(e) => match e.downcast_ref::<aris::interrupt::Interrupted>() {
                    Some(stop) => {
                        eprintln!("aris: {stop}");
                        ExitCode::from(stop.signal.exit_code())
                    }
                    None => {
                        eprintln!("aris: {e:#}");
                        ExitCode::FAILURE
                    }
                },
            }
        }
    }
}

/// The one-process run, optionally recording; returns the summary text.
fn run_in_process(
    settings: &config::Settings,
    text: &str,
    out: &std::path::Path,
    record: bool,
    progress: bool,
    export: export::ExportKinds,
) -> anyhow::Result<String> {
    use anyhow::Context;
    let staging = output::Staging::begin(out)?;
    let planned =
        pipeline::plan(settings, text, &aris::interrupt::stop).context("the simulation failed")?;
    let mut timing = std::collections::BTreeMap::new();
    timing.insert("plan_stations_s", planned.plan_s);
    let recorder = if record {
        Some(aris::record::RecorderThread::start(
            &staging.dir().join(live::RECORDING),
            &planned.header,
            pipeline::epoch_unix_ns(settings)?,
        )?)
    } else {
        None
    };
    let result = aris::threads::stream(
        settings,
        planned.header,
        aris::threads::Feed::Simulate(planned.stations),
        recorder
            .as_ref()
            .map(|r| r.output() as &(dyn pipeline::Output + Sync)),
        progress,
        timing,
        export.fitsidi || export.uvfits,
    );
    if let Some(r) = recorder {
        r.finish(result.is_ok()).context("recording")?;
    }
    if let Err(stop) = aris::interrupt::check() {
        let note = live::keep_failed_recording(staging.dir(), out);
        return Err(stop.with_note(note).into());
    }
    let result = result.context("the simulation failed")?;
    output::write_results_with(staging.dir(), settings, &result, export)
        .context("writing the results failed")?;
    aris::interrupt::check()?;
    staging.commit()?;
    Ok(report::summary_text(settings, &result))
}

fn run_replay(
    recording: &std::path::Path,
    from: replay::FromStage,
    verify: bool,
    readable_part: bool,
    out: Option<&std::path::Path>,
    quiet: bool,
) -> ExitCode {
    if let Some(out) = out
        && let Err(e) = output::check_available(out)
    {
        eprintln!("aris: {e:#}");
        return ExitCode::from(EXIT_INPUT);
    }
    let replayed = match replay::replay_file(recording, from, verify, readable_part, !quiet) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("aris: {e:#}");
            return ExitCode::from(EXIT_INPUT);
        }
    };
    if !quiet {
        print!(
            "{}",
            report::summary_text(&replayed.settings, &replayed.result)
        );
    }
    if let Some(out) = out {
        if let Err(e) = output::write(out, &replayed.settings, &replayed.result) {
            eprintln!("aris: writing the results failed: {e:#}");
            return ExitCode::FAILURE;
        }
        println!("results in {}", out.display());
    }
    if verify {
        for (topic, n) in &replayed.compared {
            println!("verified {topic}: {n} messages");
        }
        if let Some(m) = &replayed.mismatch {
            println!(
                "MISMATCH: {} message {} (t = {} s): {}",
                m.topic, m.seq, m.t_s, m.detail
            );
            return ExitCode::FAILURE;
        }
        if replayed.compared.is_empty() {
            println!(
                "nothing to verify: from the imager on no stream is produced again (the image and metrics are in the summary)"
            );
        } else {
            println!("every replayed message matches the recording");
        }
    }
    ExitCode::SUCCESS
}

/// What `aris calibrators` was asked, once its arguments are parsed (the catalogue aside).
struct CalibratorsRequest<'a> {
    /// List and rank the candidates around this target (RA, Dec), rad.
    target: Option<(f64, f64)>,
    /// The Monte Carlo probability of a candidate within `max_sep`.
    probability: bool,
    /// The paper's table 5-1.
    table_5_1: bool,
    /// The observing band, Hz.
    band: Option<f64>,
    /// Maximum separation, rad.
    max_sep: Option<f64>,
    /// Minimum predicted flux density on the baseline, Jy.
    min_flux: Option<f64>,
    /// Projected baseline of the prediction, m.
    baseline_m: f64,
    /// What to do with predictions that rest on an upper limit.
    limits: calibrators_cmd::LimitPolicy,
    /// Minimum single-scan calibrator SNR.
    min_snr: f64,
    /// The Monte Carlo region.
    region: catalogues::SkyRegion,
    /// Monte Carlo targets.
    trials: u64,
    /// Monte Carlo seed.
    seed: u64,
    /// The output folder.
    out: &'a Path,
}

/// `aris calibrators` once the catalogue is read: the text to print.
fn calibrators(cat: &catalogues::Catalogue, req: &CalibratorsRequest) -> anyhow::Result<String> {
    let &CalibratorsRequest {
        target,
        probability,
        table_5_1,
        band,
        max_sep,
        min_flux,
        baseline_m,
        limits,
        min_snr,
        region,
        trials,
        seed,
        out,
    } = req;
    use anyhow::{Context, anyhow};
    let band_of = |hz: f64| calibrators_cmd::Band {
        frequency_hz: hz,
        baseline_m,
        limits,
    };
    let query = |hz: f64, sep: Option<f64>, flux: Option<f64>| {
        let row = calibrators_cmd::table_5_1_row(hz);
        let missing = |what: &str| {
            anyhow!(
                "--{what} is needed at {:.1} GHz (defaults exist only for table 5-1's 8.4, 22 and 43 GHz)",
                hz / 1e9
            )
        };
        Ok::<_, anyhow::Error>(calibrators_cmd::ProbabilityQuery {
            band: band_of(hz),
            min_flux_jy: match flux.or(row.map(|r| r.1)) {
                Some(f) => f,
                None => return Err(missing("min-flux")),
            },
            max_sep_rad: match sep.or(row.map(|r| r.2.to_radians())) {
                Some(s) => s,
                None => return Err(missing("max-sep")),
            },
            region,
            trials,
            seed,
        })
    };
    let mkdir =
        || std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()));
    if table_5_1 {
        let rows: Vec<_> = calibrators_cmd::TABLE_5_1
            .iter()
            .map(|r| query(r.0, None, None).map(|q| calibrators_cmd::probability(cat, &q, true)))
            .collect::<anyhow::Result<_>>()?;
        mkdir()?;
        aris::sky_plots::sky_map(&out.join("fig5-1_sky_map.png"), &rows)?;
        let json = serde_json::to_string_pretty(&rows)?;
        std::fs::write(out.join("table_5_1.json"), json + "\n")?;
        return Ok(calibrators_cmd::render_table_5_1(&rows, &cat.file));
    }
    let hz = band.ok_or_else(|| anyhow!("--band is needed (GHz, e.g. --band 43)"))?;
    if probability {
        let q = query(hz, max_sep, min_flux)?;
        let r = calibrators_cmd::probability(cat, &q, true);
        mkdir()?;
        aris::sky_plots::sky_map(&out.join("sky_map.png"), std::slice::from_ref(&r))?;
        std::fs::write(
            out.join("probability.json"),
            serde_json::to_string_pretty(&r)? + "\n",
        )?;
        return Ok(calibrators_cmd::render_probability(&r, &cat.file));
    }
    let target = target.ok_or_else(|| anyhow!("--target is needed"))?;
    let sep = max_sep.unwrap_or(5f64.to_radians());
    let r = calibrators_cmd::around_target(
        cat,
        target,
        &band_of(hz),
        sep,
        min_flux.unwrap_or(0.0),
        min_snr,
    )?;
    calibrators_cmd::write_target(out, &r)?;
    Ok(calibrators_cmd::render_target(&r))
}

struct SweepArgs {
    preset: Option<String>,
    config: Option<PathBuf>,
    out: Option<PathBuf>,
    resume: Option<PathBuf>,
    threads: Option<usize>,
    no_reuse: bool,
    limit: Option<usize>,
    quiet: bool,
    list: bool,
}

fn sweep_command(a: SweepArgs) -> ExitCode {
    use aris::sweep;
    if a.list {
        for (name, about, _) in sweep::PRESETS {
            println!("{name:10} {about}");
        }
        return ExitCode::SUCCESS;
    }
    let launch = sweep::launch::detect();
    #[cfg(feature = "mpi")]
    if launch.is_some() {
        return sweep_mpi(&a);
    }
    #[cfg(not(feature = "mpi"))]
    if let Some(l) = launch.filter(sweep::launch::Launch::is_parallel) {
        eprintln!(
            "aris: started as one of several MPI ranks ({}), but this aris was built without MPI, so every rank would run the whole sweep into the same folder. Build it with MPI (needs an MPI library such as Open MPI and libclang): cargo build --release --features mpi, then mpirun -n N target/release/aris sweep ...",
            l.seen
        );
        return ExitCode::from(EXIT_INPUT);
    }
    let (grid, dir) = match open_sweep(&a) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let result = sweep::run_folder(&dir, &grid, &sweep_options(&a));
    report_sweep(result, &dir)
}

/// A sweep under an MPI launcher: rank 0 opens the folder and leads, the others follow.
#[cfg(feature = "mpi")]
fn sweep_mpi(a: &SweepArgs) -> ExitCode {
    use aris::sweep::{self, mpi::Ranks};
    let ranks = match Ranks::init() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("aris: starting MPI: {e:#}");
            return ExitCode::FAILURE;
        }
    };
    if ranks.rank() != 0 {
        return match sweep::mpi::follow(&ranks, a.threads) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("aris (rank {}): {e:#}", ranks.rank());
                ranks.abort(1)
            }
        };
    }
    let (grid, dir) = match open_sweep(a) {
        Ok(x) => x,
        Err(code) => {
            ranks.dismiss();
            return code;
        }
    };
    let work = match sweep::mpi::Work::new(&dir, &grid, &sweep_options(a)) {
        Ok(w) => w,
        Err(e) => {
            ranks.dismiss();
            eprintln!("aris: {e:#}");
            return ExitCode::FAILURE;
        }
    };
    let (records, stats) = match sweep::mpi::lead(&ranks, work) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("aris (rank 0): {e:#}");
            ranks.abort(1)
        }
    };
    report_sweep(sweep::finish_folder(&dir, &grid, &records, stats), &dir)
}

/// The sweep and its folder from the arguments (a new folder is made); the exit code of
/// an input error.
fn open_sweep(a: &SweepArgs) -> Result<(aris::sweep::Grid, PathBuf), ExitCode> {
    use aris::sweep;
    let fail = |e: &dyn std::fmt::Display| {
        eprintln!("aris: {e}");
        ExitCode::from(EXIT_INPUT)
    };
    // The largest simulation of the sweep, on every worker at once, must fit.
    let fits = |grid: &sweep::Grid| {
        let work = aris::memory::Work::Sweep {
            threads: a.threads.unwrap_or_else(rayon::current_num_threads),
        };
        let largest = (0..grid.n_sims())
            .filter_map(|i| grid.settings(&grid.sim(i)).ok())
            .map(|(s, _)| aris::memory::estimate(&s, work))
            .max_by(|x, y| x.bytes().total_cmp(&y.bytes()));
        match largest.map(aris::memory::check_estimate) {
            Some(Err(e)) => Err(fail(&e)),
            _ => Ok(()),
        }
    };
    match (&a.resume, &a.preset, &a.config) {
        (Some(dir), _, _) => {
            if a.out.as_ref().is_some_and(|o| o != dir) {
                return Err(fail(
                    &"--resume continues the sweep in its own folder; leave out --out",
                ));
            }
            let grid = sweep::load_folder(dir).map_err(|e| fail(&e))?;
            fits(&grid)?;
            Ok((grid, dir.clone()))
        }
        (None, preset, config) => {
            let loaded = match (preset, config) {
                (Some(name), None) => sweep::preset(name)
                    .and_then(|t| sweep::load_grid(t, &format!("sweep preset {name}"))),
                (None, Some(path)) => match std::fs::read_to_string(path) {
                    Ok(t) => sweep::load_grid(&t, &path.display().to_string()),
                    Err(e) => Err(sweep::SpecError::Read {
                        path: path.display().to_string(),
                        message: e.to_string(),
                    }),
                },
                _ => {
                    return Err(fail(
                        &"give --preset NAME, --config FILE or --resume DIR (aris sweep --list)",
                    ));
                }
            };
            let grid = loaded.map_err(|e| fail(&e))?;
            fits(&grid)?;
            let dir = a
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from("sweeps").join(&grid.spec.sweep.name));
            sweep::create_folder(&dir, &grid).map_err(|e| fail(&e))?;
            Ok((grid, dir))
        }
    }
}

fn sweep_options(a: &SweepArgs) -> aris::sweep::RunOptions {
    aris::sweep::RunOptions {
        threads: a.threads,
        progress: !a.quiet,
        reuse: !a.no_reuse,
        limit: a.limit,
    }
}

/// Print what a sweep run did; its exit code.
fn report_sweep(
    result: anyhow::Result<(aris::sweep::exec::RunStats, bool)>,
    dir: &Path,
) -> ExitCode {
    match result {
        Ok((stats, complete)) => {
            let ranks = if stats.ranks > 1 {
                format!(
                    " over {} ranks ({} units, {:.3} s waiting for them)",
                    stats.ranks, stats.units, stats.waited_s
                )
            } else {
                String::new()
            };
            println!(
                "{}: {} simulations run ({} found done, {} arrays planned) in {:.1} s on {} threads{ranks}: {:.3} simulations/s/core",
                dir.display(),
                stats.simulated,
                stats.resumed,
                stats.planned_arrays,
                stats.wall_s,
                stats.threads,
                stats.simulated as f64 / stats.wall_s.max(1e-9) / stats.threads as f64
            );
            if complete {
                println!(
                    "complete: results.json, points.csv, simulations.csv; aris report {}",
                    dir.display()
                );
            } else {
                println!(
                    "incomplete: continue with aris sweep --resume {}",
                    dir.display()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("aris: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn input_error(e: &ConfigErrors) -> ExitCode {
    eprint!("aris: {e}");
    ExitCode::from(EXIT_INPUT)
}
