//! What can go wrong while writing an exchange file.

use std::path::PathBuf;

/// An error writing an exchange file; the file is removed again.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExchangeError {
    /// cfitsio (through `fitsio`) refused an operation.
    #[error("{path}: {what}: {message}")]
    Fits {
        /// The file being written.
        path: PathBuf,
        /// What was being written.
        what: String,
        /// cfitsio's message.
        message: String,
    },
    /// The file could not be prepared (folder missing, an earlier file not removable).
    #[error("{path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A record holds another number of channels than its set.
    #[error("a record holds {got} channels where its set has {expected}")]
    ChannelCount {
        /// Channels per record of the set.
        expected: usize,
        /// Channels in the record.
        got: usize,
    },
    /// The antenna count does not fit the formats (1 to 255).
    #[error("{n} antennas: the FITS baseline code holds 1 to 255")]
    AntennaCount {
        /// Number of antennas.
        n: usize,
    },
    /// A record names a station that is not in the array, or a baseline not ordered i < j.
    #[error("record {record}: baseline ({i}, {j}) is not a pair i < j of the {n} antennas")]
    Baseline {
        /// Index of the record.
        record: usize,
        /// First station.
        i: u16,
        /// Second station.
        j: u16,
        /// Antennas in the array.
        n: usize,
    },
    /// The frequency set-up is empty or not positive.
    #[error("the channel frequencies and width must be positive and finite")]
    Frequencies,
    /// A dataset without records.
    #[error("{name}: no visibilities to write")]
    Empty {
        /// The source's name.
        name: String,
    },
    /// An image's `DATE-OBS` that is not an ISO 8601 UTC date or date and time.
    #[error("DATE-OBS {value:?} is not an ISO 8601 UTC date (YYYY-MM-DD) or date and time")]
    DateObs {
        /// The value given.
        value: String,
    },
    /// An image whose pixel count is not its side squared, or with a side below 2.
    #[error("an image of side {side} cannot hold {len} pixels")]
    ImageShape {
        /// Side in pixels.
        side: usize,
        /// Pixels given.
        len: usize,
    },
}
