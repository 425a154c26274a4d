//! Figure "programme map": one metric of the Strouhal programme (St, the mean pitch torque on
//! the mast, ...) over its grid of caudal-fin presets at one flow speed and one controller,
//! aspect ratio AR across and heterocercal asymmetry eps up, one coloured and labelled cell per
//! preset. The presets are categories placed in the order given, not a linear axis, because the
//! programme's grid need not be evenly spaced. Step order as the other figures: validate, lay
//! out a plan, draw it once per backend (`style::write_both`).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontTransform;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::style::{
    Figure, TICK_PX, TITLE_PX, bold, de, font, house_mesh, left_center, line, write_both,
};
use super::{FigureError, InputError};

/// Size of the figure \[px\].
pub const PROGRAMME_MAP_SIZE_PX: (u32, u32) = (1200, 900);

/// One metric over the (AR, eps) grid at one flow speed.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgrammeMap {
    /// Figure title, e.g. "St at 32.6 cm/s, PID-LRLES".
    pub title: String,
    /// The metric and its unit, for the colour bar, e.g. "St" or "mean pitch torque [N m]".
    pub metric: String,
    /// Column values (x), in the order to draw.
    pub aspect_ratios: Vec<f64>,
    /// Row values (y), in the order to draw (first row at the bottom).
    pub asymmetries: Vec<f64>,
    /// `values[row][col]`: the mean at (asymmetries[row], aspect_ratios[col]); None where no
    /// trial completed.
    pub values: Vec<Vec<Option<f64>>>,
    /// Cells whose value lies in [band[0], band[1]] get a thick black outline and the legend
    /// "efficient band 0.2–0.4" (formatted from the band); None: no band.
    pub band: Option<[f64; 2]>,
}

/// Writes `<stem>.png` and `<stem>.svg` and returns both paths.
///
/// # Errors
/// [`FigureError::Input`] for no row or column, a `values` grid that is not rows x columns, no
/// completed cell, a non-finite value, AR or eps, or a band that is not finite or is inverted;
/// otherwise as the other figures.
pub fn programme_map_figure(
    map: &ProgrammeMap,
    path_stem: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let plan = Plan::new(map).map_err(|problem| FigureError::Input {
        stem: path_stem.to_path_buf(),
        problem,
    })?;
    write_both(&plan, path_stem)
}

/// Width of the colour bar's column at the right and height of the legend strip \[px\].
const BAR_COLUMN_PX: u32 = 250;
const LEGEND_STRIP_PX: u32 = 56;
/// Width of a band outline \[px\]; nothing else in the figure is stroked this wide, so that the
/// outlines can be told apart in the SVG.
const BAND_STROKE_PX: u32 = 4;
/// A cell without a completed trial.
const MISSING: RGBColor = RGBColor(215, 215, 215);
/// Viridis at 0, 1/8, ..., 1: perceptually uniform, legible in grey and to colour-blind readers.
const VIRIDIS: [u32; 9] = [
    0x440154, 0x472c7a, 0x3b528b, 0x2c728e, 0x21918c, 0x28ae80, 0x5ec962, 0xaddc30, 0xfde725,
];
/// Blue-white-red (ColorBrewer RdBu) from -max to +max, white at 0.
const DIVERGING: [u32; 5] = [0x2166ac, 0x92c5de, 0xf7f7f7, 0xf4a582, 0xb2182b];

/// How a value becomes a colour.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scale {
    /// All values of one sign: viridis from the least to the greatest.
    Sequential { lo: f64, hi: f64 },
    /// Both signs: symmetric about 0, so that white means zero and the sign reads at a glance.
    Diverging { max_abs: f64 },
}

impl Scale {
    fn of(values: &[f64]) -> Self {
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo < 0.0 && hi > 0.0 {
            Self::Diverging {
                max_abs: hi.max(-lo),
            }
        } else {
            Self::Sequential { lo, hi }
        }
    }

    /// The values at the colour bar's bottom and top.
    fn ends(self) -> (f64, f64) {
        match self {
            Self::Sequential { lo, hi } => (lo, hi),
            Self::Diverging { max_abs } => (-max_abs, max_abs),
        }
    }

    fn color(self, v: f64) -> RGBColor {
        let (lo, hi) = self.ends();
        // a single value (lo == hi) takes the middle of the map
        let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
        let stops: &[u32] = match self {
            Self::Sequential { .. } => &VIRIDIS,
            Self::Diverging { .. } => &DIVERGING,
        };
        let x = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
        let k = (x.floor() as usize).min(stops.len() - 2);
        let (a, b, f) = (stops[k], stops[k + 1], x - k as f64);
        // channel `shift` of the two stops, mixed
        let mix = |shift: u32| {
            let (p, q) = (
                f64::from((a >> shift) & 0xff),
                f64::from((b >> shift) & 0xff),
            );
            (p + (q - p) * f).round() as u8
        };
        RGBColor(mix(16), mix(8), mix(0))
    }
}

/// Black text on light cells, white on dark ones (Rec. 709 luma).
fn text_color(c: RGBColor) -> RGBColor {
    let luma = 0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2);
    if luma > 128.0 { BLACK } else { WHITE }
}

/// `v` to 4 significant digits, in scientific notation where a fixed one would be long.
fn significant4(v: f64) -> String {
    let magnitude = v.abs().log10().floor();
    if v == 0.0 {
        "0".to_owned()
    } else if (-3.0..5.0).contains(&magnitude) {
        format!("{v:.*}", (3.0 - magnitude).max(0.0) as usize)
    } else {
        format!("{v:.3e}")
    }
}

/// A grid value as a tick label: at most 3 decimals, no trailing zeros.
fn short(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0" } else { s }.to_owned()
}

/// The tick label at `v`: the grid value at a cell centre (an integer position), none between.
fn category_label(axis: &[f64], v: f64) -> String {
    let k = v.round();
    let centre = (v - k).abs() < 1e-6 && k >= 0.0;
    centre
        .then(|| axis.get(k as usize).map(|&x| short(x)))
        .flatten()
        .unwrap_or_default()
}

fn check_finite(item: &str, field: String, value: f64) -> Result<(), InputError> {
    if value.is_finite() {
        return Ok(());
    }
    let item = item.to_owned();
    Err(InputError::NotFinite { item, field, value })
}

struct Plan<'a> {
    map: &'a ProgrammeMap,
    scale: Scale,
}

impl<'a> Plan<'a> {
    fn new(map: &'a ProgrammeMap) -> Result<Self, InputError> {
        let (rows, cols) = (map.asymmetries.len(), map.aspect_ratios.len());
        for (what, n) in [
            ("aspect ratios (columns)", cols),
            ("asymmetries (rows)", rows),
        ] {
            if n == 0 {
                return Err(InputError::Empty { what });
            }
        }
        let axes = [
            ("aspect_ratios", &map.aspect_ratios),
            ("asymmetries", &map.asymmetries),
        ];
        for (name, axis) in axes {
            for (i, &v) in axis.iter().enumerate() {
                check_finite("programme map", format!("{name}[{i}]"), v)?;
            }
        }
        let mismatch = |field, len, expected| InputError::ShapeMismatch {
            item: format!("programme map ({rows} ε rows x {cols} AR columns)"),
            field,
            len,
            expected,
        };
        if map.values.len() != rows {
            return Err(mismatch("values (rows)", map.values.len(), rows));
        }
        if let Some(row) = map.values.iter().find(|row| row.len() != cols) {
            return Err(mismatch("values (a row's columns)", row.len(), cols));
        }
        let mut present = Vec::with_capacity(rows * cols);
        for (r, row) in map.values.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                if let Some(v) = *v {
                    let (eps, ar) = (short(map.asymmetries[r]), short(map.aspect_ratios[c]));
                    let item = format!("cell ε = {eps}, AR = {ar}");
                    check_finite(&item, format!("values[{r}][{c}]"), v)?;
                    present.push(v);
                }
            }
        }
        if present.is_empty() {
            // nothing to colour: the colour bar would have no range
            let what = "completed cells (every value is None)";
            return Err(InputError::Empty { what });
        }
        if let Some([lo, hi]) = map.band {
            let item = format!("band [{lo}, {hi}]");
            check_finite(&item, "band[0]".to_owned(), lo)?;
            check_finite(&item, "band[1]".to_owned(), hi)?;
            if lo > hi {
                let (field, value) = ("band[1] − band[0]", hi - lo);
                return Err(InputError::Negative { item, field, value });
            }
        }
        let scale = Scale::of(&present);
        Ok(Self { map, scale })
    }

    fn in_band(&self, v: Option<f64>) -> bool {
        matches!((self.map.band, v), (Some([lo, hi]), Some(v)) if (lo..=hi).contains(&v))
    }

    /// The colour bar in the right-hand column, level with the plot area's rows `plot_y`.
    fn draw_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        plot_y: std::ops::Range<i32>,
    ) -> Result<(), String> {
        let top = area.get_pixel_range().1.start;
        let (y0, y1, x0, x1) = (plot_y.start - top, plot_y.end - top, 30, 70);
        let (lo, hi) = self.scale.ends();
        let strips = 120;
        let y_at = |k: i32| y1 - (y1 - y0) * k / strips;
        for k in 0..strips {
            let v = lo + (f64::from(k) + 0.5) / f64::from(strips) * (hi - lo);
            let strip = Rectangle::new(
                [(x0, y_at(k + 1)), (x1, y_at(k))],
                self.scale.color(v).filled(),
            );
            area.draw(&strip).map_err(de)?;
        }
        area.draw(&Rectangle::new([(x0, y0), (x1, y1)], line(BLACK, 1)))
            .map_err(de)?;
        let mut ticks = vec![(hi, y0), (lo, y1)];
        if let Scale::Diverging { .. } = self.scale {
            ticks.push((0.0, (y0 + y1) / 2));
        }
        for (v, y) in ticks {
            let tick = EmptyElement::at((x1, y))
                + PathElement::new(vec![(0, 0), (8, 0)], line(BLACK, 1))
                + Text::new(significant4(v), (12, 0), left_center(font(TICK_PX)));
            area.draw(&tick).map_err(de)?;
        }
        let centred = Pos::new(HPos::Center, VPos::Center);
        let name = font(TICK_PX)
            .transform(FontTransform::Rotate270)
            .pos(centred);
        let at = (area.dim_in_pixel().0 as i32 - 30, (y0 + y1) / 2);
        area.draw(&Text::new(self.map.metric.clone(), at, name))
            .map_err(de)
    }

    /// The band's legend entry, bottom left.
    fn draw_legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let Some([lo, hi]) = self.map.band else {
            return Ok(());
        };
        let label = format!("efficient band {}–{}", short(lo), short(hi));
        // a frame of two filled rectangles, not a stroked outline, so that the SVG's outlines
        // of BAND_STROKE_PX are the cells' alone
        let entry = EmptyElement::at((140, (LEGEND_STRIP_PX / 2) as i32))
            + Rectangle::new([(0, -14), (44, 14)], BLACK.filled())
            + Rectangle::new([(4, -10), (40, 10)], WHITE.filled())
            + Text::new(label, (56, 0), left_center(font(TICK_PX)));
        area.draw(&entry).map_err(de)
    }
}

impl Figure for Plan<'_> {
    fn size(&self) -> (u32, u32) {
        PROGRAMME_MAP_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let body = root.titled(&self.map.title, bold(TITLE_PX)).map_err(de)?;
        let (body_w, body_h) = body.dim_in_pixel();
        let (body, legend) = body.split_vertically(body_h - LEGEND_STRIP_PX);
        let (left, bar) = body.split_horizontally(body_w - BAR_COLUMN_PX);
        let (cols, rows) = (self.map.aspect_ratios.len(), self.map.asymmetries.len());
        let mut chart = ChartBuilder::on(&left)
            .margin(20)
            .x_label_area_size(80)
            .y_label_area_size(110)
            .build_cartesian_2d(-0.5..(cols as f64 - 0.5), -0.5..(rows as f64 - 0.5))
            .map_err(de)?;
        let x_fmt = |v: &f64| category_label(&self.map.aspect_ratios, *v);
        let y_fmt = |v: &f64| category_label(&self.map.asymmetries, *v);
        house_mesh(
            chart
                .configure_mesh()
                .x_desc("aspect ratio AR = s²/A")
                .y_desc("asymmetry ε = (upper − lower)/(upper + lower)"),
        )
        // the cells cover the plot area; step-1 key points (at most n + 1) fall on the centres
        .disable_mesh()
        .x_labels(cols + 1)
        .y_labels(rows + 1)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .draw()
        .map_err(de)?;
        let plot = chart.plotting_area();
        let (px, py) = plot.get_pixel_range();
        // the cells' labels shrink with the cells so that "-1.234e-3" still fits
        let cell_w = (px.end - px.start) as u32 / cols as u32;
        let cell_h = (py.end - py.start) as u32 / rows as u32;
        let label_px = (cell_w / 5).min(cell_h / 2).clamp(10, TICK_PX);
        let centred = Pos::new(HPos::Center, VPos::Center);
        let cells = self.map.values.iter().enumerate().flat_map(|(r, row)| {
            row.iter()
                .enumerate()
                .map(move |(c, v)| (c as f64, r as f64, *v))
        });
        for (x, y, v) in cells.clone() {
            let fill = v.map_or(MISSING, |v| self.scale.color(v));
            plot.draw(&Rectangle::new(
                [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                fill.filled(),
            ))
            .map_err(de)?;
            let (ink, label) = (text_color(fill), v.map_or("n/a".to_owned(), significant4));
            let style = font(label_px).color(&ink).pos(centred);
            plot.draw(&Text::new(label, (x, y), style)).map_err(de)?;
        }
        // inset from the cell's edges, so that outlines of neighbouring cells stay apart
        let h = 0.47;
        for (x, y, _) in cells.filter(|&(_, _, v)| self.in_band(v)) {
            let (a, b, c, d) = (x - h, x + h, y - h, y + h);
            // a path, not a Rectangle, as plotters' SVG rectangles drop the stroke width; it
            // starts mid-edge so that every corner is a join
            let corners = vec![(x, c), (b, c), (b, d), (a, d), (a, c), (x, c)];
            plot.draw(&PathElement::new(corners, line(BLACK, BAND_STROKE_PX)))
                .map_err(de)?;
        }
        self.draw_bar(&bar, py)?;
        self.draw_legend(&legend)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// St over AR 1, 2, 3 and eps -0.2, 0, 0.2: one cell missing, 4 cells in 0.2–0.4.
    fn st_map(band: Option<[f64; 2]>) -> ProgrammeMap {
        let values = [
            [0.15, 0.25, 0.35],
            [0.22, f64::NAN, 0.45],
            [0.5, 0.39, 0.41],
        ];
        ProgrammeMap {
            title: "St at 32.6 cm/s, PID-LRLES".to_owned(),
            metric: "St".to_owned(),
            aspect_ratios: vec![1.0, 2.0, 3.0],
            asymmetries: vec![-0.2, 0.0, 0.2],
            values: values
                .map(|row| row.map(|v| (!v.is_nan()).then_some(v)).to_vec())
                .to_vec(),
            band,
        }
    }

    fn stem(name: &str) -> PathBuf {
        let dir = format!("flowtank-programme-map-{}", std::process::id());
        std::env::temp_dir().join(dir).join(name)
    }

    fn refusal(map: &ProgrammeMap, name: &str) -> InputError {
        match programme_map_figure(map, &stem(name)) {
            Err(FigureError::Input { problem, .. }) => problem,
            other => panic!("expected an input error, got {other:?}"),
        }
    }

    #[test]
    fn a_3x3_map_with_a_band_writes_a_non_empty_png_and_svg() {
        let paths = programme_map_figure(&st_map(Some([0.2, 0.4])), &stem("written")).unwrap();
        assert_eq!(paths, [stem("written.png"), stem("written.svg")]);
        for path in &paths {
            let bytes = std::fs::metadata(path).unwrap().len();
            assert!(bytes > 0, "{} is empty", path.display());
        }
    }

    #[test]
    fn the_svg_outlines_exactly_the_cells_in_the_band() {
        // plotters writes a path's width as stroke-width="4"; nothing else is as wide
        let outlines = |band, name| {
            let paths = programme_map_figure(&st_map(band), &stem(name)).unwrap();
            let svg = std::fs::read_to_string(&paths[1]).unwrap();
            svg.matches(&format!("stroke-width=\"{BAND_STROKE_PX}\""))
                .count()
        };
        assert_eq!(outlines(Some([0.2, 0.4]), "band"), 4);
        assert_eq!(outlines(Some([0.4, 0.5]), "upper-band"), 3);
        assert_eq!(outlines(None, "no-band"), 0);
    }

    #[test]
    fn a_nan_value_is_refused_naming_its_cell_and_nothing_is_written() {
        let mut map = st_map(None);
        map.values[1][2] = Some(f64::NAN);
        let problem = refusal(&map, "nan");
        assert!(matches!(&problem, InputError::NotFinite { field, .. } if field == "values[1][2]"));
        assert!(problem.to_string().contains("ε = 0, AR = 3"), "{problem}");
        assert!(!stem("nan.png").exists());
    }

    #[test]
    fn a_values_grid_of_the_wrong_shape_is_refused() {
        let mut short_row = st_map(None);
        short_row.values[2].pop();
        let InputError::ShapeMismatch {
            field,
            len,
            expected,
            ..
        } = refusal(&short_row, "short")
        else {
            panic!("a short row is not a length mismatch");
        };
        assert_eq!((field, len, expected), ("values (a row's columns)", 2, 3));
        let mut extra_row = st_map(None);
        extra_row.values.push(vec![None; 3]);
        let problem = refusal(&extra_row, "extra-row");
        assert!(matches!(
            problem,
            InputError::ShapeMismatch {
                len: 4,
                expected: 3,
                ..
            }
        ));
    }

    #[test]
    fn empty_axes_a_non_finite_ar_and_bad_bands_are_refused() {
        let mut no_columns = st_map(None);
        no_columns.aspect_ratios.clear();
        assert!(matches!(
            refusal(&no_columns, "no-columns"),
            InputError::Empty { .. }
        ));
        let mut infinite_ar = st_map(None);
        infinite_ar.aspect_ratios[1] = f64::INFINITY;
        let problem = refusal(&infinite_ar, "infinite-ar");
        assert!(
            matches!(problem, InputError::NotFinite { field, .. } if field == "aspect_ratios[1]")
        );
        let inverted = refusal(&st_map(Some([0.4, 0.2])), "inverted-band");
        assert!(matches!(inverted, InputError::Negative { .. }));
        let nan = refusal(&st_map(Some([0.2, f64::NAN])), "nan-band");
        assert!(matches!(nan, InputError::NotFinite { field, .. } if field == "band[1]"));
    }

    #[test]
    fn a_signed_grid_uses_the_diverging_map_white_at_zero() {
        let mut map = st_map(None);
        map.values[0][0] = Some(-0.3);
        let scale = Plan::new(&map).unwrap().scale;
        assert_eq!(scale, Scale::Diverging { max_abs: 0.5 });
        let (zero, cold, hot) = (scale.color(0.0), scale.color(-0.5), scale.color(0.5));
        assert!(zero.0.min(zero.1).min(zero.2) >= 240, "{zero:?}");
        assert!(cold.2 > cold.0 && hot.0 > hot.2, "{cold:?} {hot:?}");
        // one sign: sequential, whose middle is not white
        let sequential = Plan::new(&st_map(None)).unwrap().scale;
        assert!(matches!(sequential, Scale::Sequential { .. }));
        assert!(sequential.color(0.3).1 < 240);
    }

    #[test]
    fn cell_labels_have_4_significant_digits_and_contrast_with_their_cell() {
        assert_eq!(significant4(0.23456), "0.2346");
        assert_eq!(significant4(-12.346), "-12.35");
        assert_eq!(significant4(1.5e-5), "1.500e-5");
        assert_eq!(text_color(RGBColor(68, 1, 84)), WHITE);
        assert_eq!(text_color(RGBColor(253, 231, 37)), BLACK);
    }
}
