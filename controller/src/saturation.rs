//! Command limits and the single anti-windup rule shared by the PID integrator and LC.
//!
//! The command sent to the pressure regulator is `bias + U`, clamped to [min, max]. The memory
//! states (int e, and LC's modes, whose slowest pole is a near-integrator at -1.5e-4 rad/s for
//! the paper's design) are advanced in a tick only if doing so does not drive the unsaturated
//! command further past the active limit ("conditional integration", applied to all memory at
//! once so the two paths cannot wind up against each other). The lab's target has no such rule
//! (its integrator runs free, docs/signal-chain.md §2): `anti_windup = false` turns it off.

use crate::error::{ControllerError, check_range};

/// Output bias and saturation of the pressure command (regulator command units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct CommandLimits {
    /// Constant added to U (the command at zero error) [command units].
    pub bias: f64,
    /// Lower command limit [command units].
    pub min: f64,
    /// Upper command limit [command units].
    pub max: f64,
    /// Conditional integration at the limits (off: the memory always advances).
    pub anti_windup: bool,
}

impl CommandLimits {
    /// Rejects min >= max or non-finite bias.
    pub fn new(bias: f64, min: f64, max: f64) -> Result<Self, ControllerError> {
        check_range("command.bias", bias, true, "finite")?;
        if min.is_nan() || max.is_nan() || min >= max {
            return Err(ControllerError::OutOfRange {
                name: "command.min",
                value: min,
                expected: "below command.max",
            });
        }
        Ok(Self {
            bias,
            min,
            max,
            anti_windup: true,
        })
    }

    /// The same limits with the anti-windup rule on or off.
    #[must_use]
    pub const fn with_anti_windup(self, anti_windup: bool) -> Self {
        Self {
            anti_windup,
            ..self
        }
    }

    /// No limits, no bias (for analysis on linear plants).
    pub const fn unlimited() -> Self {
        Self {
            bias: 0.0,
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            anti_windup: true,
        }
    }

    /// Normalised regulator command: the measured static-water trial spans 0 to 1.1 (see
    /// `shared/data/README.md`); bias 0 leaves the operating point to the integrator.
    pub const fn regulator_default() -> Self {
        Self {
            bias: 0.0,
            min: 0.0,
            max: 1.1,
            anti_windup: true,
        }
    }

    /// Clamps a command into [min, max].
    pub fn clamp(&self, command: f64) -> f64 {
        command.clamp(self.min, self.max)
    }

    /// Anti-windup rule: may the memory advance, given the unsaturated command with memory
    /// advanced (`advanced`) and held (`held`)?
    pub fn may_advance(&self, advanced: f64, held: f64) -> bool {
        if !self.anti_windup {
            true
        } else if advanced > self.max {
            advanced <= held
        } else if advanced < self.min {
            advanced >= held
        } else {
            true
        }
    }
}
