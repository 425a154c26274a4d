//! Why a trial stopped early.

/// Why a trial stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrialError {
    /// The plant or the flow failed at `time_s`.
    #[error("the trial diverged at t = {time_s:.4} s ({stage}): {cause}")]
    Diverged {
        time_s: f64,
        stage: &'static str,
        cause: String,
    },
    /// The blocks do not fit together.
    #[error("the trial cannot be assembled: {0}")]
    Setup(String),
}
