//! Gaussian kernel density estimate with Silverman's rule-of-thumb bandwidth, for the violins
//! of the error-statistics figure.

use std::f64::consts::PI;

use crate::analysis::descriptive::quantile_sorted;

/// Why a density estimate could not be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KdeError {
    /// A bandwidth needs at least two samples.
    #[error("a kernel density estimate needs at least 2 samples, got {0}")]
    TooFewSamples(usize),
    /// NaN or infinite sample.
    #[error("sample {index} is not finite ({value})")]
    NotFinite { index: usize, value: f64 },
    /// All samples are equal: the density is a point mass, no bandwidth exists.
    #[error("all samples are equal ({0}): the spread is zero")]
    ZeroSpread(f64),
}

/// Silverman's rule of thumb (Silverman 1986, eq. 3.31) for a Gaussian kernel:
/// `h = 0.9 * min(s, IQR / 1.34) * n^(-1/5)`, with `s` the sample standard deviation (n - 1)
/// and IQR the interquartile range (linear interpolation). Where the IQR is zero but `s` is not
/// (heavily tied data), `s` alone is used. Errors for fewer than 2 samples, a non-finite sample
/// or zero spread.
pub fn silverman_bandwidth(samples: &[f64]) -> Result<f64, KdeError> {
    let n = samples.len();
    if n < 2 {
        return Err(KdeError::TooFewSamples(n));
    }
    if let Some((index, &value)) = samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(KdeError::NotFinite { index, value });
    }
    let mean = samples.iter().sum::<f64>() / n as f64;
    let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let std = var.sqrt();
    let mut sorted = samples.to_vec();
    sorted.sort_by(f64::total_cmp);
    let iqr = match (
        quantile_sorted(&sorted, 0.75),
        quantile_sorted(&sorted, 0.25),
    ) {
        (Some(q3), Some(q1)) => q3 - q1,
        _ => 0.0,
    };
    let spread = if iqr > 0.0 { std.min(iqr / 1.34) } else { std };
    if spread <= 0.0 {
        return Err(KdeError::ZeroSpread(mean));
    }
    Ok(0.9 * spread * (n as f64).powf(-0.2))
}

/// A Gaussian kernel density estimate `f(x) = 1/(n h) * sum_i phi((x - x_i) / h)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Kde {
    /// The samples, sorted ascending.
    sorted: Vec<f64>,
    /// Kernel bandwidth (standard deviation of the Gaussian kernel), in the samples' unit.
    bandwidth: f64,
}

/// Kernel contributions beyond this many bandwidths (< 1.6e-8 of the peak) are neglected.
const CUTOFF_BANDWIDTHS: f64 = 6.0;

impl Kde {
    /// Estimate with Silverman's bandwidth ([`silverman_bandwidth`]).
    pub fn silverman(samples: &[f64]) -> Result<Self, KdeError> {
        let bandwidth = silverman_bandwidth(samples)?;
        let mut sorted = samples.to_vec();
        sorted.sort_by(f64::total_cmp);
        Ok(Self { sorted, bandwidth })
    }

    /// The kernel bandwidth.
    pub fn bandwidth(&self) -> f64 {
        self.bandwidth
    }

    /// Smallest and largest sample.
    pub fn sample_range(&self) -> (f64, f64) {
        (
            self.sorted.first().copied().unwrap_or(0.0),
            self.sorted.last().copied().unwrap_or(0.0),
        )
    }

    /// The density at `x` (per unit of the samples).
    pub fn density(&self, x: f64) -> f64 {
        let h = self.bandwidth;
        let lo = self
            .sorted
            .partition_point(|&v| v < x - CUTOFF_BANDWIDTHS * h);
        let hi = self
            .sorted
            .partition_point(|&v| v <= x + CUTOFF_BANDWIDTHS * h);
        let sum: f64 = self
            .sorted
            .get(lo..hi)
            .unwrap_or(&[])
            .iter()
            .map(|v| {
                let z = (x - v) / h;
                (-0.5 * z * z).exp()
            })
            .sum();
        sum / (self.sorted.len() as f64 * h * (2.0 * PI).sqrt())
    }

    /// `points` (at least 2) equally spaced abscissae from `cut` bandwidths below the smallest
    /// sample to `cut` bandwidths above the largest, with the density at each.
    pub fn grid(&self, cut: f64, points: usize) -> Vec<(f64, f64)> {
        let (lo, hi) = self.sample_range();
        let (a, b) = (lo - cut * self.bandwidth, hi + cut * self.bandwidth);
        let points = points.max(2);
        (0..points)
            .map(|i| {
                let x = a + (b - a) * i as f64 / (points - 1) as f64;
                (x, self.density(x))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn silverman_bandwidth_of_a_known_sample() {
        // 1..=10: mean 5.5, s = sqrt(82.5/9) = 3.02765, IQR = 7.75 - 3.25 = 4.5,
        // min(s, 4.5/1.34 = 3.35821) = s, h = 0.9 * 3.02765 * 10^-0.2 = 1.719286.
        let x: Vec<f64> = (1..=10).map(f64::from).collect();
        let h = silverman_bandwidth(&x).unwrap();
        let expected = 0.9 * (82.5_f64 / 9.0).sqrt() * 10f64.powf(-0.2);
        assert!((h - expected).abs() < 1e-12, "{h} vs {expected}");
        assert!((h - 1.719_286).abs() < 1e-6);

        // heavy tails: IQR/1.34 < s picks the IQR branch
        let y = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 50.0, -50.0];
        let mut sorted = y.to_vec();
        sorted.sort_by(f64::total_cmp);
        let iqr = quantile_sorted(&sorted, 0.75).unwrap() - quantile_sorted(&sorted, 0.25).unwrap();
        let h = silverman_bandwidth(&y).unwrap();
        assert!((h - 0.9 * iqr / 1.34 * 10f64.powf(-0.2)).abs() < 1e-12);
    }

    #[test]
    fn density_integrates_to_one() {
        // a bimodal, deterministic sample
        let x: Vec<f64> = (0..400)
            .map(|i| {
                let u = (i as f64 + 0.5) / 400.0;
                if i % 3 == 0 {
                    0.02 * (u - 0.5)
                } else {
                    0.01 + 0.005 * (6.0 * u).sin()
                }
            })
            .collect();
        let kde = Kde::silverman(&x).unwrap();
        let grid = kde.grid(8.0, 4001);
        let integral: f64 = grid
            .windows(2)
            .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
            .sum();
        assert!((integral - 1.0).abs() < 1e-3, "integral {integral}");
        assert!(grid.iter().all(|&(_, d)| d >= 0.0 && d.is_finite()));
    }

    #[test]
    fn single_sample_density_is_the_kernel() {
        let kde = Kde {
            sorted: vec![1.0],
            bandwidth: 0.5,
        };
        let peak = 1.0 / (0.5 * (2.0 * PI).sqrt());
        assert!((kde.density(1.0) - peak).abs() < 1e-12);
        assert!((kde.density(1.5) - peak * (-0.5f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn bad_samples_are_errors() {
        assert_eq!(silverman_bandwidth(&[1.0]), Err(KdeError::TooFewSamples(1)));
        assert_eq!(silverman_bandwidth(&[]), Err(KdeError::TooFewSamples(0)));
        assert!(matches!(
            silverman_bandwidth(&[1.0, f64::NAN]),
            Err(KdeError::NotFinite { index: 1, .. })
        ));
        assert_eq!(
            silverman_bandwidth(&[2.0, 2.0, 2.0]),
            Err(KdeError::ZeroSpread(2.0))
        );
    }
}
