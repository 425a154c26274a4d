//! trials.csv: one row per trial that ran, by index, with its seeds, its swimming metrics
//! (flapping frequency, tail excursion, St, thrust, mast torques, the F/T clipping, the body's
//! torsion), its
//! failure, why its recording was lost (if it was), and its bump metrics (the envelope's
//! residual after the reference's harmonics: band powers, dominant frequencies, modes) and,
//! for a lattice trial, its wake's DMD frequencies (`;`-separated), width and Strouhal number,
//! and its DMD modes' frequencies and amplitudes at k f_flap (`;`-separated, k = 1, 2, 3).

use crate::campaign::TrialResult;
use std::fmt::Write as _;

/// The header; every column but the identifiers carries its unit.
const HEADER: &str = "index,flow_speed_cm_s,controller,repetition,status,warmup_s,warmup_steady,rmse_rad,flapping_frequency_hz,tail_excursion_m,strouhal,mean_thrust_n,pitch_torque_mean_n_m,pitch_torque_amplitude_n_m,yaw_torque_mean_n_m,yaw_torque_amplitude_n_m,force_torque_saturated_share,torsion_mean_rad,torsion_amplitude_rad,start_phase_s,sensor_seed,turbulence_seed,failure,recording_error,strouhal_note,bump_harmonics,bump_residual_rms_rad,bump_band_power_rad2,bump_band_dominant_hz,bump_flapping_power_rad2,bump_flapping_dominant_hz,bump_modes,bump_strongest_hz,bump_strongest_amplitude_rad,bump_note,wake_frames,wake_dominant_hz,wake_frequencies_hz,wake_station_x_m,wake_width_m,wake_strouhal,wake_harmonic_frequencies_hz,wake_harmonic_amplitudes_1_s,wake_note";

/// A value with 7 significant digits in scientific form, empty where there is none
/// (the forces and torques span decades, so fixed decimals would lose the small ones).
fn sci(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v:.6e}"))
}

/// `;`-separated values, an empty entry where there is none (`1.2;;3.6`).
fn listed(values: Option<&[Option<f64>]>, f: impl Fn(f64) -> String) -> String {
    values.map_or(String::new(), |v| {
        v.iter()
            .map(|x| x.map_or(String::new(), &f))
            .collect::<Vec<_>>()
            .join(";")
    })
}

/// A message as a quoted field: its double quotes become single ones.
fn quoted(text: Option<&str>) -> String {
    format!("\"{}\"", text.unwrap_or_default().replace('"', "'"))
}

/// The CSV text, header first.
pub(super) fn trials_csv(results: &[TrialResult]) -> String {
    let mut csv = format!("{HEADER}\n");
    for r in results {
        let m = &r.swim;
        let b = &r.bumps;
        let w = &r.wake;
        let count = |v: Option<usize>| v.map_or(String::new(), |v| v.to_string());
        let hz = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6}"));
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{:.4},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.6},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.spec.index,
            r.spec.flow_speed_cm_s,
            r.spec.controller_name,
            r.spec.repetition,
            r.status,
            r.warmup_s,
            r.warmup_steady,
            r.rmse_rad.map_or(String::new(), |v| format!("{v:.6}")),
            m.flapping_frequency_hz
                .map_or(String::new(), |v| format!("{v:.6}")),
            sci(m.tail_excursion_m),
            m.strouhal.map_or(String::new(), |v| format!("{v:.6}")),
            sci(m.mean_thrust_n),
            sci(m.pitch_torque_mean_n_m),
            sci(m.pitch_torque_amplitude_n_m),
            sci(m.yaw_torque_mean_n_m),
            sci(m.yaw_torque_amplitude_n_m),
            m.force_torque_saturated_share
                .map_or(String::new(), |v| format!("{v:.4}")),
            sci(m.torsion_mean_rad),
            sci(m.torsion_amplitude_rad),
            r.spec.start_phase_s,
            r.spec.sensor_seed,
            r.spec.turbulence_seed,
            quoted(r.failure.as_deref()),
            quoted(r.recording_error.as_deref()),
            quoted(m.strouhal_note.as_deref()),
            count(b.bump_harmonics),
            sci(b.bump_residual_rms_rad),
            sci(b.bump_band_power_rad2),
            hz(b.bump_band_dominant_hz),
            sci(b.bump_flapping_power_rad2),
            hz(b.bump_flapping_dominant_hz),
            count(b.bump_modes),
            hz(b.bump_strongest_hz),
            sci(b.bump_strongest_amplitude_rad),
            quoted(b.bump_note.as_deref()),
            count(w.wake_frames),
            hz(w.wake_dominant_hz),
            w.wake_frequencies_hz.as_ref().map_or(String::new(), |f| f
                .iter()
                .map(|v| format!("{v:.6}"))
                .collect::<Vec<_>>()
                .join(";")),
            w.wake_station_x_m
                .map_or(String::new(), |v| format!("{v:.4}")),
            sci(w.wake_width_m),
            w.wake_strouhal.map_or(String::new(), |v| format!("{v:.6}")),
            listed(w.wake_harmonic_frequencies_hz.as_deref(), |v| format!(
                "{v:.6}"
            )),
            listed(w.wake_harmonic_amplitudes_1_s.as_deref(), |v| format!(
                "{v:.6e}"
            )),
            quoted(w.wake_note.as_deref()),
        );
    }
    csv
}
