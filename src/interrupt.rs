//! Stopping long work early: the typed error of a run stopped by its test budget
//! (`max_computed`, how tests simulate a kill), and a process-wide stop request (an
//! embedding's Ctrl-C) that the DEM loop polls. Callers tell an interruption from a
//! failed test by its type or the request, never by its message.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

/// A run that stopped because its budget of computed tests was used up; what finished
/// is checkpointed, so a rerun resumes.
#[derive(Debug, thiserror::Error)]
#[error("interrupted: test budget of {max_computed} runs used up")]
pub struct Interrupted {
    pub max_computed: usize,
}

impl Interrupted {
    /// Whether an error is (or was caused by) an interruption, or came while a stop was
    /// requested (its cause may have been formatted into a message on the way up).
    pub fn is(e: &anyhow::Error) -> bool {
        stop_requested() || e.chain().any(|c| c.is::<Interrupted>())
    }
}

/// Ask every running simulation to stop at its next cycle with an error; checkpointed
/// work stays checkpointed. Stays set until [`clear_stop`].
pub fn request_stop() {
    STOP.store(true, Ordering::SeqCst);
}

/// Whether a stop was requested.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// Withdraw the stop request (before the next run).
pub fn clear_stop() {
    STOP.store(false, Ordering::SeqCst);
}
