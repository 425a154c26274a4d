//! The bumps table of report.md: per speed and controller, the envelope residual's slow-band
//! power and dominant frequency, the modes detected per trial, and the lobes and dip test of
//! the condition's error distribution.

use super::{Run, mean_std};
use crate::analysis::bumps::{DEFAULT_ALPHA, DEFAULT_BAND_HZ, metrics::MIN_CONDITION_SAMPLES};
use std::fmt::Write as _;

/// The section: heading, definitions and table.
pub(super) fn bumps_table(run: &Run) -> String {
    let s = &run.campaign.scenario.scenario();
    let [t0, t1] = s.protocol.rmse_window_s;
    let (lo, hi) = DEFAULT_BAND_HZ;
    let mut md = String::new();
    let _ = writeln!(md, "\n## Bumps\n");
    let _ = writeln!(
        md,
        "Over the RMSE window [{t0}, {t1}] s of each trial: the envelope's residual after a least-squares fit of the reference's harmonics at or below {lo} Hz, its Welch spectrum (0.05 Hz bins), the residual's power in {lo}–{hi} Hz and its dominant frequency there, and the modes standing above the residual's noise floor at a family-wise false-alarm rate of {DEFAULT_ALPHA} (mean ± std over the trials). Per condition: each trial's per-sample errors thinned to one sample per correlation length (autocorrelation below 1/e), pooled, their Gaussian-KDE lobes (Silverman's bandwidth) and Hartigan's dip test of unimodality (p below 0.05: more than one mode). Per-trial values in trials.csv (`bump_*`), the lobes in summary.json.\n"
    );
    let _ = writeln!(
        md,
        "| U [cm/s] | controller | band power [1e-6 rad²] | dominant [Hz] | modes per trial | samples | lobes | dip p |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    let mut short = false;
    for c in &run.conditions {
        let (samples, lobes, p) = match &c.lobes {
            Some(l) => (
                l.samples.to_string(),
                l.lobe_count.to_string(),
                format!("{:.3}", l.dip_p_value),
            ),
            None => {
                short = true;
                ("-".to_owned(), "-¹".to_owned(), "-".to_owned())
            }
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {samples} | {lobes} | {p} |",
            c.flow_speed_cm_s,
            c.controller,
            mean_std(c.bump_band_power_rad2.as_ref(), 1e6, 2),
            mean_std(c.bump_band_dominant_hz.as_ref(), 1.0, 3),
            mean_std(c.bump_modes.as_ref(), 1.0, 1),
        );
    }
    if short {
        let _ = writeln!(
            md,
            "\n¹ Fewer than {MIN_CONDITION_SAMPLES} independent samples (or none completed): no lobes."
        );
    }
    md
}
