//! Quartiles and Tukey whiskers of a sorted sample, for the violins' inner boxes and the RMSE
//! box plot.

use crate::analysis::descriptive::quantile_sorted;

/// Quartiles and Tukey whiskers (most extreme samples within 1.5 IQR of the box).
#[derive(Debug, Clone, Copy)]
pub(super) struct BoxStats {
    pub(super) q1: f64,
    pub(super) median: f64,
    pub(super) q3: f64,
    pub(super) whisker_lo: f64,
    pub(super) whisker_hi: f64,
}

impl BoxStats {
    /// Of sorted, non-empty, finite data.
    pub(super) fn of_sorted(sorted: &[f64]) -> Option<Self> {
        let q1 = quantile_sorted(sorted, 0.25)?;
        let median = quantile_sorted(sorted, 0.5)?;
        let q3 = quantile_sorted(sorted, 0.75)?;
        let iqr = q3 - q1;
        let whisker_lo = sorted
            .iter()
            .copied()
            .find(|&v| v >= q1 - 1.5 * iqr)
            .unwrap_or(q1);
        let whisker_hi = sorted
            .iter()
            .rev()
            .copied()
            .find(|&v| v <= q3 + 1.5 * iqr)
            .unwrap_or(q3);
        Some(Self {
            q1,
            median,
            q3,
            whisker_lo,
            whisker_hi,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_statistics_follow_tukey() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 100.0];
        let b = BoxStats::of_sorted(&v).unwrap();
        assert_eq!((b.q1, b.median, b.q3), (3.0, 5.0, 7.0));
        assert_eq!((b.whisker_lo, b.whisker_hi), (1.0, 8.0));
        assert!(BoxStats::of_sorted(&[]).is_none());
    }
}
