//! Figure "dmd": a field stack's dynamic modes (`flowtank analyse dmd`).
//!
//! (a) the discrete eigenvalues λ on the unit circle (inside: decaying, outside: growing),
//! each marker's area by the mode's amplitude; (b) amplitude against frequency, with the
//! harmonics k f of a given frequency (the flapping frequency, say) marked; (c) the real part
//! of the leading oscillatory modes over the grid (the first delay's frame when embedded),
//! each scaled to its own largest magnitude. Step order as the other figures: lay the data out
//! into a plan (the modes' shapes averaged down to at most [`SHAPE_CELLS`] cells a side), then
//! draw it once per backend (`style::write_both`).

use super::error::FigureError;
use super::style::{Figure, TITLE_PX, bold, de, font, house_mesh, line, write_both};
use crate::analysis::dmd::Dmd;
use faer::c64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const WIDTH_PX: u32 = 2000;
const PANEL_PX: u32 = 760;
const SHAPES_PX: u32 = 520;
/// Cells a side a mode's shape is averaged down to for drawing.
const SHAPE_CELLS: usize = 160;
/// Oscillatory modes drawn in (c).
const SHAPES: usize = 3;
const MODE_COLOR: RGBColor = RGBColor(31, 90, 165);
const MARK_COLOR: RGBColor = RGBColor(214, 96, 39);

/// One mode's shape to draw: its index into [`Dmd::modes`] and its values (d·n, as
/// [`Dmd::modes`](crate::analysis::dmd::Dmd::modes) returns them).
pub struct ModeShape<'a> {
    pub index: usize,
    pub values: &'a [c64],
}

/// Writes the DMD figure as `<stem>.png` and `<stem>.svg`. `frame_shape` is one frame's
/// `[ny, nx]` (or `[nz, ny, nx]`: the first layer is drawn); `mark_hz` marks its harmonics
/// in (b).
///
/// # Errors
/// [`FigureError`]: the files cannot be written, or there is nothing to draw.
pub fn dmd_figure(
    d: &Dmd,
    shapes: &[ModeShape],
    frame_shape: &[usize],
    mark_hz: Option<f64>,
    stem: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let plan =
        DmdPlan::lay_out(d, shapes, frame_shape, mark_hz).ok_or_else(|| FigureError::Render {
            file: stem.to_path_buf(),
            message: "nothing to draw: no modes".into(),
        })?;
    write_both(&plan, stem)
}

struct Shape {
    title: String,
    /// Rows (y) of columns (x), each in [-1, 1].
    cells: Vec<Vec<f64>>,
}

struct DmdPlan {
    eigenvalues: Vec<(f64, f64, f64)>,
    spectrum: Vec<(f64, f64)>,
    frequency_max_hz: f64,
    amplitude_range: (f64, f64),
    marks_hz: Vec<f64>,
    shapes: Vec<Shape>,
    caption: String,
}

/// The real part of `values`' first `ny x nx` layer averaged into at most [`SHAPE_CELLS`]
/// cells a side, scaled to its largest magnitude.
fn shape_cells(values: &[c64], ny: usize, nx: usize) -> Option<Vec<Vec<f64>>> {
    if ny == 0 || nx == 0 || values.len() < ny * nx {
        return None;
    }
    let (by, bx) = (ny.div_ceil(SHAPE_CELLS), nx.div_ceil(SHAPE_CELLS));
    let (my, mx) = (ny.div_ceil(by), nx.div_ceil(bx));
    let mut cells = vec![vec![0.0; mx]; my];
    for (r, row) in cells.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            let (mut sum, mut n) = (0.0, 0usize);
            for j in r * by..((r + 1) * by).min(ny) {
                for i in c * bx..((c + 1) * bx).min(nx) {
                    sum += values[j * nx + i].re;
                    n += 1;
                }
            }
            *v = sum / n.max(1) as f64;
        }
    }
    let peak = cells.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
    if peak > 0.0 {
        for v in cells.iter_mut().flatten() {
            *v /= peak;
        }
    }
    Some(cells)
}

/// Blue (negative) through white to red (positive).
fn diverging(v: f64) -> RGBColor {
    let t = v.clamp(-1.0, 1.0);
    let fade = |a: u8, t: f64| (255.0 - (255.0 - f64::from(a)) * t).round() as u8;
    if t >= 0.0 {
        RGBColor(fade(178, t), fade(24, t), fade(43, t))
    } else {
        RGBColor(fade(33, -t), fade(102, -t), fade(172, -t))
    }
}

impl DmdPlan {
    fn lay_out(
        d: &Dmd,
        shapes: &[ModeShape],
        frame_shape: &[usize],
        mark_hz: Option<f64>,
    ) -> Option<Self> {
        if d.modes.is_empty() {
            return None;
        }
        let peak = d.modes.iter().map(|m| m.amplitude).fold(0.0_f64, f64::max);
        let eigenvalues = d
            .modes
            .iter()
            .map(|m| {
                (
                    m.eigenvalue_re,
                    m.eigenvalue_im,
                    if peak > 0.0 { m.amplitude / peak } else { 0.0 },
                )
            })
            .collect();
        let spectrum: Vec<(f64, f64)> = d
            .modes
            .iter()
            .filter(|m| m.frequency_hz >= 0.0)
            .map(|m| (m.frequency_hz, m.amplitude.max(f64::MIN_POSITIVE)))
            .collect();
        let nyquist_hz = 0.5 / d.dt_s;
        let top = spectrum.iter().map(|p| p.0).fold(0.0_f64, f64::max);
        let frequency_max_hz = (1.1 * top).clamp(1e-3, nyquist_hz);
        let lo = spectrum.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = spectrum.iter().map(|p| p.1).fold(0.0_f64, f64::max);
        let amplitude_range = (lo.min(hi * 1e-6).max(f64::MIN_POSITIVE) * 0.5, hi * 2.0);
        let marks_hz = mark_hz
            .filter(|f| f.is_finite() && *f > 0.0)
            .map(|f| {
                (1..)
                    .map(|k| k as f64 * f)
                    .take_while(|x| *x <= frequency_max_hz)
                    .take(50)
                    .collect()
            })
            .unwrap_or_default();
        let n = frame_shape.len();
        let shapes = if n >= 2 {
            let (ny, nx) = (frame_shape[n - 2], frame_shape[n - 1]);
            shapes
                .iter()
                .take(SHAPES)
                .filter_map(|s| {
                    let m = d.modes.get(s.index)?;
                    Some(Shape {
                        title: format!(
                            "(c) mode {}, real part: {:.4} Hz, {:+.3} 1/s",
                            s.index, m.frequency_hz, m.growth_rate_1_s
                        ),
                        cells: shape_cells(s.values, ny, nx)?,
                    })
                })
                .collect()
        } else {
            Vec::new()
        };
        Some(Self {
            eigenvalues,
            spectrum,
            frequency_max_hz,
            amplitude_range,
            marks_hz,
            shapes,
            caption: format!(
                "{} frames every {:.4e} s, rank {} ({} delays), reconstruction error {:.2e}",
                d.frames, d.dt_s, d.rank.rank, d.hankel_delays, d.reconstruction_error
            ),
        })
    }

    fn draw_eigenvalues<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        let reach = self
            .eigenvalues
            .iter()
            .map(|e| e.0.hypot(e.1))
            .fold(1.0_f64, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(area)
            .caption("(a) eigenvalues on the unit circle", bold(TITLE_PX))
            .margin(14)
            .x_label_area_size(62)
            .y_label_area_size(90)
            .build_cartesian_2d(-reach..reach, -reach..reach)
            .map_err(de)?;
        house_mesh(chart.configure_mesh().x_desc("Re λ").y_desc("Im λ"))
            .x_labels(5)
            .y_labels(5)
            .draw()
            .map_err(de)?;
        let circle = (0..=360).map(|k| {
            let a = f64::from(k).to_radians();
            (a.cos(), a.sin())
        });
        chart
            .draw_series(LineSeries::new(circle, line(BLACK, 1)))
            .map_err(de)?;
        chart
            .draw_series(self.eigenvalues.iter().map(|&(re, im, w)| {
                Circle::new((re, im), 4 + (16.0 * w.sqrt()) as i32, MODE_COLOR.filled())
            }))
            .map_err(de)?;
        Ok(())
    }

    fn draw_spectrum<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        let (lo, hi) = self.amplitude_range;
        let mut chart = ChartBuilder::on(area)
            .caption("(b) amplitude against frequency", bold(TITLE_PX))
            .margin(14)
            .margin_right(34)
            .x_label_area_size(62)
            .y_label_area_size(110)
            .build_cartesian_2d(0.0..self.frequency_max_hz, (lo..hi).log_scale())
            .map_err(de)?;
        house_mesh(
            chart
                .configure_mesh()
                .x_desc("frequency [Hz]")
                .y_desc("amplitude |b|"),
        )
        .x_labels(8)
        .y_labels(5)
        .y_label_formatter(&|v: &f64| format!("{v:.0e}"))
        .draw()
        .map_err(de)?;
        for &f in &self.marks_hz {
            chart
                .draw_series(DashedLineSeries::new(
                    [(f, lo), (f, hi)],
                    10,
                    8,
                    line(MARK_COLOR, 2),
                ))
                .map_err(de)?;
        }
        for &(f, a) in &self.spectrum {
            chart
                .draw_series(LineSeries::new([(f, lo), (f, a)], line(MODE_COLOR, 2)))
                .map_err(de)?;
            chart
                .draw_series(std::iter::once(Circle::new((f, a), 6, MODE_COLOR.filled())))
                .map_err(de)?;
        }
        Ok(())
    }

    fn draw_shape<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        shape: &Shape,
    ) -> Result<(), String> {
        let (my, mx) = (shape.cells.len(), shape.cells.first().map_or(0, Vec::len));
        let mut chart = ChartBuilder::on(area)
            .caption(&shape.title, bold(TITLE_PX))
            .margin(14)
            .build_cartesian_2d(0..mx, 0..my)
            .map_err(de)?;
        chart
            .draw_series(shape.cells.iter().enumerate().flat_map(|(r, row)| {
                row.iter().enumerate().map(move |(c, &v)| {
                    Rectangle::new([(c, r), (c + 1, r + 1)], diverging(v).filled())
                })
            }))
            .map_err(de)?;
        Ok(())
    }
}

impl Figure for DmdPlan {
    fn size(&self) -> (u32, u32) {
        let shapes = if self.shapes.is_empty() { 0 } else { SHAPES_PX };
        (WIDTH_PX, 70 + PANEL_PX + shapes)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let (header, rest) = root.split_vertically(70);
        header
            .draw(&Text::new(self.caption.clone(), (40, 35), font(TITLE_PX)))
            .map_err(de)?;
        let (top, bottom) = rest.split_vertically(PANEL_PX);
        let (left, right) = top.split_horizontally(PANEL_PX);
        self.draw_eigenvalues(&left)?;
        self.draw_spectrum(&right)?;
        if !self.shapes.is_empty() {
            let cells = bottom.split_evenly((1, self.shapes.len()));
            for (area, shape) in cells.iter().zip(&self.shapes) {
                Self::draw_shape(area, shape)?;
            }
        }
        Ok(())
    }
}
