//! Long native calls that Ctrl-C interrupts, and allocations that fail with `MemoryError`
//! instead of aborting the interpreter. The work runs without the GIL; between its pieces
//! (or, for one long piece, while it runs on a worker thread) the interpreter's signal
//! handlers are run, so a Ctrl-C raises `KeyboardInterrupt` within a fraction of a second.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;

/// Steps a long call takes between two looks at the interpreter's signals.
pub const STEPS_BETWEEN_SIGNAL_CHECKS: usize = 2_000;

/// How often a waiting call looks at the interpreter's signals.
const SIGNAL_POLL: Duration = Duration::from_millis(20);

/// Runs `work` on a worker thread without the GIL, running the interpreter's signal
/// handlers every few milliseconds while it works: a Ctrl-C sets the cancel flag `work`
/// is given, and its exception (`KeyboardInterrupt`) is raised once `work` has returned.
pub fn run_interruptibly<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| work(&cancel));
        let mut interrupted = None;
        while !worker.is_finished() {
            py.allow_threads(|| std::thread::sleep(SIGNAL_POLL));
            if interrupted.is_none() {
                if let Err(error) = py.check_signals() {
                    cancel.store(true, Ordering::SeqCst);
                    interrupted = Some(error);
                }
            }
        }
        let result = match worker.join() {
            Ok(result) => result,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        match interrupted {
            Some(error) => Err(error),
            None => Ok(result),
        }
    })
}

/// Reserves room for `additional` more items in `values`, or raises `MemoryError` naming
/// `what` (Rust would abort the interpreter on an allocation that fails).
pub fn reserve<T>(values: &mut Vec<T>, additional: usize, what: &str) -> PyResult<()> {
    values.try_reserve(additional).map_err(|_| {
        PyMemoryError::new_err(format!(
            "not enough memory for {what} ({additional} more items)"
        ))
    })
}
