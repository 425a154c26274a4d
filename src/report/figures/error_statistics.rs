//! The paper's Figure "error_statistics": (a) violins of the per-sample tracking error per flow
//! speed and controller, (b) a box plot of the per-trial RMSE per controller.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axes::{
    CategoryAxis, category_label, format_flow_speed_cm_s, padded_range, tick_decimals,
};
use super::box_stats::BoxStats;
use super::order::{order_controllers, order_speeds, speed_key};
use super::style::{
    AXIS_DESC_PX, Figure, GRID_BOLD, GRID_LIGHT, TICK_PX, TITLE_PX, bold, controller_color, de,
    font, house_legend, lighten, line, write_both,
};
use super::validate::{check_counts, check_unique, validate_statistic};
use super::violin::{Violin, draw_violin};
use super::{FigureError, InputError, TrialStatistic};

/// Height of the error-statistics figure \[px\].
pub const ERROR_FIGURE_HEIGHT_PX: u32 = 780;

/// Size \[px\] of the error-statistics figure for `speeds` flow speeds.
pub fn error_statistics_figure_size(speeds: usize) -> (u32, u32) {
    (
        violin_panel_width(speeds) + BOX_PANEL_WIDTH_PX,
        ERROR_FIGURE_HEIGHT_PX,
    )
}

const BOX_PANEL_WIDTH_PX: u32 = 600;

fn violin_panel_width(speeds: usize) -> u32 {
    (250 + 180 * speeds as u32).max(1150)
}

/// The paper's Figure "error_statistics": (a) per flow speed, violins of the per-sample
/// tracking error of each controller, pooled over its trials (Gaussian KDE with Silverman's
/// bandwidth, each violin scaled to the same maximum width, tails cut 2 bandwidths past the
/// extreme errors, inner box: interquartile range, 1.5 IQR whiskers and the median as a white
/// dot); (b) the per-trial RMSE pooled over flow speeds, per controller, as a Tukey box plot
/// (median as a thick black line) over the individual trials. Writes `<stem>.png` and
/// `<stem>.svg` (creating the folder) and returns both paths; 1750 x 780 px for 5 speeds. Errors
/// as [`tracking_figure`] does.
pub fn error_statistics_figure(
    stats: &[TrialStatistic],
    path_stem: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let plan = ErrorPlan::new(stats).map_err(|problem| FigureError::Input {
        stem: path_stem.to_path_buf(),
        problem,
    })?;
    write_both(&plan, path_stem)
}

/// The error-statistics figure laid out: the violins of each cell, the RMSE per controller
/// and both panels' value ranges.
struct ErrorPlan {
    speeds: Vec<f64>,
    controllers: Vec<String>,
    /// \[speed\]\[controller\]
    violins: Vec<Vec<Option<Violin>>>,
    /// \[controller\]: sorted per-trial RMSE pooled over speeds.
    rmse: Vec<Vec<f64>>,
    error_range: (f64, f64),
    rmse_range: (f64, f64),
}

impl ErrorPlan {
    fn new(stats: &[TrialStatistic]) -> Result<Self, InputError> {
        if stats.is_empty() {
            return Err(InputError::Empty {
                what: "trial statistics",
            });
        }
        for s in stats {
            validate_statistic(s)?;
        }
        check_unique(
            stats
                .iter()
                .map(|s| (s.controller.as_str(), s.flow_speed_m_s, s.trial)),
        )?;
        let speeds = order_speeds(stats.iter().map(|s| s.flow_speed_m_s));
        let controllers = order_controllers(stats.iter().map(|s| s.controller.as_str()));
        check_counts(speeds.len(), controllers.len())?;
        let mut extent: Vec<f64> = Vec::new();
        let violins: Vec<Vec<Option<Violin>>> = speeds
            .iter()
            .map(|&v| {
                controllers
                    .iter()
                    .map(|c| {
                        let mut pooled: Vec<f64> = stats
                            .iter()
                            .filter(|s| {
                                speed_key(s.flow_speed_m_s) == speed_key(v) && &s.controller == c
                            })
                            .flat_map(|s| s.errors_rad.iter().copied())
                            .collect();
                        pooled.sort_by(f64::total_cmp);
                        let violin = Violin::of_sorted(&pooled)?;
                        extent.extend(violin.outline.iter().map(|p| p.0));
                        extent.extend(pooled.first().copied());
                        extent.extend(pooled.last().copied());
                        Some(violin)
                    })
                    .collect()
            })
            .collect();
        let rmse: Vec<Vec<f64>> = controllers
            .iter()
            .map(|c| {
                let mut r: Vec<f64> = stats
                    .iter()
                    .filter(|s| &s.controller == c)
                    .map(|s| s.rmse_rad)
                    .collect();
                r.sort_by(f64::total_cmp);
                r
            })
            .collect();
        let (lo, hi) = padded_range(extent.into_iter(), 0.04);
        // headroom for the legend
        let error_range = (lo, hi + 0.22 * (hi - lo));
        let (lo, hi) = padded_range(rmse.iter().flatten().copied(), 0.08);
        // headroom for the median labels above the highest trial
        let rmse_range = (lo, hi + 0.08 * (hi - lo));
        Ok(Self {
            speeds,
            controllers,
            violins,
            rmse,
            error_range,
            rmse_range,
        })
    }

    fn draw_violins<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        let n = self.speeds.len();
        let m = self.controllers.len().max(1);
        let labels: Vec<String> = self
            .speeds
            .iter()
            .map(|&v| format_flow_speed_cm_s(v))
            .collect();
        let (y0, y1) = self.error_range;
        let x_range = CategoryAxis(n);
        let mut chart = ChartBuilder::on(area)
            .caption(
                "(a) Per-sample tracking error over the steady-state window [10, 30] s",
                bold(TITLE_PX),
            )
            .margin(20)
            .margin_right(30)
            .x_label_area_size(70)
            .y_label_area_size(110)
            .build_cartesian_2d(x_range, y0..y1)
            .map_err(de)?;
        let x_fmt = |x: &f64| category_label(&labels, *x);
        let decimals = tick_decimals(y1 - y0);
        let y_fmt = |v: &f64| format!("{v:.decimals$}");
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc("flow speed U [cm/s]")
            .y_desc("tracking error e = q - q* [rad]")
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .y_labels(8)
            .label_style(font(TICK_PX))
            .axis_desc_style(font(AXIS_DESC_PX))
            .bold_line_style(GRID_BOLD)
            .light_line_style(GRID_LIGHT)
            .axis_style(line(BLACK, 1))
            .draw()
            .map_err(de)?;
        // zero error and group separators
        chart
            .draw_series(DashedLineSeries::new(
                [(-0.5, 0.0), (n as f64 - 0.5, 0.0)],
                10,
                8,
                line(RGBColor(120, 120, 120), 2),
            ))
            .map_err(de)?;
        for i in 1..n {
            let x = i as f64 - 0.5;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, y0), (x, y1)],
                    line(GRID_BOLD, 1),
                )))
                .map_err(de)?;
        }
        let slot = 0.8 / m as f64;
        let half = 0.46 * slot;
        for (i, row) in self.violins.iter().enumerate() {
            for (j, violin) in row.iter().enumerate() {
                let Some(violin) = violin else { continue };
                let c = self.controllers.get(j).map(String::as_str).unwrap_or("");
                let color = controller_color(c, &self.controllers);
                let cx = i as f64 + (j as f64 - (m as f64 - 1.0) / 2.0) * slot;
                draw_violin(&mut chart, violin, cx, half, color)?;
            }
        }
        for c in &self.controllers {
            let color = controller_color(c, &self.controllers);
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(de)?
                .label(c.as_str())
                .legend(move |(x, y)| {
                    Rectangle::new(
                        [(x - 2, y - 11), (x + 26, y + 11)],
                        color.mix(0.65).filled(),
                    )
                });
        }
        house_legend(&mut chart)
    }

    fn draw_boxes<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let m = self.controllers.len();
        let labels: Vec<String> = self
            .controllers
            .iter()
            .zip(&self.rmse)
            .map(|(c, r)| format!("{c} (n = {})", r.len()))
            .collect();
        let (y0, y1) = self.rmse_range;
        let x_range = CategoryAxis(m);
        let mut chart = ChartBuilder::on(area)
            .caption("(b) Per-trial RMSE, all flow speeds", bold(TITLE_PX))
            .margin(20)
            .margin_right(30)
            .x_label_area_size(70)
            .y_label_area_size(120)
            .build_cartesian_2d(x_range, y0..y1)
            .map_err(de)?;
        let x_fmt = |x: &f64| category_label(&labels, *x);
        let decimals = tick_decimals(y1 - y0);
        let y_fmt = |v: &f64| format!("{v:.decimals$}");
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc("controller")
            .y_desc("per-trial RMSE [rad]")
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .y_labels(8)
            .label_style(font(TICK_PX))
            .axis_desc_style(font(AXIS_DESC_PX))
            .bold_line_style(GRID_BOLD)
            .light_line_style(GRID_LIGHT)
            .axis_style(line(BLACK, 1))
            .draw()
            .map_err(de)?;
        let w = 0.2;
        for (j, (c, values)) in self.controllers.iter().zip(&self.rmse).enumerate() {
            let Some(b) = BoxStats::of_sorted(values) else {
                continue;
            };
            let color = controller_color(c, &self.controllers);
            let cx = j as f64;
            let dark = line(BLACK, 2);
            chart
                .draw_series([
                    Rectangle::new(
                        [(cx - w, b.q1), (cx + w, b.q3)],
                        lighten(color, 0.7).filled(),
                    ),
                    Rectangle::new([(cx - w, b.q1), (cx + w, b.q3)], line(color, 3)),
                ])
                .map_err(de)?;
            chart
                .draw_series([
                    PathElement::new(vec![(cx, b.q3), (cx, b.whisker_hi)], dark),
                    PathElement::new(vec![(cx, b.q1), (cx, b.whisker_lo)], dark),
                    PathElement::new(
                        vec![(cx - w / 2.0, b.whisker_hi), (cx + w / 2.0, b.whisker_hi)],
                        dark,
                    ),
                    PathElement::new(
                        vec![(cx - w / 2.0, b.whisker_lo), (cx + w / 2.0, b.whisker_lo)],
                        dark,
                    ),
                ])
                .map_err(de)?;
            // the trials, deterministically jittered (golden-ratio sequence)
            let points: Vec<(f64, f64)> = values
                .iter()
                .enumerate()
                .map(|(k, &v)| (cx + ((k as f64 * 0.618_034).fract() - 0.5) * 1.4 * w, v))
                .collect();
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&p| Circle::new(p, 7, color.mix(0.85).filled())),
                )
                .map_err(de)?;
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 7, line(BLACK, 1))))
                .map_err(de)?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(cx - w, b.median), (cx + w, b.median)],
                    line(BLACK, 5),
                )))
                .map_err(de)?;
            let d = decimals + 1;
            let top = values.last().copied().unwrap_or(b.whisker_hi);
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("median {:.d$} rad", b.median),
                    (cx, top + 0.025 * (y1 - y0)),
                    font(TICK_PX).pos(Pos::new(HPos::Center, VPos::Bottom)),
                )))
                .map_err(de)?;
        }
        Ok(())
    }
}

impl Figure for ErrorPlan {
    fn size(&self) -> (u32, u32) {
        error_statistics_figure_size(self.speeds.len())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let (a, b) = root.split_horizontally(violin_panel_width(self.speeds.len()));
        self.draw_violins(&a)?;
        self.draw_boxes(&b)?;
        Ok(())
    }
}
