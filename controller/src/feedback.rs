//! Tracking error and the feedback signal F = de/dt + gamma e (eq. 2).
//!
//! The derivative of the measured envelope goes through a first-order filter s/(tau_f s + 1),
//! discretised by backward Euler. A raw backward difference is unsafe here: with the learning
//! term's direct gain (about 0.55 for the paper's design) adding to kp, the effective derivative
//! gain on a relative-degree-one plant pushes the sampled 1 kHz loop past its Nyquist limit
//! (docs/controller.md §4: spectral radius 1.117 raw, 1 - 1.4e-7 with tau_f = 10 ms).
//! The reference's derivative is analytic, so only the measurement is differentiated.

use crate::error::{ControllerError, check_range};
use crate::reference::EnvelopeReference;

/// Default derivative-filter time constant [s].
pub const DEFAULT_DERIVATIVE_FILTER_S: f64 = 0.010;

/// One tick's error signals.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorSignals {
    /// q* at this tick [rad].
    pub reference_rad: f64,
    /// e = q - q* [rad] (the paper's q tilde).
    pub error_rad: f64,
    /// Filtered de/dt [rad/s].
    pub error_rate_rad_s: f64,
    /// F = de/dt + gamma e (eq. 2) [rad/s].
    pub feedback: f64,
}

/// Filtered differentiator of the envelope and the F signal of eq. 2.
#[derive(Debug, Clone)]
pub struct FeedbackFilter {
    gamma: f64,
    filter_s: f64,
    dt_s: f64,
    previous_envelope_rad: Option<f64>,
    envelope_rate_rad_s: f64,
}

impl FeedbackFilter {
    /// `gamma` weights e against de/dt in F; `filter_s` is tau_f (0 gives a raw difference).
    pub fn new(gamma: f64, filter_s: f64, dt_s: f64) -> Result<Self, ControllerError> {
        check_range("gamma", gamma, gamma >= 0.0, ">= 0 (eq. 2)")?;
        check_range("derivative_filter_s", filter_s, filter_s >= 0.0, ">= 0 s")?;
        check_range("dt_s", dt_s, dt_s > 0.0, "> 0 s")?;
        Ok(Self {
            gamma,
            filter_s,
            dt_s,
            previous_envelope_rad: None,
            envelope_rate_rad_s: 0.0,
        })
    }

    /// The weight gamma of eq. 2.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Forgets the derivative history (the first tick after a reset has de/dt = -dq*/dt).
    pub fn reset(&mut self) {
        self.previous_envelope_rad = None;
        self.envelope_rate_rad_s = 0.0;
    }

    /// Advances one tick with the envelope `envelope_rad` measured at `time_s`.
    pub fn step(
        &mut self,
        reference: &EnvelopeReference,
        time_s: f64,
        envelope_rad: f64,
    ) -> ErrorSignals {
        let increment = match self.previous_envelope_rad {
            Some(prev) => envelope_rad - prev,
            None => 0.0,
        };
        self.previous_envelope_rad = Some(envelope_rad);
        // Backward Euler of tau_f y' + y = dq/dt: (tau_f + dt) y_k = tau_f y_{k-1} + (q_k - q_{k-1}).
        self.envelope_rate_rad_s =
            (self.filter_s * self.envelope_rate_rad_s + increment) / (self.filter_s + self.dt_s);
        let reference_rad = reference.value_rad(time_s);
        let error_rad = envelope_rad - reference_rad;
        let error_rate_rad_s = self.envelope_rate_rad_s - reference.rate_rad_s(time_s);
        ErrorSignals {
            reference_rad,
            error_rad,
            error_rate_rad_s,
            feedback: error_rate_rad_s + self.gamma * error_rad,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filtered_derivative_of_a_ramp_settles_to_its_slope_with_the_filter_lag() {
        let r = EnvelopeReference::new(0.0, 0.0, 30.0, 0.0).unwrap();
        let mut f = FeedbackFilter::new(4.0, 0.01, 1e-3).unwrap();
        let mut s = ErrorSignals::default();
        for k in 0..200 {
            s = f.step(&r, k as f64 * 1e-3, 0.5 * k as f64 * 1e-3);
        }
        assert!((s.error_rate_rad_s - 0.5).abs() < 1e-6);
        // F = e' + gamma e with e = 0.5 t at t = 0.199 s.
        assert!((s.feedback - (0.5 + 4.0 * 0.5 * 0.199)).abs() < 1e-6);
    }

    #[test]
    fn step_response_of_the_filter_decays_with_tau_f() {
        let r = EnvelopeReference::new(0.0, 0.0, 30.0, 0.0).unwrap();
        let tau = 0.01;
        let dt = 1e-3;
        let mut f = FeedbackFilter::new(0.0, tau, dt).unwrap();
        f.step(&r, 0.0, 0.0);
        let first = f.step(&r, dt, 1.0).error_rate_rad_s;
        assert!((first - 1.0 / (tau + dt)).abs() < 1e-9);
        let mut y = first;
        for k in 2..12 {
            y = f.step(&r, k as f64 * dt, 1.0).error_rate_rad_s;
        }
        let expected = first * (tau / (tau + dt)).powi(10);
        assert!((y - expected).abs() < 1e-9);
    }
}
