//! The library behind the `aris` command: the configuration file and its error-by-key
//! reporting, the three transports (threads over crossbeam, `threads`; processes over
//! iceoryx2, `live`; MCAP recordings, `record` and `replay`), the results folder, reports,
//! plots and the subcommands' work. The stage layer (settings, stage wrappers, taps,
//! planning, results) is the `pipeline` crate; the stage logic lives in the stage crates
//! (`stations`, `correlator`, `calibrator`, `imager`); the message types in `recordings`.
//! `main.rs` is only the command line.

pub mod budget_cmd;
pub mod calibrators_cmd;
pub mod config;
pub mod export;
pub mod interrupt;
pub mod live;
pub mod memory;
pub mod output;
pub mod paper;
pub mod plots;
pub mod record;
pub mod replay;
pub mod report;
pub mod screen_cmd;
pub mod sky_plots;
pub mod sweep;
pub mod threads;
