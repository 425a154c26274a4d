//! RMSE = sqrt(1/(t2 - t1) int_{t1}^{t2} e(t)^2 dt) (eq. 10).

use super::AnalysisError;

/// Eq. 10 over [t1, t2] for a sampled error signal, by the trapezoidal rule on the samples
/// inside the window (the loop's samples are uniform, so this is the mean of e^2 up to the two
/// half-weighted end samples).
pub fn rmse_over_window(
    times_s: &[f64],
    errors: &[f64],
    t1_s: f64,
    t2_s: f64,
) -> Result<f64, AnalysisError> {
    if times_s.len() != errors.len() {
        return Err(AnalysisError::LengthMismatch {
            what: "RMSE",
            left: times_s.len(),
            right: errors.len(),
        });
    }
    let mut integral = 0.0;
    let mut span = 0.0;
    let mut previous: Option<(f64, f64)> = None;
    for (&t, &e) in times_s.iter().zip(errors) {
        if t < t1_s || t > t2_s {
            continue;
        }
        if !e.is_finite() {
            return Err(AnalysisError::NotFinite {
                what: "RMSE",
                value: e,
            });
        }
        if let Some((tp, ep)) = previous {
            let dt = t - tp;
            integral += 0.5 * dt * (ep * ep + e * e);
            span += dt;
        }
        previous = Some((t, e));
    }
    if span <= 0.0 {
        return Err(AnalysisError::Empty {
            what: "RMSE",
            detail: format!(" in the window [{t1_s}, {t2_s}] s"),
        });
    }
    Ok((integral / span).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rmse_of_a_sine_is_amplitude_over_root_two() {
        let t: Vec<f64> = (0..=30_000).map(|k| k as f64 * 1e-3).collect();
        let e: Vec<f64> = t
            .iter()
            .map(|t| 0.02 * (std::f64::consts::TAU * 1.2 * t).sin())
            .collect();
        // [10, 30] s holds 24 whole periods of 1.2 Hz.
        let r = rmse_over_window(&t, &e, 10.0, 30.0).unwrap();
        assert!((r - 0.02 / 2f64.sqrt()).abs() < 1e-8);
    }

    #[test]
    fn a_constant_error_has_its_own_rmse_and_an_empty_window_is_an_error() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.5).collect();
        let e = vec![-0.03; 100];
        assert!((rmse_over_window(&t, &e, 10.0, 30.0).unwrap() - 0.03).abs() < 1e-15);
        assert!(rmse_over_window(&t, &e, 60.0, 70.0).is_err());
    }
}
