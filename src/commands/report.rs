//! `aris report`: figures and a markdown page of a finished sweep.

use std::path::PathBuf;

use super::{Failure, Outcome};

/// The arguments of `aris report`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The sweep folder.
    pub dir: PathBuf,
}

/// Write the report; print where it is.
pub fn run(a: Args) -> Outcome {
    let path = aris::sweep::report::write(&a.dir).map_err(Failure::Input)?;
    println!("{}", path.display());
    Ok(())
}
