//! `aris stage` (hidden): one stage process of a live run, started by `aris run --live`.

use aris::live;

use super::{Failure, Outcome};

/// Run the stage. Its own errors are printed here, naming the stage (the orchestrator
/// reports the run's); stopped by the orchestrator, it exits 1 quietly.
pub fn run(args: live::StageArgs) -> Outcome {
    match live::run_stage(&args) {
        Ok(()) => Ok(()),
        Err(_) if live::was_stopped() => Err(Failure::Reported(1)),
        Err(e) => {
            eprintln!("aris stage {}: {e:#}", args.describe());
            Err(Failure::Reported(1))
        }
    }
}
