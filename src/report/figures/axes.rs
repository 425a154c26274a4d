//! Axes of both figures: padded value ranges, tick decimals, the category axis of the
//! error-statistics panels and the paper's flow-speed labels.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::prelude::*;

/// A flow speed in cm/s with three significant figures as in the paper (0, 5.10, 13.6, 22.7,
/// 32.6), from m/s.
pub fn format_flow_speed_cm_s(flow_speed_m_s: f64) -> String {
    let v = flow_speed_m_s * 100.0;
    if v.abs() < 5e-4 {
        return "0".to_string();
    }
    let decimals = (2.0 - v.abs().log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}

/// (min, max) of the values, widened by `pad` of the span on each side; a zero span becomes
/// a small interval around the value.
pub(super) fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 0.0 {
        let d = (lo.abs() * 0.1).max(1e-3);
        return (lo - d, hi + d);
    }
    (lo - pad * span, hi + pad * span)
}

/// Decimals for tick labels of an axis spanning `span`.
pub(super) fn tick_decimals(span: f64) -> usize {
    if span <= 0.0 || !span.is_finite() {
        return 3;
    }
    (1.0 - span.log10().floor()).clamp(0.0, 6.0) as usize
}

/// An axis of `n` categories at 0, 1, ..., n - 1 over [-0.5, n - 0.5], ticked at the
/// categories only (plotters' `WithKeyPoints` over f64 cannot use `configure_mesh`).
#[derive(Debug, Clone, Copy)]
pub(super) struct CategoryAxis(pub(super) usize);

impl Ranged for CategoryAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let (lo, hi) = (-0.5, self.0.max(1) as f64 - 0.5);
        let t = (value - lo) / (hi - lo);
        (f64::from(limit.0) + t * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            (0..self.0).map(|i| i as f64).collect()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        -0.5..self.0.max(1) as f64 - 0.5
    }
}

/// The label of category `x` of a category axis (ticks at integers; none between them).
pub(super) fn category_label(labels: &[String], x: f64) -> String {
    let i = x.round();
    if (x - i).abs() < 1e-6 && i >= 0.0 {
        labels.get(i as usize).cloned().unwrap_or_default()
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_ticks() {
        assert_eq!(padded_range([1.0, 3.0].into_iter(), 0.5), (0.0, 4.0));
        let (lo, hi) = padded_range([2.0, 2.0].into_iter(), 0.1);
        assert!(lo < 2.0 && hi > 2.0);
        assert_eq!(padded_range(std::iter::empty(), 0.1), (0.0, 1.0));
        assert_eq!(tick_decimals(1.6), 1);
        assert_eq!(tick_decimals(0.02), 3);
    }
}
