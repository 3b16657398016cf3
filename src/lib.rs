//! The library behind the `aris` command: configuration, the one-process pipeline over
//! crossbeam channels, the results folder, reports and plots. The stage logic lives in the
//! stage crates (`stations`, `correlator`, `calibrator`, `imager`); the message types in
//! `recordings`. `main.rs` is only the command line.

pub mod astrometry;
pub mod budget_cmd;
pub mod calibrators_cmd;
pub mod config;
pub mod export;
pub mod interrupt;
pub mod live;
pub mod memory;
pub mod output;
pub mod pipeline;
pub mod plots;
pub mod record;
pub mod replay;
pub mod report;
pub mod screen_cmd;
pub mod sky_plots;
pub mod stages;
pub mod sweep;
