//! The run report of a campaign: its written outputs ([`outputs`]: trials.csv, report.md,
//! summary.json), the paper's two publication figures, Figure "dynamic_flow_tracking"
//! ([`tracking_figure`]) and Figure "error_statistics" ([`error_statistics_figure`]), and the
//! Strouhal number against the flow speed ([`strouhal_figure`]), each written as PNG and SVG (`figures/`, with the violins' densities from [`Kde`]), and the figure
//! of `flowtank compare` ([`comparison_figure`]), of `flowtank analyse dmd` ([`dmd_figure`])
//! and of `flowtank study continuation` ([`continuation_figure`]).

mod figures;
mod kde;
pub mod outputs;

pub use figures::{AxisMetric, AxisPoint, SWEEP_FIGURE_SIZE_PX, sweep_axis_figure};
pub use figures::{
    BUMPS_FIGURE_SIZE_PX, BumpPoint, CONTINUATION_FIGURE_SIZE_PX, EFFICIENT_STROUHAL_BAND,
    ERROR_FIGURE_HEIGHT_PX, FigureError, InputError, ModeShape, STROUHAL_FIGURE_SIZE_PX,
    StrouhalPoint, TRACKING_HEADER_PX, TRACKING_PANEL_HEIGHT_PX, TRACKING_PANEL_WIDTH_PX,
    TrialSeries, TrialStatistic, bumps_figure, comparison_figure, continuation_figure,
    controller_color, dmd_figure, error_statistics_figure, error_statistics_figure_size,
    format_flow_speed_cm_s, strouhal_figure, tracking_figure, tracking_figure_size,
};
pub use figures::{PROGRAMME_MAP_SIZE_PX, ProgrammeMap, programme_map_figure};
pub use kde::{Kde, KdeError, silverman_bandwidth};
