//! The subcommands of `aris`, one module each. A command returns `Ok(())` or a
//! [`Failure`], which `main` prints once (with its cause chain) and maps to an exit code.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::anyhow;

use aris::config::quantity::{Dimension, parse as parse_quantity};

use aris::config::{ConfigErrors, Settings, Sources};
use aris::interrupt::Interrupted;

pub mod budget;
pub mod calibrators;
pub mod config;
pub mod export;
pub mod inspect;
pub mod paper;
pub mod replay;
pub mod report;
pub mod run;
pub mod screen;
pub mod stage;
pub mod sweep;

/// Exit code for usage and input errors (as ripgrep and most Unix tools).
const EXIT_INPUT: u8 = 2;

/// Why a command failed, and so how `aris` exits.
#[derive(Debug)]
pub enum Failure {
    /// Bad input (arguments, a file, a refused size): exit 2, printed `aris: <cause chain>`.
    Input(anyhow::Error),
    /// The configuration's problems, each by the key the user set: exit 2, printed as they are.
    Config(ConfigErrors),
    /// The work itself failed: exit 1, printed `aris: <cause chain>`.
    Failed(anyhow::Error),
    /// Stopped by SIGINT or SIGTERM: exit 130 or 143, printed `aris: interrupted (...)`.
    Interrupted(Interrupted),
    /// Already said (on standard output, or by the command itself): only this exit code.
    Reported(u8),
}

impl Failure {
    /// Print the failure once and return its exit code.
    pub fn exit(self) -> ExitCode {
        match self {
            Failure::Input(e) => {
                eprintln!("aris: {e:#}");
                ExitCode::from(EXIT_INPUT)
            }
            Failure::Config(e) => {
                eprint!("aris: {e}");
                ExitCode::from(EXIT_INPUT)
            }
            Failure::Failed(e) => {
                eprintln!("aris: {e:#}");
                ExitCode::FAILURE
            }
            Failure::Interrupted(stop) => {
                eprintln!("aris: {stop}");
                ExitCode::from(stop.signal.exit_code())
            }
            Failure::Reported(code) => ExitCode::from(code),
        }
    }

    /// A failure of the work, or the interruption it was (`Interrupted` anywhere in its chain).
    fn of_work(e: anyhow::Error) -> Failure {
        match e.downcast::<Interrupted>() {
            Ok(stop) => Failure::Interrupted(stop),
            Err(e) => Failure::Failed(e),
        }
    }
}

/// The result of a command.
pub type Outcome = Result<(), Failure>;

/// An input error from a message.
fn input(message: impl std::fmt::Display) -> Failure {
    Failure::Input(anyhow!("{message}"))
}

/// The layered configuration of `presets` and `file`.
fn load(presets: &[String], file: &Option<PathBuf>) -> Result<(Settings, String), Failure> {
    aris::config::load(&Sources {
        presets,
        file: file.as_deref(),
    })
    .map_err(Failure::Config)
}

/// Refuse a run whose estimated memory does not fit (`aris::memory`).
fn fits(result: Result<(), aris::memory::TooLarge>) -> Outcome {
    result.map_err(input)
}

/// An elevation in degrees, above 0 and at most 90.
fn parse_elevation(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .parse()
        .map_err(|_| format!("\"{text}\" is not a number of degrees"))?;
    if v > 0.0 && v <= 90.0 {
        Ok(v)
    } else {
        Err(format!("{v} deg: must be above 0 and at most 90"))
    }
}

/// A quantity with a unit, or a bare number in `unit`; positive.
fn quantity(text: &str, dimension: Dimension, unit: &str) -> Result<f64, String> {
    let t = text.trim();
    let with_unit = if t.parse::<f64>().is_ok() {
        format!("{t} {unit}")
    } else {
        t.to_string()
    };
    let v = parse_quantity(&with_unit, dimension).map_err(|e| e.to_string())?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{text}: must be positive"))
    }
}

/// A frequency, GHz if no unit is given; Hz out.
fn parse_band(text: &str) -> Result<f64, String> {
    quantity(text, Dimension::Frequency, "GHz")
}

/// An angle, deg if no unit is given; rad out.
fn parse_separation(text: &str) -> Result<f64, String> {
    let v = quantity(text, Dimension::Angle, "deg")?;
    if v <= std::f64::consts::PI {
        Ok(v)
    } else {
        Err(format!("{text}: at most 180 deg"))
    }
}

/// A flux density, Jy if no unit is given.
fn parse_flux(text: &str) -> Result<f64, String> {
    quantity(text, Dimension::FluxDensity, "Jy")
}

/// A length, km if no unit is given; m out.
fn parse_km(text: &str) -> Result<f64, String> {
    quantity(text, Dimension::Length, "km")
}

/// A declination in degrees, -90 to 90; rad out.
fn parse_declination_deg(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("\"{text}\" is not a number of degrees"))?;
    if (-90.0..=90.0).contains(&v) {
        Ok(v.to_radians())
    } else {
        Err(format!("{v} deg: a declination is within +-90"))
    }
}

/// A target "RA DEC", e.g. "06:00:00 +59:00:00" or "06h00m00s +59d00m00s"; rad out.
fn parse_target(text: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = text.split_whitespace().collect();
    let [ra, dec] = parts.as_slice() else {
        return Err(format!(
            "\"{text}\": write the target as \"RA DEC\", e.g. \"06:00:00 +59:00:00\""
        ));
    };
    Ok((
        aris::config::quantity::parse_ra(ra)?,
        aris::config::quantity::parse_dec(dec)?,
    ))
}
