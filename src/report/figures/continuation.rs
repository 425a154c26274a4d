//! Figure "continuation": the U continuation's diagram (`flowtank study continuation`).
//!
//! Six panels against the flow speed: (a) the mean deflection, (b) the mean envelope, (c) the
//! tail's peak-to-peak amplitude, (d) the flapping frequency, (e) the bump frequency and (f)
//! its band power; the up sweep solid with filled circles, the down sweep dashed with open
//! squares, each point with its +-1 standard error, so that two branches show as two curves.
//! A speed where the two sweeps differ beyond the hysteresis threshold is shaded in the
//! panel of that quantity. Bump frequencies whose PSD holds no line above the band's floor
//! are drawn hollow and small. Step order as the other figures: lay out a plan, draw it once
//! per backend (`style::write_both`).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axes::{padded_range, tick_decimals};
use super::style::{
    Figure, TITLE_PX, bold, de, font, house_legend, house_mesh, lighten, line, write_both,
};
use super::{FigureError, InputError};
use crate::analysis::continuation::{
    Difference, Direction, Estimate, Hysteresis, HysteresisRow, StepSummary,
};

/// Size of the figure \[px\].
pub const CONTINUATION_FIGURE_SIZE_PX: (u32, u32) = (2000, 1800);
/// The up and down sweeps: the Okabe-Ito vermillion and blue of the house palette.
const UP: RGBColor = RGBColor(213, 94, 0);
const DOWN: RGBColor = RGBColor(0, 114, 178);
/// The shading of a branch change.
const BRANCH: RGBColor = RGBColor(204, 121, 167);
const HEADER_PX: u32 = 70;
/// The panel that carries the legend, (c) the tail amplitude, whose upper right the
/// amplitude's fall with U leaves free; its range gets headroom for it too.
const LEGEND_PANEL: usize = 2;

/// Writes `<stem>.png` and `<stem>.svg` and returns both paths.
///
/// # Errors
/// [`FigureError::Input`] when no step has a value to draw; otherwise as the other figures.
pub fn continuation_figure(
    steps: &[StepSummary],
    hysteresis: &Hysteresis,
    path_stem: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let plan = ContinuationPlan::new(steps, hysteresis).map_err(|problem| FigureError::Input {
        stem: path_stem.to_path_buf(),
        problem,
    })?;
    write_both(&plan, path_stem)
}

/// One marker: speed [cm/s] (offset per sweep), value, its SE, filled or hollow.
#[derive(Debug, Clone, Copy)]
struct Point {
    x: f64,
    y: f64,
    se: Option<f64>,
    filled: bool,
}

struct Panel {
    title: &'static str,
    y_desc: &'static str,
    /// \[up, down\].
    sweeps: [Vec<Point>; 2],
    /// Speeds with a branch change in this quantity [cm/s].
    branch_changes: Vec<f64>,
    y_range: (f64, f64),
}

struct ContinuationPlan {
    panels: Vec<Panel>,
    x_range: (f64, f64),
    /// Half the width of a branch change's shading [cm/s].
    shade_half_width: f64,
    caption: String,
}

/// What each panel draws: its titles, the value of a step, and its hysteresis entry.
type Quantity = (
    &'static str,
    &'static str,
    fn(&StepSummary) -> Option<(f64, Option<f64>, bool)>,
    fn(&HysteresisRow) -> Option<Difference>,
);

fn estimate(e: &Estimate, scale: f64) -> Option<(f64, Option<f64>, bool)> {
    e.value
        .map(|v| (v * scale, e.standard_error.map(|s| s * scale), true))
}

const QUANTITIES: [Quantity; 6] = [
    (
        "(a) mean deflection",
        "mean bending angle [rad]",
        |s| estimate(&s.mean_deflection_rad, 1.0),
        |r| r.mean_deflection_rad,
    ),
    (
        "(b) mean envelope",
        "envelope [rad]",
        |s| estimate(&s.mean_envelope_rad, 1.0),
        |r| r.mean_envelope_rad,
    ),
    (
        "(c) tail amplitude, peak to peak",
        "tail amplitude [cm]",
        |s| estimate(&s.tail_amplitude_m, 100.0),
        |r| r.tail_amplitude_m,
    ),
    (
        "(d) flapping frequency",
        "frequency [Hz]",
        |s| estimate(&s.flapping_frequency_hz, 1.0),
        |r| r.flapping_frequency_hz,
    ),
    (
        "(e) bump frequency, 0.1-0.6 Hz (hollow: no line above the floor)",
        "frequency [Hz]",
        |s| s.bump.map(|b| (b.frequency_hz, None, b.line_resolved)),
        |r| r.bump_frequency_hz,
    ),
    (
        "(f) bump band power, 0.1-0.6 Hz",
        "power [rad^2]",
        |s| {
            s.bump.map(|b| {
                (
                    b.band_power_rad2,
                    Some(b.band_power_standard_error_rad2),
                    true,
                )
            })
        },
        |r| r.bump_band_power_rad2,
    ),
];

impl ContinuationPlan {
    fn new(steps: &[StepSummary], hysteresis: &Hysteresis) -> Result<Self, InputError> {
        let cm = |u: f64| 100.0 * u;
        let mut speeds: Vec<f64> = steps.iter().map(|s| cm(s.flow_speed_m_s)).collect();
        if let Some(bad) = speeds.iter().find(|v| !v.is_finite()) {
            return Err(InputError::NotFinite {
                item: "continuation".into(),
                field: "flow_speed_m_s".into(),
                value: *bad,
            });
        }
        speeds.sort_by(f64::total_cmp);
        speeds.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let spacing = speeds
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let spacing = if spacing.is_finite() { spacing } else { 1.0 };
        let (lo, hi) = match (speeds.first(), speeds.last()) {
            (Some(&lo), Some(&hi)) => (lo, hi),
            _ => {
                return Err(InputError::Empty {
                    what: "continuation steps",
                });
            }
        };
        let offset = |d: Direction| match d {
            Direction::Up => -0.12 * spacing,
            Direction::Down => 0.12 * spacing,
        };
        let mut panels = QUANTITIES
            .iter()
            .map(|(title, y_desc, value, difference)| {
                let sweep = |d: Direction| -> Vec<Point> {
                    steps
                        .iter()
                        .filter(|s| s.direction == d)
                        .filter_map(|s| {
                            let (y, se, filled) = value(s)?;
                            y.is_finite().then_some(Point {
                                x: cm(s.flow_speed_m_s) + offset(d),
                                y,
                                se: se.filter(|e| e.is_finite()),
                                filled,
                            })
                        })
                        .collect()
                };
                let sweeps = [sweep(Direction::Up), sweep(Direction::Down)];
                let extent = sweeps.iter().flatten().flat_map(|p| {
                    let e = p.se.unwrap_or(0.0);
                    [p.y - e, p.y + e]
                });
                Panel {
                    title,
                    y_desc,
                    branch_changes: hysteresis
                        .rows
                        .iter()
                        .filter(|r| difference(r).is_some_and(|d| d.branch_change))
                        .map(|r| cm(r.flow_speed_m_s))
                        .collect(),
                    y_range: padded_range(extent, 0.08),
                    sweeps,
                }
            })
            .collect::<Vec<_>>();
        if let Some(p) = panels.get_mut(LEGEND_PANEL) {
            p.y_range.1 += 0.35 * (p.y_range.1 - p.y_range.0);
        }
        if panels.iter().all(|p| p.sweeps.iter().all(Vec::is_empty)) {
            return Err(InputError::Empty {
                what: "continuation values",
            });
        }
        let pad = 0.5 * spacing;
        Ok(Self {
            panels,
            x_range: (lo - pad, hi + pad),
            shade_half_width: 0.45 * spacing,
            caption: format!(
                "U continuation: {} speed steps, {} with a branch change between the sweeps \
                 (family-wise false-alarm rate {:.0} % per quantity)",
                steps.len(),
                hysteresis.branch_changes,
                100.0 * hysteresis.family_alpha
            ),
        })
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &Panel,
        legend: bool,
    ) -> Result<(), String> {
        let (x0, x1) = self.x_range;
        let (y0, y1) = panel.y_range;
        let mut chart = ChartBuilder::on(area)
            .caption(panel.title, bold(TITLE_PX))
            .margin(14)
            .margin_right(34)
            .x_label_area_size(62)
            .y_label_area_size(120)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(de)?;
        let decimals = tick_decimals(y1 - y0);
        let y_fmt = |v: &f64| {
            if v.abs() < 1e-9 * (y1 - y0) {
                "0".to_owned()
            } else if (y1 - y0) < 1e-3 {
                format!("{v:.1e}")
            } else {
                format!("{v:.decimals$}")
            }
        };
        let x_fmt = |v: &f64| format!("{v:.0}");
        house_mesh(
            chart
                .configure_mesh()
                .x_desc("flow speed U [cm/s]")
                .y_desc(panel.y_desc),
        )
        .x_labels(11)
        .y_labels(6)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .draw()
        .map_err(de)?;
        let w = self.shade_half_width;
        chart
            .draw_series(panel.branch_changes.iter().map(|&u| {
                Rectangle::new([(u - w, y0), (u + w, y1)], lighten(BRANCH, 0.6).filled())
            }))
            .map_err(de)?;
        for (points, color, dashed, label) in [
            (&panel.sweeps[0], UP, false, "up sweep"),
            (&panel.sweeps[1], DOWN, true, "down sweep"),
        ] {
            chart
                .draw_series(points.iter().filter_map(|p| {
                    p.se.map(|e| {
                        PathElement::new(vec![(p.x, p.y - e), (p.x, p.y + e)], line(color, 2))
                    })
                }))
                .map_err(de)?;
            let path = points.iter().map(|p| (p.x, p.y));
            if dashed {
                chart
                    .draw_series(DashedLineSeries::new(path, 12, 8, line(color, 2)))
                    .map_err(de)?;
            } else {
                chart
                    .draw_series(LineSeries::new(path, line(color, 2)))
                    .map_err(de)?;
            }
            // a hollow or small marker: a bump frequency with no line above the floor
            let size = |p: &Point| if p.filled { 7 } else { 4 };
            let series = if dashed {
                chart
                    .draw_series(points.iter().map(|p| {
                        let r = size(p);
                        EmptyElement::at((p.x, p.y))
                            + Rectangle::new([(-r, -r), (r, r)], line(color, 2))
                    }))
                    .map_err(de)?
            } else {
                chart
                    .draw_series(points.iter().map(|p| {
                        let style = if p.filled {
                            color.filled()
                        } else {
                            line(color, 2)
                        };
                        EmptyElement::at((p.x, p.y)) + Circle::new((0, 0), size(p), style)
                    }))
                    .map_err(de)?
            };
            if legend {
                series.label(label).legend(move |(x, y)| {
                    PathElement::new(vec![(x - 4, y), (x + 28, y)], line(color, 3))
                });
            }
        }
        if legend {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, y0), (x0, y0)],
                    lighten(BRANCH, 0.6).filled(),
                )))
                .map_err(de)?
                .label("branch change (up - down beyond the threshold)")
                .legend(|(x, y)| {
                    Rectangle::new(
                        [(x - 2, y - 11), (x + 26, y + 11)],
                        lighten(BRANCH, 0.6).filled(),
                    )
                });
            house_legend(&mut chart)?;
        }
        Ok(())
    }
}

impl Figure for ContinuationPlan {
    fn size(&self) -> (u32, u32) {
        CONTINUATION_FIGURE_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let (header, rest) = root.split_vertically(HEADER_PX);
        header
            .draw(&Text::new(self.caption.clone(), (40, 24), font(TITLE_PX)))
            .map_err(de)?;
        for (i, (area, panel)) in rest
            .split_evenly((3, 2))
            .iter()
            .zip(&self.panels)
            .enumerate()
        {
            self.draw_panel(area, panel, i == LEGEND_PANEL)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_step_or_no_value_is_refused_before_a_file_is_written() {
        let hysteresis = crate::analysis::continuation::hysteresis(&[]);
        let stem = std::env::temp_dir().join(format!(
            "flowtank-continuation-figure-{}",
            std::process::id()
        ));
        let refused = continuation_figure(&[], &hysteresis, &stem);
        assert!(matches!(
            refused,
            Err(FigureError::Input {
                problem: InputError::Empty { .. },
                ..
            })
        ));
        assert!(!stem.with_extension("png").exists());
    }
}
