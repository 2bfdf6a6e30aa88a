//! Long Rust work off the interpreter: run it on a worker thread with the interpreter released,
//! wake every 100 ms to let Python handle signals, so Ctrl-C interrupts within a second.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use pyo3::prelude::*;

/// What the work of [`run_interruptible_with`] sees of its caller: whether the call was
/// interrupted (the work should stop before it writes anything more), and the caller's progress
/// lines, which reach Python on the calling thread.
#[derive(Debug)]
pub struct Worker {
    stop: Arc<AtomicBool>,
    notes: mpsc::Sender<String>,
}

impl Worker {
    /// Whether the call was interrupted (Ctrl-C): the caller has already raised
    /// `KeyboardInterrupt`, and nothing the work does now reaches it.
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }
}

impl lfdnav::experiments::Progress for Worker {
    /// Sends `line` to the calling thread, which hands it to its `on_note`.
    fn note(&self, line: &str) {
        let _ = self.notes.send(line.to_string());
    }
}

/// Runs `work` on a new thread while the calling thread waits with the interpreter detached,
/// checking for signals (Ctrl-C → `KeyboardInterrupt`) every 100 ms. On an interrupt the
/// worker is abandoned: it finishes in the background and its result is dropped. A panic in the
/// worker becomes a `RuntimeError`, never an abort.
pub fn run_interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce() -> T + Send + 'static,
{
    run_interruptible_with(py, &mut |_, _| Ok(()), move |_| work())
}

/// [`run_interruptible`] for work that reports progress and stops when asked: each line the
/// work notes ([`Worker`] is its [`lfdnav::experiments::Progress`]) is handed to `on_note` on the
/// calling thread, in order, all of them before the result returns; on an interrupt the worker's
/// [`Worker::stopped`] turns true before `KeyboardInterrupt` is raised.
pub fn run_interruptible_with<T, F>(
    py: Python<'_>,
    on_note: &mut dyn FnMut(Python<'_>, String) -> PyResult<()>,
    work: F,
) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce(&Worker) -> T + Send + 'static,
{
    let stop = Arc::new(AtomicBool::new(false));
    let (notes_tx, notes) = mpsc::channel();
    let worker = Worker { stop: Arc::clone(&stop), notes: notes_tx };
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("lfdnav-work".into())
        .spawn(move || {
            let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(&worker)));
            let _ = tx.send(out);
        })
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start a thread: {e}")))?;
    let mut rx = rx;
    let mut drain = |py: Python<'_>| -> PyResult<()> {
        while let Ok(line) = notes.try_recv() {
            on_note(py, line)?;
        }
        Ok(())
    };
    loop {
        // The receiver moves into the detached closure and back (it is Send, not Sync).
        let (got, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(100)), rx));
        rx = back;
        let interrupted = |e: PyErr| {
            stop.store(true, Ordering::SeqCst);
            e
        };
        match got {
            Ok(Ok(v)) => {
                drain(py).map_err(interrupted)?;
                return Ok(v);
            }
            Ok(Err(panic)) => {
                let what = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "unknown panic".into());
                return Err(pyo3::exceptions::PyRuntimeError::new_err(format!("internal error: {what}")));
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                drain(py).map_err(interrupted)?;
                py.check_signals().map_err(interrupted)?;
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err("the worker thread vanished"))
            }
        }
    }
}
