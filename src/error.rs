//! rayme's error type: every failure names the file (when there is one) and the problem.

use std::path::{Path, PathBuf};

/// Everything that can go wrong loading, building, rendering or writing.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A file was read but its content is malformed or unusable.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// The request itself is invalid (bad option values, unavailable backend, absurd sizes).
    #[error("{0}")]
    Invalid(String),
    /// The ray-tracing backend failed.
    #[error("{0}")]
    Backend(String),
    /// The user interrupted the work (Ctrl-C); what could be saved was.
    #[error("interrupted: {0}")]
    Interrupted(String),
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Error {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// A content error in `path`.
    pub fn parse(path: &Path, message: impl Into<String>) -> Error {
        Error::Parse {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

/// `Result` with rayme's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
