//! The stream contract of ARIS-RS.
//!
//! Every message that flows between stages is defined here, so that a recording describes
//! itself and the stage crates depend on this crate and never on each other
//! (docs/ARCHITECTURE.md, "Dependency graph" and "Message flow"):
//!
//! ```text
//! station i --StationSample (1 s)--> correlator --Fringe--> calibrator --CalibratedFringe--> imager
//!                                                                  \--CalSolution
//! ```
//!
//! Conventions, for every message:
//! - Time is `t_s`, whole seconds since the observation start given in the [`RunHeader`]
//!   (UTC, ISO 8601). A sample describes the instant `t_s` (ARIS samples once per second).
//! - SI units everywhere: seconds, metres, hertz, radians; flux densities in jansky.
//! - Positions are GCRS (geocentric celestial, axes aligned with ICRS/J2000), metres.
//! - Baselines are ordered pairs `(i, j)` of station indices with `i < j`; the fringe is
//!   `F = G_i G_j^* V` (eq 4-3), so a delay error at station `i` adds
//!   `-2 pi nu tau_i` to the fringe phase and one at `j` adds `+2 pi nu tau_j` (eq 4-2).
//! - Visibilities use `V(u, v) = sum S exp(-2 pi i (u l + v m))`, `l` toward east, `m` north.
//! - Every stream carries a per-stream sequence number `seq`, starting at 0 and increasing by
//!   one per message, so that a consumer can detect a gap.

#![deny(missing_docs)]

mod flags;
pub mod geometry;
mod messages;
pub mod multiview;
pub mod products;
pub mod recording;
mod run_header;
mod schedule;
pub mod seeds;
pub mod wire;

pub use flags::Flags;
pub use messages::{
    CalSolution, CalibratedFringe, DelayErrors, Fringe, KAPPA, LineOfSight, Pointing,
    SPEED_OF_LIGHT_M_S, SourceRole, StationSample,
};
pub use run_header::{RunHeader, SourceInfo, StaticDraw, StationInfo, StationKind};
pub use schedule::{FringeFinderBlocks, LargeAngleSlew, ScheduleTime, SwitchingSchedule};

/// Complex visibility type used in every message (jansky).
pub type Complex = num_complex::Complex64;

/// The per-channel visibilities of one fringe (jansky): held inline for one channel (the
/// paper's 256-MHz IF is one channel), on the heap for more, so forming and passing on a
/// one-channel fringe allocates nothing. Encoded exactly as a sequence (`aris/Complex[]`).
pub type Channels = smallvec::SmallVec<[Complex; 1]>;
