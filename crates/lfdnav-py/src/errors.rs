//! Rust errors → specific Python exceptions.
//!
//! | Rust error | Python exception |
//! |---|---|
//! | I/O, file not found | `FileNotFoundError` |
//! | a file where a folder is needed | `NotADirectoryError` |
//! | other I/O | `OSError` |
//! | malformed map / routes file (`Parse`, `ParseAt`) | `lfdnav.MapFormatError` (a `ValueError`) |
//! | cell outside the map | `lfdnav.OutOfBoundsError` (a `ValueError`) |
//! | unknown or invalid hyper-parameter | `lfdnav.InvalidParameterError` (a `ValueError`) |
//! | bad training / prediction data | `lfdnav.InvalidDataError` (a `ValueError`) |
//! | unusable model file | `lfdnav.ModelFormatError` (a `ValueError`) |
//! | any other invalid argument | `ValueError` |

use pyo3::exceptions::{PyFileNotFoundError, PyNotADirectoryError, PyOSError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    _lfdnav,
    MapFormatError,
    PyValueError,
    "A map or routes file that does not follow its format."
);
pyo3::create_exception!(_lfdnav, OutOfBoundsError, PyValueError, "A cell outside the map.");
pyo3::create_exception!(
    _lfdnav,
    InvalidParameterError,
    PyValueError,
    "An unknown hyper-parameter or a value outside its range."
);
pyo3::create_exception!(
    _lfdnav,
    InvalidDataError,
    PyValueError,
    "Training or prediction data of the wrong shape or content."
);
pyo3::create_exception!(
    _lfdnav,
    ModelFormatError,
    PyValueError,
    "A model file or state that cannot be used."
);

fn io_error(message: String, kind: std::io::ErrorKind) -> PyErr {
    match kind {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        std::io::ErrorKind::NotADirectory => PyNotADirectoryError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

/// The Python exception for a core error, carrying its message.
pub fn core_err(e: lfdnav::core::Error) -> PyErr {
    core_class(&e, e.to_string())
}

/// The exception class of a core error, with `message`.
fn core_class(e: &lfdnav::core::Error, message: String) -> PyErr {
    use lfdnav::core::Error as E;
    match e {
        E::Io { error, .. } => io_error(message, error.kind()),
        E::Parse { .. } | E::ParseAt { .. } => MapFormatError::new_err(message),
        E::OutOfBounds { .. } => OutOfBoundsError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// The Python exception for an ml error, carrying its message.
pub fn ml_err(e: lfdnav::ml::MlError) -> PyErr {
    ml_class(&e, e.to_string())
}

/// The exception class of an ml error, with `message`.
fn ml_class(e: &lfdnav::ml::MlError, message: String) -> PyErr {
    use lfdnav::ml::MlError as E;
    match e {
        E::Io { error, .. } => io_error(message, error.kind()),
        E::InvalidParam { .. } => InvalidParameterError::new_err(message),
        E::InvalidData(_) => InvalidDataError::new_err(message),
        E::InvalidModel { .. } => ModelFormatError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// The Python exception for an error of the `lfdnav` library crate: the innermost cause decides
/// the class (the core's and ml's as above, a bad file `ModelFormatError`, anything else
/// `ValueError`); the message is the whole chain (`context: cause`), each setting named as its
/// keyword argument ([`lfdnav::Error::render`]).
pub fn lib_err(e: lfdnav::Error) -> PyErr {
    use lfdnav::Error as E;
    let message = e.render(&|setting: &str| setting.to_string());
    match e.innermost() {
        E::Core(c) => core_class(c, message),
        E::Ml(m) => ml_class(m, message),
        E::Io { source, .. } => io_error(message, source.kind()),
        E::BadFile(_) | E::Csv(_) => ModelFormatError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("MapFormatError", py.get_type::<MapFormatError>())?;
    m.add("OutOfBoundsError", py.get_type::<OutOfBoundsError>())?;
    m.add("InvalidParameterError", py.get_type::<InvalidParameterError>())?;
    m.add("InvalidDataError", py.get_type::<InvalidDataError>())?;
    m.add("ModelFormatError", py.get_type::<ModelFormatError>())?;
    Ok(())
}
