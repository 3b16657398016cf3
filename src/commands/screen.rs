//! `aris screen`: the simulated tropospheric or ionospheric delay of one ground station.

use std::path::PathBuf;

use aris::screen_cmd;

use super::{Failure, Outcome, fits, load};

/// The arguments of `aris screen`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Configuration file.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Presets (repeatable).
    #[arg(long, value_name = "NAME")]
    pub preset: Vec<String>,
    /// Ground station code (for a space baseline, its ground antenna).
    #[arg(long, default_value = "KP")]
    pub station: String,
    /// Which dynamic component.
    #[arg(long, value_enum, default_value = "troposphere")]
    pub component: screen_cmd::Component,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "runs/screen")]
    pub out: PathBuf,
}

/// Write the series; print its summary line.
pub fn run(a: Args) -> Outcome {
    let (settings, _) = load(&a.preset, &a.config)?;
    fits(aris::memory::check(&settings, aris::memory::Work::Stations))?;
    let series = screen_cmd::series(&settings, &a.station, a.component)
        .and_then(|series| {
            screen_cmd::write(&a.out, &settings, &series)?;
            Ok(series)
        })
        .map_err(Failure::Input)?;
    println!(
        "{}: {} s of delay; Allan deviation {:.2e} at 1 s; results in {}",
        series.station,
        series.delay_s.len(),
        series.allan.first().map_or(f64::NAN, |a| a.1),
        a.out.display()
    );
    Ok(())
}
