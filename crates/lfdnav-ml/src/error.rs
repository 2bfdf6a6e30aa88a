//! The crate's typed errors.

/// Everything that can go wrong in `lfdnav-ml`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MlError {
    /// A hyper-parameter outside its valid range.
    #[error("invalid parameter {name}: {message}")]
    InvalidParam {
        /// Parameter name, as the user spells it (`max_depth`, `n_estimators`, ...).
        name: String,
        /// What is wrong.
        message: String,
    },
    /// Training or prediction data of the wrong shape or content.
    #[error("invalid data: {0}")]
    InvalidData(String),
    /// A model file that cannot be used (wrong version, truncated, bad indices...).
    #[error("invalid model{}: {message}", .path.as_ref().map(|p| format!(" {}", p.display())).unwrap_or_default())]
    InvalidModel {
        /// The file, when the model came from one.
        path: Option<std::path::PathBuf>,
        /// What is wrong, including the place (JSON path, tree and node index).
        message: String,
    },
    /// An I/O error on `path`. The message shows the operating system's error, so it is not also
    /// a `source` (a printed chain would repeat it).
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The underlying error (shown in the message, not chained).
        error: std::io::Error,
    },
    // --- variants added by later modules go below this line ---
    /// An error raised by linfa (crate feature `linfa`); shown in the message, not chained.
    #[cfg(feature = "linfa")]
    #[error("linfa: {0}")]
    Linfa(linfa::Error),
}

#[cfg(feature = "linfa")]
impl From<linfa::Error> for MlError {
    fn from(e: linfa::Error) -> Self {
        MlError::Linfa(e)
    }
}

/// `Result` with [`MlError`].
pub type Result<T, E = MlError> = std::result::Result<T, E>;
