//! Errors of reading a catalogue.

/// Why a catalogue could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CatalogueError {
    /// The file could not be read.
    #[error("{file}: cannot read the catalogue")]
    Io {
        /// The file.
        file: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A line (or the record starting on it) is malformed or truncated.
    #[error("{file}, line {line}: {message}")]
    Line {
        /// The file.
        file: String,
        /// Line number, 1-based.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The format could not be recognised from the text.
    #[error("{file}: {message}")]
    Format {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
}
