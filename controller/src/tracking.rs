//! The two envelope-tracking laws: the PID baseline (eq. 3/4) and PID-LRLES (eq. 9, corrected).
//!
//! Sign. With LC(s) = -mu b d_p / q_pi (eq. 8), eq. 9 as printed, U = -(kp + ki/s + LC) F,
//! reverses the learning term: at low frequency LC ~ -(mu/T)/s, so "-LC" is an integral action
//! of the wrong sign, and the loop is unstable on every test plant (docs/controller.md §2).
//! The learning estimate must reinforce the integral action:
//!     U = -kp F - ki int F + xi_hat,   xi_hat = LC(s) F,
//! which is what [`LearningSign::Corrected`] implements. [`LearningSign::AsPrinted`] exists only
//! so that a test can show the printed law diverging; never use it for control.

use crate::error::{ControllerError, check_range};
use crate::feedback::{ErrorSignals, FeedbackFilter};
use crate::lrles::ModalLc;
use crate::pid::{EFormGains, FFormGains, PidBlock};
use crate::reference::EnvelopeReference;
use crate::saturation::CommandLimits;

/// How the learning estimate enters the command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LearningSign {
    /// U = -kp F - ki int F + LC F: the estimate reinforces the integral action (correct).
    Corrected,
    /// U = -(kp + ki/s + LC) F, eq. 9 as printed: unstable; kept to demonstrate the error.
    AsPrinted,
}

impl LearningSign {
    fn factor(self) -> f64 {
        match self {
            Self::Corrected => 1.0,
            Self::AsPrinted => -1.0,
        }
    }
}

/// Everything one tick of a tracking law computed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackingOutput {
    /// Error signals: q*, e, de/dt, F.
    pub signals: ErrorSignals,
    /// The PID block's contribution to U.
    pub pid_term: f64,
    /// The learning estimate xi_hat as it enters U (0 for the PID baseline).
    pub learning_term: f64,
    /// bias + U before saturation.
    pub unsaturated_command: f64,
    /// The command sent to the regulator.
    pub command: f64,
    /// Whether the memory (int e and LC) advanced this tick (false: anti-windup held it).
    pub memory_advanced: bool,
}

#[derive(Debug, Clone)]
struct Learning {
    filter: ModalLc,
    sign: f64,
}

/// A PID or PID-LRLES tracking law on the bending envelope, stepped every `dt_s`.
#[derive(Debug, Clone)]
pub struct TrackingController {
    reference: EnvelopeReference,
    feedback: FeedbackFilter,
    pid: PidBlock,
    learning: Option<Learning>,
    limits: CommandLimits,
    dt_s: f64,
}

impl TrackingController {
    /// The PID baseline in e-form gains (Table 2 gives them in this form).
    /// The F signal it records uses the smaller-gamma F-form when one exists.
    pub fn pid(
        reference: EnvelopeReference,
        gains: EFormGains,
        derivative_filter_s: f64,
        limits: CommandLimits,
        dt_s: f64,
    ) -> Result<Self, ControllerError> {
        let gamma = gains.to_f_forms().map(|f| f[0].gamma).unwrap_or(0.0);
        Ok(Self {
            reference,
            feedback: FeedbackFilter::new(gamma, derivative_filter_s, dt_s)?,
            pid: PidBlock::new(gains, dt_s)?,
            learning: None,
            limits,
            dt_s,
        })
    }

    /// PID-LRLES: the F-form PID block and the learning filter in parallel on F (eq. 9 with the
    /// sign corrected when `sign` is [`LearningSign::Corrected`]).
    pub fn pid_lrles(
        reference: EnvelopeReference,
        gains: FFormGains,
        learning_filter: ModalLc,
        sign: LearningSign,
        derivative_filter_s: f64,
        limits: CommandLimits,
        dt_s: f64,
    ) -> Result<Self, ControllerError> {
        check_range(
            "learning filter dt_s",
            learning_filter.dt_s(),
            (learning_filter.dt_s() - dt_s).abs() <= 1e-12 * dt_s,
            "equal to the control step",
        )?;
        Ok(Self {
            reference,
            feedback: FeedbackFilter::new(gains.gamma, derivative_filter_s, dt_s)?,
            pid: PidBlock::new(gains.to_e_form(), dt_s)?,
            learning: Some(Learning {
                filter: learning_filter,
                sign: sign.factor(),
            }),
            limits,
            dt_s,
        })
    }

    /// The reference being tracked.
    pub fn reference(&self) -> &EnvelopeReference {
        &self.reference
    }

    /// The control step [s].
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The command limits.
    pub fn limits(&self) -> &CommandLimits {
        &self.limits
    }

    /// Number of controller states: the integrator plus LC's modes.
    pub fn state_count(&self) -> usize {
        1 + self.learning.as_ref().map_or(0, |l| l.filter.state_count())
    }

    /// Presets the integrator so that the first closed-loop command equals `command` at error
    /// `error_rad` (bumpless switch from the open-loop warm-up). No effect when Ki = 0.
    pub fn preload_for_command(&mut self, command: f64, error_rad: f64) {
        let g = self.pid.gains();
        if g.ki > 0.0 {
            self.pid
                .set_integral((self.limits.bias - g.kp * error_rad - command) / g.ki);
        }
    }

    /// One control tick with the envelope `envelope_rad` available at `time_s`.
    pub fn step(&mut self, time_s: f64, envelope_rad: f64) -> TrackingOutput {
        let signals = self.feedback.step(&self.reference, time_s, envelope_rad);
        let f = signals.feedback;
        let pid_advanced = self.pid.output_advanced(&signals);
        let pid_held = self.pid.output_held(&signals);
        let (lc_advanced, lc_held) = match &self.learning {
            Some(l) => (
                l.sign * l.filter.output_advanced(f),
                l.sign * l.filter.output_held(f),
            ),
            None => (0.0, 0.0),
        };
        let advanced = self.limits.bias + pid_advanced + lc_advanced;
        let held = self.limits.bias + pid_held + lc_held;
        let advance = self.limits.may_advance(advanced, held);
        if advance {
            self.pid.advance(&signals);
        }
        if let Some(l) = &mut self.learning {
            l.filter.commit(f, advance);
        }
        let (pid_term, learning_term, unsaturated) = if advance {
            (pid_advanced, lc_advanced, advanced)
        } else {
            (pid_held, lc_held, held)
        };
        TrackingOutput {
            signals,
            pid_term,
            learning_term,
            unsaturated_command: unsaturated,
            command: self.limits.clamp(unsaturated),
            memory_advanced: advance,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lrles::LrlesParams;
    use crate::lrles::design::LrlesDesign;

    /// Reference 0.8 rad for 5 s (unreachable: the command saturates at 0.5 and the plant is
    /// q = u), then 0.3 rad. Without anti-windup the integrator would hold ~5 s x 0.3 rad of
    /// error and keep the command pinned at its limit for seconds after the step down.
    fn windup_trial(learning: bool) -> (f64, bool) {
        let dt = 1e-3;
        let reference =
            EnvelopeReference::new(0.55, 0.25, 20.0, core::f64::consts::FRAC_PI_2).unwrap();
        let limits = CommandLimits::new(0.0, 0.0, 0.5).unwrap();
        let gains = FFormGains::new(0.01, 0.3, 4.0).unwrap();
        let mut c = if learning {
            let filter = LrlesDesign::new(&LrlesParams::paper(20.0))
                .unwrap()
                .realise(dt)
                .unwrap();
            TrackingController::pid_lrles(
                reference,
                gains,
                filter,
                LearningSign::Corrected,
                0.01,
                limits,
                dt,
            )
            .unwrap()
        } else {
            TrackingController::pid(reference, gains.to_e_form(), 0.01, limits, dt).unwrap()
        };
        let mut q = 0.0;
        let mut held_while_saturated = false;
        let mut left_saturation_at = f64::INFINITY;
        for k in 0..20_000 {
            let t = k as f64 * dt;
            let out = c.step(t, q);
            if t < 5.0 && out.command >= 0.5 && !out.memory_advanced {
                held_while_saturated = true;
            }
            // The reference falls below 0.5 rad (reachable again) at t = 20 / 3 s.
            if t > 20.0 / 3.0 && out.command < 0.5 && left_saturation_at.is_infinite() {
                left_saturation_at = t - 20.0 / 3.0;
            }
            q = out.command;
        }
        (left_saturation_at, held_while_saturated)
    }

    #[test]
    fn anti_windup_holds_both_memories_and_releases_the_limit_promptly() {
        for learning in [false, true] {
            let (delay, held) = windup_trial(learning);
            assert!(
                held,
                "memory was never held while saturated (learning = {learning})"
            );
            assert!(
                delay < 0.5,
                "command stayed saturated {delay} s after the reference became reachable (learning = {learning})"
            );
        }
    }
}
