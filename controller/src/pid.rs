//! The PID block in its two parameterisations (eq. 3-5).
//!
//! F-form (eq. 3): U = -kp F - ki int F, with F = de/dt + gamma e.
//! e-form (eq. 4): U = -Kp e - Ki int e - Kd de/dt.
//! They are the same law under Kp = kp gamma + ki, Ki = ki gamma, Kd = kp (eq. 5), because
//! int F = e + gamma int e (taking the integrator's start value as e(0)).
//!
//! The block evaluates the e-form on the error signals of [`crate::feedback`]: every PID,
//! including ones whose zeros are complex (no real F-form), runs through the same code, and the
//! F-form gains of PID-LRLES enter through eq. 5. The filtered derivative is the one F uses.

use crate::error::{ControllerError, check_range};
use crate::feedback::ErrorSignals;

/// F-form gains (kp, ki, gamma) of eq. 3.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct FFormGains {
    pub kp: f64,
    pub ki: f64,
    pub gamma: f64,
}

/// e-form gains (Kp, Ki, Kd) of eq. 4.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct EFormGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

impl FFormGains {
    /// Rejects negative or non-finite gains.
    pub fn new(kp: f64, ki: f64, gamma: f64) -> Result<Self, ControllerError> {
        check_range("kp", kp, kp >= 0.0, ">= 0 (eq. 3)")?;
        check_range("ki", ki, ki >= 0.0, ">= 0 (eq. 3)")?;
        check_range("gamma", gamma, gamma >= 0.0, ">= 0 (eq. 2)")?;
        Ok(Self { kp, ki, gamma })
    }

    /// Eq. 5: Kp = kp gamma + ki, Ki = ki gamma, Kd = kp.
    pub fn to_e_form(self) -> EFormGains {
        EFormGains {
            kp: self.kp * self.gamma + self.ki,
            ki: self.ki * self.gamma,
            kd: self.kp,
        }
    }
}

impl EFormGains {
    /// Rejects negative or non-finite gains.
    pub fn new(kp: f64, ki: f64, kd: f64) -> Result<Self, ControllerError> {
        check_range("Kp", kp, kp >= 0.0, ">= 0 (eq. 4)")?;
        check_range("Ki", ki, ki >= 0.0, ">= 0 (eq. 4)")?;
        check_range("Kd", kd, kd >= 0.0, ">= 0 (eq. 4)")?;
        Ok(Self { kp, ki, kd })
    }

    /// Eq. 5 inverted. kp = Kd, and gamma solves Kd gamma^2 - Kp gamma + Ki = 0, so there are
    /// two F-forms when Kp^2 > 4 Ki Kd (returned with the smaller gamma first), one when equal,
    /// and none when the PID's zeros are complex. With Kd = 0: kp = 0, ki = Kp, gamma = Ki/Kp.
    pub fn to_f_forms(self) -> Result<[FFormGains; 2], ControllerError> {
        let Self { kp, ki, kd } = self;
        if kd == 0.0 {
            if kp == 0.0 {
                return Err(ControllerError::NoRealFForm { kp, ki, kd });
            }
            let f = FFormGains {
                kp: 0.0,
                ki: kp,
                gamma: ki / kp,
            };
            return Ok([f, f]);
        }
        let disc = kp * kp - 4.0 * ki * kd;
        if disc < 0.0 {
            return Err(ControllerError::NoRealFForm { kp, ki, kd });
        }
        let root = libm::sqrt(disc);
        // Cancellation-free pair: the larger root directly, the smaller from the product Ki/Kd.
        let large = (kp + root) / (2.0 * kd);
        let small = if large > 0.0 { ki / (kd * large) } else { 0.0 };
        let form = |gamma: f64| FFormGains {
            kp: kd,
            ki: if gamma > 0.0 {
                ki / gamma
            } else {
                kp - kd * gamma
            },
            gamma,
        };
        Ok([form(small), form(large)])
    }
}

/// The PID block: e-form law with a rectangular integrator of e.
#[derive(Debug, Clone)]
pub struct PidBlock {
    gains: EFormGains,
    dt_s: f64,
    integral: f64,
}

impl PidBlock {
    /// A PID block stepped every `dt_s`.
    pub fn new(gains: EFormGains, dt_s: f64) -> Result<Self, ControllerError> {
        check_range("dt_s", dt_s, dt_s > 0.0, "> 0 s")?;
        Ok(Self {
            gains,
            dt_s,
            integral: 0.0,
        })
    }

    /// The gains in e-form.
    pub fn gains(&self) -> EFormGains {
        self.gains
    }

    /// Current value of int e [rad s].
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// Sets int e, e.g. for a bumpless switch from open-loop warm-up.
    pub fn set_integral(&mut self, integral: f64) {
        self.integral = integral;
    }

    /// Output with the integrator advanced by this tick's error (not committed).
    pub fn output_advanced(&self, s: &ErrorSignals) -> f64 {
        self.output_with(s, self.integral + self.dt_s * s.error_rad)
    }

    /// Output with the integrator held.
    pub fn output_held(&self, s: &ErrorSignals) -> f64 {
        self.output_with(s, self.integral)
    }

    fn output_with(&self, s: &ErrorSignals, integral: f64) -> f64 {
        -(self.gains.kp * s.error_rad
            + self.gains.ki * integral
            + self.gains.kd * s.error_rate_rad_s)
    }

    /// Commits the integrator advance of this tick.
    pub fn advance(&mut self, s: &ErrorSignals) {
        self.integral += self.dt_s * s.error_rad;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gain_mapping_round_trips_for_the_paper_gains() {
        // PID-LRLES's F-form (Table 2) -> e-form -> back: the smaller-gamma root is the original.
        let f = FFormGains::new(0.01, 0.3, 4.0).unwrap();
        let e = f.to_e_form();
        assert!((e.kp - 0.34).abs() < 1e-15 && (e.ki - 1.2).abs() < 1e-15 && e.kd == 0.01);
        let back = e.to_f_forms().unwrap();
        assert!((back[0].gamma - 4.0).abs() < 1e-12 && (back[0].ki - 0.3).abs() < 1e-12);
        assert!((back[1].gamma - 30.0).abs() < 1e-12);
        // PID's e-form (Table 2) -> both F-forms -> e-form again.
        let pid = EFormGains::new(3.0, 0.28, 0.15).unwrap();
        for form in pid.to_f_forms().unwrap() {
            let again = form.to_e_form();
            assert!((again.kp - 3.0).abs() < 1e-12);
            assert!((again.ki - 0.28).abs() < 1e-12);
            assert!((again.kd - 0.15).abs() < 1e-15);
        }
    }

    #[test]
    fn complex_zero_pid_has_no_real_f_form() {
        let e = EFormGains::new(1.0, 1.0, 1.0)
            .unwrap()
            .to_f_forms()
            .unwrap_err();
        assert!(matches!(e, ControllerError::NoRealFForm { .. }));
    }

    #[test]
    fn negative_gain_is_rejected_by_name() {
        let e = EFormGains::new(3.0, -0.1, 0.15).unwrap_err();
        assert!(e.to_string().contains("`Ki`"));
    }
}
