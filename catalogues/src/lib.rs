//! VLBI calibrator catalogues and calibrator availability (Asaki et al. 2007, section 5.1,
//! eq 5-1, table 5-1, figure 5-1).
//!
//! One job: read calibrator catalogues and answer "is there a usable phase-referencing
//! calibrator near this target, at this band, on this baseline?".
//!
//! * [`read`] / [`parse`] read a catalogue ([`Format::Rfc`]: the SCHED keyin form of Petrov's
//!   Radio Fundamental Catalogue; [`Format::Vlba`]: the NRAO VLBA calibrator list;
//!   [`Format::Csv`]: a CSV with named columns, see [`csv`]) into a [`Catalogue`] of
//!   [`Source`]s. Each source carries, per band, visibility points ([`VisibilityPoint`]:
//!   projected baseline and [`Flux`], which may be an upper limit). A bad or truncated line is an
//!   error naming the file and line ([`CatalogueError::Line`]) unless
//!   [`ReadOptions::skip_bad_lines`] is set, in which case it is counted in
//!   [`Catalogue::skipped`].
//! * [`extrapolation`] fits eq 5-1, `S(nu, B) = S0 exp(-2 (pi nu B delta / c)^2)`, per band and
//!   extrapolates it with `delta ~ nu^-alpha`, `S0 ~ nu^-beta` (fitted between S and X band) to
//!   another frequency and a space baseline ([`predict`]).
//! * [`sexagesimal`] reads the positions as the files write them ("06:30:00", "-00d30m00s"),
//!   sign apart from magnitude; the configuration of the `aris` command reads its positions
//!   with it too.
//! * [`sky`] has angular separations and a declination-sorted index ([`SkyIndex`]) for
//!   "all sources within r of a direction".
//! * [`probability`] is the Monte Carlo of section 5.1: the probability that a random target
//!   in a region of the sky ([`SkyRegion`]) has a candidate within the radius, with its binomial
//!   error ([`monte_carlo`]).
//!
//! # Units and conventions
//!
//! SI inside: radians, hertz, metres, janskys (the one non-SI unit, as in the files). Right
//! ascension and declination are J2000 (as the files give them). Catalogue fluxes as the files
//! define them: RFC total flux is the visibility at zero baseline, RFC unresolved flux the
//! visibility at [`ReadOptions::rfc_unresolved_baseline_m`]; VLBA list "Sh" / "Lg" at 400 / 5000 km.
//!
//! The built-in catalogue [`RFC_2015A`] is rfc_2015a (see `data/PROVENANCE.md`).
#![deny(missing_docs)]

pub mod csv;
mod error;
pub mod extrapolation;
pub mod probability;
mod read;
mod rfc;
pub mod sexagesimal;
pub mod sky;
mod source;
mod vlba;

pub use error::CatalogueError;
pub use extrapolation::{
    ExtrapolationConfig, GaussianFit, Prediction, eq_5_1_visibility_jy, fit_band, predict,
};
pub use probability::{Probability, SkyRegion, monte_carlo};
pub use read::{Format, ReadOptions, detect_format, parse, read};
pub use sky::{SkyIndex, angular_separation_rad};
pub use source::{BandFluxes, Catalogue, Flux, SkippedLine, Source, VisibilityPoint};

/// The text of the built-in catalogue, rfc_2015a in SCHED keyin format (9,120 sources; see
/// `catalogues/data/PROVENANCE.md`).
pub const RFC_2015A: &str = include_str!("../data/rfc_2015a_cat.key");

/// The name the built-in catalogue is reported under.
pub const RFC_2015A_NAME: &str = "built-in rfc_2015a_cat.key";

/// Speed of light in vacuum, m/s (eq 5-1's c; the value of `recordings::SPEED_OF_LIGHT_M_S`,
/// this crate does not depend on the stream contract).
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;
