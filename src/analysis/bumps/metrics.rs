//! The bump analysis as a campaign keeps it: per trial a few numbers (trials.csv,
//! summary.json, the journal), per condition the lobes of the pooled, thinned errors.

use serde::{Deserialize, Serialize};

use super::{
    BumpsError, ConditionLobes, ConditionOptions, TrialOptions, WelchOptions, condition_lobes,
    trial_bumps,
};

/// Autocorrelation below which two samples count as independent (1/e: the integral scale of
/// an exponential correlation).
const INDEPENDENCE_CORRELATION: f64 = 1.0 / std::f64::consts::E;

/// Fewer thinned samples than this in a condition give no lobes: the KDE and the dip test
/// need a distribution, and Hartigan's dip has no power below a few tens of samples.
pub const MIN_CONDITION_SAMPLES: usize = 20;

/// The reference's harmonics fitted in a trial: those at or below the band's lower edge,
/// at least the fundamental, at most `max`. A harmonic inside the band is left in the
/// residual: over a window of T seconds lines closer than 1/T cannot be told apart, and the
/// paper's 30 s reference seen through its 20 s window puts its 4th to 18th harmonics 1/30 Hz
/// apart across the 0.1-0.6 Hz band, so fitting them would take out the very modes sought.
/// A bump that is a harmonic of the reference shows as a dominant frequency at k f_ref.
#[must_use]
pub fn harmonics_up_to_band(f_ref_hz: f64, band_lo_hz: f64, max: usize) -> usize {
    let k = (band_lo_hz / f_ref_hz * (1.0 + 1e-9)).floor();
    if k.is_finite() && k >= 1.0 {
        (k as usize).min(max).max(1)
    } else {
        1
    }
}

/// A trial's bump metrics; `None` where the analysis could not run (`bump_note` says why).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct BumpMetrics {
    /// K, the reference's harmonics fitted.
    pub bump_harmonics: Option<usize>,
    /// RMS of the envelope's residual after the fit [rad].
    pub bump_residual_rms_rad: Option<f64>,
    /// The residual's power in the slow band [rad^2] and its dominant frequency [Hz].
    pub bump_band_power_rad2: Option<f64>,
    pub bump_band_dominant_hz: Option<f64>,
    /// The same in the window around the flapping frequency.
    pub bump_flapping_power_rad2: Option<f64>,
    pub bump_flapping_dominant_hz: Option<f64>,
    /// Modes in the slow band above the noise floor at the stated false-alarm rate.
    pub bump_modes: Option<usize>,
    /// The strongest of them: frequency [Hz] and amplitude [rad].
    pub bump_strongest_hz: Option<f64>,
    pub bump_strongest_amplitude_rad: Option<f64>,
    /// Why the metrics are missing, or a caveat (the reference's shape not captured).
    pub bump_note: Option<String>,
}

/// The samples of one trial's window that enter the analysis.
#[derive(Debug, Clone, Copy)]
pub struct TrialWindow<'a> {
    pub time_s: &'a [f64],
    pub envelope_rad: &'a [f64],
    pub reference_rad: &'a [f64],
}

/// The metrics of one trial's window at reference frequency `f_ref_hz` and flapping
/// frequency `f_flap_hz`, the harmonics chosen by [`harmonics_up_to_band`].
#[must_use]
pub fn trial_metrics(window: &TrialWindow<'_>, f_ref_hz: f64, f_flap_hz: f64) -> BumpMetrics {
    let defaults = TrialOptions::default();
    // a window shorter than the default segment (20 s) gets one segment of its own length:
    // the finest resolution it allows
    let duration_s = match (window.time_s.first(), window.time_s.last()) {
        (Some(a), Some(b)) if window.time_s.len() > 1 => {
            (b - a) * window.time_s.len() as f64 / (window.time_s.len() - 1) as f64
        }
        _ => f64::NAN,
    };
    let resolution_hz = if duration_s.is_finite() && duration_s > 0.0 {
        defaults.welch.resolution_hz.max((1.0 + 1e-9) / duration_s)
    } else {
        defaults.welch.resolution_hz
    };
    let options = TrialOptions {
        harmonics: harmonics_up_to_band(f_ref_hz, defaults.band_hz.0, defaults.harmonics),
        welch: WelchOptions { resolution_hz },
        ..defaults
    };
    match trial_bumps(
        window.time_s,
        window.envelope_rad,
        window.reference_rad,
        f_ref_hz,
        f_flap_hz,
        &options,
    ) {
        Ok(b) => {
            let strongest = b.modes.first();
            // the reference's own leftover above a tenth of the residual would leak into it
            let note = (b.reference_leftover_rms_rad > 0.1 * b.residual_rms_rad).then(|| {
                format!(
                    "the fit leaves {:.2e} rad RMS of the reference itself (the residual: {:.2e})",
                    b.reference_leftover_rms_rad, b.residual_rms_rad
                )
            });
            BumpMetrics {
                bump_harmonics: Some(b.harmonics),
                bump_residual_rms_rad: Some(b.residual_rms_rad),
                bump_band_power_rad2: Some(b.band.power),
                bump_band_dominant_hz: Some(b.band.dominant_hz),
                bump_flapping_power_rad2: Some(b.flapping.power),
                bump_flapping_dominant_hz: Some(b.flapping.dominant_hz),
                bump_modes: Some(b.modes.len()),
                bump_strongest_hz: strongest.map(|m| m.frequency_hz),
                bump_strongest_amplitude_rad: strongest.map(|m| m.amplitude),
                bump_note: note,
            }
        }
        Err(e) => BumpMetrics {
            bump_note: Some(e.to_string()),
            ..BumpMetrics::default()
        },
    }
}

/// The first lag at which the sample autocorrelation of `x` (its mean removed) falls below
/// 1/e, at least 1; `x.len()` when it never does within half the record.
#[must_use]
pub fn correlation_length(x: &[f64]) -> usize {
    let n = x.len();
    if n < 2 {
        return 1;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let d: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let c0: f64 = d.iter().map(|v| v * v).sum();
    if c0 <= 0.0 {
        return 1;
    }
    for lag in 1..=n / 2 {
        let c: f64 = d[..n - lag].iter().zip(&d[lag..]).map(|(a, b)| a * b).sum();
        if c / c0 < INDEPENDENCE_CORRELATION {
            return lag;
        }
    }
    n
}

/// Every `correlation_length`-th sample of `x`, starting with the first.
#[must_use]
pub fn thinned(x: &[f64]) -> Vec<f64> {
    x.iter().step_by(correlation_length(x)).copied().collect()
}

/// The lobes of a condition: each trial's window errors thinned to about one sample per
/// correlation length (the dip test's p-value assumes independent samples), then pooled.
///
/// # Errors
/// Fewer than [`MIN_CONDITION_SAMPLES`] thinned samples, or what [`condition_lobes`] refuses.
pub fn condition_metrics(trial_errors_rad: &[&[f64]]) -> Result<ConditionLobes, BumpsError> {
    let pooled: Vec<f64> = trial_errors_rad.iter().flat_map(|e| thinned(e)).collect();
    if pooled.len() < MIN_CONDITION_SAMPLES {
        return Err(BumpsError::TooShort {
            what: "the condition's errors thinned to one sample per correlation length",
            have: pooled.len(),
            need: MIN_CONDITION_SAMPLES,
        });
    }
    condition_lobes(&pooled, &ConditionOptions::default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// A trial's metrics at a flapping frequency of 1.2 Hz.
    fn metrics_of(t: &[f64], envelope: &[f64], reference: &[f64], f_ref: f64) -> BumpMetrics {
        let window = TrialWindow {
            time_s: t,
            envelope_rad: envelope,
            reference_rad: reference,
        };
        trial_metrics(&window, f_ref, 1.2)
    }

    #[test]
    fn the_harmonics_fitted_reach_the_band_edge_and_not_into_it() {
        // the paper: f_ref = 1/30 Hz, band from 0.1 Hz: the 3rd harmonic is the edge
        assert_eq!(harmonics_up_to_band(1.0 / 30.0, 0.1, 10), 3);
        assert_eq!(harmonics_up_to_band(0.03, 0.1, 10), 3);
        assert_eq!(harmonics_up_to_band(0.01, 0.1, 10), 10);
        // a reference faster than the band keeps its fundamental
        assert_eq!(harmonics_up_to_band(0.5, 0.1, 10), 1);
        assert_eq!(harmonics_up_to_band(f64::NAN, 0.1, 10), 1);
    }

    #[test]
    fn an_ar1_sequence_thins_to_its_integral_scale() {
        // AR(1) with phi: rho_k = phi^k falls below 1/e at k = ceil(-1 / ln phi)
        let phi: f64 = 0.9;
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut x = vec![0.0];
        for _ in 0..200_000 {
            // a sum of 12 uniforms: near Gaussian, unit variance
            let g: f64 = (0..12).map(|_| uniform()).sum::<f64>() - 6.0;
            let last = *x.last().unwrap_or(&0.0);
            x.push(phi * last + g);
        }
        let expected = (-1.0 / phi.ln()).ceil() as usize; // 10
        let found = correlation_length(&x);
        // the estimate's standard error at lag k is about sqrt(1/N) = 0.002 in rho, while
        // rho changes by 0.04 per lag near 1/e: the crossing is exact to one lag
        assert!(found.abs_diff(expected) <= 1, "{found} against {expected}");
        assert_eq!(correlation_length(&[1.0; 10]), 1);
    }

    #[test]
    fn a_paper_sized_window_gives_metrics_and_a_mode_between_harmonics_is_found() {
        // 20 s at 1 kHz of a 30 s reference, a 0.35 Hz mode of 0.01 rad and white noise
        let f_ref = 1.0 / 30.0;
        let n = 20_000;
        let t: Vec<f64> = (0..n).map(|i| 10.0 + i as f64 * 1e-3).collect();
        let reference: Vec<f64> = t
            .iter()
            .map(|t| 0.6 + 0.15 * (TAU * f_ref * t).sin())
            .collect();
        let mut state = 7_u64;
        let envelope: Vec<f64> = t
            .iter()
            .zip(&reference)
            .map(|(t, r)| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                0.95 * r + 0.01 * (TAU * 0.35 * t + 0.3).sin() + 1e-3 * u
            })
            .collect();
        let m = metrics_of(&t, &envelope, &reference, f_ref);
        assert_eq!(m.bump_harmonics, Some(3), "{m:?}");
        assert!(m.bump_note.is_none(), "{m:?}");
        let f = m.bump_strongest_hz.expect("a mode");
        // within a quarter of the 0.05 Hz bin
        assert!((f - 0.35).abs() < 0.0125, "{f}");
        let a = m.bump_strongest_amplitude_rad.expect("an amplitude");
        // the main lobe holds 99.9 % of a line's power (spectrum.rs: 0.05 % in amplitude);
        // the 7 fitted columns, the highest 5 bins below the line, project out of order
        // (1 / (pi 5))^2 = 0.4 % of its power; the noise floor (1.7e-10 rad^2/Hz) is 1e-6 of
        // it: 1 % in amplitude covers the three
        assert!((a / 0.01 - 1.0).abs() < 0.01, "{a}");
    }

    #[test]
    fn a_window_shorter_than_the_default_segment_gets_a_segment_of_its_own_length() {
        // 15.5 s at 100 Hz: one segment of 1550 samples, bins 1 / 15.5 Hz apart
        let f_ref = 1.0 / 30.0;
        let t: Vec<f64> = (0..1550).map(|i| 0.5 + i as f64 * 0.01).collect();
        let reference: Vec<f64> = t
            .iter()
            .map(|t| 0.6 + 0.15 * (TAU * f_ref * t).sin())
            .collect();
        let envelope: Vec<f64> = t
            .iter()
            .zip(&reference)
            .map(|(t, r)| r + 0.01 * (TAU * 0.3 * t).sin() + 1e-4 * (TAU * 7.7 * t).sin())
            .collect();
        let m = metrics_of(&t, &envelope, &reference, f_ref);
        let f = m.bump_band_dominant_hz.unwrap_or_else(|| panic!("{m:?}"));
        // the lobe's centroid: within a fraction of a bin of the line
        assert!((f - 0.3).abs() < 0.25 / 15.5, "{f}");
    }

    #[test]
    fn too_few_samples_give_no_lobes_and_say_so() {
        let e = [0.0, 0.1, -0.1];
        let r = condition_metrics(&[&e]);
        assert!(matches!(r, Err(BumpsError::TooShort { .. })), "{r:?}");
    }
}
