//! The typed error of a run stopped by its test budget (`max_computed`, how tests
//! simulate a kill): callers tell an interruption from a failed test by its type,
//! never by its message.

/// A run that stopped because its budget of computed tests was used up; what finished
/// is checkpointed, so a rerun resumes.
#[derive(Debug, thiserror::Error)]
#[error("interrupted: test budget of {max_computed} runs used up")]
pub struct Interrupted {
    pub max_computed: usize,
}

impl Interrupted {
    /// Whether an error is (or was caused by) an interruption.
    pub fn is(e: &anyhow::Error) -> bool {
        e.chain().any(|c| c.is::<Interrupted>())
    }
}
