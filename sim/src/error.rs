//! The one error type of flowtank-sim.

/// Why a body model was rejected or a step failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A parameter outside its physical range; `name` is the scenario key.
    #[error("parameter `{name}` = {value} is out of range: it must be {expected}")]
    InvalidParameter {
        name: String,
        value: f64,
        expected: String,
    },
    /// The solver diverged (NaN, energy blow-up, no convergence) at `time_s`.
    #[error("the body solver diverged at t = {time_s} s: {cause}")]
    Diverged { time_s: f64, cause: String },
}

impl SimError {
    /// Shorthand for [`SimError::InvalidParameter`].
    pub fn invalid(name: &str, value: f64, expected: &str) -> Self {
        Self::InvalidParameter {
            name: name.to_owned(),
            value,
            expected: expected.to_owned(),
        }
    }
}

impl From<flowtank_seam::LoadsError> for SimError {
    fn from(e: flowtank_seam::LoadsError) -> Self {
        Self::invalid(e.name, e.value, e.expected)
    }
}
