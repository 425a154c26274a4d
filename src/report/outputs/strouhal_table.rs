//! The Strouhal table of report.md: per speed and controller, mean ± std over the trials of
//! the flapping frequency, the tail excursion, St and the mean thrust.

use super::figures::STROUHAL_STEM;
use super::{Run, mean_std};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The section: heading, definitions, table, the U = 0 footnote and the figure's name.
pub(super) fn strouhal_table(run: &Run, figure_files: &[PathBuf]) -> String {
    let s = &run.campaign.scenario.scenario();
    let [t0, t1] = s.protocol.rmse_window_s;
    let mut md = String::new();
    let _ = writeln!(md, "\n## Strouhal number and thrust\n");
    let _ = writeln!(
        md,
        "Over the RMSE window [{t0}, {t1}] s, mean ± std over the trials: the flapping frequency f (upward crossings of the tail's mean lateral position), the tail excursion A_tail (peak-to-peak lateral position of the rod's tail node, mean over whole cycles), St = f A_tail / U, and the mean thrust (minus the mean downstream force on the mast from the F/T reading, so positive thrust pulls the mast upstream). Efficient swimming lies in 0.2 ≤ St ≤ 0.4.\n"
    );
    let _ = writeln!(
        md,
        "| U [cm/s] | controller | trials | f [Hz] | A_tail [mm] | St | thrust [mN] |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    let mut still = false;
    for c in &run.conditions {
        let st = if c.flow_speed_cm_s == 0.0 {
            still = true;
            "—¹".to_owned()
        } else {
            mean_std(c.strouhal.as_ref(), 1.0, 3)
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {st} | {} |",
            c.flow_speed_cm_s,
            c.controller,
            c.flapping_frequency_hz.as_ref().map_or(0, |f| f.n),
            mean_std(c.flapping_frequency_hz.as_ref(), 1.0, 3),
            mean_std(c.tail_excursion_m.as_ref(), 1e3, 1),
            mean_std(c.mean_thrust_n.as_ref(), 1e3, 1),
        );
    }
    if still {
        let _ = writeln!(
            md,
            "\n¹ U = 0: no free stream, so St = f A_tail / U is not defined."
        );
    }
    let clipped = run
        .results
        .iter()
        .filter_map(|r| r.swim.force_torque_saturated_share)
        .fold(0.0, f64::max);
    if clipped > 0.0 {
        let _ = writeln!(
            md,
            "\nThe F/T reading was clipped to the sensor's range in up to {:.0} % of a trial's samples (any of its six axes; `force_torque_saturated_share` in trials.csv): the mast torques of those trials are the clipped signal's and understate the load (`sensor.force_torque.torque_range_n_m` widens the range).",
            100.0 * clipped
        );
    }
    if run.conditions.iter().any(|c| c.wake_dominant_hz.is_some()) {
        let _ = writeln!(
            md,
            "\nThe wake (lattice trials): the vorticity from the tail to 1.5 body lengths behind it at 10 frames per second over the window; f_wake, the strongest positive frequency of its exact DMD (the mean kept); A_wake, twice the standard deviation of the cross-stream position weighted by the vorticity's time-RMS fluctuation one body length behind the tail; St_wake = f_wake A_wake / U.\n"
        );
        let _ = writeln!(
            md,
            "| U [cm/s] | controller | f_wake [Hz] | A_wake [mm] | St_wake |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|");
        for c in &run.conditions {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} |",
                c.flow_speed_cm_s,
                c.controller,
                mean_std(c.wake_dominant_hz.as_ref(), 1.0, 3),
                mean_std(c.wake_width_m.as_ref(), 1e3, 1),
                mean_std(c.wake_strouhal.as_ref(), 1.0, 3),
            );
        }
    }
    let png = format!("{STROUHAL_STEM}.png");
    if figure_files
        .iter()
        .any(|f| f.file_name().is_some_and(|n| n.to_string_lossy() == png))
    {
        let _ = writeln!(
            md,
            "\nSt against U per controller, with the band 0.2–0.4 shaded: [{png}]({png}) (below)."
        );
    }
    md
}
