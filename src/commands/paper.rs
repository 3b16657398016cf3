//! `aris paper`: the paper's reported values and claims, run again, beside ours.

use std::path::PathBuf;

use super::{Failure, Outcome};

/// The arguments of `aris paper`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The report folder.
    #[arg(long, value_name = "DIR", default_value = "runs/paper")]
    pub out: PathBuf,
    /// Sweeps at 2 position angles with 20-min observations (1 h for the space-baseline-only
    /// sweeps) instead of 16 angles and 15 h.
    #[arg(long)]
    pub quick: bool,
    /// Reuse what an interrupted run in DIR finished (its groups, and its sweeps' simulations).
    #[arg(long)]
    pub resume: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Run everything, write the reports, print the tally.
pub fn run(a: Args) -> Outcome {
    aris::interrupt::install()
        .map_err(|e| Failure::Failed(anyhow::anyhow!("installing the signal handlers: {e}")))?;
    let items = aris::paper::run(&aris::paper::Options {
        out: a.out.clone(),
        quick: a.quick,
        resume: a.resume,
        progress: !a.quiet,
    })
    .map_err(Failure::of_work)?;
    let n = |v| items.iter().filter(|i| i.verdict == v).count();
    println!(
        "{} items: {} agree, {} differ, {} without data; {}",
        items.len(),
        n(aris::paper::Verdict::Agrees),
        n(aris::paper::Verdict::Differs),
        n(aris::paper::Verdict::NoData),
        a.out.join("index.html").display()
    );
    Ok(())
}
