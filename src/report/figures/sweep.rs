//! Figure "sweep axis": a metric of a sweep over one of its axes (`flowtank sweep gather`),
//! one series per controller: the mean over every trial at each of the axis's values (the
//! other axes pooled), joined, with its ±1 standard deviation as a bar and the number of trials
//! beside it. The axis's values are categories (a value may be a list or a word), placed in
//! the order the axis lists them. Step order as the other figures: validate, lay out a plan,
//! draw it once per backend (`style::write_both`).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::{
    Figure, TITLE_PX, bold, controller_color, de, house_legend, house_mesh, line, write_both,
};
use super::{FigureError, InputError};

/// Size of the figure \[px\].
pub const SWEEP_FIGURE_SIZE_PX: (u32, u32) = (1400, 900);

/// One series' value at one of the axis's values.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisPoint {
    /// Position of the value on the axis (0-based).
    pub value_index: usize,
    pub mean: f64,
    pub std: f64,
    pub trials: usize,
}

/// A metric over one axis, one series per controller.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisMetric {
    /// The axis's key(s), e.g. `reference.amplitude_rad`.
    pub axis: String,
    /// The axis's values as written, in order.
    pub values: Vec<String>,
    /// The metric and its unit, e.g. `RMSE [rad]`.
    pub metric: String,
    /// (controller, points) in the order to draw.
    pub series: Vec<(String, Vec<AxisPoint>)>,
}

/// Writes `<stem>.png` and `<stem>.svg` and returns both paths.
///
/// # Errors
/// [`FigureError::Input`] for no point, or a non-finite mean or deviation; otherwise as the
/// other figures.
pub fn sweep_axis_figure(
    metric: &AxisMetric,
    path_stem: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let plan = Plan::new(metric).map_err(|problem| FigureError::Input {
        stem: path_stem.to_path_buf(),
        problem,
    })?;
    write_both(&plan, path_stem)
}

struct Plan<'a> {
    metric: &'a AxisMetric,
    controllers: Vec<String>,
    y_range: (f64, f64),
}

impl<'a> Plan<'a> {
    fn new(metric: &'a AxisMetric) -> Result<Self, InputError> {
        let points: Vec<&AxisPoint> = metric.series.iter().flat_map(|s| &s.1).collect();
        if points.is_empty() || metric.values.is_empty() {
            return Err(InputError::Empty {
                what: "sweep points",
            });
        }
        for (c, series) in &metric.series {
            for p in series {
                for (field, v) in [("mean", p.mean), ("std", p.std)] {
                    if !v.is_finite() {
                        return Err(InputError::NotFinite {
                            item: format!("{c} at {}", p.value_index),
                            field: field.to_owned(),
                            value: v,
                        });
                    }
                }
            }
        }
        let lo = points
            .iter()
            .map(|p| p.mean - p.std)
            .fold(f64::INFINITY, f64::min)
            .min(0.0);
        let hi = points
            .iter()
            .map(|p| p.mean + p.std)
            .fold(f64::NEG_INFINITY, f64::max);
        let span = (hi - lo).max(1e-12);
        Ok(Self {
            metric,
            controllers: metric.series.iter().map(|s| s.0.clone()).collect(),
            // headroom for the legend
            y_range: (lo, hi + 0.3 * span),
        })
    }
}

impl Figure for Plan<'_> {
    fn size(&self) -> (u32, u32) {
        SWEEP_FIGURE_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let n = self.metric.values.len();
        let (y0, y1) = self.y_range;
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("{} over {}", self.metric.metric, self.metric.axis),
                bold(TITLE_PX),
            )
            .margin(20)
            .margin_right(40)
            .x_label_area_size(70)
            .y_label_area_size(110)
            .build_cartesian_2d(-0.5..(n as f64 - 0.5), y0..y1)
            .map_err(de)?;
        let values = &self.metric.values;
        let x_fmt = |v: &f64| {
            let k = v.round();
            if (v - k).abs() < 1e-6 && k >= 0.0 {
                values.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let y_fmt = |v: &f64| format!("{v:.3}");
        let y_desc = format!("{}: trials' mean, ±1 s.d.", self.metric.metric);
        house_mesh(
            chart
                .configure_mesh()
                .x_desc(self.metric.axis.as_str())
                .y_desc(y_desc.as_str()),
        )
        .x_labels(n + 1)
        .y_labels(10)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .draw()
        .map_err(de)?;
        let m = self.controllers.len() as f64;
        for (j, (c, points)) in self.metric.series.iter().enumerate() {
            let color = controller_color(c, &self.controllers);
            // the controllers side by side at each value
            let dx = (j as f64 - (m - 1.0) / 2.0) * 0.06;
            let at = |p: &AxisPoint| (p.value_index as f64 + dx, p.mean);
            chart
                .draw_series(LineSeries::new(points.iter().map(at), line(color, 2)))
                .map_err(de)?;
            chart
                .draw_series(points.iter().map(|p| {
                    let x = p.value_index as f64 + dx;
                    PathElement::new(
                        vec![(x, p.mean - p.std), (x, p.mean + p.std)],
                        line(color, 2),
                    )
                }))
                .map_err(de)?;
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|p| Circle::new(at(p), 10, color.filled())),
                )
                .map_err(de)?
                .label(c.as_str())
                .legend(move |(x, y)| Circle::new((x + 12, y), 10, color.filled()));
        }
        house_legend(&mut chart)
    }
}
