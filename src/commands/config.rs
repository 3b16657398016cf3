//! `aris config`: print the built-in default, the presets, or a merged configuration.

use std::path::PathBuf;

use clap::Subcommand;

use super::{Outcome, load};

/// What `aris config` prints.
#[derive(Subcommand, Debug)]
pub enum ConfigCommand {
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

/// Print it.
pub fn run(what: ConfigCommand) -> Outcome {
    match what {
        ConfigCommand::Default => print!("{}", aris::config::DEFAULT_TOML),
        ConfigCommand::Presets => {
            for (name, about, _) in aris::config::PRESETS {
                println!("{name:18} {about}");
            }
        }
        ConfigCommand::Show { config, preset } => {
            let (_, text) = load(&preset, &config)?;
            print!("{text}");
        }
    }
    Ok(())
}
