//! trials.csv: one row per trial that ran, by index, with its seeds, its failure and why its
//! recording was lost (if it was).

use crate::campaign::TrialResult;
use std::fmt::Write as _;

/// The CSV text, header first; a message's double quotes become single ones.
pub(super) fn trials_csv(results: &[TrialResult]) -> String {
    let mut csv = String::from(
        "index,flow_speed_cm_s,controller,repetition,status,warmup_s,warmup_steady,rmse_rad,start_phase_s,sensor_seed,turbulence_seed,failure,recording_error\n",
    );
    for r in results {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{:.4},{},{},{:.6},{},{},\"{}\",\"{}\"",
            r.spec.index,
            r.spec.flow_speed_cm_s,
            r.spec.controller_name,
            r.spec.repetition,
            r.status,
            r.warmup_s,
            r.warmup_steady,
            r.rmse_rad.map_or(String::new(), |v| format!("{v:.6}")),
            r.spec.start_phase_s,
            r.spec.sensor_seed,
            r.spec.turbulence_seed,
            r.failure.clone().unwrap_or_default().replace('"', "'"),
            r.recording_error
                .clone()
                .unwrap_or_default()
                .replace('"', "'")
        );
    }
    csv
}
