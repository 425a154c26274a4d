//! report.md: the heading, a notice when the run is incomplete, the protocol, the results
//! table, the Strouhal table, the bumps table, then the failed trials, the figures and the
//! warnings.

use super::Run;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The markdown text around `table` ([`super::table::results_table`]).
pub(super) fn report_md(
    run: &Run,
    table: &str,
    figure_files: &[PathBuf],
    warnings: &[&String],
) -> String {
    let (campaign, results, cancelled) = (run.campaign, run.results, run.cancelled);
    let s = &campaign.scenario.scenario();
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# flowtank run: {}\n",
        s.name.as_deref().unwrap_or("scenario")
    );
    if !run.complete {
        let _ = writeln!(
            md,
            "**Incomplete report:** {} of {} trials completed{}.\n",
            results.iter().filter(|r| r.status == "completed").count(),
            campaign.trials.len(),
            if cancelled { " (interrupted)" } else { "" }
        );
    }
    let _ = writeln!(
        md,
        "Flow model `{:?}`, {} trials per condition, RMSE (eq. 10) over [{}, {}] s of the {} s closed loop. Simulated values, the paper's Table 3 in parentheses; the lower simulated mean per speed in bold.\n",
        s.flow.model,
        s.protocol.trials_per_condition,
        s.protocol.rmse_window_s[0],
        s.protocol.rmse_window_s[1],
        s.protocol.closed_loop_s
    );
    md.push_str(table);
    md.push_str(&super::strouhal_table::strouhal_table(run, figure_files));
    md.push_str(&super::bumps_table::bumps_table(run));
    let failures: Vec<_> = results.iter().filter(|r| r.status == "failed").collect();
    if !failures.is_empty() {
        let _ = writeln!(md, "\n## Failed trials\n");
        for r in failures {
            let _ = writeln!(
                md,
                "- trial {} ({} at {} cm/s): {}",
                r.spec.index,
                r.spec.controller_name,
                r.spec.flow_speed_cm_s,
                r.failure.as_deref().unwrap_or("")
            );
        }
    }
    if !figure_files.is_empty() {
        let _ = writeln!(md, "\n## Figures\n");
        for f in figure_files
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "png"))
        {
            if let Some(file) = f.file_name() {
                let _ = writeln!(md, "![{0}]({0})", file.to_string_lossy());
            }
        }
    }
    for e in warnings {
        let _ = writeln!(md, "\nWarning: {e}");
    }
    md
}
