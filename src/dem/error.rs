//! Errors of the engine. Each message names the likely cause, so an unstable run stops
//! with something a user can act on.

use thiserror::Error;

/// Why a simulation stopped.
#[derive(Debug, Clone, Error)]
pub enum DemError {
    #[error("non-finite {what} of ball id {ball} at step {step}: {cause}")]
    NonFinite {
        step: u64,
        ball: u32,
        what: &'static str,
        cause: String,
    },
    #[error("kinetic energy runaway at step {step}: ball id {ball} moves {per_step_m:.3e} m per step (more than half its radius {radius_m:.3e} m); {cause}")]
    EnergyRunaway {
        step: u64,
        ball: u32,
        per_step_m: f64,
        radius_m: f64,
        cause: String,
    },
    #[error("ball id {ball} escaped the box through wall {wall} at step {step}: {cause}")]
    Escaped {
        step: u64,
        ball: u32,
        wall: usize,
        cause: String,
    },
    #[error("invalid micro-parameters: {0}")]
    InvalidParams(String),
    #[error("invalid setup: {0}")]
    Setup(String),
    #[error("stopped on request at step {step}")]
    Stopped { step: u64 },
}
