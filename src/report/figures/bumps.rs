//! Figure "bumps" (`flowtank study bumps`): per drive (open loop, PID, PID-LRLES) and flow
//! model, the condition means of the envelope residual's slow-band power (log axis) and of its
//! dominant frequency against the flow speed. A control artefact moves with the drive's
//! colour; a body-fluid mode keeps its place across colours and moves with U. Colour: the
//! drive; line: the flow model (solid the first, dashed the others).

use std::path::{Path, PathBuf};

use plotters::chart::SeriesAnno;
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use serde::Serialize;

use super::style::{
    Figure, TITLE_PX, bold, controller_color, de, house_legend, house_mesh, line, write_both,
};
use super::{FigureError, InputError};

/// Size of the figure \[px\].
pub const BUMPS_FIGURE_SIZE_PX: (u32, u32) = (1800, 800);

/// One condition's means.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BumpPoint {
    /// "rom", "lbm".
    pub flow: String,
    /// "open loop" or a controller's name.
    pub drive: String,
    pub flow_speed_cm_s: f64,
    /// Mean slow-band power of the residual \[rad^2\] (> 0).
    pub band_power_rad2: f64,
    /// Mean dominant frequency in the band \[Hz\].
    pub dominant_hz: f64,
}

/// Writes `<stem>.png` and `<stem>.svg` and returns both paths.
///
/// # Errors
/// [`FigureError::Input`] for no point, a non-finite value or a power that is not positive;
/// otherwise as the other figures.
pub fn bumps_figure(points: &[BumpPoint], path_stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    let plan = BumpsPlan::new(points).map_err(|problem| FigureError::Input {
        stem: path_stem.to_path_buf(),
        problem,
    })?;
    write_both(&plan, path_stem)
}

/// A series: its drive, flow and (U, power, frequency) by speed.
struct Series {
    drive: String,
    flow: String,
    points: Vec<(f64, f64, f64)>,
}

struct BumpsPlan {
    drives: Vec<String>,
    flows: Vec<String>,
    series: Vec<Series>,
    x_max: f64,
    power_range: (f64, f64),
    frequency_max: f64,
}

impl BumpsPlan {
    fn new(points: &[BumpPoint]) -> Result<Self, InputError> {
        if points.is_empty() {
            return Err(InputError::Empty {
                what: "bump conditions",
            });
        }
        for p in points {
            let item = || format!("{} in {} at {} cm/s", p.drive, p.flow, p.flow_speed_cm_s);
            for (field, v) in [
                ("flow_speed_cm_s", p.flow_speed_cm_s),
                ("band_power_rad2", p.band_power_rad2),
                ("dominant_hz", p.dominant_hz),
            ] {
                if !v.is_finite() {
                    return Err(InputError::NotFinite {
                        item: item(),
                        field: field.to_owned(),
                        value: v,
                    });
                }
                // a power of 0 has no place on the log axis
                if v < 0.0 || (field == "band_power_rad2" && v == 0.0) {
                    return Err(InputError::Negative {
                        item: item(),
                        field,
                        value: v,
                    });
                }
            }
        }
        let mut drives: Vec<String> = Vec::new();
        let mut flows: Vec<String> = Vec::new();
        for p in points {
            if !drives.contains(&p.drive) {
                drives.push(p.drive.clone());
            }
            if !flows.contains(&p.flow) {
                flows.push(p.flow.clone());
            }
        }
        let mut series = Vec::new();
        for f in &flows {
            for d in &drives {
                let mut pts: Vec<(f64, f64, f64)> = points
                    .iter()
                    .filter(|p| &p.flow == f && &p.drive == d)
                    .map(|p| (p.flow_speed_cm_s, p.band_power_rad2, p.dominant_hz))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                if !pts.is_empty() {
                    series.push(Series {
                        drive: d.clone(),
                        flow: f.clone(),
                        points: pts,
                    });
                }
            }
        }
        let fold = |pick: fn(&BumpPoint) -> f64, init: f64, f: fn(f64, f64) -> f64| {
            points.iter().map(pick).fold(init, f)
        };
        let lo = fold(|p| p.band_power_rad2, f64::INFINITY, f64::min);
        let hi = fold(|p| p.band_power_rad2, 0.0, f64::max);
        Ok(Self {
            drives,
            flows,
            series,
            x_max: fold(|p| p.flow_speed_cm_s, 1.0, f64::max),
            // a decade of headroom above for the legend, half one below
            power_range: (lo / 3.0, hi * 10.0),
            frequency_max: 0.7_f64.max(1.1 * fold(|p| p.dominant_hz, 0.0, f64::max)),
        })
    }
}

impl Figure for BumpsPlan {
    fn size(&self) -> (u32, u32) {
        BUMPS_FIGURE_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let (title, body) = root.split_vertically(60);
        title
            .draw_text(
                "Envelope residual after the reference's harmonics: slow band 0.1–0.6 Hz",
                &bold(TITLE_PX),
                (30, 15),
            )
            .map_err(de)?;
        let panels = body.split_evenly((1, 2));
        let x = -0.03 * self.x_max..1.05 * self.x_max;
        let x_fmt = |v: &f64| format!("{v:.0}");
        let style_of = |s: &Series| {
            let color = controller_color(&s.drive, &self.drives);
            let dashed = self.flows.first() != Some(&s.flow);
            (color, dashed, format!("{}, {}", s.drive, s.flow))
        };
        // power
        let (p0, p1) = self.power_range;
        let mut chart = ChartBuilder::on(&panels[0])
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(120)
            .build_cartesian_2d(x.clone(), (p0..p1).log_scale())
            .map_err(de)?;
        let p_fmt = |v: &f64| format!("{v:.0e}");
        house_mesh(
            chart
                .configure_mesh()
                .x_desc("flow speed U [cm/s]")
                .y_desc("band power [rad²]"),
        )
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&p_fmt)
        .draw()
        .map_err(de)?;
        for s in &self.series {
            let (color, dashed, label) = style_of(s);
            let pts: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, p.1)).collect();
            draw_line(&mut chart, &pts, color, dashed)?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 12, y), 8, color.filled()));
        }
        house_legend(&mut chart)?;
        // frequency
        let mut chart = ChartBuilder::on(&panels[1])
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(100)
            .build_cartesian_2d(x, 0.0..self.frequency_max)
            .map_err(de)?;
        let f_fmt = |v: &f64| format!("{v:.2}");
        house_mesh(
            chart
                .configure_mesh()
                .x_desc("flow speed U [cm/s]")
                .y_desc("dominant frequency in the band [Hz]"),
        )
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&f_fmt)
        .draw()
        .map_err(de)?;
        for s in &self.series {
            let (color, dashed, _) = style_of(s);
            let pts: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, p.2)).collect();
            draw_line(&mut chart, &pts, color, dashed)?;
        }
        Ok(())
    }
}

/// One series: its line (dashed or solid) and its markers; the markers' annotation is
/// returned for a legend entry.
fn draw_line<'a, 'b, DB, CT>(
    chart: &'b mut ChartContext<'a, DB, CT>,
    pts: &[(f64, f64)],
    color: RGBColor,
    dashed: bool,
) -> Result<&'b mut SeriesAnno<'a, DB>, String>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = (f64, f64)>,
{
    if dashed {
        chart
            .draw_series(DashedLineSeries::new(pts.to_vec(), 12, 8, line(color, 3)))
            .map_err(de)?;
    } else {
        chart
            .draw_series(LineSeries::new(pts.to_vec(), line(color, 3)))
            .map_err(de)?;
    }
    chart
        .draw_series(pts.iter().map(|&p| Circle::new(p, 8, color.filled())))
        .map_err(de)
}
