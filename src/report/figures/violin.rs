//! One violin of the error-statistics figure: the Gaussian KDE outline of a cell's pooled
//! errors (Silverman's bandwidth, scaled to a common maximum width) with its inner box.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::axes::CategoryAxis;
use super::box_stats::BoxStats;
use super::style::{de, lighten, line};
use crate::report::kde::Kde;

/// Points of each violin outline.
const VIOLIN_POINTS: usize = 256;
/// Violin tails extend this many bandwidths past the extreme samples (seaborn's `cut=2`).
const VIOLIN_CUT: f64 = 2.0;

pub(super) struct Violin {
    /// (error \[rad\], density / peak density) along the outline; empty for a point mass.
    pub(super) outline: Vec<(f64, f64)>,
    stats: BoxStats,
}

impl Violin {
    /// Of the sorted errors pooled over one cell's trials; `None` for no errors.
    pub(super) fn of_sorted(pooled: &[f64]) -> Option<Self> {
        let stats = BoxStats::of_sorted(pooled)?;
        let outline = match Kde::silverman(pooled) {
            Ok(kde) => {
                let grid = kde.grid(VIOLIN_CUT, VIOLIN_POINTS);
                let peak = grid.iter().map(|p| p.1).fold(0.0, f64::max);
                if peak > 0.0 {
                    grid.into_iter().map(|(x, d)| (x, d / peak)).collect()
                } else {
                    Vec::new()
                }
            }
            // fewer than 2 samples or all equal: drawn as a flat bar
            Err(_) => Vec::new(),
        };
        Some(Self { outline, stats })
    }
}

pub(super) type ViolinChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<CategoryAxis, RangedCoordf64>>;

pub(super) fn draw_violin<DB: DrawingBackend>(
    chart: &mut ViolinChart<'_, DB>,
    violin: &Violin,
    cx: f64,
    half: f64,
    color: RGBColor,
) -> Result<(), String> {
    let b = violin.stats;
    if violin.outline.is_empty() {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(cx - half, b.median), (cx + half, b.median)],
                line(color, 4),
            )))
            .map_err(de)?;
        return Ok(());
    }
    let mut shape: Vec<(f64, f64)> = violin
        .outline
        .iter()
        .map(|&(y, d)| (cx + half * d, y))
        .collect();
    shape.extend(
        violin
            .outline
            .iter()
            .rev()
            .map(|&(y, d)| (cx - half * d, y)),
    );
    chart
        .draw_series(std::iter::once(Polygon::new(
            shape.clone(),
            lighten(color, 0.35).filled(),
        )))
        .map_err(de)?;
    if let Some(&first) = shape.first() {
        shape.push(first);
    }
    chart
        .draw_series(std::iter::once(PathElement::new(shape, line(color, 2))))
        .map_err(de)?;
    // inner box: whiskers thin, IQR thick, median white dot
    let inner = RGBColor(25, 25, 25);
    chart
        .draw_series([
            PathElement::new(vec![(cx, b.whisker_lo), (cx, b.whisker_hi)], line(inner, 2)),
            PathElement::new(vec![(cx, b.q1), (cx, b.q3)], line(inner, 9)),
        ])
        .map_err(de)?;
    chart
        .draw_series(std::iter::once(Circle::new(
            (cx, b.median),
            5,
            WHITE.filled(),
        )))
        .map_err(de)?;
    Ok(())
}
