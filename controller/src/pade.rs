//! [m, m] Padé approximants of a pure delay e^{-x} (eq. 6).
//!
//! P_m(x) = sum_k C(m,k) (2m-k)! / (2m)! x^k and e^{-x} ~ P_m(-x) / P_m(x). The coefficients are
//! built by the ratio c_{k+1} / c_k = (m - k) / ((k + 1)(2m - k)), which never forms a factorial.
//! Products of these degree-m factors are evaluated directly, never expanded into one
//! high-degree polynomial (whose coefficients span ~T^(p m) and lose all precision).

use alloc::vec::Vec;
use num_complex::Complex64;

/// Ascending coefficients c_0..c_m of P_m (c_0 = 1).
pub fn pade_coefficients(m: usize) -> Vec<f64> {
    let mut c = Vec::with_capacity(m + 1);
    c.push(1.0);
    for k in 0..m {
        let next = c[k] * (m - k) as f64 / ((k + 1) as f64 * (2 * m - k) as f64);
        c.push(next);
    }
    c
}

/// P_m(x) and dP_m/dx at a complex point, by Horner.
pub fn pade_polynomial(coefficients: &[f64], x: Complex64) -> (Complex64, Complex64) {
    let mut value = Complex64::new(0.0, 0.0);
    let mut slope = Complex64::new(0.0, 0.0);
    for &c in coefficients.iter().rev() {
        slope = slope * x + value;
        value = value * x + c;
    }
    (value, slope)
}

/// The approximant R(x) = P_m(-x) / P_m(x) of e^{-x} and its derivative dR/dx.
pub fn pade_delay(coefficients: &[f64], x: Complex64) -> (Complex64, Complex64) {
    let (den, dden) = pade_polynomial(coefficients, x);
    let (num, dnum_at_minus) = pade_polynomial(coefficients, -x);
    let ratio = num / den;
    // d/dx [P(-x)/P(x)] = (-P'(-x) P(x) - P(-x) P'(x)) / P(x)^2
    let slope = (-dnum_at_minus - ratio * dden) / den;
    (ratio, slope)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_match_the_closed_form_for_m7() {
        // Exact rationals from eq. 6 (also python-control's pade).
        let exact = [
            1.0,
            1.0 / 2.0,
            3.0 / 26.0,
            5.0 / 312.0,
            5.0 / 3432.0,
            1.0 / 11440.0,
            1.0 / 308880.0,
            1.0 / 17297280.0,
        ];
        for (c, e) in pade_coefficients(7).iter().zip(exact) {
            assert!(((c - e) / e).abs() < 1e-15);
        }
    }

    #[test]
    fn m1_is_the_bilinear_delay_approximation() {
        for &x in &[0.1, 1.0, 3.0] {
            let (r, _) = pade_delay(&pade_coefficients(1), Complex64::new(x, 0.0));
            let bilinear = (1.0 - x / 2.0) / (1.0 + x / 2.0);
            assert!((r.re - bilinear).abs() < 1e-15 && r.im.abs() < 1e-15);
        }
    }

    #[test]
    fn approximant_is_all_pass_and_its_phase_follows_the_delay_for_small_x() {
        for m in [1usize, 3, 7, 15] {
            let c = pade_coefficients(m);
            for i in 0..200 {
                let w = 1e-3 * 1.07f64.powi(i);
                let (r, _) = pade_delay(&c, Complex64::new(0.0, w));
                assert!((r.norm() - 1.0).abs() < 1e-13, "m = {m}, w = {w}");
                if w < 0.2 * m as f64 {
                    // phase error of a [m,m] approximant grows like x^(2m+1)
                    let err = (r * Complex64::new(0.0, w).exp()).arg();
                    assert!(err.abs() < 1e-3, "m = {m}, w = {w}, err = {err}");
                }
            }
        }
    }

    #[test]
    fn analytic_derivative_matches_a_central_difference() {
        let c = pade_coefficients(7);
        let x = Complex64::new(0.3, 2.0);
        let h = 1e-6;
        let (_, d) = pade_delay(&c, x);
        let fd = (pade_delay(&c, x + h).0 - pade_delay(&c, x - h).0) / (2.0 * h);
        assert!((d - fd).norm() < 1e-8);
    }
}
