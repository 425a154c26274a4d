//! The look both figures share and their writing as PNG and SVG: fonts and text sizes, the
//! controller palette and line styles, and [`write_both`], which draws a laid-out [`Figure`]
//! once per backend.
//!
//! # Fonts
//! plotters' default `ttf` feature finds fonts through font-kit / fontconfig on the system,
//! which a fresh headless machine or a CI container may not have (text then fails to render).
//! This crate builds plotters with `default-features = false` and its `ab_glyph` feature
//! instead, and registers DejaVu Sans (regular and bold), embedded in the binary by the
//! `dejavu` crate (MIT/Apache-2.0 wrapper; the fonts' own licence is the free Bitstream
//! Vera / DejaVu licence), as the `sans-serif` family before drawing. No system font is ever
//! read. The SVGs name the `sans-serif` family in their `<text>` elements and are rendered
//! by the viewer's fonts. (Should another crate of the build ever enable plotters' `ttf`
//! feature, plotters would prefer system fonts again.)

use std::ffi::OsString;
use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::FigureError;
use super::order::KNOWN_CONTROLLERS;

/// Okabe-Ito colour-blind-safe palette: PID vermillion, PID-LRLES blue, then the others.
const PALETTE: [RGBColor; 6] = [
    RGBColor(213, 94, 0),
    RGBColor(0, 114, 178),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];
/// The reference q* of the tracking panels, near-black.
pub(super) const REFERENCE_COLOR: RGBColor = RGBColor(30, 30, 30);
/// Major and minor grid lines.
pub(super) const GRID_BOLD: RGBColor = RGBColor(205, 205, 205);
pub(super) const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);
/// Text sizes \[px\]: panel titles, axis descriptions, tick labels, legend entries.
pub(super) const TITLE_PX: u32 = 30;
pub(super) const AXIS_DESC_PX: u32 = 26;
pub(super) const TICK_PX: u32 = 24;
pub(super) const LEGEND_PX: u32 = 24;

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

/// A laid-out figure that can be drawn on any plotters backend.
pub(super) trait Figure {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Stringify a plotters error.
pub(super) fn de<E: Display>(e: E) -> String {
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
/// the module documentation for why).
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

pub(super) fn write_both<F: Figure>(figure: &F, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    let png = with_suffix(stem, "png");
    let svg = with_suffix(stem, "svg");
    if let Some(parent) = png.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|source| FigureError::Io {
            file: png.clone(),
            source,
        })?;
    }
    let size = figure.size();
    // Each file is drawn under a temporary name and renamed when whole, so that a failed
    // write (a full disk) leaves no truncated figure under the final name.
    let png_partial = with_suffix(stem, "partial.png");
    let drawn = (|| {
        let render = |message| FigureError::Render {
            file: png.clone(),
            message,
        };
        ensure_fonts().map_err(render)?;
        let root = BitMapBackend::new(&png_partial, size).into_drawing_area();
        figure.draw(&root).map_err(render)?;
        root.present().map_err(de).map_err(render)
    })()
    .and_then(|()| {
        std::fs::rename(&png_partial, &png).map_err(|source| FigureError::Io {
            file: png.clone(),
            source,
        })
    });
    if drawn.is_err() {
        let _ = std::fs::remove_file(&png_partial);
    }
    drawn?;
    let mut text = String::new();
    {
        let render = |message| FigureError::Render {
            file: svg.clone(),
            message,
        };
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        figure.draw(&root).map_err(render)?;
        root.present().map_err(de).map_err(render)?;
    }
    crate::campaign::journal::write_atomically(&svg, text.as_bytes()).map_err(|source| {
        FigureError::Io {
            file: svg.clone(),
            source,
        }
    })?;
    Ok(vec![png, svg])
}

pub(super) fn font(px: u32) -> TextStyle<'static> {
    (FontFamily::SansSerif, px).into_font().color(&BLACK)
}

pub(super) fn bold(px: u32) -> TextStyle<'static> {
    // not `.into_font().style(Bold)`: plotters' `FontDesc::style` keeps the regular glyphs
    FontDesc::new(FontFamily::SansSerif, f64::from(px), FontStyle::Bold).color(&BLACK)
}

pub(super) fn left_center(style: TextStyle<'static>) -> TextStyle<'static> {
    style.pos(Pos::new(HPos::Left, VPos::Center))
}

/// The colour blended towards white by `amount` (0: unchanged, 1: white).
pub(super) fn lighten(c: RGBColor, amount: f64) -> RGBColor {
    let mix = |v: u8| {
        (f64::from(v) + (255.0 - f64::from(v)) * amount)
            .round()
            .clamp(0.0, 255.0) as u8
    };
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

pub(super) fn line(color: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: color.to_rgba(),
        filled: false,
        stroke_width: width,
    }
}

/// The house style of an axis mesh: tick and description fonts, the two grid weights, a thin
/// black axis (every chart of the figures but the category axes).
pub(super) fn house_mesh<'m, 'a, 'b, X, Y, XT, YT, DB>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged<ValueType = XT> + ValueFormatter<XT>,
    Y: Ranged<ValueType = YT> + ValueFormatter<YT>,
    DB: DrawingBackend,
{
    mesh.label_style(font(TICK_PX))
        .axis_desc_style(font(AXIS_DESC_PX))
        .bold_line_style(GRID_BOLD)
        .light_line_style(GRID_LIGHT)
        .axis_style(line(BLACK, 1))
}

/// The house style of a chart's series legend: upper right, legend font, on a translucent
/// white box with a grey border.
pub(super) fn house_legend<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .margin(14)
        .legend_area_size(40)
        .label_font(font(LEGEND_PX))
        .background_style(WHITE.mix(0.9))
        .border_style(line(RGBColor(150, 150, 150), 1))
        .draw()
        .map_err(de)
}
