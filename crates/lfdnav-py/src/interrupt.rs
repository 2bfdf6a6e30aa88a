//! Long Rust work off the interpreter: run it on a worker thread with the interpreter released,
//! wake every 100 ms to let Python handle signals, so Ctrl-C interrupts within a second.

use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;

/// Runs `work` on a new thread while the calling thread waits with the interpreter detached,
/// checking for signals (Ctrl-C → `KeyboardInterrupt`) every 100 ms. On an interrupt the
/// worker is abandoned: it finishes in the background and its result is dropped. A panic in the
/// worker becomes a `RuntimeError`, never an abort.
pub fn run_interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce() -> T + Send + 'static,
{
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("lfdnav-work".into())
        .spawn(move || {
            let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
            let _ = tx.send(out);
        })
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start a thread: {e}")))?;
    let mut rx = rx;
    loop {
        // The receiver moves into the detached closure and back (it is Send, not Sync).
        let (got, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(100)), rx));
        rx = back;
        match got {
            Ok(Ok(v)) => return Ok(v),
            Ok(Err(panic)) => {
                let what = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "unknown panic".into());
                return Err(pyo3::exceptions::PyRuntimeError::new_err(format!("internal error: {what}")));
            }
            Err(mpsc::RecvTimeoutError::Timeout) => py.check_signals()?,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err("the worker thread vanished"))
            }
        }
    }
}
