//! The crate's one error type: the world's and the learners' errors, bad settings, bad files, and
//! context added on the way up (which model, which map set), each kept as a `source` so a caller
//! can print the whole chain.

use std::path::PathBuf;

/// Everything that can go wrong in `lfdnav`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// From the world: maps, routes, sonars, the expert, episodes, demonstrations.
    #[error(transparent)]
    Core(#[from] lfdnav_core::Error),
    /// From the learners: data sets, fitting, predicting, model files.
    #[error(transparent)]
    Ml(#[from] lfdnav_ml::MlError),
    /// From a CSV reader (a table's path and line are added as context).
    #[error(transparent)]
    Csv(#[from] csv::Error),
    /// A setting out of range or a spec that does not parse; the message names the setting.
    #[error("{0}")]
    Invalid(String),
    /// A file whose content is not what it should be; the message names the file (and line).
    #[error("{0}")]
    BadFile(String),
    /// A file or folder that cannot be read or written.
    #[error("{what} {}", path.display())]
    Io {
        /// What was tried: "cannot read", "cannot create", ...
        what: &'static str,
        /// The path.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// `source` happened while doing `context` (e.g. "training RF", "DAgger of rf").
    #[error("{context}")]
    Context {
        /// What was being done.
        context: String,
        /// What went wrong.
        #[source]
        source: Box<Error>,
    },
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An [`Error::Invalid`] with this message.
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::Invalid(message.into())
    }

    /// An [`Error::Io`].
    pub fn io(what: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { what, path: path.into(), source }
    }
}

/// Adds context to any error that converts into [`Error`].
pub trait Context<T> {
    /// On error, wraps it in [`Error::Context`] with the message `f()`.
    fn context_with<S: Into<String>>(self, f: impl FnOnce() -> S) -> Result<T>;
}

impl<T, E: Into<Error>> Context<T> for std::result::Result<T, E> {
    fn context_with<S: Into<String>>(self, f: impl FnOnce() -> S) -> Result<T> {
        self.map_err(|e| Error::Context { context: f().into(), source: Box::new(e.into()) })
    }
}

impl<T> Context<T> for Option<T> {
    /// On `None`, an [`Error::Invalid`] with the message `f()`.
    fn context_with<S: Into<String>>(self, f: impl FnOnce() -> S) -> Result<T> {
        self.ok_or_else(|| Error::Invalid(f().into()))
    }
}

/// Returns early with an [`Error::Invalid`] built by `format!`.
macro_rules! invalid {
    ($($arg:tt)*) => {
        return Err($crate::error::Error::Invalid(format!($($arg)*)))
    };
}
pub(crate) use invalid;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn context_keeps_the_cause_as_source() {
        let e: Result<()> = Err(Error::invalid("max_depth must be at least 1"));
        let e = e.context_with(|| "training RF").unwrap_err();
        assert_eq!(e.to_string(), "training RF");
        let cause = std::error::Error::source(&e).unwrap();
        assert_eq!(cause.to_string(), "max_depth must be at least 1");
    }
}
