//! The written report of a campaign. Step order of [`write_outputs`]: trials.csv, the figures
//! (when the scenario asks for them), report.md (with the results table also printed on the
//! terminal, and the Strouhal table) and summary.json; each stage is one file here.

mod bumps_table;
mod figures;
mod report_md;
mod strouhal_table;
mod summary_json;
mod table;
mod trials_csv;

use crate::analysis::descriptive::Summary;
use crate::campaign::journal::write_atomically;
use crate::campaign::results::{Comparison, ConditionSummary, comparisons, condition_summaries};
use crate::campaign::{Campaign, TrialResult};
use std::path::{Path, PathBuf};

use figures::FigureFiles;

/// What [`write_outputs`] produced for the terminal.
pub struct Outputs {
    /// Everything of summary.json.
    pub summary: serde_json::Value,
    /// The markdown table of the per-condition statistics and the tests.
    pub table: String,
}

/// Why the outputs could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct OutputError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

/// The campaign, its results and what the stages derive from them once.
struct Run<'a> {
    campaign: &'a Campaign,
    results: &'a [TrialResult],
    /// The run was interrupted.
    cancelled: bool,
    /// Trials are still running (the outputs written between trials).
    running: bool,
    /// Every planned trial ran and completed, uninterrupted, and every file was written.
    complete: bool,
    /// The controllers' names in campaign order.
    names: Vec<String>,
    /// Per (speed, controller) statistics of the per-trial RMSE and swimming metrics.
    conditions: Vec<ConditionSummary>,
    /// The paired tests of each controller against the first.
    tests: Vec<Comparison>,
}

impl<'a> Run<'a> {
    fn new(
        campaign: &'a Campaign,
        results: &'a [TrialResult],
        cancelled: bool,
        running: bool,
        write_errors: &[String],
    ) -> Self {
        let s = &campaign.scenario.scenario();
        let names: Vec<String> = campaign
            .scenario
            .controllers
            .iter()
            .map(|c| c.name.clone())
            .collect();
        let conditions = condition_summaries(results, &s.flow.speeds_cm_s, &names);
        let tests: Vec<Comparison> = comparisons(results, &names);
        let complete = !cancelled
            && !running
            && write_errors.is_empty()
            && results.len() == campaign.trials.len()
            && results
                .iter()
                .all(|r| r.status == "completed" && r.recording_error.is_none());
        Self {
            campaign,
            results,
            cancelled,
            running,
            complete,
            names,
            conditions,
            tests,
        }
    }
}

/// Writes every output of a campaign into `out_dir`: trials.csv, the figures (when the
/// scenario asks for them), report.md and summary.json. `write_errors` are the files that
/// could not be written during the run (each makes the run incomplete).
pub fn write_outputs(
    campaign: &Campaign,
    results: &[TrialResult],
    out_dir: &Path,
    cancelled: bool,
    write_errors: &[String],
) -> Result<Outputs, OutputError> {
    let mut run = Run::new(campaign, results, cancelled, false, write_errors);
    // Every file is attempted even if one fails (a full disk), and summary.json, written
    // last, says which did not make it. The results come first: trials.csv and a summary
    // of every trial before the figures, so that a disk the figures fill keeps them (the
    // last summary, when it cannot replace this one, only lacks the list of figures).
    let mut failed: Vec<OutputError> = Vec::new();
    if let Err(e) = write_trials_csv(results, out_dir) {
        failed.push(e);
    }
    {
        let warnings: Vec<&String> = write_errors.iter().collect();
        let first = summary_json::summary_json(&run, &[], &warnings);
        if let Err(e) = write(
            out_dir.join("summary.json"),
            &serde_json::to_string_pretty(&first).unwrap_or_default(),
        ) {
            failed.push(e);
        }
    }
    let figure_files = if campaign.scenario.scenario().outputs.figures {
        figures::write_figures(results, out_dir)
    } else {
        FigureFiles::default()
    };
    let table = table::results_table(&run);
    {
        let warnings: Vec<&String> = figure_files.errors.iter().chain(write_errors).collect();
        let report = report_md::report_md(&run, &table, &figure_files.files, &warnings);
        if let Err(e) = write(out_dir.join("report.md"), &report) {
            failed.push(e);
        }
    }
    let failures: Vec<String> = failed.iter().map(ToString::to_string).collect();
    if !failures.is_empty() {
        run.complete = false;
    }
    let warnings: Vec<&String> = figure_files
        .errors
        .iter()
        .chain(write_errors)
        .chain(&failures)
        .collect();
    let summary = summary_json::summary_json(&run, &figure_files.files, &warnings);
    // A Value built by json! always serialises.
    let summary_written = write(
        out_dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary).unwrap_or_default(),
    );
    match failed.into_iter().next() {
        Some(first) => Err(first),
        None => summary_written.map(|()| Outputs { summary, table }),
    }
}

/// Writes trials.csv (atomically: a reader never sees half a table) with `results`' rows.
///
/// # Errors
/// The file cannot be written.
pub fn write_trials_csv(results: &[TrialResult], out_dir: &Path) -> Result<(), OutputError> {
    write(out_dir.join("trials.csv"), &trials_csv::trials_csv(results))
}

/// Writes trials.csv and summary.json of a run still going on (`running` true, `complete`
/// false) with the trials finished so far: what a killed run leaves.
///
/// # Errors
/// A file cannot be written.
pub fn write_progress(
    campaign: &Campaign,
    results: &[TrialResult],
    out_dir: &Path,
    write_errors: &[String],
) -> Result<(), OutputError> {
    let run = Run::new(campaign, results, false, true, write_errors);
    write_trials_csv(results, out_dir)?;
    let warnings: Vec<&String> = write_errors.iter().collect();
    let summary = summary_json::summary_json(&run, &[], &warnings);
    write(
        out_dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary).unwrap_or_default(),
    )
}

/// Every output file is written through a temporary name, synced and renamed.
fn write(path: PathBuf, text: &str) -> Result<(), OutputError> {
    write_atomically(&path, text.as_bytes()).map_err(|source| OutputError { path, source })
}

/// "mean ± std" of `s` scaled by `scale` in `decimals`, `-` where no trial has the value
/// (the report's tables).
#[must_use]
pub fn mean_std(s: Option<&Summary>, scale: f64, decimals: usize) -> String {
    s.map_or("-".to_owned(), |s| {
        format!(
            "{:.decimals$} ± {:.decimals$}",
            s.mean * scale,
            s.std * scale
        )
    })
}
