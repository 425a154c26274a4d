//! Figure "strouhal": the Strouhal number St = f A_tail / U of every trial against the flow
//! speed, one marker series per controller (each trial small, the condition mean large and
//! joined), over the band 0.2 <= St <= 0.4 in which swimming and flying animals cruise and
//! oscillating foils are most efficient (Taylor, Nudds & Thomas 2003). St is not defined at
//! U = 0, so still-water trials are left out. Step order as the other figures: validate, lay
//! out a plan, draw it once per backend (`style::write_both`).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::Serialize;

use super::order::{order_controllers, order_speeds, speed_key};
use super::style::{
    Figure, TICK_PX, TITLE_PX, bold, controller_color, de, font, house_legend, house_mesh, lighten,
    line, write_both,
};
use super::validate::{check_counts, check_unique, validate_strouhal};
use super::{FigureError, InputError};

/// The efficient band of the Strouhal number (Taylor, Nudds & Thomas 2003).
pub const EFFICIENT_STROUHAL_BAND: (f64, f64) = (0.2, 0.4);

/// Size of the Strouhal figure \[px\].
pub const STROUHAL_FIGURE_SIZE_PX: (u32, u32) = (1400, 900);

/// The band's fill (the palette's green, light).
const BAND: RGBColor = RGBColor(0, 158, 115);

/// One trial's Strouhal number.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrouhalPoint {
    /// Bulk flow speed U of the tank \[m/s\].
    pub flow_speed_m_s: f64,
    /// Controller name, e.g. "PID" or "PID-LRLES".
    pub controller: String,
    /// Trial (repetition) number within the condition.
    pub trial: usize,
    /// St = f A_tail / U.
    pub strouhal: f64,
}

/// Writes `<stem>.png` and `<stem>.svg` (creating the folder) and returns both paths; points at
/// U = 0 are not drawn.
///
/// # Errors
/// [`FigureError::Input`] for a non-finite or negative value, an empty name, a trial given
/// twice, or no point at U > 0; otherwise as [`super::tracking_figure`] does.
pub fn strouhal_figure(
    points: &[StrouhalPoint],
    path_stem: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let plan = StrouhalPlan::new(points).map_err(|problem| FigureError::Input {
        stem: path_stem.to_path_buf(),
        problem,
    })?;
    write_both(&plan, path_stem)
}

/// The figure laid out, speeds in cm/s.
struct StrouhalPlan {
    controllers: Vec<String>,
    /// \[controller\]: (U, St) of each trial.
    trials: Vec<Vec<(f64, f64)>>,
    /// \[controller\]: (U, mean St) of each condition, by speed.
    means: Vec<Vec<(f64, f64)>>,
    x_range: (f64, f64),
    y_range: (f64, f64),
}

impl StrouhalPlan {
    fn new(points: &[StrouhalPoint]) -> Result<Self, InputError> {
        for p in points {
            validate_strouhal(&p.controller, p.flow_speed_m_s, p.trial, p.strouhal)?;
        }
        check_unique(
            points
                .iter()
                .map(|p| (p.controller.as_str(), p.flow_speed_m_s, p.trial)),
        )?;
        let moving: Vec<&StrouhalPoint> = points
            .iter()
            .filter(|p| speed_key(p.flow_speed_m_s) > 0)
            .collect();
        if moving.is_empty() {
            return Err(InputError::Empty {
                what: "Strouhal numbers at U > 0",
            });
        }
        let speeds = order_speeds(moving.iter().map(|p| p.flow_speed_m_s));
        let controllers = order_controllers(moving.iter().map(|p| p.controller.as_str()));
        check_counts(speeds.len(), controllers.len())?;
        let cm = |v: f64| 100.0 * v;
        let x_max = cm(speeds.last().copied().unwrap_or(1.0));
        // the controllers' markers side by side at each speed, not on top of each other
        let offset = |j: usize| {
            let m = controllers.len() as f64;
            (j as f64 - (m - 1.0) / 2.0) * 0.012 * x_max
        };
        let trials: Vec<Vec<(f64, f64)>> = controllers
            .iter()
            .enumerate()
            .map(|(j, c)| {
                moving
                    .iter()
                    .filter(|p| &p.controller == c)
                    .map(|p| (cm(p.flow_speed_m_s) + offset(j), p.strouhal))
                    .collect()
            })
            .collect();
        let means: Vec<Vec<(f64, f64)>> = controllers
            .iter()
            .enumerate()
            .map(|(j, c)| {
                speeds
                    .iter()
                    .filter_map(|&v| {
                        let cell: Vec<f64> = moving
                            .iter()
                            .filter(|p| {
                                &p.controller == c && speed_key(p.flow_speed_m_s) == speed_key(v)
                            })
                            .map(|p| p.strouhal)
                            .collect();
                        (!cell.is_empty()).then(|| {
                            (
                                cm(v) + offset(j),
                                cell.iter().sum::<f64>() / cell.len() as f64,
                            )
                        })
                    })
                    .collect()
            })
            .collect();
        let st_max = moving
            .iter()
            .map(|p| p.strouhal)
            .fold(EFFICIENT_STROUHAL_BAND.1, f64::max);
        Ok(Self {
            controllers,
            trials,
            means,
            x_range: (0.0, 1.08 * x_max),
            // from 0, the band always in view, headroom for the legend
            y_range: (0.0, 1.3 * st_max),
        })
    }
}

impl Figure for StrouhalPlan {
    fn size(&self) -> (u32, u32) {
        STROUHAL_FIGURE_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Strouhal number of the tail against the flow speed (U = 0 not shown: no free stream)",
                bold(TITLE_PX),
            )
            .margin(20)
            .margin_right(40)
            .x_label_area_size(70)
            .y_label_area_size(100)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(de)?;
        let y_fmt = |v: &f64| format!("{v:.2}");
        let x_fmt = |v: &f64| format!("{v:.0}");
        house_mesh(
            chart
                .configure_mesh()
                .x_desc("flow speed U [cm/s]")
                .y_desc("St = f A_tail / U"),
        )
        .x_labels(10)
        .y_labels(10)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .draw()
        .map_err(de)?;
        let (lo, hi) = EFFICIENT_STROUHAL_BAND;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, lo), (x1, hi)],
                lighten(BAND, 0.8).filled(),
            )))
            .map_err(de)?
            .label("efficient band, St 0.2–0.4")
            .legend(|(x, y)| {
                Rectangle::new(
                    [(x - 2, y - 11), (x + 26, y + 11)],
                    lighten(BAND, 0.8).filled(),
                )
            });
        for bound in [lo, hi] {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, bound), (x1, bound)],
                    10,
                    8,
                    line(BAND, 2),
                ))
                .map_err(de)?;
        }
        chart
            .draw_series(std::iter::once(Text::new(
                "efficient band (Taylor et al. 2003)",
                (x0 + 0.02 * (x1 - x0), hi - 0.01 * (y1 - y0)),
                font(TICK_PX).pos(Pos::new(HPos::Left, VPos::Top)),
            )))
            .map_err(de)?;
        for (j, c) in self.controllers.iter().enumerate() {
            let color = controller_color(c, &self.controllers);
            let trials = self.trials.get(j).map_or(&[][..], Vec::as_slice);
            let means = self.means.get(j).map_or(&[][..], Vec::as_slice);
            chart
                .draw_series(
                    trials
                        .iter()
                        .map(|&p| Circle::new(p, 6, color.mix(0.45).filled())),
                )
                .map_err(de)?
                .label(format!("{c}, each trial"))
                .legend(move |(x, y)| Circle::new((x + 12, y), 6, color.mix(0.45).filled()));
            chart
                .draw_series(LineSeries::new(means.iter().copied(), line(color, 2)))
                .map_err(de)?;
            chart
                .draw_series(means.iter().map(|&p| Circle::new(p, 11, color.filled())))
                .map_err(de)?
                .label(format!("{c}, condition mean"))
                .legend(move |(x, y)| Circle::new((x + 12, y), 11, color.filled()));
            chart
                .draw_series(means.iter().map(|&p| Circle::new(p, 11, line(BLACK, 2))))
                .map_err(de)?;
        }
        house_legend(&mut chart)
    }
}
