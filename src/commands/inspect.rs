//! `aris inspect`: describe a recording, plot one field of a station stream, or print the
//! Foxglove layout for recordings.

use std::path::PathBuf;

use aris::replay;

use super::{Failure, Outcome};

/// The arguments of `aris inspect`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The recording (run.mcap).
    #[arg(required_unless_present = "foxglove_layout")]
    pub recording: Option<PathBuf>,
    /// Print the Foxglove layout for our recordings (docs/foxglove-layout.json: station delay
    /// components, fringe phases of a chosen baseline before and after referencing, the
    /// calibrator solutions, flags and the images); import it in Foxglove's Layouts menu.
    #[arg(long, conflicts_with = "plot")]
    pub foxglove_layout: bool,
    /// Plot one field of a station stream: /station/<CODE>/<delay|troposphere|tec|elevation|sefd>.
    #[arg(long, value_name = "TOPIC/FIELD")]
    pub plot: Option<String>,
    /// Where the plot goes.
    #[arg(long, value_name = "PNG", default_value = "plot.png")]
    pub out: PathBuf,
}

/// Print the description (or plot); a damaged or incomplete recording exits 1 after it.
pub fn run(a: Args) -> Outcome {
    let Some(recording) = a.recording.filter(|_| !a.foxglove_layout) else {
        print!("{}", replay::FOXGLOVE_LAYOUT);
        return Ok(());
    };
    let (text, whole) = match a.plot {
        Some(what) => replay::plot_field(&recording, &what, &a.out).map(|n| {
            (
                format!("{n} samples plotted to {}\n", a.out.display()),
                true,
            )
        }),
        None => replay::inspect(&recording).map(|i| (i.text, i.complete)),
    }
    .map_err(Failure::Input)?;
    print!("{text}");
    if whole {
        Ok(())
    } else {
        Err(Failure::Reported(1))
    }
}
