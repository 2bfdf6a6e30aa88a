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
    Core(lfdnav_core::Error),
    /// From the learners: data sets, fitting, predicting, model files.
    #[error(transparent)]
    Ml(#[from] lfdnav_ml::MlError),
    /// From a CSV reader (a table's path and line are added as context).
    #[error(transparent)]
    Csv(#[from] csv::Error),
    /// A setting of a protocol or a call out of range, by its neutral name (`beta_schedule`):
    /// each front end spells the name its own way ([`Error::render`]).
    #[error("{}", .0.spelled(&|name: &str| name.to_string()))]
    Setting(SettingError),
    /// A spec that does not parse or a value out of range that is not one setting; the message
    /// says what.
    #[error("{0}")]
    Invalid(String),
    /// Bad input to a [`crate::Navigator`], naming the argument.
    #[error(transparent)]
    Navigator(#[from] crate::navigator::error::NavigatorError),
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

/// A setting out of range: its neutral name, what is wrong with it, and the other settings the
/// message names.
///
/// The message is written with neutral names, another setting in backticks (`` `fresh_maps` ``);
/// [`SettingError::spelled`] writes `setting` and each name of `mentions` as a front end spells
/// them.
///
/// ```
/// use lfdnav::error::SettingError;
/// let e = SettingError::new("fresh_narrow", "3 needs `fresh_maps` at least 1 (fresh maps)").mentioning(&["fresh_maps"]);
/// assert_eq!(e.spelled(&|n: &str| n.to_string()), "fresh_narrow 3 needs `fresh_maps` at least 1 (fresh maps)");
/// let flag = |n: &str| format!("--{}", n.replace('_', "-"));
/// assert_eq!(e.spelled(&flag), "--fresh-narrow 3 needs `--fresh-maps` at least 1 (fresh maps)");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SettingError {
    /// The setting's neutral name (a config struct's field: `beta_schedule`).
    pub setting: std::borrow::Cow<'static, str>,
    /// What is wrong, written after the name (`3 is too many: at most 1000`).
    pub message: String,
    /// Other settings the message names, each in backticks, by their neutral names.
    pub mentions: Vec<&'static str>,
}

impl SettingError {
    /// The error of `setting`, with `message` written after its name.
    pub fn new(setting: impl Into<std::borrow::Cow<'static, str>>, message: impl Into<String>) -> Self {
        SettingError { setting: setting.into(), message: message.into(), mentions: Vec::new() }
    }

    /// The same error, declaring that its message names the settings `names` (in backticks).
    pub fn mentioning(mut self, names: &[&'static str]) -> Self {
        self.mentions.extend_from_slice(names);
        self
    }

    /// The message with every setting name written by `spell`.
    pub fn spelled(&self, spell: &dyn Fn(&str) -> String) -> String {
        let message = self.mentions.iter().fold(self.message.clone(), |m, name| {
            m.replace(&format!("`{name}`"), &format!("`{}`", spell(name)))
        });
        if message.is_empty() {
            spell(&self.setting)
        } else if message.starts_with(':') {
            format!("{}{message}", spell(&self.setting))
        } else {
            format!("{} {message}", spell(&self.setting))
        }
    }
}

impl From<SettingError> for Error {
    fn from(e: SettingError) -> Self {
        Error::Setting(e)
    }
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A world's error; a setting's error of the world becomes the facade's [`Error::Setting`], so
/// each front end spells its name its own way.
impl From<lfdnav_core::Error> for Error {
    fn from(e: lfdnav_core::Error) -> Error {
        match e {
            lfdnav_core::Error::Setting { setting, message } => {
                Error::Setting(SettingError::new(setting, message))
            }
            e => Error::Core(e),
        }
    }
}

impl Error {
    /// An [`Error::Invalid`] with this message.
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::Invalid(message.into())
    }

    /// An [`Error::Setting`] of `setting` with `message` written after its name.
    pub fn setting(setting: &'static str, message: impl Into<String>) -> Self {
        Error::Setting(SettingError::new(setting, message))
    }

    /// The whole chain of this error, `context: cause: ...`, with every setting name written by
    /// `spell` (the command writes `--beta-schedule`, Python `beta_schedule`).
    ///
    /// ```
    /// use lfdnav::error::{Context, Error};
    /// let e: lfdnav::Result<()> = Err(Error::setting("test_fraction", "2: must be strictly between 0 and 1"));
    /// let e = e.context_with(|| "reproduce").unwrap_err();
    /// let flag = |n: &str| format!("--{}", n.replace('_', "-"));
    /// assert_eq!(e.render(&flag), "reproduce: --test-fraction 2: must be strictly between 0 and 1");
    /// assert_eq!(e.render(&|n: &str| n.to_string()), "reproduce: test_fraction 2: must be strictly between 0 and 1");
    /// ```
    pub fn render(&self, spell: &dyn Fn(&str) -> String) -> String {
        self.render_parts(spell).join(": ")
    }

    /// [`Error::render`] as its parts, outermost first (the command prints one per line).
    pub fn render_parts(&self, spell: &dyn Fn(&str) -> String) -> Vec<String> {
        let mut parts = Vec::new();
        let mut e = self;
        loop {
            match e {
                Error::Context { context, source } => {
                    parts.push(context.clone());
                    e = source;
                }
                Error::Setting(s) => {
                    parts.push(s.spelled(spell));
                    break;
                }
                other => {
                    parts.push(other.to_string());
                    let mut cause = std::error::Error::source(other);
                    while let Some(c) = cause {
                        parts.push(c.to_string());
                        cause = c.source();
                    }
                    break;
                }
            }
        }
        parts
    }

    /// The innermost error of a chain of [`Error::Context`]s.
    pub fn innermost(&self) -> &Error {
        match self {
            Error::Context { source, .. } => source.innermost(),
            other => other,
        }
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

/// Returns early with an [`Error::Setting`] of the setting `$name` (a neutral name), its message
/// built by `format!`.
macro_rules! bad_setting {
    ($name:expr_2021, $($arg:tt)*) => {
        return Err($crate::error::Error::setting($name, format!($($arg)*)))
    };
}
pub(crate) use bad_setting;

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
