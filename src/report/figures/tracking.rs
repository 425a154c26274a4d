//! The paper's Figure "dynamic_flow_tracking": one panel per flow speed and controller with
//! the bending angle, the envelope q and the reference q* of the cell's representative trial.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axes::{format_flow_speed_cm_s, padded_range, tick_decimals};
use super::decimate::decimate;
use super::order::{order_controllers, order_speeds, speed_key};
use super::style::{
    AXIS_DESC_PX, Figure, GRID_BOLD, GRID_LIGHT, LEGEND_PX, REFERENCE_COLOR, TICK_PX, TITLE_PX,
    bold, controller_color, de, font, left_center, lighten, line, write_both,
};
use super::validate::{check_counts, check_unique, validate_series};
use super::{FigureError, InputError, TrialSeries};

/// Width of one panel of the tracking figure \[px\].
pub const TRACKING_PANEL_WIDTH_PX: u32 = 800;
/// Height of one panel (one flow speed) of the tracking figure \[px\].
pub const TRACKING_PANEL_HEIGHT_PX: u32 = 376;
/// Height of the legend strip above the tracking grid, for up to two controllers \[px\]
/// (40 px more per further controller).
pub const TRACKING_HEADER_PX: u32 = 120;
/// Min/max buckets per trace across the time axis (about 2 per horizontal pixel).
const DECIMATION_BUCKETS: usize = 1400;

/// Size \[px\] of the tracking figure for `speeds` rows and `controllers` columns.
pub fn tracking_figure_size(speeds: usize, controllers: usize) -> (u32, u32) {
    let cols = controllers.max(1) as u32;
    let rows = speeds.max(1) as u32;
    (
        cols * TRACKING_PANEL_WIDTH_PX,
        header_height(controllers) + rows * TRACKING_PANEL_HEIGHT_PX,
    )
}

fn header_height(controllers: usize) -> u32 {
    TRACKING_HEADER_PX + 40 * controllers.saturating_sub(2) as u32
}

/// The paper's Figure "dynamic_flow_tracking": one row per flow speed (ascending), one column
/// per controller ("PID", "PID-LRLES", then any other); each panel shows the bending angle
/// (thin, light), the reconstructed envelope q (solid) and the reference q* (dashed) against
/// time of the representative trial of its cell, the one with the lowest trial number. All
/// panels share their axes' ranges. Writes `<stem>.png` and `<stem>.svg` (creating the folder)
/// and returns both paths; 1600 x 2000 px for 5 speeds x 2 controllers. Errors, before writing
/// anything, for empty, non-finite, mismatched or duplicate data and for more than 40 flow
/// speeds or 8 controllers.
pub fn tracking_figure(
    series: &[TrialSeries],
    path_stem: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let plan = TrackingPlan::new(series).map_err(|problem| FigureError::Input {
        stem: path_stem.to_path_buf(),
        problem,
    })?;
    write_both(&plan, path_stem)
}

/// The decimated traces of one panel.
struct Traces {
    angle: Vec<(f64, f64)>,
    envelope: Vec<(f64, f64)>,
    reference: Vec<(f64, f64)>,
}

/// The tracking figure laid out: its grid, each cell's traces and the shared axis ranges.
struct TrackingPlan {
    speeds: Vec<f64>,
    controllers: Vec<String>,
    /// \[row\]\[column\]: the representative trial's traces, `None` where no trial was given.
    cells: Vec<Vec<Option<(usize, Traces)>>>,
    t_range: (f64, f64),
    y_range: (f64, f64),
}

impl TrackingPlan {
    fn new(series: &[TrialSeries]) -> Result<Self, InputError> {
        if series.is_empty() {
            return Err(InputError::Empty {
                what: "trial series",
            });
        }
        for s in series {
            validate_series(s)?;
        }
        check_unique(
            series
                .iter()
                .map(|s| (s.controller.as_str(), s.flow_speed_m_s, s.trial)),
        )?;
        let speeds = order_speeds(series.iter().map(|s| s.flow_speed_m_s));
        let controllers = order_controllers(series.iter().map(|s| s.controller.as_str()));
        check_counts(speeds.len(), controllers.len())?;
        let t_range = padded_range(
            series
                .iter()
                .flat_map(|s| [s.time_s.first().copied(), s.time_s.last().copied()])
                .flatten(),
            0.0,
        );
        let mut cells = Vec::with_capacity(speeds.len());
        let mut y_values: Vec<f64> = Vec::new();
        for &v in &speeds {
            let mut row = Vec::with_capacity(controllers.len());
            for c in &controllers {
                let chosen = series
                    .iter()
                    .filter(|s| speed_key(s.flow_speed_m_s) == speed_key(v) && &s.controller == c)
                    .min_by_key(|s| s.trial);
                row.push(chosen.map(|s| {
                    let zip = |y: &[f64]| -> Vec<(f64, f64)> {
                        let pts: Vec<(f64, f64)> =
                            s.time_s.iter().copied().zip(y.iter().copied()).collect();
                        decimate(&pts, t_range.0, t_range.1, DECIMATION_BUCKETS)
                    };
                    let traces = Traces {
                        angle: zip(&s.bending_angle_rad),
                        envelope: zip(&s.envelope_rad),
                        reference: zip(&s.reference_rad),
                    };
                    for t in [&traces.angle, &traces.envelope, &traces.reference] {
                        y_values.extend(t.iter().map(|p| p.1));
                    }
                    (s.trial, traces)
                }));
            }
            cells.push(row);
        }
        let y_range = padded_range(y_values.into_iter(), 0.06);
        Ok(Self {
            speeds,
            controllers,
            cells,
            t_range,
            y_range,
        })
    }

    fn draw_header<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let entry = |x: i32,
                     y: i32,
                     style: ShapeStyle,
                     dashed: bool,
                     label: String|
         -> Result<(), String> {
            if dashed {
                for k in 0..3 {
                    let x0 = x + k * 22;
                    area.draw(&PathElement::new(vec![(x0, y), (x0 + 13, y)], style))
                        .map_err(de)?;
                }
            } else {
                area.draw(&PathElement::new(vec![(x, y), (x + 57, y)], style))
                    .map_err(de)?;
            }
            area.draw(&Text::new(label, (x + 72, y), left_center(font(LEGEND_PX))))
                .map_err(de)?;
            Ok(())
        };
        for (j, c) in self.controllers.iter().enumerate() {
            let color = controller_color(c, &self.controllers);
            let y = 40 + 40 * j as i32;
            entry(
                60,
                y,
                line(lighten(color, 0.45), 2),
                false,
                format!("{c}: bending angle"),
            )?;
            entry(560, y, line(color, 4), false, format!("{c}: envelope q"))?;
        }
        entry(
            1060,
            40,
            line(REFERENCE_COLOR, 3),
            true,
            "reference q*".to_string(),
        )?;
        Ok(())
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        speed: f64,
        controller: &str,
        cell: Option<&(usize, Traces)>,
    ) -> Result<(), String> {
        let color = controller_color(controller, &self.controllers);
        let title = format!("{controller}, U = {} cm/s", format_flow_speed_cm_s(speed));
        let (t0, t1) = self.t_range;
        let (y0, y1) = self.y_range;
        let mut chart = ChartBuilder::on(area)
            .caption(title, bold(TITLE_PX))
            .margin(14)
            .margin_right(34)
            .x_label_area_size(62)
            .y_label_area_size(100)
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(de)?;
        let decimals = tick_decimals(y1 - y0);
        let y_fmt = |v: &f64| format!("{v:.decimals$}");
        let t_decimals = tick_decimals(t1 - t0);
        let t_fmt = |v: &f64| format!("{v:.t_decimals$}");
        chart
            .configure_mesh()
            .x_label_formatter(&t_fmt)
            .x_desc("time [s]")
            .y_desc("bending angle [rad]")
            .x_labels(7)
            .y_labels(6)
            .y_label_formatter(&y_fmt)
            .label_style(font(TICK_PX))
            .axis_desc_style(font(AXIS_DESC_PX))
            .bold_line_style(GRID_BOLD)
            .light_line_style(GRID_LIGHT)
            .axis_style(line(BLACK, 1))
            .draw()
            .map_err(de)?;
        let Some((_, traces)) = cell else {
            let mid = ((t0 + t1) / 2.0, (y0 + y1) / 2.0);
            let style = font(AXIS_DESC_PX).pos(Pos::new(HPos::Center, VPos::Center));
            chart
                .draw_series(std::iter::once(Text::new("no trial", mid, style)))
                .map_err(de)?;
            return Ok(());
        };
        chart
            .draw_series(LineSeries::new(
                traces.angle.iter().copied(),
                line(lighten(color, 0.45), 1),
            ))
            .map_err(de)?;
        chart
            .draw_series(LineSeries::new(
                traces.envelope.iter().copied(),
                line(color, 3),
            ))
            .map_err(de)?;
        chart
            .draw_series(DashedLineSeries::new(
                traces.reference.iter().copied(),
                14,
                9,
                line(REFERENCE_COLOR, 3),
            ))
            .map_err(de)?;
        Ok(())
    }
}

impl Figure for TrackingPlan {
    fn size(&self) -> (u32, u32) {
        tracking_figure_size(self.speeds.len(), self.controllers.len())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let (header, grid) = root.split_vertically(header_height(self.controllers.len()));
        self.draw_header(&header)?;
        let panels = grid.split_evenly((self.speeds.len(), self.controllers.len()));
        for (k, area) in panels.iter().enumerate() {
            let (row, col) = (k / self.controllers.len(), k % self.controllers.len());
            let (Some(&speed), Some(controller)) =
                (self.speeds.get(row), self.controllers.get(col))
            else {
                continue;
            };
            let cell = self
                .cells
                .get(row)
                .and_then(|r| r.get(col))
                .and_then(Option::as_ref);
            self.draw_panel(area, speed, controller, cell)?;
        }
        Ok(())
    }
}
