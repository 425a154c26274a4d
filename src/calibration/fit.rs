//! The fit and its uncertainty.
//!
//! **Fit.** Nelder-Mead on the parameters' natural logarithms (a step is then a ratio, and the
//! bounds of [`super::parameters`] are a box), from the base scenario's values with an initial
//! step of a factor 1.5 per parameter; a point outside the box, or one whose trial fails (a body
//! solver that diverges under a moment far beyond the physical), costs +inf.
//!
//! **Uncertainty.** The cost is a mean of squared residuals, J = (1/N) sum r^2, so near its
//! minimum its Hessian in the log-parameters is H = (2/N) A^T A (A the residuals' Jacobian) and
//! the Gauss-Markov covariance is s^2 (A^T A)^-1 = (2 s^2 / N) H^-1 with s^2 = J_min. The
//! residuals are correlated in time, so N is the number of independent samples: the window's
//! length over twice the envelope residual's integral correlation time. H is measured by central
//! differences with steps of 10 % in each parameter (one-sided where a step's trial fails). A
//! parameter is reported as not
//! identifiable from the recording when its standard deviation exceeds a factor 2 (ln 2 in the
//! logarithm) or H is not positive definite along it.

use super::Calibration;
use super::nelder_mead;
use super::objective::{Cost, Target};
use super::parameters::{COUNT, PARAMETERS, within_bounds};
use serde::Serialize;

/// The fit's result.
#[derive(Debug, Clone, Serialize)]
pub struct Fit {
    pub values: [f64; COUNT],
    pub cost: Cost,
    pub evaluations: usize,
}

/// One parameter's uncertainty.
#[derive(Debug, Clone, Serialize)]
pub struct ParameterUncertainty {
    pub key: &'static str,
    pub value: f64,
    /// Standard deviation of ln(value): 0.1 is about 10 %.
    pub sigma_ln: f64,
    /// The 1-sigma range [value e^-sigma, value e^sigma].
    pub range: [f64; 2],
    pub identifiable: bool,
}

/// The uncertainty of a fit.
#[derive(Debug, Clone, Serialize)]
pub struct Uncertainty {
    pub parameters: Vec<ParameterUncertainty>,
    /// Independent samples the window holds (its length over twice the residual's
    /// correlation time).
    pub independent_samples: f64,
    /// The residual's integral correlation time [s].
    pub correlation_time_s: f64,
    /// Eigenvalues of the Hessian of the cost in the log-parameters.
    pub hessian_eigenvalues: Vec<f64>,
    /// Whether the fit sits at a minimum of the cost at the stencil's scale (every
    /// eigenvalue > 0). When it does not, the parameters along the non-positive directions
    /// are reported as not identifiable, and the others' ranges are conditional on them.
    pub at_minimum: bool,
}

impl ParameterUncertainty {
    /// "1 sigma A .. B" for a bounded parameter, or why there is no such range.
    #[must_use]
    pub fn describe(&self) -> String {
        if self.identifiable {
            format!("1 sigma {:.3e} .. {:.3e}", self.range[0], self.range[1])
        } else if self.sigma_ln.is_finite() {
            format!(
                "1 sigma {:.3e} .. {:.3e}: wider than a factor 2, not identifiable",
                self.range[0], self.range[1]
            )
        } else {
            "not identifiable: the cost does not curve upwards along it".to_owned()
        }
    }
}

/// The cost of `values` over `target`, or None where the scenario is refused or a trial fails.
fn cost_of(calibration: &Calibration, target: &Target, values: &[f64; COUNT]) -> Option<Cost> {
    if !within_bounds(values) {
        return None;
    }
    let sim = calibration.simulate(values).ok()?;
    target.cost(&sim).ok()
}

/// Fits the parameters over `target`'s window, starting from `start`.
///
/// # Errors
/// The start itself cannot be evaluated.
pub fn fit(
    calibration: &Calibration,
    target: &Target,
    start: [f64; COUNT],
    max_evaluations: usize,
    mut progress: impl FnMut(usize, f64),
) -> Result<Fit, String> {
    let first = calibration
        .simulate(&start)
        .and_then(|s| target.cost(&s))
        .map_err(|e| format!("the starting point cannot be evaluated: {e}"))?;
    let mut evaluations = 0;
    let (best, _) = nelder_mead::minimize(
        |x: [f64; COUNT]| {
            evaluations += 1;
            cost_of(calibration, target, &x.map(f64::exp)).map(|c| c.cost)
        },
        start.map(f64::ln),
        [1.5_f64.ln(); COUNT],
        max_evaluations,
        &mut progress,
    );
    let values = best.map(f64::exp);
    let (values, cost) = match cost_of(calibration, target, &values) {
        // exp(ln x) is not always x to the last digit, and a 60 s trial does not contract a
        // last-digit change (src/calibration/objective.rs): where the simplex found nothing
        // better than the start, the start itself is the fit
        Some(c) if c.cost < first.cost => (values, c),
        _ => (start, first),
    };
    Ok(Fit {
        values,
        cost,
        evaluations: evaluations + 1,
    })
}

/// The integral correlation time of `x` sampled every `dt_s`: the sum of its normalised
/// autocorrelation up to the first lag where it turns negative.
fn correlation_time_s(x: &[f64], dt_s: f64) -> f64 {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n.max(1) as f64;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
    if var <= 0.0 {
        return dt_s;
    }
    let mut tau = 0.5;
    // lags in steps of 10 samples (the sensor's period), enough to resolve a decay over seconds
    let step = 10;
    for lag in (step..n / 2).step_by(step) {
        let r = (0..n - lag)
            .map(|i| (x[i] - mean) * (x[i + lag] - mean))
            .sum::<f64>()
            / var;
        if r <= 0.0 {
            break;
        }
        tau += r * step as f64;
    }
    tau * dt_s
}

/// The fit's uncertainty (2 COUNT^2 + 1 evaluations of the cost). A stencil point whose trial
/// fails is replaced by the one-sided difference on the other side; a parameter whose
/// curvature cannot be measured on either side is reported as not identifiable.
///
/// # Errors
/// The best fit itself cannot be simulated again.
pub fn uncertainty(
    calibration: &Calibration,
    target: &Target,
    fit: &Fit,
) -> Result<Uncertainty, String> {
    let h = 0.1_f64;
    let ln0 = fit.values.map(f64::ln);
    // a stencil point whose trial fails (or leaves the bounds) gives None
    let eval = |dx: &[f64; COUNT]| -> Option<f64> {
        let mut x = ln0;
        for (xi, d) in x.iter_mut().zip(dx) {
            *xi += d;
        }
        cost_of(calibration, target, &x.map(f64::exp)).map(|c| c.cost)
    };
    let at = |pairs: &[(usize, f64)]| {
        let mut d = [0.0; COUNT];
        for &(i, v) in pairs {
            d[i] = v;
        }
        eval(&d)
    };
    let f0 = fit.cost.cost;
    let mut hess = [[0.0; COUNT]; COUNT];
    // parameters whose curvature could not be measured on either side
    let mut unmeasured = [false; COUNT];
    for i in 0..COUNT {
        hess[i][i] = match (at(&[(i, h)]), at(&[(i, -h)])) {
            (Some(fp), Some(fm)) => (fp - 2.0 * f0 + fm) / (h * h),
            // one side fails: the one-sided second difference on the other
            (Some(fp), None) => {
                at(&[(i, 2.0 * h)]).map_or(f64::NAN, |fpp| (fpp - 2.0 * fp + f0) / (h * h))
            }
            (None, Some(fm)) => {
                at(&[(i, -2.0 * h)]).map_or(f64::NAN, |fmm| (fmm - 2.0 * fm + f0) / (h * h))
            }
            (None, None) => f64::NAN,
        };
        if !hess[i][i].is_finite() {
            unmeasured[i] = true;
            hess[i][i] = 0.0;
        }
    }
    for i in 0..COUNT {
        for j in 0..i {
            if unmeasured[i] || unmeasured[j] {
                continue;
            }
            let corners = [
                at(&[(i, h), (j, h)]),
                at(&[(i, h), (j, -h)]),
                at(&[(i, -h), (j, h)]),
                at(&[(i, -h), (j, -h)]),
            ];
            // a failing corner drops this correlation (the diagonal still holds)
            if let [Some(a), Some(b), Some(c), Some(d)] = corners {
                let v = (a - b - c + d) / (4.0 * h * h);
                hess[i][j] = v;
                hess[j][i] = v;
            }
        }
    }
    // the residual's correlation time, from the best fit's first realisation (closed loop
    // where the objective fits it, else opened)
    let sim = calibration.simulate(&fit.values)?;
    let first = sim
        .closed_loop
        .first()
        .or_else(|| sim.open_loop.first())
        .ok_or("no realisation")?;
    let residual = target.residual(first)?;
    let dt = calibration.recording.dt_s();
    let tau = correlation_time_s(&residual, dt);
    let length = target.window_s[1] - target.window_s[0];
    let n_eff = (length / (2.0 * tau)).max(1.0);
    let m = faer::Mat::<f64>::from_fn(COUNT, COUNT, |i, j| hess[i][j]);
    let eigen = m
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|e| format!("the Hessian's eigen-decomposition failed: {e:?}"))?;
    let values_e: Vec<f64> = (0..COUNT).map(|k| eigen.S()[k]).collect();
    // covariance (2 J / N) H^-1 through the eigen-decomposition, discarding non-positive
    // directions (a parameter along one is not identifiable)
    let scale = 2.0 * f0 / n_eff;
    let u = eigen.U();
    let mut cov = [[0.0; COUNT]; COUNT];
    let mut flat = unmeasured;
    let largest = values_e.iter().copied().fold(0.0_f64, f64::max);
    for (k, &lambda) in values_e.iter().enumerate() {
        if lambda <= 1e-9 * largest {
            for (i, f) in flat.iter_mut().enumerate() {
                if u[(i, k)].abs() > 0.3 {
                    *f = true;
                }
            }
            continue;
        }
        for i in 0..COUNT {
            for j in 0..COUNT {
                cov[i][j] += scale * u[(i, k)] * u[(j, k)] / lambda;
            }
        }
    }
    let parameters = PARAMETERS
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let sigma = cov[i][i].max(0.0).sqrt();
            let v = fit.values[i];
            let sigma = if flat[i] { f64::INFINITY } else { sigma };
            ParameterUncertainty {
                key: p.key,
                value: v,
                sigma_ln: sigma,
                range: [v * (-sigma).exp(), v * sigma.exp()],
                identifiable: !flat[i] && sigma < std::f64::consts::LN_2,
            }
        })
        .collect();
    Ok(Uncertainty {
        parameters,
        independent_samples: n_eff,
        correlation_time_s: tau,
        at_minimum: values_e.iter().all(|&l| l > 0.0),
        hessian_eigenvalues: values_e,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_noise_is_uncorrelated_and_a_slow_sine_is_not() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let noise: Vec<f64> = (0..20_000).map(|_| rng.random_range(-1.0..1.0)).collect();
        // white noise: the first lag checked (10 ms) is already ~0: tau = half a sample
        assert!(correlation_time_s(&noise, 1e-3) < 0.002);
        // a 0.25 Hz sine: positive correlation for a quarter period, integral 1/(2 pi f)
        let sine: Vec<f64> = (0..60_000)
            .map(|i| (std::f64::consts::TAU * 0.25 * i as f64 * 1e-3).sin())
            .collect();
        let tau = correlation_time_s(&sine, 1e-3);
        let expected = 1.0 / (std::f64::consts::TAU * 0.25);
        assert!(
            (tau - expected).abs() < 0.05 * expected,
            "{tau} vs {expected}"
        );
    }
}
