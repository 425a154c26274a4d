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

/// The q-th quantile (0..1) of sorted data by linear interpolation between closest ranks
/// (numpy.percentile's default, Hyndman-Fan type 7).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Summary of a sample.
pub fn summarize(values: &[f64]) -> Result<Summary, AnalysisError> {
    if values.is_empty() {
        return Err(AnalysisError::Empty {
            what: "summary",
            detail: String::new(),
        });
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
    Ok(Summary {
        n,
        mean,
        std,
        iqr: quantile_sorted(&sorted, 0.75) - quantile_sorted(&sorted, 0.25),
        median: quantile_sorted(&sorted, 0.5),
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
}
