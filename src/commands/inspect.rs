//! `aris inspect`: describe a recording, or plot one field of a station stream.

use std::path::PathBuf;

use aris::replay;

use super::{Failure, Outcome};

/// The arguments of `aris inspect`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The recording (run.mcap).
    pub recording: PathBuf,
    /// Plot one field of a station stream: /station/<CODE>/<delay|troposphere|tec|elevation|sefd>.
    #[arg(long, value_name = "TOPIC/FIELD")]
    pub plot: Option<String>,
    /// Where the plot goes.
    #[arg(long, value_name = "PNG", default_value = "plot.png")]
    pub out: PathBuf,
}

/// Print the description (or plot); a damaged or incomplete recording exits 1 after it.
pub fn run(a: Args) -> Outcome {
    let (text, whole) = match a.plot {
        Some(what) => replay::plot_field(&a.recording, &what, &a.out).map(|n| {
            (
                format!("{n} samples plotted to {}\n", a.out.display()),
                true,
            )
        }),
        None => replay::inspect(&a.recording).map(|i| (i.text, i.complete)),
    }
    .map_err(Failure::Input)?;
    print!("{text}");
    if whole {
        Ok(())
    } else {
        Err(Failure::Reported(1))
    }
}
