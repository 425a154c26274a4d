//! Figure "comparison": a simulated trial beside a recorded one (`flowtank compare`).
//!
//! Three panels over the recording's clock: (a) the envelopes and the reference, (b) the
//! commands, (c) the amplitude spectra of both tracking errors over the comparison window
//! (0-3 Hz, log scale: the slow oscillations, the flapping band), the window marked in (a)
//! and (b). Step order as the other figures: lay the data out into a plan (decimated traces,
//! spectra, ranges), then draw it once per backend (`style::write_both`).

use super::axes::tick_decimals;
use super::decimate::decimate;
use super::error::FigureError;
use super::style::{
    Figure, LEGEND_PX, REFERENCE_COLOR, TITLE_PX, bold, de, font, house_mesh, left_center, line,
    write_both,
};
use crate::analysis::comparison::{Comparison, TrialSignals};
use plotters::coord::Shift;
use plotters::prelude::*;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use std::path::{Path, PathBuf};

const RECORDED: RGBColor = RGBColor(20, 20, 20);
const SIMULATED: RGBColor = RGBColor(214, 96, 39);
const WIDTH_PX: u32 = 2000;
const PANEL_PX: u32 = 560;
const HEADER_PX: u32 = 90;
/// Points per trace after min/max decimation (enough for the 1.2 Hz ripple over 60 s).
const TRACE_POINTS: usize = 4000;
/// Highest frequency of the spectra panel [Hz].
const SPECTRUM_MAX_HZ: f64 = 3.0;

/// Writes the comparison figure as `<stem>.png` and `<stem>.svg`.
///
/// # Errors
/// [`FigureError`]: the files cannot be written, or the signals are empty.
pub fn comparison_figure(
    recorded: &TrialSignals,
    simulated: &TrialSignals,
    comparison: &Comparison,
    stem: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let plan = ComparisonPlan::lay_out(recorded, simulated, comparison).ok_or_else(|| {
        FigureError::Render {
            file: stem.to_path_buf(),
            message: "nothing to draw: a trial has no samples".into(),
        }
    })?;
    write_both(&plan, stem)
}

struct ComparisonPlan {
    window_s: [f64; 2],
    t_range: (f64, f64),
    envelope_range: (f64, f64),
    command_range: (f64, f64),
    envelopes: [Vec<(f64, f64)>; 2],
    reference: Vec<(f64, f64)>,
    commands: [Vec<(f64, f64)>; 2],
    spectra: [Vec<(f64, f64)>; 2],
    spectrum_range: (f64, f64),
    legend: [String; 2],
}

fn trace(t: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = t.iter().copied().zip(v.iter().copied()).collect();
    match (t.first(), t.last()) {
        (Some(&t0), Some(&t1)) if t1 > t0 => decimate(&pts, t0, t1, TRACE_POINTS / 2),
        _ => pts,
    }
}

fn range(series: &[&[(f64, f64)]]) -> Option<(f64, f64)> {
    let (lo, hi) = series
        .iter()
        .flat_map(|s| s.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo <= hi).then(|| {
        let pad = 0.05 * (hi - lo).max(1e-3);
        (lo - pad, hi + pad)
    })
}

/// Amplitude spectrum (Hann window, amplitude of the equivalent sine) up to
/// [`SPECTRUM_MAX_HZ`] of the error over the window.
fn error_spectrum(s: &TrialSignals, window_s: [f64; 2]) -> Vec<(f64, f64)> {
    let w = s.window(window_s[0], window_s[1]);
    let e = w.error_rad();
    let n = e.len();
    if n < 16 {
        return Vec::new();
    }
    let dt = (w.time_s[n - 1] - w.time_s[0]) / (n - 1) as f64;
    let mean = e.iter().sum::<f64>() / n as f64;
    let mut sum_w = 0.0;
    let mut buf: Vec<Complex<f64>> = e
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let h = 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / (n - 1) as f64).cos();
            sum_w += h;
            Complex::new((x - mean) * h, 0.0)
        })
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let df = 1.0 / (n as f64 * dt);
    buf.iter()
        .enumerate()
        .skip(1)
        .take_while(|(k, _)| *k as f64 * df <= SPECTRUM_MAX_HZ)
        .map(|(k, c)| (k as f64 * df, (2.0 * c.norm() / sum_w).max(1e-7)))
        .collect()
}

impl ComparisonPlan {
    fn lay_out(rec: &TrialSignals, sim: &TrialSignals, c: &Comparison) -> Option<Self> {
        let t0 = rec
            .time_s
            .first()
            .copied()?
            .min(sim.time_s.first().copied()?);
        let t1 = rec.time_s.last().copied()?.max(sim.time_s.last().copied()?);
        let envelopes = [
            trace(&rec.time_s, &rec.envelope_rad),
            trace(&sim.time_s, &sim.envelope_rad),
        ];
        let reference = trace(&rec.time_s, &rec.reference_rad);
        let commands = [
            trace(&rec.time_s, &rec.command),
            trace(&sim.time_s, &sim.command),
        ];
        let spectra = [
            error_spectrum(rec, c.window_s),
            error_spectrum(sim, c.window_s),
        ];
        let peak = spectra
            .iter()
            .flat_map(|s| s.iter().map(|p| p.1))
            .fold(1e-6_f64, f64::max);
        Some(Self {
            window_s: c.window_s,
            t_range: (t0, t1),
            envelope_range: range(&[&envelopes[0], &envelopes[1], &reference])?,
            command_range: range(&[&commands[0], &commands[1]])?,
            envelopes,
            reference,
            commands,
            spectra,
            spectrum_range: (peak * 1e-4, peak * 2.0),
            legend: [
                format!("recorded (RMSE {:.4} rad)", c.recorded.rmse_rad),
                format!("simulated (RMSE {:.4} rad)", c.simulated.rmse_rad),
            ],
        })
    }

    fn draw_header<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let entries = [
            (60, line(RECORDED, 3), false, self.legend[0].clone()),
            (760, line(SIMULATED, 3), false, self.legend[1].clone()),
            (
                1460,
                line(REFERENCE_COLOR, 2),
                true,
                "reference q*".to_owned(),
            ),
        ];
        for (x, style, dashed, label) in entries {
            let y = 45;
            let dashes: &[(i32, i32)] = if dashed {
                &[(0, 13), (22, 35), (44, 57)]
            } else {
                &[(0, 57)]
            };
            for &(a, b) in dashes {
                area.draw(&PathElement::new(vec![(x + a, y), (x + b, y)], style))
                    .map_err(de)?;
            }
            area.draw(&Text::new(label, (x + 72, y), left_center(font(LEGEND_PX))))
                .map_err(de)?;
        }
        Ok(())
    }

    fn draw_time_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        title: &str,
        y_desc: &str,
        y_range: (f64, f64),
        traces: [&[(f64, f64)]; 2],
        reference: Option<&[(f64, f64)]>,
    ) -> Result<(), String> {
        let (t0, t1) = self.t_range;
        let mut chart = ChartBuilder::on(area)
            .caption(title, bold(TITLE_PX))
            .margin(14)
            .margin_right(34)
            .x_label_area_size(62)
            .y_label_area_size(110)
            .build_cartesian_2d(t0..t1, y_range.0..y_range.1)
            .map_err(de)?;
        let decimals = tick_decimals(y_range.1 - y_range.0);
        let y_fmt = |v: &f64| format!("{v:.decimals$}");
        house_mesh(
            chart
                .configure_mesh()
                .x_desc("time of the recording [s]")
                .y_desc(y_desc),
        )
        .x_labels(13)
        .y_labels(6)
        .y_label_formatter(&y_fmt)
        .draw()
        .map_err(de)?;
        // the comparison window, shaded
        let shade = RGBColor(240, 240, 250).filled();
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(self.window_s[0], y_range.0), (self.window_s[1], y_range.1)],
                shade,
            )))
            .map_err(de)?;
        if let Some(r) = reference {
            chart
                .draw_series(DashedLineSeries::new(
                    r.iter().copied(),
                    14,
                    9,
                    line(REFERENCE_COLOR, 2),
                ))
                .map_err(de)?;
        }
        for (pts, color, width) in [(traces[0], RECORDED, 2), (traces[1], SIMULATED, 2)] {
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), line(color, width)))
                .map_err(de)?;
        }
        Ok(())
    }

    fn draw_spectra<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        let (lo, hi) = self.spectrum_range;
        let mut chart = ChartBuilder::on(area)
            .caption(
                "(c) amplitude spectrum of the error over the window",
                bold(TITLE_PX),
            )
            .margin(14)
            .margin_right(34)
            .x_label_area_size(62)
            .y_label_area_size(110)
            .build_cartesian_2d(0.0..SPECTRUM_MAX_HZ, (lo..hi).log_scale())
            .map_err(de)?;
        house_mesh(
            chart
                .configure_mesh()
                .x_desc("frequency [Hz]")
                .y_desc("amplitude [rad]"),
        )
        .x_labels(13)
        .y_labels(5)
        .y_label_formatter(&|v: &f64| format!("{v:.0e}"))
        .draw()
        .map_err(de)?;
        for (pts, color) in [(&self.spectra[0], RECORDED), (&self.spectra[1], SIMULATED)] {
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), line(color, 2)))
                .map_err(de)?;
        }
        Ok(())
    }
}

impl Figure for ComparisonPlan {
    fn size(&self) -> (u32, u32) {
        (WIDTH_PX, HEADER_PX + 3 * PANEL_PX)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let (header, rest) = root.split_vertically(HEADER_PX);
        self.draw_header(&header)?;
        let panels = rest.split_evenly((3, 1));
        self.draw_time_panel(
            &panels[0],
            "(a) envelope q and reference q*",
            "bending angle [rad]",
            self.envelope_range,
            [&self.envelopes[0], &self.envelopes[1]],
            Some(&self.reference),
        )?;
        self.draw_time_panel(
            &panels[1],
            "(b) controller output",
            "command",
            self.command_range,
            [&self.commands[0], &self.commands[1]],
            None,
        )?;
        self.draw_spectra(&panels[2])
    }
}
