//! Ctrl-C during a long call. A call into the core releases the GIL, so
//! Python cannot run its SIGINT handler until the call returns. For work
//! that may run long, [`interruptible`] runs it on a worker thread while the
//! calling thread (Python's main thread when the user pressed Ctrl-C there)
//! wakes every [`POLL`] to run the pending signal handlers: on
//! `KeyboardInterrupt` (or any exception a handler raises) it cancels the
//! running core work ([`cancel_running`]: the searches of the call's
//! [`Scope`] poll the flag about every millisecond), waits for the worker to
//! stop and raises that exception. Small calls run directly: they end before a person reacts.

use std::sync::mpsc;
use std::time::Duration;

use offroad_core::search::cancel::{cancel_running, Scope};
use pyo3::prelude::*;

use crate::errors::InternalError;

/// How often the calling thread runs the signal handlers while it waits.
pub const POLL: Duration = Duration::from_millis(50);

/// Rasters from this many cells run under the watcher (below, a search
/// takes milliseconds).
pub const WATCH_FROM_CELLS: usize = 1 << 16;

/// Runs `f` with the GIL released: directly when `cells <
/// WATCH_FROM_CELLS`, else on a worker thread with the signal watch above.
///
/// # Errors
/// What `f` returns, or the exception a signal handler raised (then the
/// work was cancelled and has stopped).
pub fn interruptible<T: Send>(
    py: Python<'_>,
    cells: usize,
    f: impl FnOnce() -> PyResult<T> + Send,
) -> PyResult<T> {
    // A signal that came during an earlier call (which returned before
    // Python ran its handler) raises before any work starts.
    py.check_signals()?;
    if cells < WATCH_FROM_CELLS {
        return py.detach(f);
    }
    let mut raised: Option<PyErr> = None;
    let _call = Scope::enter();
    let joined = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = mpsc::channel::<()>();
            let worker = scope.spawn(move || {
                let out = f();
                let _ = done.send(());
                out
            });
            while let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(POLL) {
                if raised.is_none() {
                    #[allow(clippy::redundant_closure_for_method_calls)]
                    // the method is generic over the lifetime
                    let checked = Python::attach(|py| py.check_signals());
                    if let Err(e) = checked {
                        cancel_running();
                        raised = Some(e);
                    }
                }
            }
            worker.join()
        })
    });
    if let Some(e) = raised {
        return Err(e);
    }
    joined.unwrap_or_else(|_| {
        Err(InternalError::new_err("internal error: a worker thread of offroad's core panicked"))
    })
}
