//! Poles and residues of LC(s): the design step that turns (p, m, alpha_i, alpha, beta, mu, T)
//! into the modal table that [`super::ModalLc`] steps.
//!
//! 1. Expand q_pi (eq. 8) in sigma = s T, then substitute sigma = rho z with rho the geometric
//!    mean root magnitude so that the monic coefficients are O(1) (unscaled, they span ~1e-17..1).
//! 2. Initial roots from the companion matrix's eigenvalues (faer's non-symmetric EVD).
//! 3. Aberth-Ehrlich simultaneous iteration on q_pi, with the Newton correction q_pi/q_pi'
//!    evaluated from the Padé factors (accurate where the expanded polynomial is not); the
//!    mutual repulsion term keeps every estimate on its own root, so no two collapse onto one.
//! 4. Residues without q_pi': since q_pi = d_p g and g(p_i) = 0, q_pi'(p_i) = d_p(p_i) g'(p_i),
//!    hence r_i = -mu b d_p(p_i) / q_pi'(p_i) = -mu b / g'(p_i).
//! 5. Check the partial-fraction sum against the factor form of LC at test frequencies.

use super::modal::{LcMode, ModalLc};
use super::params::LrlesParams;
use super::response::LcResponse;
use crate::error::ControllerError;
use crate::pade::pade_coefficients;
use num_complex::Complex64;

/// A designed learning filter: its continuous poles and modes, ready to discretise.
#[derive(Debug, Clone)]
pub struct LrlesDesign {
    /// The validated parameters.
    pub params: LrlesParams,
    /// Padé coefficients of P_m.
    pub pade_coefficients: Vec<f64>,
    /// All poles of LC(s) (roots of q_pi), conjugates included.
    pub poles: Vec<Complex64>,
    /// One mode per real pole or conjugate pair.
    pub modes: Vec<LcMode>,
    /// LC(inf).
    pub feedthrough: f64,
}

impl LrlesDesign {
    /// Designs LC(s) for `params`, rejecting invalid parameters and unstable filters.
    pub fn new(params: &LrlesParams) -> Result<Self, ControllerError> {
        params.validate()?;
        // g(0) = 1 - beta P(0) = 1 - beta: with beta = 1 the origin is a root of q_pi (a pure
        // integrator), on the boundary of the closed right half-plane that eq. 8 excludes.
        if params.filter_beta >= 1.0 {
            return Err(ControllerError::UnstableLearningFilter { max_real_root: 0.0 });
        }
        let coefficients = pade_coefficients(params.pade_order);
        let degree = params.lc_states();
        let sigma_poly = q_pi_in_sigma(params, &coefficients);
        let initial = scaled_companion_roots(&sigma_poly, degree)?;
        let response = LcResponse::new(params, &coefficients);
        let initial: Vec<Complex64> = initial
            .into_iter()
            .map(|sigma| sigma / params.period_s)
            .collect();
        let mut poles = aberth(&response, initial, degree)?;
        check_distinct(&poles, degree)?;
        let max_real_root = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        if max_real_root >= 0.0 {
            return Err(ControllerError::UnstableLearningFilter { max_real_root });
        }
        let gain = -params.learning_gain * params.b();
        let mut modes = Vec::new();
        let mut real_count = 0usize;
        let mut pair_count = 0usize;
        for p in &mut poles {
            // Imaginary parts below this are round-off of a real root.
            if p.im.abs() <= 1e-10 * p.norm() {
                p.im = 0.0;
            }
        }
        for p in &poles {
            if p.im < 0.0 {
                continue;
            }
            let (_, dg) = response.denominator(*p);
            let mut residue = Complex64::new(gain, 0.0) / dg;
            if p.im == 0.0 {
                residue.im = 0.0;
                real_count += 1;
            } else {
                pair_count += 1;
            }
            modes.push(LcMode::new(*p, residue));
        }
        if real_count + 2 * pair_count != degree {
            return Err(ControllerError::RootsUnresolved {
                degree,
                detail: "complex roots did not come in conjugate pairs",
            });
        }
        let design = Self {
            params: params.clone(),
            pade_coefficients: coefficients,
            poles,
            modes,
            feedthrough: params.feedthrough(),
        };
        design.check_partial_fractions()?;
        Ok(design)
    }

    /// Largest real part of the roots of q_pi [rad/s].
    pub fn max_real_root(&self) -> f64 {
        self.poles
            .iter()
            .map(|p| p.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The factor-form evaluator of LC(s) for these parameters.
    pub fn response(&self) -> LcResponse<'_> {
        LcResponse::new(&self.params, &self.pade_coefficients)
    }

    /// LC(s) from the partial fractions: D + sum r/(s - p) (+ conjugates).
    pub fn modal_transfer(&self, s: Complex64) -> Complex64 {
        let mut h = Complex64::new(self.feedthrough, 0.0);
        for m in &self.modes {
            let p: Complex64 = m.pole.into();
            let r: Complex64 = m.residue.into();
            h += r / (s - p);
            if p.im != 0.0 {
                h += r.conj() / (s - p.conj());
            }
        }
        h
    }

    /// Discretises the modes at `dt_s` (Tustin per mode).
    pub fn realise(&self, dt_s: f64) -> Result<ModalLc, ControllerError> {
        ModalLc::new(&self.modes, self.feedthrough, dt_s)
    }

    fn check_partial_fractions(&self) -> Result<(), ControllerError> {
        let response = self.response();
        let mut worst: f64 = 0.0;
        for k in 0..=60 {
            let w = 1e-4 * 10f64.powf(k as f64 / 10.0);
            let s = Complex64::new(0.0, w);
            let exact = response.transfer(s);
            worst = worst.max((self.modal_transfer(s) - exact).norm() / exact.norm());
        }
        if worst > 1e-7 {
            return Err(ControllerError::RootsUnresolved {
                degree: self.poles.len(),
                detail: "partial fractions do not reproduce LC(jw)",
            });
        }
        Ok(())
    }
}

/// Ascending real coefficients of q_pi(sigma / T) for sigma = s T.
fn q_pi_in_sigma(params: &LrlesParams, coefficients: &[f64]) -> Vec<f64> {
    let p = params.memory_cycles;
    // a_i(sigma) = P_m(i sigma), n_i(sigma) = P_m(-i sigma).
    let scaled = |i: usize, sign: f64| -> Vec<f64> {
        let mut factor = 1.0;
        coefficients
            .iter()
            .map(|&c| {
                let v = c * factor;
                factor *= sign * i as f64;
                v
            })
            .collect()
    };
    let dens: Vec<Vec<f64>> = (1..=p).map(|i| scaled(i, 1.0)).collect();
    let nums: Vec<Vec<f64>> = (1..=p).map(|i| scaled(i, -1.0)).collect();
    let mut d_p = vec![1.0];
    for d in &dens {
        d_p = poly_mul(&d_p, d);
    }
    let mut n_p = vec![0.0];
    for (i, (num, weight)) in nums.iter().zip(&params.cycle_weights).enumerate() {
        let mut term = num.iter().map(|c| c * weight).collect::<Vec<_>>();
        for (j, d) in dens.iter().enumerate() {
            if j != i {
                term = poly_mul(&term, d);
            }
        }
        n_p = poly_add(&n_p, &term);
    }
    // (alpha s + 1) d_p - beta n_p with alpha s = (alpha / T) sigma.
    let shifted: Vec<f64> = core::iter::once(0.0)
        .chain(
            d_p.iter()
                .map(|c| c * params.filter_alpha_s / params.period_s),
        )
        .collect();
    let q = poly_add(
        &poly_add(&d_p, &shifted),
        &n_p.iter()
            .map(|c| -params.filter_beta * c)
            .collect::<Vec<_>>(),
    );
    let degree = params.lc_states();
    q[..=degree].to_vec()
}

fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn poly_add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len().max(b.len())];
    for (i, x) in a.iter().enumerate() {
        out[i] += x;
    }
    for (i, y) in b.iter().enumerate() {
        out[i] += y;
    }
    out
}

/// Roots of an ascending polynomial via the companion matrix of its rho-scaled monic form.
fn scaled_companion_roots(
    coefficients: &[f64],
    degree: usize,
) -> Result<Vec<Complex64>, ControllerError> {
    let lead = coefficients[degree];
    let c0 = coefficients[0];
    if lead == 0.0 || c0 == 0.0 || !lead.is_finite() {
        return Err(ControllerError::RootsUnresolved {
            degree,
            detail: "degenerate leading or constant coefficient of q_pi",
        });
    }
    let rho = (c0 / lead).abs().powf(1.0 / degree as f64);
    // monic in z: z^n + sum_k (c_k rho^k / (c_n rho^n)) z^k
    let monic: Vec<f64> = (0..degree)
        .map(|k| coefficients[k] / lead * rho.powi(k as i32 - degree as i32))
        .collect();
    let companion = faer::Mat::<f64>::from_fn(degree, degree, |i, j| {
        if i == 0 {
            -monic[degree - 1 - j]
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    let eig = companion
        .eigenvalues()
        .map_err(|_| ControllerError::RootsUnresolved {
            degree,
            detail: "eigenvalue iteration of the companion matrix did not converge",
        })?;
    Ok(eig
        .into_iter()
        .map(|z| Complex64::new(z.re, z.im) * rho)
        .collect())
}

/// Aberth-Ehrlich iteration: z_k -= N_k / (1 - N_k sum_{j != k} 1/(z_k - z_j)), N = q/q'.
fn aberth(
    response: &LcResponse<'_>,
    mut roots: Vec<Complex64>,
    degree: usize,
) -> Result<Vec<Complex64>, ControllerError> {
    let n = roots.len();
    let mut best = f64::INFINITY;
    let mut since_best = 0usize;
    for _ in 0..500 {
        let mut largest: f64 = 0.0;
        for k in 0..n {
            let z = roots[k];
            let newton = Complex64::new(1.0, 0.0) / response.q_pi_log_derivative(z);
            let repulsion: Complex64 = (0..n)
                .filter(|&j| j != k)
                .map(|j| Complex64::new(1.0, 0.0) / (z - roots[j]))
                .sum();
            let mut step = newton / (Complex64::new(1.0, 0.0) - newton * repulsion);
            if !step.re.is_finite() || !step.im.is_finite() {
                // q_pi'/q_pi overflowed: z is a root to working precision.
                step = Complex64::new(0.0, 0.0);
            }
            roots[k] = z - step;
            largest = largest.max(step.norm() / roots[k].norm().max(f64::MIN_POSITIVE));
        }
        // Done at machine precision, or once the corrections have stalled at the round-off
        // floor of the factor evaluation for 10 iterations (~1e-11 relative for p = 3, m = 15,
        // ~1e-8 for m = 21); the partial-fraction check afterwards judges the result.
        if largest < 0.5 * best {
            best = largest;
            since_best = 0;
        } else {
            since_best += 1;
        }
        let stalled = best <= 1e-6 && since_best >= 10;
        if largest <= 1e-14 || stalled {
            return roots
                .iter()
                .all(|z| z.re.is_finite() && z.im.is_finite())
                .then_some(roots)
                .ok_or(ControllerError::RootsUnresolved {
                    degree,
                    detail: "Aberth iteration produced a non-finite root",
                });
        }
    }
    Err(ControllerError::RootsUnresolved {
        degree,
        detail: "Aberth iteration did not converge",
    })
}

fn check_distinct(poles: &[Complex64], degree: usize) -> Result<(), ControllerError> {
    for i in 0..poles.len() {
        for j in i + 1..poles.len() {
            let scale = poles[i].norm().max(poles[j].norm());
            if (poles[i] - poles[j]).norm() <= 1e-8 * scale {
                return Err(ControllerError::RootsUnresolved {
                    degree,
                    detail: "two poles coincide (repeated root or two estimates polished onto one root)",
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_design_has_the_published_slowest_pole_and_21_states() {
        let d = LrlesDesign::new(&LrlesParams::paper(30.0)).unwrap();
        assert_eq!(d.poles.len(), 21);
        // mpmath, 60 digits (docs/controller.md §5)
        assert!((d.max_real_root() + 1.5215791001195066e-4).abs() < 1e-15);
        assert_eq!(d.modes.len(), 12); // 3 real + 9 pairs
    }

    #[test]
    fn beta_one_puts_a_root_of_q_pi_at_the_origin_and_is_rejected() {
        let params = LrlesParams {
            filter_beta: 1.0,
            ..LrlesParams::paper(30.0)
        };
        let e = LrlesDesign::new(&params).unwrap_err();
        assert!(matches!(e, ControllerError::UnstableLearningFilter { .. }));
        assert!(e.to_string().contains("unstable"), "{e}");
    }

    #[test]
    fn larger_and_filtered_designs_resolve_all_their_poles() {
        let paper = LrlesParams::paper(30.0);
        let cases = [
            (
                LrlesParams {
                    pade_order: 15,
                    ..paper.clone()
                },
                45,
            ),
            (
                LrlesParams {
                    memory_cycles: 1,
                    cycle_weights: vec![1.0],
                    ..paper.clone()
                },
                7,
            ),
            (
                LrlesParams {
                    filter_alpha_s: 0.05,
                    ..paper.clone()
                },
                22,
            ),
            (
                LrlesParams {
                    pade_order: 8,
                    filter_alpha_s: 0.05,
                    ..paper.clone()
                },
                25,
            ),
            (
                LrlesParams {
                    pade_order: 21,
                    ..paper
                },
                63,
            ),
        ];
        for (params, states) in cases {
            let d = LrlesDesign::new(&params).unwrap();
            assert_eq!(d.poles.len(), states);
            // Every pole is a root of g: |g(p)| tiny against |g'(p) p|.
            let r = d.response();
            for p in &d.poles {
                let (g, dg) = r.denominator(*p);
                assert!(
                    g.norm() <= 1e-7 * (dg * p).norm(),
                    "m = {}: {p}",
                    params.pade_order
                );
            }
        }
    }
}
