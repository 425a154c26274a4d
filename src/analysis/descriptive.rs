//! Per-condition statistics of per-trial RMSE: mean, standard deviation, interquartile range.

use super::AnalysisError;
use serde::Serialize;

/// Mean, sample standard deviation (n - 1) and IQR (numpy's default linear percentile).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub std: f64,
    pub iqr: f64,
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

/// The q-th quantile (0..=1, clamped) of sorted data by linear interpolation between closest
/// ranks (numpy.percentile's default, Hyndman-Fan type 7); `None` for empty data. The one
/// quantile of the crate: the condition summaries and the report's figures both use it.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    let h = last as f64 * q.clamp(0.0, 1.0);
    let lo = (h.floor() as usize).min(last);
    let hi = (lo + 1).min(last);
    let (a, b) = (*sorted.get(lo)?, *sorted.get(hi)?);
    Some(a + (h - lo as f64) * (b - a))
}

/// Summary of a sample.
pub fn summarize(values: &[f64]) -> Result<Summary, AnalysisError> {
    let empty = || AnalysisError::Empty {
        what: "summary",
        detail: String::new(),
    };
    if values.is_empty() {
        return Err(empty());
    }
    if let Some(&bad) = values.iter().find(|v| !v.is_finite()) {
        return Err(AnalysisError::NotFinite {
            what: "summary",
            value: bad,
        });
    }
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n as f64;
    let std = if n > 1 {
        (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let quantile = |q| quantile_sorted(&sorted, q).ok_or_else(empty);
    Ok(Summary {
        n,
        mean,
        std,
        iqr: quantile(0.75)? - quantile(0.25)?,
        median: quantile(0.5)?,
        min: sorted[0],
        max: sorted[n - 1],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_numpy_std_ddof1_and_scipy_iqr() {
        // numpy.std(v, ddof=1) = 0.006938505396903365, scipy.stats.iqr(v) = 0.0085
        let v = [0.021, 0.025, 0.030, 0.025, 0.040, 0.033, 0.021];
        let s = summarize(&v).unwrap();
        assert!((s.std - 0.006938505396903365).abs() < 1e-15);
        assert!((s.iqr - 0.0085).abs() < 1e-15);
        assert!((s.mean - 0.195 / 7.0).abs() < 1e-15);
    }

    #[test]
    fn the_quantile_of_empty_data_is_none() {
        assert_eq!(quantile_sorted(&[], 0.5), None);
    }
}
