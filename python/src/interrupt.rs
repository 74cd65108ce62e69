//! Long work with the GIL released and Ctrl-C still heard: the work runs on
//! a thread of its own while the calling thread — the one Python delivers
//! signals to — waits, checking for a signal (`PyErr_CheckSignals`) every
//! [`SIGNAL_POLL`]. A signal sets the work's cancel flag; renders stop at
//! their next pass boundary.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use pyo3::prelude::*;

/// How often the waiting thread looks for a signal.
pub const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `work` on another thread with the GIL released, setting `cancel` on
/// the first signal; returns its result (`Err` if it panicked) and whether a
/// signal came. The signal's exception (a `KeyboardInterrupt`) is dropped:
/// the caller says what the interruption left.
pub fn watched<T: Send>(
    py: Python<'_>,
    cancel: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> (std::thread::Result<T>, bool) {
    py.detach(|| {
        std::thread::scope(|s| {
            // Dropped when the work ends, returning or unwinding: the waiter
            // wakes at once.
            let (done, finished) = mpsc::channel::<()>();
            let worker = s.spawn(move || {
                let _done = done;
                work()
            });
            let mut interrupted = false;
            while let Err(RecvTimeoutError::Timeout) = finished.recv_timeout(SIGNAL_POLL) {
                if !interrupted && Python::attach(|py| py.check_signals()).is_err() {
                    interrupted = true;
                    cancel.store(true, Ordering::Relaxed);
                }
            }
            (worker.join(), interrupted)
        })
    })
}

/// The message of a panic that crossed a worker thread: a bug, named as the
/// command line's panic hook names it.
pub fn internal_error(panic: &(dyn std::any::Any + Send)) -> String {
    let text = panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_owned());
    format!("internal error (please report): {text}")
}
