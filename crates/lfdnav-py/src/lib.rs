//! Python bindings for lfdnav (filled in by its own issue).

use pyo3::prelude::*;

/// The native module `lfdnav._lfdnav`.
#[pymodule]
fn _lfdnav(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
