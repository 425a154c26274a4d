//! Drawing of the two publication figures with plotters (bitmap and SVG backends).
//!
//! Both figures are first validated and laid out into a backend-independent plan
//! ([`TrackingPlan`], [`ErrorPlan`]), then drawn once per backend by [`Figure::draw`].

use std::ffi::OsString;
use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::kde::Kde;
use super::{FigureError, InputError, TrialSeries, TrialStatistic, describe_trial};
use crate::analysis::descriptive::quantile_sorted;

/// Width of one panel of the tracking figure \[px\].
pub const TRACKING_PANEL_WIDTH_PX: u32 = 800;
/// Height of one panel (one flow speed) of the tracking figure \[px\].
pub const TRACKING_PANEL_HEIGHT_PX: u32 = 376;
/// Height of the legend strip above the tracking grid, for up to two controllers \[px\]
/// (40 px more per further controller).
pub const TRACKING_HEADER_PX: u32 = 120;
/// Height of the error-statistics figure \[px\].
pub const ERROR_FIGURE_HEIGHT_PX: u32 = 780;

/// Controllers drawn in this order (columns, violins, boxes); others follow in order of
/// first appearance.
const KNOWN_CONTROLLERS: [&str; 2] = ["PID", "PID-LRLES"];
/// Okabe-Ito colour-blind-safe palette: PID vermillion, PID-LRLES blue, then the others.
const PALETTE: [RGBColor; 6] = [
    RGBColor(213, 94, 0),
    RGBColor(0, 114, 178),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];
const REFERENCE_COLOR: RGBColor = RGBColor(30, 30, 30);
const GRID_BOLD: RGBColor = RGBColor(205, 205, 205);
const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);
const TITLE_PX: u32 = 30;
const AXIS_DESC_PX: u32 = 26;
const TICK_PX: u32 = 24;
const LEGEND_PX: u32 = 24;
/// At most this many flow speeds (rows, violin groups) per figure.
const MAX_SPEEDS: usize = 40;
/// At most this many controllers (columns, violins per group) per figure.
const MAX_CONTROLLERS: usize = 8;
/// Min/max buckets per trace across the time axis (about 2 per horizontal pixel).
const DECIMATION_BUCKETS: usize = 1400;
/// Points of each violin outline.
const VIOLIN_POINTS: usize = 256;
/// Violin tails extend this many bandwidths past the extreme samples (seaborn's `cut=2`).
const VIOLIN_CUT: f64 = 2.0;

/// The colour of `controller` in both figures, given the ordered controllers of the figure:
/// "PID" is always vermillion and "PID-LRLES" blue.
pub fn controller_color(controller: &str, controllers: &[String]) -> RGBColor {
    if let Some(k) = KNOWN_CONTROLLERS.iter().position(|c| *c == controller) {
        return PALETTE[k];
    }
    let others = controllers
        .iter()
        .filter(|c| !KNOWN_CONTROLLERS.contains(&c.as_str()));
    let k = others.take_while(|c| *c != controller).count();
    PALETTE[KNOWN_CONTROLLERS.len() + k % (PALETTE.len() - KNOWN_CONTROLLERS.len())]
}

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

/// Size \[px\] of the tracking figure for `speeds` rows and `controllers` columns.
pub fn tracking_figure_size(speeds: usize, controllers: usize) -> (u32, u32) {
    let cols = controllers.max(1) as u32;
    let rows = speeds.max(1) as u32;
    (
        cols * TRACKING_PANEL_WIDTH_PX,
        header_height(controllers) + rows * TRACKING_PANEL_HEIGHT_PX,
    )
}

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

// ------------------------------------------------------------------------------------------
// common machinery

/// A laid-out figure that can be drawn on any plotters backend.
trait Figure {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Stringify a plotters error.
fn de<E: Display>(e: E) -> String {
    e.to_string()
}

/// `stem` + `extension` (not `with_extension`, which would eat a dot in the stem's name).
fn with_suffix(stem: &Path, extension: &str) -> PathBuf {
    let mut s: OsString = stem.as_os_str().to_owned();
    s.push(".");
    s.push(extension);
    PathBuf::from(s)
}

/// Registers the embedded DejaVu Sans as plotters' `sans-serif` family, once per process (see
/// the module documentation of `report` for why).
fn ensure_fonts() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            for (style, bytes) in [
                (FontStyle::Normal, dejavu::sans::regular()),
                (FontStyle::Bold, dejavu::sans::bold()),
            ] {
                plotters::style::register_font("sans-serif", style, bytes).map_err(|_| {
                    format!(
                        "the embedded DejaVu Sans ({}) is not a valid font",
                        style.as_str()
                    )
                })?;
            }
            Ok(())
        })
        .clone()
}

fn write_both<F: Figure>(figure: &F, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    let png = with_suffix(stem, "png");
    let svg = with_suffix(stem, "svg");
    if let Some(parent) = png.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|source| FigureError::Io {
            file: png.clone(),
            source,
        })?;
    }
    let size = figure.size();
    {
        let render = |message| FigureError::Render {
            file: png.clone(),
            message,
        };
        ensure_fonts().map_err(render)?;
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        figure.draw(&root).map_err(render)?;
        root.present().map_err(de).map_err(render)?;
    }
    {
        let render = |message| FigureError::Render {
            file: svg.clone(),
            message,
        };
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        figure.draw(&root).map_err(render)?;
        root.present().map_err(de).map_err(render)?;
    }
    Ok(vec![png, svg])
}

fn font(px: u32) -> TextStyle<'static> {
    (FontFamily::SansSerif, px).into_font().color(&BLACK)
}

fn bold(px: u32) -> TextStyle<'static> {
    // not `.into_font().style(Bold)`: plotters' `FontDesc::style` keeps the regular glyphs
    FontDesc::new(FontFamily::SansSerif, f64::from(px), FontStyle::Bold).color(&BLACK)
}

fn left_center(style: TextStyle<'static>) -> TextStyle<'static> {
    style.pos(Pos::new(HPos::Left, VPos::Center))
}

/// The colour blended towards white by `amount` (0: unchanged, 1: white).
fn lighten(c: RGBColor, amount: f64) -> RGBColor {
    let mix = |v: u8| {
        (f64::from(v) + (255.0 - f64::from(v)) * amount)
            .round()
            .clamp(0.0, 255.0) as u8
    };
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

fn line(color: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: color.to_rgba(),
        filled: false,
        stroke_width: width,
    }
}

/// Key of a flow speed for grouping: micrometres per second.
fn speed_key(v: f64) -> i64 {
    (v * 1e6).round() as i64
}

/// Controllers in figure order: the known ones first, then the others by first appearance.
fn order_controllers<'a>(names: impl Iterator<Item = &'a str> + Clone) -> Vec<String> {
    let mut out: Vec<String> = KNOWN_CONTROLLERS
        .iter()
        .filter(|k| names.clone().any(|n| n == **k))
        .map(|k| k.to_string())
        .collect();
    for n in names {
        if !out.iter().any(|o| o == n) {
            out.push(n.to_string());
        }
    }
    out
}

/// Sorted distinct flow speeds (by [`speed_key`]).
fn order_speeds(speeds: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = speeds.collect();
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| speed_key(*a) == speed_key(*b));
    v
}

fn check_counts(speeds: usize, controllers: usize) -> Result<(), InputError> {
    for (what, count, max) in [
        ("flow speeds", speeds, MAX_SPEEDS),
        ("controllers", controllers, MAX_CONTROLLERS),
    ] {
        if count > max {
            return Err(InputError::TooMany { what, count, max });
        }
    }
    Ok(())
}

fn check_finite(item: &str, field: &str, values: &[f64]) -> Result<(), InputError> {
    match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((i, &value)) => Err(InputError::NotFinite {
            item: item.to_string(),
            field: format!("{field}[{i}]"),
            value,
        }),
        None => Ok(()),
    }
}

fn check_scalar(item: &str, field: &'static str, value: f64) -> Result<(), InputError> {
    if !value.is_finite() {
        return Err(InputError::NotFinite {
            item: item.to_string(),
            field: field.to_string(),
            value,
        });
    }
    if value < 0.0 {
        return Err(InputError::Negative {
            item: item.to_string(),
            field,
            value,
        });
    }
    Ok(())
}

fn check_identity(item: &str, controller: &str, flow_speed_m_s: f64) -> Result<(), InputError> {
    check_scalar(item, "flow_speed_m_s", flow_speed_m_s)?;
    if controller.trim().is_empty() {
        return Err(InputError::EmptyController {
            item: item.to_string(),
        });
    }
    Ok(())
}

fn check_unique<'a>(ids: impl Iterator<Item = (&'a str, f64, usize)>) -> Result<(), InputError> {
    let mut seen: Vec<(&str, i64, usize)> = Vec::new();
    for (c, v, t) in ids {
        let key = (c, speed_key(v), t);
        if seen.contains(&key) {
            return Err(InputError::Duplicate {
                item: describe_trial(c, v, t),
            });
        }
        seen.push(key);
    }
    Ok(())
}

/// (min, max) of the values, widened by `pad` of the span on each side; a zero span becomes
/// a small interval around the value.
fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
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
fn tick_decimals(span: f64) -> usize {
    if span <= 0.0 || !span.is_finite() {
        return 3;
    }
    (1.0 - span.log10().floor()).clamp(0.0, 6.0) as usize
}

/// Reduces a trace to the first, minimum, maximum and last sample of each of `buckets` equal
/// time bins over [t0, t1], which keeps its drawn appearance (the envelope of a fast
/// oscillation) with a bounded number of points.
fn decimate(points: &[(f64, f64)], t0: f64, t1: f64, buckets: usize) -> Vec<(f64, f64)> {
    if points.len() <= 4 * buckets || t1 <= t0 {
        return points.to_vec();
    }
    let width = (t1 - t0) / buckets as f64;
    let mut out = Vec::with_capacity(4 * buckets + 4);
    let mut rest = points;
    while let Some(&(t_first, _)) = rest.first() {
        let end = t0 + (((t_first - t0) / width).floor() + 1.0) * width;
        let n = rest.iter().skip(1).take_while(|p| p.0 < end).count() + 1;
        let (bucket, tail) = rest.split_at(n.min(rest.len()));
        let mut idx = [0, 0, 0, bucket.len() - 1];
        for (i, p) in bucket.iter().enumerate() {
            if p.1 < bucket[idx[1]].1 {
                idx[1] = i;
            }
            if p.1 > bucket[idx[2]].1 {
                idx[2] = i;
            }
        }
        idx.sort_unstable();
        let mut last = None;
        for i in idx {
            if last != Some(i) {
                out.push(bucket[i]);
                last = Some(i);
            }
        }
        rest = tail;
    }
    out
}

// ------------------------------------------------------------------------------------------
// tracking figure

struct Traces {
    angle: Vec<(f64, f64)>,
    envelope: Vec<(f64, f64)>,
    reference: Vec<(f64, f64)>,
}

struct TrackingPlan {
    speeds: Vec<f64>,
    controllers: Vec<String>,
    /// \[row\]\[column\]: the representative trial's traces, `None` where no trial was given.
    cells: Vec<Vec<Option<(usize, Traces)>>>,
    t_range: (f64, f64),
    y_range: (f64, f64),
}

fn validate_series(s: &TrialSeries) -> Result<(), InputError> {
    let item = describe_trial(&s.controller, s.flow_speed_m_s, s.trial);
    check_identity(&item, &s.controller, s.flow_speed_m_s)?;
    let n = s.time_s.len();
    if n == 0 {
        return Err(InputError::EmptyField {
            item,
            field: "time_s",
        });
    }
    for (field, values) in [
        ("bending_angle_rad", &s.bending_angle_rad),
        ("envelope_rad", &s.envelope_rad),
        ("reference_rad", &s.reference_rad),
    ] {
        if values.len() != n {
            return Err(InputError::LengthMismatch {
                item,
                field,
                len: values.len(),
                expected: n,
            });
        }
    }
    for (field, values) in [
        ("time_s", &s.time_s),
        ("bending_angle_rad", &s.bending_angle_rad),
        ("envelope_rad", &s.envelope_rad),
        ("reference_rad", &s.reference_rad),
    ] {
        check_finite(&item, field, values)?;
    }
    if let Some((i, w)) = s.time_s.windows(2).enumerate().find(|(_, w)| w[1] <= w[0]) {
        return Err(InputError::TimeNotIncreasing {
            item,
            index: i + 1,
            previous: w[0],
            value: w[1],
        });
    }
    Ok(())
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

// ------------------------------------------------------------------------------------------
// error-statistics figure

/// Quartiles and Tukey whiskers (most extreme samples within 1.5 IQR of the box).
#[derive(Debug, Clone, Copy)]
struct BoxStats {
    q1: f64,
    median: f64,
    q3: f64,
    whisker_lo: f64,
    whisker_hi: f64,
}

impl BoxStats {
    /// Of sorted, non-empty, finite data.
    fn of_sorted(sorted: &[f64]) -> Option<Self> {
        let q1 = quantile_sorted(sorted, 0.25)?;
        let median = quantile_sorted(sorted, 0.5)?;
        let q3 = quantile_sorted(sorted, 0.75)?;
        let iqr = q3 - q1;
        let whisker_lo = sorted
            .iter()
            .copied()
            .find(|&v| v >= q1 - 1.5 * iqr)
            .unwrap_or(q1);
        let whisker_hi = sorted
            .iter()
            .rev()
            .copied()
            .find(|&v| v <= q3 + 1.5 * iqr)
            .unwrap_or(q3);
        Some(Self {
            q1,
            median,
            q3,
            whisker_lo,
            whisker_hi,
        })
    }
}

struct Violin {
    /// (error \[rad\], density / peak density) along the outline; empty for a point mass.
    outline: Vec<(f64, f64)>,
    stats: BoxStats,
}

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

fn validate_statistic(s: &TrialStatistic) -> Result<(), InputError> {
    let item = describe_trial(&s.controller, s.flow_speed_m_s, s.trial);
    check_identity(&item, &s.controller, s.flow_speed_m_s)?;
    check_scalar(&item, "rmse_rad", s.rmse_rad)?;
    if s.errors_rad.is_empty() {
        return Err(InputError::EmptyField {
            item,
            field: "errors_rad",
        });
    }
    check_finite(&item, "errors_rad", &s.errors_rad)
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
                        let stats = BoxStats::of_sorted(&pooled)?;
                        let outline = match Kde::silverman(&pooled) {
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
                        extent.extend(outline.iter().map(|p| p.0));
                        extent.extend(pooled.first().copied());
                        extent.extend(pooled.last().copied());
                        Some(Violin { outline, stats })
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
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .margin(14)
            .legend_area_size(40)
            .label_font(font(LEGEND_PX))
            .background_style(WHITE.mix(0.9))
            .border_style(line(RGBColor(150, 150, 150), 1))
            .draw()
            .map_err(de)?;
        Ok(())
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

/// An axis of `n` categories at 0, 1, ..., n - 1 over [-0.5, n - 0.5], ticked at the
/// categories only (plotters' `WithKeyPoints` over f64 cannot use `configure_mesh`).
#[derive(Debug, Clone, Copy)]
struct CategoryAxis(usize);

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

type ViolinChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<CategoryAxis, RangedCoordf64>>;

fn draw_violin<DB: DrawingBackend>(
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

/// The label of category `x` of a category axis (ticks at integers; none between them).
fn category_label(labels: &[String], x: f64) -> String {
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
    fn decimation_keeps_extremes_and_bounds_the_points() {
        let pts: Vec<(f64, f64)> = (0..30_001)
            .map(|i| {
                let t = i as f64 / 1000.0;
                (
                    t,
                    (2.0 * std::f64::consts::PI * 1.2 * t).sin() * (1.0 + t / 30.0),
                )
            })
            .collect();
        let d = decimate(&pts, 0.0, 30.0, 500);
        assert!(d.len() <= 4 * 501, "{}", d.len());
        assert!(d.windows(2).all(|w| w[1].0 > w[0].0), "time order is kept");
        let max = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert_eq!(max(&d), max(&pts));
        assert_eq!(min(&d), min(&pts));
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        let short = &pts[..100];
        assert_eq!(decimate(short, 0.0, 30.0, 500), short.to_vec());
    }

    #[test]
    fn box_statistics_follow_tukey() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 100.0];
        let b = BoxStats::of_sorted(&v).unwrap();
        assert_eq!((b.q1, b.median, b.q3), (3.0, 5.0, 7.0));
        assert_eq!((b.whisker_lo, b.whisker_hi), (1.0, 8.0));
        assert!(BoxStats::of_sorted(&[]).is_none());
    }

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
