//! Paired Wilcoxon signed-rank test, two-sided, with scipy.stats.wilcoxon's defaults
//! (zero_method = "wilcox": zero differences are dropped; no continuity correction;
//! method = "auto").
//!
//! Method, as scipy's "auto" chooses it (n counts all pairs, zeros included):
//! - n <= 50, no ties and no zeros: the exact null distribution of W+ (all 2^n sign patterns
//!   counted by dynamic programming over the integer ranks);
//! - n <= 13 with ties or zeros: the exact permutation distribution of W+ with the actual
//!   (averaged) ranks, by enumerating all 2^n sign flips;
//! - otherwise the normal approximation z = (W+ - n'(n'+1)/4) / sigma with the tie correction
//!   sigma^2 = (n'(n'+1)(2n'+1) - sum(t^3 - t)/2) / 24, n' the non-zero pairs.
//!
//! The statistic reported is min(W+, W-). Reference: Wilcoxon (1945); Hollander, Wolfe &
//! Chicken, *Nonparametric Statistical Methods* (3rd ed.), §3.1.

use super::AnalysisError;
use serde::Serialize;

/// Which null distribution gave the p-value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WilcoxonMethod {
    Exact,
    Permutation,
    NormalApproximation,
}

/// Result of the test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WilcoxonResult {
    /// min(W+, W-).
    pub statistic: f64,
    pub w_plus: f64,
    pub w_minus: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    pub method: WilcoxonMethod,
    /// Pairs, zeros included.
    pub n_pairs: usize,
    pub n_zero_differences: usize,
    pub has_ties: bool,
    /// Normal-approximation z (for the normal approximation only).
    pub z: Option<f64>,
}

/// Average ranks (1-based) of `values` and the sizes of tied groups.
fn average_ranks(values: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; values.len()];
    let mut groups = Vec::new();
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && values[order[j + 1]] == values[order[i]] {
            j += 1;
        }
        let rank = (i + j) as f64 / 2.0 + 1.0;
        for &k in &order[i..=j] {
            ranks[k] = rank;
        }
        groups.push(j - i + 1);
        i = j + 1;
    }
    (ranks, groups)
}

/// Standard normal upper tail.
fn normal_sf(z: f64) -> f64 {
    0.5 * libm::erfc(z / std::f64::consts::SQRT_2)
}

/// Number of sign patterns with W+ = w, for w = 0..n(n+1)/2 (ranks 1..n).
fn exact_counts(n: usize) -> Vec<f64> {
    let max = n * (n + 1) / 2;
    let mut counts = vec![0.0; max + 1];
    counts[0] = 1.0;
    for rank in 1..=n {
        for w in (rank..=max).rev() {
            counts[w] += counts[w - rank];
        }
    }
    counts
}

/// Two-sided paired test of x against y (differences d = x - y).
pub fn wilcoxon_signed_rank(x: &[f64], y: &[f64]) -> Result<WilcoxonResult, AnalysisError> {
    if x.len() != y.len() {
        return Err(AnalysisError::LengthMismatch {
            what: "Wilcoxon signed-rank test",
            left: x.len(),
            right: y.len(),
        });
    }
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    if let Some(&bad) = d.iter().find(|v| !v.is_finite()) {
        return Err(AnalysisError::NotFinite {
            what: "Wilcoxon signed-rank test",
            value: bad,
        });
    }
    let n_pairs = d.len();
    let nonzero: Vec<f64> = d.iter().copied().filter(|v| *v != 0.0).collect();
    let n_zero = n_pairs - nonzero.len();
    if nonzero.is_empty() {
        return Err(AnalysisError::Empty {
            what: "Wilcoxon signed-rank test",
            detail: " with a non-zero difference".to_owned(),
        });
    }
    let magnitudes: Vec<f64> = nonzero.iter().map(|v| v.abs()).collect();
    let (ranks, groups) = average_ranks(&magnitudes);
    let has_ties = groups.iter().any(|&g| g > 1);
    // Rank sums start from +0 (an empty float sum is -0.0, which would print as "-0").
    let rank_sum = |positive: bool| -> f64 {
        nonzero
            .iter()
            .zip(&ranks)
            .filter(|(v, _)| if positive { **v > 0.0 } else { **v < 0.0 })
            .fold(0.0, |acc, (_, r)| acc + r)
    };
    let (w_plus, w_minus) = (rank_sum(true), rank_sum(false));
    let n = nonzero.len();
    let (method, p_value, z) = if n_pairs <= 50 && !has_ties && n_zero == 0 {
        let counts = exact_counts(n);
        let total: f64 = counts.iter().sum();
        let w = w_plus.round() as usize;
        let cdf: f64 = counts[..=w].iter().sum::<f64>() / total;
        let sf: f64 = counts[w..].iter().sum::<f64>() / total;
        (WilcoxonMethod::Exact, (2.0 * cdf.min(sf)).min(1.0), None)
    } else if n_pairs <= 13 {
        // All 2^n' sign flips of the non-zero differences (flipping a zero changes nothing,
        // so the proportions equal those over all 2^n pairs).
        let patterns = 1usize << n;
        let tolerance = 1e-14 * w_plus.abs().max(1.0);
        let (mut less, mut greater) = (0usize, 0usize);
        for mask in 0..patterns {
            let w: f64 = ranks
                .iter()
                .enumerate()
                .filter(|(i, _)| mask >> i & 1 == 1)
                .map(|(_, r)| r)
                .sum();
            if w <= w_plus + tolerance {
                less += 1;
            }
            if w >= w_plus - tolerance {
                greater += 1;
            }
        }
        let p = 2.0 * (less.min(greater) as f64) / patterns as f64;
        (WilcoxonMethod::Permutation, p.min(1.0), None)
    } else {
        let nf = n as f64;
        let mean = nf * (nf + 1.0) / 4.0;
        let tie: f64 = groups.iter().map(|&t| (t * t * t - t) as f64).sum();
        let sigma = ((nf * (nf + 1.0) * (2.0 * nf + 1.0) - tie / 2.0) / 24.0).sqrt();
        let z = (w_plus - mean) / sigma;
        (
            WilcoxonMethod::NormalApproximation,
            (2.0 * normal_sf(z.abs())).min(1.0),
            Some(-z.abs()),
        )
    };
    Ok(WilcoxonResult {
        statistic: w_plus.min(w_minus),
        w_plus,
        w_minus,
        p_value,
        method,
        n_pairs,
        n_zero_differences: n_zero,
        has_ties,
        z,
    })
}
