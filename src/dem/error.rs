//! Errors of the engine layer.

use thiserror::Error;

/// Why the engine refused an input or stopped a run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum EngineError {
    /// A value given to the engine is out of its physical range; the message names it.
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// The run became numerically unstable and was stopped.
    #[error("unstable at step {step} (t = {time_s:.6e} s), body {body}: {cause}")]
    Unstable {
        /// The step it was stopped at.
        step: u64,
        /// Simulated time then \[s\].
        time_s: f64,
        /// Index of the body found unstable.
        body: usize,
        /// What was wrong, in words (a sphere moving more than its radius in a step, ...).
        cause: String,
    },
    /// A phase of a run reached its simulated-time limit without meeting its end criterion; the
    /// message says which and why.
    #[error("time limit: {0}")]
    TimeLimit(String),
    /// The run was cancelled from outside (through the cancel flag).
    #[error("cancelled at step {step}")]
    Cancelled {
        /// The step it stopped at.
        step: u64,
    },
}
