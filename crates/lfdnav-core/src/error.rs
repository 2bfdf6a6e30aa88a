//! The crate's typed errors. Malformed input names the file and the line or cell.

use std::path::PathBuf;

/// Everything that can go wrong in `lfdnav-core`.
///
/// Input errors carry the path of the offending file and, where it applies, the line or the cell,
/// so that a message such as `maps/x.map:7: row has 52 cells, header says width 53` points at the
/// place to fix.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An I/O error while reading or writing `path`. The message shows the operating system's
    /// error, so it is not also a `source` (a printed chain would repeat it).
    #[error("{path}: {error}")]
    Io {
        /// The file being read or written.
        path: PathBuf,
        /// The underlying error (shown in the message, not chained).
        error: std::io::Error,
    },
    /// A file whose content does not follow its format; `line` is 1-based (0 when unknown).
    #[error("{path}:{line}: {message}")]
    Parse {
        /// The offending file.
        path: PathBuf,
        /// 1-based line number, 0 when the format has no lines (an image, say).
        line: usize,
        /// What is wrong, in words.
        message: String,
    },
    /// A cell outside the grid.
    #[error("cell ({x}, {y}) is outside the {width}x{height} map")]
    OutOfBounds {
        /// Column.
        x: i64,
        /// Row.
        y: i64,
        /// Map width.
        width: usize,
        /// Map height.
        height: usize,
    },
    /// An invalid argument or configuration value.
    #[error("{0}")]
    Invalid(String),
    // --- variants added by later modules go below this line ---
    /// A bad character or field at a known line and column (both 1-based).
    #[error("{path}:{line}:{column}: {message}")]
    ParseAt {
        /// The offending file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// 1-based column (character position in the line).
        column: usize,
        /// What is wrong, in words.
        message: String,
    },
    /// A setting out of range, by its neutral name (`restarts`, `robot_radius`): a front end
    /// spells the name its own way (the command as a flag, Python as a keyword). The message is
    /// written after the name, with a space unless it starts with `:`.
    #[error("{setting}{}{message}", if message.starts_with(':') { "" } else { " " })]
    Setting {
        /// The setting's neutral name.
        setting: &'static str,
        /// What is wrong, written after the name.
        message: String,
    },
}

/// `Result` with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The item of `all` whose `name` is `s` (surrounding spaces ignored): the one parse of the
/// enums named by a word (a teacher, a baseline, a feature set, an outcome). Any other text is an
/// [`Error::Invalid`] `"{what} {s:?}: expected one of {names}"`.
pub(crate) fn by_name<T: Copy>(
    what: &str,
    s: &str,
    all: &[T],
    name: impl Fn(T) -> &'static str,
) -> Result<T> {
    all.iter().copied().find(|&t| name(t) == s.trim()).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|&t| name(t)).collect();
        Error::Invalid(format!("{what} {s:?}: expected one of {}", names.join(", ")))
    })
}

impl Error {
    /// A [`Error::Parse`] for `path` at `line`.
    pub fn parse(path: impl Into<PathBuf>, line: usize, message: impl Into<String>) -> Self {
        Error::Parse { path: path.into(), line, message: message.into() }
    }

    /// A [`Error::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, error: std::io::Error) -> Self {
        Error::Io { path: path.into(), error }
    }

    /// A [`Error::Setting`] of `setting`.
    pub fn setting(setting: &'static str, message: impl Into<String>) -> Self {
        Error::Setting { setting, message: message.into() }
    }

    /// The error said of the input `what` (a file): a setting's error stays one, with `what`
    /// after its message; any other becomes [`Error::Invalid`] `"{what}: {self}"`.
    ///
    /// ```
    /// use lfdnav_core::Error;
    /// let e = Error::setting("cell_size", "3 is too large").about("map.yaml");
    /// assert_eq!(e.to_string(), "cell_size 3 is too large (map.yaml)");
    /// assert_eq!(Error::Invalid("bad".into()).about("map.yaml").to_string(), "map.yaml: bad");
    /// ```
    pub fn about(self, what: &str) -> Self {
        match self {
            Error::Setting { setting, message } => {
                Error::Setting { setting, message: format!("{message} ({what})") }
            }
            e => Error::Invalid(format!("{what}: {e}")),
        }
    }
}
