//! The paper's two publication figures, drawn with plotters on its bitmap and SVG backends:
//! Figure "dynamic_flow_tracking" ([`tracking_figure`]) and Figure "error_statistics"
//! ([`error_statistics_figure`]), each written as `<stem>.png` and `<stem>.svg`.
//!
//! Step order of both: validate the input (`validate`), lay it out into a backend-independent
//! plan (`TrackingPlan` in `tracking`, `ErrorPlan` in `error_statistics`), then draw that plan
//! once per backend (`style::write_both`).
//!
//! - `trial`: the input, one trial's series and statistic; `error`: why nothing was written;
//! - `validate`, `order`: checks of the input and the grid of flow speeds x controllers;
//! - `style`: fonts, colours, text sizes, line styles and the PNG + SVG writer;
//! - `axes`: value ranges, tick decimals, the category axis, the flow-speed labels;
//! - `tracking` (with `decimate`): Figure "dynamic_flow_tracking";
//! - `error_statistics` (with `violin`, `box_stats`): Figure "error_statistics";
//! - `strouhal`: Figure "strouhal", St of every trial against U over the efficient band;
//! - `bumps`: the bump study's slow-band power and frequency against U per drive and flow;
//! - `comparison`: a simulated trial beside a recorded one (`flowtank compare`);
//! - `continuation`: the U continuation's diagram (`flowtank study continuation`);
//! - `dmd`: a field stack's dynamic modes (`flowtank analyse dmd`).

mod axes;
mod box_stats;
mod bumps;
mod comparison;
mod continuation;
mod decimate;
mod dmd;
mod error;
mod error_statistics;
mod order;
mod programme_map;
mod strouhal;
mod style;
mod sweep;
mod tracking;
mod trial;
mod validate;
mod violin;

#[cfg(test)]
mod tests;

pub use axes::format_flow_speed_cm_s;
pub use bumps::{BUMPS_FIGURE_SIZE_PX, BumpPoint, bumps_figure};
pub use comparison::comparison_figure;
pub use continuation::{CONTINUATION_FIGURE_SIZE_PX, continuation_figure};
pub use dmd::{ModeShape, dmd_figure};
pub use error::{FigureError, InputError};
pub use error_statistics::{
    ERROR_FIGURE_HEIGHT_PX, error_statistics_figure, error_statistics_figure_size,
};
pub use programme_map::{PROGRAMME_MAP_SIZE_PX, ProgrammeMap, programme_map_figure};
pub use strouhal::{
    EFFICIENT_STROUHAL_BAND, STROUHAL_FIGURE_SIZE_PX, StrouhalPoint, strouhal_figure,
};
pub use style::controller_color;
pub use sweep::{AxisMetric, AxisPoint, SWEEP_FIGURE_SIZE_PX, sweep_axis_figure};
pub use tracking::{
    TRACKING_HEADER_PX, TRACKING_PANEL_HEIGHT_PX, TRACKING_PANEL_WIDTH_PX, tracking_figure,
    tracking_figure_size,
};
use trial::describe_trial;
pub use trial::{TrialSeries, TrialStatistic};
