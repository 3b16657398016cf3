//! `aris export`: a recorded run's visibilities and images in exchange formats.

use std::path::PathBuf;

use aris::{export, replay};

use super::{Failure, Outcome};

/// The arguments of `aris export`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The recording (run.mcap).
    pub recording: PathBuf,
    /// fitsidi, uvfits, images (comma-separated).
    #[arg(long, value_name = "FORMATS", value_parser = export::ExportKinds::parse, default_value = "fitsidi,uvfits")]
    pub formats: export::ExportKinds,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "export")]
    pub out: PathBuf,
}

/// Write the files; print what was written.
pub fn run(a: Args) -> Outcome {
    let text = replay::export_file(&a.recording, a.formats, &a.out).map_err(Failure::Input)?;
    print!("{text}");
    Ok(())
}
