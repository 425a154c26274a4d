//! LC(s) evaluated from its degree-m Padé factors: the accurate reference for every realisation.
//!
//! Dividing eq. 8 by d_p gives LC(s) = -mu b / g(s) with g(s) = alpha s + 1 - beta P(s) and
//! P(s) = sum_i alpha_i Pade_m(i s T) (eq. 7). Evaluated this way, LC costs p degree-m Horner
//! evaluations and keeps ~1e-13 relative accuracy, whereas the expanded degree-21 polynomials
//! would span 21 decades of coefficients.

use super::params::LrlesParams;
use crate::pade::pade_delay;
use num_complex::Complex64;

/// Learning-filter evaluator bound to one parameter set and its Padé coefficients.
#[derive(Debug, Clone)]
pub struct LcResponse<'a> {
    params: &'a LrlesParams,
    coefficients: &'a [f64],
}

impl<'a> LcResponse<'a> {
    /// `coefficients` must be `pade_coefficients(params.pade_order)`.
    pub fn new(params: &'a LrlesParams, coefficients: &'a [f64]) -> Self {
        Self {
            params,
            coefficients,
        }
    }

    /// P(s) and dP/ds (eq. 7).
    pub fn memory(&self, s: Complex64) -> (Complex64, Complex64) {
        let t = self.params.period_s;
        let mut value = Complex64::new(0.0, 0.0);
        let mut slope = Complex64::new(0.0, 0.0);
        for (i, &a) in self.params.cycle_weights.iter().enumerate() {
            let delay = (i + 1) as f64 * t;
            let (r, dr) = pade_delay(self.coefficients, s * delay);
            value += r * a;
            slope += dr * (a * delay);
        }
        (value, slope)
    }

    /// g(s) = alpha s + 1 - beta P(s) and g'(s); the poles of LC are the zeros of g.
    pub fn denominator(&self, s: Complex64) -> (Complex64, Complex64) {
        let (p, dp) = self.memory(s);
        let alpha = self.params.filter_alpha_s;
        let beta = self.params.filter_beta;
        (
            s * alpha + 1.0 - p * beta,
            Complex64::new(alpha, 0.0) - dp * beta,
        )
    }

    /// q_pi'(s) / q_pi(s), from the factors: q_pi = d_p g with d_p = prod_i P_m(i s T), so the
    /// log-derivative is sum_i i T P_m'(i s T) / P_m(i s T) + g'(s) / g(s). This is the Newton
    /// correction of the full degree-p m polynomial without ever expanding it.
    pub fn q_pi_log_derivative(&self, s: Complex64) -> Complex64 {
        let t = self.params.period_s;
        let mut sum = Complex64::new(0.0, 0.0);
        for i in 1..=self.params.memory_cycles {
            let delay = i as f64 * t;
            let (v, dv) = crate::pade::pade_polynomial(self.coefficients, s * delay);
            sum += dv / v * delay;
        }
        let (g, dg) = self.denominator(s);
        sum + dg / g
    }

    /// LC(s) = -mu b / g(s) (eq. 8).
    pub fn transfer(&self, s: Complex64) -> Complex64 {
        let (g, _) = self.denominator(s);
        Complex64::new(-self.params.learning_gain * self.params.b(), 0.0) / g
    }

    /// LC(j w).
    pub fn at_frequency(&self, omega_rad_s: f64) -> Complex64 {
        self.transfer(Complex64::new(0.0, omega_rad_s))
    }
}
