//! The figures stage: the results as figure input (completed trials' series, every RMSE's
//! window errors, every Strouhal number), the figures written, a figure that fails kept as a
//! warning.

use crate::campaign::TrialResult;
use crate::report::{
    StrouhalPoint, TrialSeries, TrialStatistic, error_statistics_figure, strouhal_figure,
    tracking_figure,
};
use std::path::{Path, PathBuf};

/// File stem of the Strouhal figure in the output folder.
pub(super) const STROUHAL_STEM: &str = "strouhal";

/// What the figures stage wrote and why a figure was not written.
#[derive(Debug, Default)]
pub(super) struct FigureFiles {
    /// The PNG and SVG of each figure written, in figure order.
    pub(super) files: Vec<PathBuf>,
    /// One message per figure not written.
    pub(super) errors: Vec<String>,
}

/// Writes `tracking.{png,svg}`, `error-statistics.{png,svg}` and, when a trial at U > 0 has
/// a Strouhal number, `strouhal.{png,svg}` into `out_dir` (a still-water campaign has none to
/// draw, which is no failure).
pub(super) fn write_figures(results: &[TrialResult], out_dir: &Path) -> FigureFiles {
    let mut out = FigureFiles::default();
    let series: Vec<TrialSeries> = results
        .iter()
        .filter(|r| r.status == "completed")
        .map(|r| TrialSeries {
            flow_speed_m_s: r.spec.flow_speed_m_s(),
            controller: r.spec.controller_name.clone(),
            trial: r.spec.repetition,
            time_s: r.series.time_s.clone(),
            bending_angle_rad: r.series.bending_angle_rad.clone(),
            envelope_rad: r.series.envelope_rad.clone(),
            reference_rad: r.series.reference_rad.clone(),
        })
        .collect();
    let stats: Vec<TrialStatistic> = results
        .iter()
        .filter_map(|r| {
            Some(TrialStatistic {
                flow_speed_m_s: r.spec.flow_speed_m_s(),
                controller: r.spec.controller_name.clone(),
                trial: r.spec.repetition,
                rmse_rad: r.rmse_rad?,
                errors_rad: r.window_errors_rad.clone(),
            })
        })
        .collect();
    match tracking_figure(&series, &out_dir.join("tracking")) {
        Ok(files) => out.files.extend(files),
        Err(e) => out.errors.push(e.to_string()),
    }
    match error_statistics_figure(&stats, &out_dir.join("error-statistics")) {
        Ok(files) => out.files.extend(files),
        Err(e) => out.errors.push(e.to_string()),
    }
    let strouhal: Vec<StrouhalPoint> = results
        .iter()
        .filter_map(|r| {
            Some(StrouhalPoint {
                flow_speed_m_s: r.spec.flow_speed_m_s(),
                controller: r.spec.controller_name.clone(),
                trial: r.spec.repetition,
                strouhal: r.swim.strouhal?,
            })
        })
        .collect();
    if !strouhal.is_empty() {
        match strouhal_figure(&strouhal, &out_dir.join(STROUHAL_STEM)) {
            Ok(files) => out.files.extend(files),
            Err(e) => out.errors.push(e.to_string()),
        }
    }
    out
}
