//! The envelope reference q*(t) = q0 + A sin(2 pi t / T + phi0) (eq. 1).

use crate::error::{ControllerError, check_range};
use core::f64::consts::TAU;

/// The periodic bending-envelope reference of eq. 1.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct EnvelopeReference {
    /// Offset q0 [rad].
    pub offset_rad: f64,
    /// Amplitude A [rad].
    pub amplitude_rad: f64,
    /// Period T [s]; the learning filter remembers whole periods of this length.
    pub period_s: f64,
    /// Phase phi0 [rad].
    pub phase_rad: f64,
}

impl EnvelopeReference {
    /// Builds a reference, rejecting a non-positive period or non-finite values.
    pub fn new(
        offset_rad: f64,
        amplitude_rad: f64,
        period_s: f64,
        phase_rad: f64,
    ) -> Result<Self, ControllerError> {
        check_range("reference.offset_rad", offset_rad, true, "finite")?;
        check_range("reference.amplitude_rad", amplitude_rad, true, "finite")?;
        check_range("reference.period_s", period_s, period_s > 0.0, "> 0 s")?;
        check_range("reference.phase_rad", phase_rad, true, "finite")?;
        Ok(Self {
            offset_rad,
            amplitude_rad,
            period_s,
            phase_rad,
        })
    }

    /// The flow study's reference: q* = 0.6 + 0.15 sin(2 pi t / 30) rad.
    pub const fn paper_flow_study() -> Self {
        Self {
            offset_rad: 0.6,
            amplitude_rad: 0.15,
            period_s: 30.0,
            phase_rad: 0.0,
        }
    }

    /// The static-water companion study's reference: q* = 0.6 + 0.1 sin(2 pi t / 30) rad.
    pub const fn static_water_study() -> Self {
        Self {
            offset_rad: 0.6,
            amplitude_rad: 0.1,
            period_s: 30.0,
            phase_rad: 0.0,
        }
    }

    /// Fundamental angular frequency w0 = 2 pi / T [rad/s].
    pub fn angular_frequency_rad_s(&self) -> f64 {
        TAU / self.period_s
    }

    /// q*(t) [rad].
    pub fn value_rad(&self, time_s: f64) -> f64 {
        self.offset_rad
            + self.amplitude_rad
                * libm::sin(self.angular_frequency_rad_s() * time_s + self.phase_rad)
    }

    /// dq*/dt [rad/s], analytic so that the feedback signal differentiates only the measurement.
    pub fn rate_rad_s(&self, time_s: f64) -> f64 {
        let w = self.angular_frequency_rad_s();
        self.amplitude_rad * w * libm::cos(w * time_s + self.phase_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_follows_eq1_and_its_derivative_matches_a_central_difference() {
        let r = EnvelopeReference::paper_flow_study();
        assert!((r.value_rad(7.5) - 0.75).abs() < 1e-12); // quarter period: sin = 1
        let h = 1e-5;
        for &t in &[0.0, 3.3, 11.0, 29.9] {
            let fd = (r.value_rad(t + h) - r.value_rad(t - h)) / (2.0 * h);
            assert!((fd - r.rate_rad_s(t)).abs() < 1e-9);
        }
    }

    #[test]
    fn non_positive_period_is_rejected_by_name() {
        let e = EnvelopeReference::new(0.6, 0.1, 0.0, 0.0).unwrap_err();
        assert!(e.to_string().contains("reference.period_s"));
    }
}
