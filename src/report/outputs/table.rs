//! The results table of report.md and the terminal: per speed and controller the mean RMSE
//! (the paper's in parentheses, the lower mean in bold), std and IQR, then the paired tests.

use super::Run;
use std::fmt::Write as _;

/// A statistic with 4 decimals, `-` where there is none.
fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("-".to_owned(), |v| format!("{v:.4}"))
}

/// The markdown table and the Wilcoxon lines under it.
pub(super) fn results_table(run: &Run) -> String {
    let s = &run.campaign.scenario.scenario();
    let (names, conditions, tests) = (&run.names, &run.conditions, &run.tests);
    let mut table = String::new();
    let _ = write!(table, "| U [cm/s] |");
    for n in names {
        let _ = write!(
            table,
            " {n}: mean RMSE [rad] (paper) | {n}: std | {n}: IQR |"
        );
    }
    let _ = writeln!(table);
    let _ = write!(table, "|---|");
    for _ in names {
        let _ = write!(table, "---|---|---|");
    }
    let _ = writeln!(table);
    for &speed in &s.flow.speeds_cm_s {
        let row: Vec<_> = conditions
            .iter()
            .filter(|c| c.flow_speed_cm_s == speed)
            .collect();
        let best = row
            .iter()
            .filter_map(|c| c.rmse.map(|r| r.mean))
            .fold(f64::INFINITY, f64::min);
        let _ = write!(table, "| {speed} |");
        for c in &row {
            let mean = c.rmse.map(|r| r.mean);
            let mean_text = fmt_opt(mean);
            let mean_text = if mean == Some(best) && row.len() > 1 {
                format!("**{mean_text}**")
            } else {
                mean_text
            };
            let paper = c
                .paper_mean_rmse_rad
                .map_or(String::new(), |p| format!(" ({p:.3})"));
            let _ = write!(
                table,
                " {mean_text}{paper} | {} | {} |",
                fmt_opt(c.rmse.map(|r| r.std)),
                fmt_opt(c.rmse.map(|r| r.iqr))
            );
        }
        let _ = writeln!(table);
    }
    for t in tests {
        match &t.wilcoxon {
            Some(w) => {
                let _ = writeln!(
                    table,
                    "\nPaired Wilcoxon signed-rank test, {} vs {}, per-trial RMSE pooled over speeds: n_pairs = {}, statistic = {}, p = {:.3e} ({:?}){}.",
                    t.baseline,
                    t.candidate,
                    t.n_pairs,
                    w.statistic,
                    w.p_value,
                    w.method,
                    t.paper_p_value.map_or(String::new(), |p| format!(
                        "; the paper reports p = {p:.1e}"
                    ))
                );
            }
            None => {
                let _ = writeln!(
                    table,
                    "\nPaired Wilcoxon test {} vs {}: not computed ({}).",
                    t.baseline,
                    t.candidate,
                    t.wilcoxon_error.as_deref().unwrap_or("no pairs")
                );
            }
        }
    }
    table
}
