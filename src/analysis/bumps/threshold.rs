//! The detection threshold, with the noise floor's own sampling error.
//!
//! Under the null each band bin is Y_k = S_k / (S g_k) ~ chi2(nu_k) / nu_k ([`super::null`]),
//! and the floor is estimated as S^ = S Q(U) / Q(1/2): the median of the M values S_j / g_j
//! over the chi-square median, Q the chi2(nu) quantile and U the CDF value the median lands
//! on. A known floor would give the threshold Q_nu(1 - alpha/M) / nu; with 11 bins of nu = 4
//! (30 s records) the median's spread (30 %) lifts that rule's rate 2.5-fold at alpha = 0.01
//! (simulated). So the threshold integrates over the floor's law: in the tail the candidate
//! bin lies above the median, which is then the r = (M + 1)/2-th smallest of the other M - 1
//! bins, whose CDF value is Beta(r, M - r) for independent bins (order statistics of
//! uniforms; David & Nagaraja 2003, eq. 2.2.2). The per-bin exceedance is
//!
//!   P_k(q) = E_U[ P(chi2(nu_k) > nu_k q Q(U) / Q(1/2)) ],  U ~ Beta(r, M - r),
//!
//! and bin k is above the floor when S_k > S^ g_k q_k with M P_k(q_k) = alpha (Bonferroni).
//! Adjacent Hann bins are correlated (4/9): in the tail the candidate's neighbours stand above
//! the median with it more often than independence allows, and the rule is conservative: its
//! family-wise rate measured 0.7-0.8 alpha in white noise for nu from 4 to 55 (11 bins), and
//! 0.5-0.95 alpha through the harmonic fit (30 s and 300 s records, alpha 0.05 and 0.01).

use statrs::distribution::{ChiSquared, Continuous, ContinuousCDF};
use statrs::function::gamma::ln_gamma;

use super::BumpsError;

/// Simpson intervals over U in (0, 1): the Beta law of an 11-bin median has a sd of 0.14,
/// 56 intervals per sd.
const INTERVALS: usize = 400;

/// The x with P(chi2(nu) > x) = tail: statrs' inverse CDF, polished by Newton's method on the
/// survival function inside a bracket (its Gamma inverse stops after a few steps).
pub fn chi_square_upper_quantile(nu: f64, tail: f64) -> Result<f64, BumpsError> {
    let bad = |what, value| BumpsError::InvalidParameter {
        what,
        expected: "degrees of freedom > 0 and a tail probability in (0, 1)",
        value,
    };
    if tail.is_nan() || tail <= 0.0 || tail >= 1.0 {
        return Err(bad("chi-square tail probability", tail));
    }
    let dist = ChiSquared::new(nu).map_err(|_| bad("chi-square degrees of freedom", nu))?;
    let (mut lo, mut hi) = (0.0, nu.max(1.0));
    while dist.sf(hi) > tail {
        lo = hi;
        hi *= 2.0;
        if !hi.is_finite() {
            return Err(bad("chi-square tail probability", tail));
        }
    }
    let start = dist.inverse_cdf(1.0 - tail);
    let mut x = if start > lo && start < hi {
        start
    } else {
        0.5 * (lo + hi)
    };
    for _ in 0..200 {
        let f = dist.sf(x) - tail;
        if f > 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let pdf = dist.pdf(x);
        let newton = x + f / pdf;
        let next = if pdf > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 1e-14 * x.max(1e-300) || hi - lo <= 1e-15 * hi {
            return Ok(next);
        }
        x = next;
    }
    Ok(x)
}

/// The floor's law: the median of `bins` values of chi2(nu)/nu, relative to its own median.
#[derive(Debug, Clone, PartialEq)]
pub struct FloorLaw {
    bins: usize,
    /// (Simpson weight times the Beta density, Q(u) / Q(1/2)) at the interior nodes.
    nodes: Vec<(f64, f64)>,
}

impl FloorLaw {
    /// The law of the median of `bins` (>= 3) bins of `nu` degrees of freedom.
    pub fn new(nu: f64, bins: usize) -> Result<Self, BumpsError> {
        if bins < 3 {
            return Err(BumpsError::TooShort {
                what: "frequency bins for a median noise floor",
                have: bins,
                need: 3,
            });
        }
        let median = chi_square_upper_quantile(nu, 0.5)?;
        let r = (bins as f64 + 1.0) / 2.0;
        let s = bins as f64 - r;
        let ln_beta = ln_gamma(r) + ln_gamma(s) - ln_gamma(r + s);
        let h = 1.0 / INTERVALS as f64;
        let mut nodes = Vec::with_capacity(INTERVALS - 1);
        // The end nodes carry nothing: the density vanishes at 0 (r >= 2) and P(chi2 > inf)
        // at 1.
        for i in 1..INTERVALS {
            let u = i as f64 * h;
            let simpson = if i % 2 == 1 { 4.0 } else { 2.0 } * h / 3.0;
            let density = ((r - 1.0) * u.ln() + (s - 1.0) * (1.0 - u).ln() - ln_beta).exp();
            let y = chi_square_upper_quantile(nu, 1.0 - u)? / median;
            nodes.push((simpson * density, y));
        }
        Ok(FloorLaw { bins, nodes })
    }

    /// M P_k(q) for a bin of `nu` degrees of freedom: the Bonferroni-adjusted probability
    /// that the bin exceeds q times the estimated floor under the null.
    pub fn adjusted_exceedance(&self, nu: f64, q: f64) -> f64 {
        let Ok(dist) = ChiSquared::new(nu) else {
            return 1.0;
        };
        let p: f64 = self
            .nodes
            .iter()
            .map(|(w, y)| w * dist.sf(nu * q * y))
            .sum();
        (self.bins as f64 * p).clamp(0.0, 1.0)
    }

    /// The q with M P_k(q) = alpha (regula falsi, Illinois variant, on a bracket grown from
    /// the known-floor threshold).
    pub fn threshold(&self, nu: f64, alpha: f64) -> Result<f64, BumpsError> {
        let known = chi_square_upper_quantile(nu, alpha / self.bins as f64)? / nu;
        let f = |q: f64| self.adjusted_exceedance(nu, q) - alpha;
        let (mut lo, mut hi) = (known, known);
        let (mut flo, mut fhi) = (f(lo), f(hi));
        for _ in 0..60 {
            if flo >= 0.0 {
                break;
            }
            lo *= 0.5;
            flo = f(lo);
        }
        for _ in 0..60 {
            if fhi <= 0.0 {
                break;
            }
            hi *= 2.0;
            fhi = f(hi);
        }
        if flo < 0.0 || fhi > 0.0 {
            return Err(BumpsError::InvalidParameter {
                what: "false-alarm rate alpha for the floor-aware threshold",
                expected: "a rate the bins can reach",
                value: alpha,
            });
        }
        let mut side = 0;
        for _ in 0..100 {
            let q = (lo * fhi - hi * flo) / (fhi - flo);
            let fq = f(q);
            if fq.abs() <= 1e-9 * alpha || hi - lo <= 1e-12 * hi {
                return Ok(q);
            }
            if fq > 0.0 {
                (lo, flo) = (q, fq);
                if side == 1 {
                    fhi *= 0.5;
                }
                side = 1;
            } else {
                (hi, fhi) = (q, fq);
                if side == -1 {
                    flo *= 0.5;
                }
                side = -1;
            }
        }
        Ok(0.5 * (lo + hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chi_square_quantile_is_exact_where_it_has_a_closed_form() {
        // chi2(2) is exponential with mean 2: P(X > x) = exp(-x / 2).
        for tail in [0.5, 0.01 / 11.0, 1e-6] {
            let x = chi_square_upper_quantile(2.0, tail).unwrap();
            assert!((x + 2.0 * tail.ln()).abs() < 1e-9 * x, "{tail} {x}");
        }
        // chi2(1) is a squared normal: P(X > 3.841458820694124) = 0.05.
        let x = chi_square_upper_quantile(1.0, 0.05).unwrap();
        assert!((x - 3.841_458_820_694_124).abs() < 1e-9, "{x}");
        assert!(chi_square_upper_quantile(-1.0, 0.5).is_err());
        assert!(chi_square_upper_quantile(3.0, 1.0).is_err());
    }

    #[test]
    fn the_floor_aware_threshold_exceeds_the_known_floor_one_and_meets_alpha() {
        // Monte Carlo of the rule's per-bin exceedance for independent bins would need 1e6
        // draws; instead check the integral's limits and its consistency.
        let law = FloorLaw::new(3.9, 11).unwrap();
        let q = law.threshold(3.9, 0.01).unwrap();
        let known = chi_square_upper_quantile(3.9, 0.01 / 11.0).unwrap() / 3.9;
        assert!(q > known, "{q} {known}");
        assert!((law.adjusted_exceedance(3.9, q) - 0.01).abs() < 1e-9);
        // The weights integrate the Beta density to one.
        let mass: f64 = law.nodes.iter().map(|(w, _)| w).sum();
        assert!((mass - 1.0).abs() < 1e-6, "{mass}");
        // With many degrees of freedom the floor is nearly exact: q tends to the known one.
        let law = FloorLaw::new(2000.0, 11).unwrap();
        let q = law.threshold(2000.0, 0.01).unwrap();
        let known = chi_square_upper_quantile(2000.0, 0.01 / 11.0).unwrap() / 2000.0;
        assert!(q > known && q / known - 1.0 < 0.01, "{q} {known}");
        assert!(FloorLaw::new(4.0, 2).is_err());
    }
}
