//! The swimming of one trial over a window: the flapping frequency f and the peak-to-peak tail
//! excursion A_tail from the tail's lateral position, the Strouhal number St = f A_tail / U,
//! and the mean thrust and the pitch and yaw torques at the mast from the F/T reading.
//!
//! Cycles are the intervals between upward crossings of the tail's mean over the window (as
//! [`super::forces`] counts the lift's), each crossing time linearly interpolated between
//! samples. A crossing counts only after the signal has been below the mean by a tenth of the
//! half range (a Schmitt trigger), so jitter near the mean cannot add crossings. The F/T
//! statistics are taken over the same whole cycles, so that a partial cycle at either end of
//! the window biases neither a mean nor an amplitude.

use serde::{Deserialize, Serialize};

use super::AnalysisError;

/// Fewer whole periods than this in the window give no frequency (nor anything per cycle).
pub const MIN_PERIODS: usize = 2;

/// Hysteresis of the crossing detector, as a fraction of the half range (max - min) / 2.
const HYSTERESIS_OF_HALF_RANGE: f64 = 0.1;

/// Why St is missing at zero flow speed.
pub const NO_FREE_STREAM: &str = "U = 0: no free stream";

/// The signals of one trial, one value per sample (all the same length).
#[derive(Debug, Clone, Copy)]
pub struct SwimSignals<'a> {
    /// Sample times [s], increasing.
    pub time_s: &'a [f64],
    /// Lateral position of the tail node [m].
    pub tail_lateral_m: &'a [f64],
    /// Mount-frame force on the mast [N] (`x` downstream, `y` lateral, `z` up).
    pub mast_force_n: &'a [[f64; 3]],
    /// Mount-frame torque on the mast about the sensor origin [N m].
    pub mast_torque_n_m: &'a [[f64; 3]],
    /// Whether the F/T reading had an axis clipped to its range.
    pub force_torque_saturated: &'a [bool],
    /// The body's torsion angle, head clamp to tail [rad]; empty where not recorded.
    pub body_twist_rad: &'a [f64],
}

/// The per-trial swimming metrics; `None` where the window does not allow the value.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct SwimMetrics {
    /// Whole flapping periods found in the window.
    pub flapping_periods: usize,
    /// Flapping frequency: whole periods over their span [Hz].
    pub flapping_frequency_hz: Option<f64>,
    /// A_tail: the mean over whole cycles of the tail's (max - min) lateral position [m].
    pub tail_excursion_m: Option<f64>,
    /// St = f A_tail / U (U > 0).
    pub strouhal: Option<f64>,
    /// Why `strouhal` is missing (U = 0, too few periods, bad data).
    pub strouhal_note: Option<String>,
    /// Mean thrust: minus the mean mount-frame `x` force on the mast [N]. `x` points
    /// downstream and the F/T sensor reads what the fish exerts on the mast, so a fish that
    /// pushes itself upstream pulls the mast upstream (`F_x < 0`): thrust > 0 beats the drag.
    pub mean_thrust_n: Option<f64>,
    /// Mean torque on the mast about `y` (pitch) [N m].
    pub pitch_torque_mean_n_m: Option<f64>,
    /// Pitch torque amplitude: sqrt(2) times its RMS about the mean [N m].
    pub pitch_torque_amplitude_n_m: Option<f64>,
    /// Mean torque on the mast about `z` (yaw) [N m].
    pub yaw_torque_mean_n_m: Option<f64>,
    /// Yaw torque amplitude: sqrt(2) times its RMS about the mean [N m].
    pub yaw_torque_amplitude_n_m: Option<f64>,
    /// Share of the samples over the whole cycles whose F/T reading had any of its six axes
    /// clipped to the sensor's range: above 0, the amplitudes (and possibly the means) are
    /// the clipped signal's.
    pub force_torque_saturated_share: Option<f64>,
    /// Mean torsion angle of the body, head clamp to tail, over the whole cycles [rad]: what
    /// an asymmetric fin twists the body by (positive: right-handed about the downstream axis).
    pub torsion_mean_rad: Option<f64>,
    /// Torsion amplitude: sqrt(2) times its RMS about the mean [rad].
    pub torsion_amplitude_rad: Option<f64>,
}

impl SwimMetrics {
    /// Nothing computed, for the reason given.
    #[must_use]
    pub fn missing(reason: impl Into<String>) -> Self {
        Self {
            strouhal_note: Some(reason.into()),
            ..Self::default()
        }
    }
}

/// The metrics over the samples with `window_s[0] <= t <= window_s[1]` (the RMSE's window) at
/// flow speed `flow_speed_m_s` [m/s]. Too few periods give `None`s, not an error.
///
/// # Errors
/// The signals differ in length, the window holds no sample, or a sample in it (or the
/// speed) is not finite.
pub fn swim_metrics(
    signals: &SwimSignals<'_>,
    window_s: [f64; 2],
    flow_speed_m_s: f64,
) -> Result<SwimMetrics, AnalysisError> {
    const WHAT: &str = "swimming metrics";
    let n = signals.time_s.len();
    for len in [
        signals.tail_lateral_m.len(),
        signals.mast_force_n.len(),
        signals.mast_torque_n_m.len(),
        signals.force_torque_saturated.len(),
        if signals.body_twist_rad.is_empty() {
            n
        } else {
            signals.body_twist_rad.len()
        },
    ] {
        if len != n {
            return Err(AnalysisError::LengthMismatch {
                what: WHAT,
                left: n,
                right: len,
            });
        }
    }
    if !flow_speed_m_s.is_finite() {
        return Err(AnalysisError::NotFinite {
            what: WHAT,
            value: flow_speed_m_s,
        });
    }
    let inside: Vec<usize> = (0..n)
        .filter(|&i| signals.time_s[i] >= window_s[0] && signals.time_s[i] <= window_s[1])
        .collect();
    if inside.len() < 2 {
        return Err(AnalysisError::Empty {
            what: WHAT,
            detail: format!(" in the window [{}, {}] s", window_s[0], window_s[1]),
        });
    }
    for &i in &inside {
        let values = [signals.time_s[i], signals.tail_lateral_m[i]]
            .into_iter()
            .chain(signals.mast_force_n[i])
            .chain(signals.mast_torque_n_m[i]);
        for v in values {
            if !v.is_finite() {
                return Err(AnalysisError::NotFinite {
                    what: WHAT,
                    value: v,
                });
            }
        }
    }
    let t: Vec<f64> = inside.iter().map(|&i| signals.time_s[i]).collect();
    let y: Vec<f64> = inside.iter().map(|&i| signals.tail_lateral_m[i]).collect();
    let crossings = upward_crossings(&t, &y);
    let periods = crossings.len().saturating_sub(1);
    if periods < MIN_PERIODS {
        let mut m = SwimMetrics::missing(format!(
            "{periods} whole flapping period(s) in the window [{}, {}] s, fewer than {MIN_PERIODS}",
            window_s[0], window_s[1]
        ));
        m.flapping_periods = periods;
        return Ok(m);
    }
    let (first, last) = (crossings[0], crossings[periods]);
    let frequency = periods as f64 / (last - first);
    let excursion = crossings
        .windows(2)
        .map(|c| {
            let (lo, hi) = t
                .iter()
                .zip(&y)
                .filter(|(ti, _)| **ti >= c[0] && **ti <= c[1])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, &v)| {
                    (lo.min(v), hi.max(v))
                });
            hi - lo
        })
        .sum::<f64>()
        / periods as f64;
    let (strouhal, note) = if flow_speed_m_s > 0.0 {
        (Some(frequency * excursion / flow_speed_m_s), None)
    } else if flow_speed_m_s == 0.0 {
        (None, Some(NO_FREE_STREAM.to_owned()))
    } else {
        (None, Some(format!("U = {flow_speed_m_s} m/s < 0")))
    };
    let fx: Vec<f64> = inside.iter().map(|&i| signals.mast_force_n[i][0]).collect();
    let ty: Vec<f64> = inside
        .iter()
        .map(|&i| signals.mast_torque_n_m[i][1])
        .collect();
    let tz: Vec<f64> = inside
        .iter()
        .map(|&i| signals.mast_torque_n_m[i][2])
        .collect();
    let span = (first, last);
    let clipped: Vec<bool> = inside
        .iter()
        .filter(|&&i| (first..=last).contains(&signals.time_s[i]))
        .map(|&i| signals.force_torque_saturated[i])
        .collect();
    let saturated_share =
        clipped.iter().filter(|c| **c).count() as f64 / clipped.len().max(1) as f64;
    let (pitch_mean, pitch_amplitude) = mean_and_amplitude(&t, &ty, span);
    let (yaw_mean, yaw_amplitude) = mean_and_amplitude(&t, &tz, span);
    let twist: Vec<f64> = if signals.body_twist_rad.is_empty() {
        Vec::new()
    } else {
        inside.iter().map(|&i| signals.body_twist_rad[i]).collect()
    };
    let (torsion_mean, torsion_amplitude) =
        if !twist.is_empty() && twist.iter().all(|v| v.is_finite()) {
            let (m, a) = mean_and_amplitude(&t, &twist, span);
            (Some(m), Some(a))
        } else {
            (None, None)
        };
    Ok(SwimMetrics {
        flapping_periods: periods,
        flapping_frequency_hz: Some(frequency),
        tail_excursion_m: Some(excursion),
        strouhal,
        strouhal_note: note,
        mean_thrust_n: Some(-interpolant_mean(&t, &fx, span, |v| v)),
        pitch_torque_mean_n_m: Some(pitch_mean),
        pitch_torque_amplitude_n_m: Some(pitch_amplitude),
        yaw_torque_mean_n_m: Some(yaw_mean),
        yaw_torque_amplitude_n_m: Some(yaw_amplitude),
        force_torque_saturated_share: Some(saturated_share),
        torsion_mean_rad: torsion_mean,
        torsion_amplitude_rad: torsion_amplitude,
    })
}

/// Upward crossings of the mean of `y`, interpolated, each armed by a dip below the mean by
/// the hysteresis.
fn upward_crossings(t: &[f64], y: &[f64]) -> Vec<f64> {
    upward_crossings_between(t, y)
        .into_iter()
        .map(|(_, at)| at)
        .collect()
}

/// The same crossings as (k, t): between samples `k` and `k + 1`, at time `t` (the U
/// continuation's cycles use this detector too).
pub(crate) fn upward_crossings_between(t: &[f64], y: &[f64]) -> Vec<(usize, f64)> {
    let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
    let (lo, hi) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let hysteresis = HYSTERESIS_OF_HALF_RANGE * 0.5 * (hi - lo);
    let mut armed = false;
    let mut out = Vec::new();
    for k in 0..y.len().saturating_sub(1) {
        let (a, b) = (y[k] - mean, y[k + 1] - mean);
        if a < -hysteresis {
            armed = true;
        }
        if armed && a < 0.0 && b >= 0.0 {
            out.push((k, t[k] + (t[k + 1] - t[k]) * a / (a - b)));
            armed = false;
        }
    }
    out
}

/// The mean over `[a, b]` of `g` applied to the piecewise-linear interpolant of the samples
/// (trapezoidal rule; the span's ends fall between samples).
fn interpolant_mean(t: &[f64], v: &[f64], (a, b): (f64, f64), g: impl Fn(f64) -> f64) -> f64 {
    let mut integral = 0.0;
    for k in 0..t.len().saturating_sub(1) {
        let (t0, t1) = (t[k], t[k + 1]);
        let (lo, hi) = (t0.max(a), t1.min(b));
        if hi <= lo || t1 <= t0 {
            continue;
        }
        let at = |s: f64| v[k] + (v[k + 1] - v[k]) * (s - t0) / (t1 - t0);
        integral += 0.5 * (hi - lo) * (g(at(lo)) + g(at(hi)));
    }
    integral / (b - a)
}

/// Mean and amplitude (sqrt 2 times the RMS about the mean) over `span`. The RMS rather than
/// half the peak-to-peak: the F/T reading's noise then adds in quadrature instead of to the
/// extremes, and for a sinusoid over whole periods it is the sinusoid's amplitude.
fn mean_and_amplitude(t: &[f64], v: &[f64], span: (f64, f64)) -> (f64, f64) {
    let mean = interpolant_mean(t, v, span, |x| x);
    let variance = interpolant_mean(t, v, span, |x| (x - mean) * (x - mean));
    (mean, (2.0 * variance.max(0.0)).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::{PI, TAU};

    struct Synthetic {
        t: Vec<f64>,
        y: Vec<f64>,
        force: Vec<[f64; 3]>,
        torque: Vec<[f64; 3]>,
        saturated: Vec<bool>,
        twist: Vec<f64>,
    }

    impl Synthetic {
        /// 1 kHz for `duration_s`: the tail a sine of `f` Hz, amplitude `a` m about 3 mm;
        /// F_x = -0.05 + 0.01 sin(2 omega t) N, torques about y and z sines at f of amplitude
        /// 2e-3 and 4e-3 N m about 1e-3 and -2e-3 N m; the F/T reading clipped over [20, 22) s.
        fn new(f: f64, a: f64, duration_s: f64) -> Self {
            let n = (duration_s * 1000.0).round() as usize;
            let t: Vec<f64> = (0..=n).map(|k| k as f64 * 1e-3).collect();
            let w = TAU * f;
            Self {
                y: t.iter().map(|t| 0.003 + a * (w * t + 0.4).sin()).collect(),
                force: t
                    .iter()
                    .map(|t| [-0.05 + 0.01 * (2.0 * w * t).sin(), 0.0, 0.0])
                    .collect(),
                torque: t
                    .iter()
                    .map(|t| {
                        [
                            0.0,
                            1e-3 + 2e-3 * (w * t + 1.0).cos(),
                            -2e-3 + 4e-3 * (w * t).sin(),
                        ]
                    })
                    .collect(),
                saturated: t.iter().map(|t| (20.0..22.0).contains(t)).collect(),
                // the body twisting -0.03 rad on average, 0.07 rad about it, at f
                twist: t
                    .iter()
                    .map(|t| -0.03 + 0.07 * (w * t + 0.3).sin())
                    .collect(),
                t,
            }
        }

        fn signals(&self) -> SwimSignals<'_> {
            SwimSignals {
                time_s: &self.t,
                tail_lateral_m: &self.y,
                mast_force_n: &self.force,
                mast_torque_n_m: &self.torque,
                force_torque_saturated: &self.saturated,
                body_twist_rad: &self.twist,
            }
        }
    }

    fn rel(a: Option<f64>, b: f64) -> f64 {
        a.map_or(f64::INFINITY, |a| ((a - b) / b).abs())
    }

    #[test]
    fn a_sine_gives_its_frequency_excursion_strouhal_thrust_and_torques() {
        let (f, a, u) = (1.23, 0.02, 0.227);
        let s = Synthetic::new(f, a, 30.0);
        let m = swim_metrics(&s.signals(), [10.0, 30.0], u).unwrap();
        assert!(rel(m.flapping_frequency_hz, f) < 1e-6, "{m:?}");
        assert!(m.flapping_periods >= 23, "{m:?}");
        // the sampled extremes miss the true ones by at most a (1 - cos(pi f dt)) each
        let sampling = 2.0 * a * (1.0 - (PI * f * 1e-3).cos());
        let excursion = m.tail_excursion_m.unwrap();
        assert!(
            excursion <= 2.0 * a && excursion >= 2.0 * a - sampling - 1e-15,
            "{m:?}"
        );
        assert!(rel(m.strouhal, f * 2.0 * a / u) < 1e-5, "{m:?}");
        assert_eq!(m.strouhal_note, None);
        assert!(rel(m.mean_thrust_n, 0.05) < 1e-4, "{m:?}");
        assert!(rel(m.pitch_torque_mean_n_m, 1e-3) < 1e-4, "{m:?}");
        assert!(rel(m.pitch_torque_amplitude_n_m, 2e-3) < 1e-4, "{m:?}");
        assert!(rel(m.yaw_torque_mean_n_m, -2e-3) < 1e-4, "{m:?}");
        assert!(rel(m.yaw_torque_amplitude_n_m, 4e-3) < 1e-4, "{m:?}");
        assert!(rel(m.torsion_mean_rad, -0.03) < 1e-4, "{m:?}");
        assert!(rel(m.torsion_amplitude_rad, 0.07) < 1e-4, "{m:?}");
        // a trial that did not record the twist has no torsion, and the rest stands
        let untwisted = SwimSignals {
            body_twist_rad: &[],
            ..s.signals()
        };
        let n = swim_metrics(&untwisted, [10.0, 30.0], u).unwrap();
        assert_eq!((n.torsion_mean_rad, n.torsion_amplitude_rad), (None, None));
        assert_eq!(n.strouhal, m.strouhal);
        // clipped over [20, 22) s: 2 s of the 23 whole cycles' 18.7 s
        let share = m.force_torque_saturated_share.unwrap();
        let expected = 2.0 / (23.0 / f);
        assert!((share - expected).abs() < 1e-3, "{m:?}");
    }

    #[test]
    fn zero_flow_speed_gives_no_strouhal_number_and_says_why() {
        let s = Synthetic::new(1.2, 0.02, 12.0);
        let m = swim_metrics(&s.signals(), [2.0, 12.0], 0.0).unwrap();
        assert!(rel(m.flapping_frequency_hz, 1.2) < 1e-6, "{m:?}");
        assert!(m.tail_excursion_m.is_some() && m.mean_thrust_n.is_some());
        assert_eq!(m.strouhal, None);
        assert_eq!(m.strouhal_note.as_deref(), Some(NO_FREE_STREAM));
    }

    #[test]
    fn too_short_a_window_gives_none_not_a_panic() {
        let s = Synthetic::new(1.2, 0.02, 12.0);
        // 1.5 s holds one whole period of 1.2 Hz at most
        let m = swim_metrics(&s.signals(), [2.0, 3.5], 0.1).unwrap();
        assert!(m.flapping_periods < MIN_PERIODS, "{m:?}");
        assert_eq!(m.flapping_frequency_hz, None);
        assert_eq!(m.tail_excursion_m, None);
        assert_eq!(m.strouhal, None);
        assert_eq!(m.mean_thrust_n, None);
        assert!(m.strouhal_note.unwrap().contains("fewer than 2"));
        // a window with no sample, or a single one, is an error
        assert!(matches!(
            swim_metrics(&s.signals(), [20.0, 30.0], 0.1),
            Err(AnalysisError::Empty { .. })
        ));
        assert!(swim_metrics(&s.signals(), [5.0, 5.0], 0.1).is_err());
        // a still tail has no period
        let still = SwimSignals {
            tail_lateral_m: &vec![0.001; s.t.len()],
            ..s.signals()
        };
        let m = swim_metrics(&still, [2.0, 12.0], 0.1).unwrap();
        assert_eq!((m.flapping_periods, m.strouhal), (0, None));
    }

    #[test]
    fn bad_data_is_an_error_not_a_panic() {
        let mut s = Synthetic::new(1.2, 0.02, 12.0);
        s.y[5000] = f64::NAN;
        assert!(matches!(
            swim_metrics(&s.signals(), [2.0, 12.0], 0.1),
            Err(AnalysisError::NotFinite { .. })
        ));
        // outside the window it does not matter
        assert!(swim_metrics(&s.signals(), [6.0, 12.0], 0.1).is_ok());
        s.y[5000] = 0.0;
        s.torque[7000][2] = f64::INFINITY;
        assert!(swim_metrics(&s.signals(), [2.0, 12.0], 0.1).is_err());
        s.torque[7000][2] = 0.0;
        assert!(swim_metrics(&s.signals(), [2.0, 12.0], f64::NAN).is_err());
        let short = SwimSignals {
            mast_force_n: &s.force[..10],
            ..s.signals()
        };
        assert!(matches!(
            swim_metrics(&short, [2.0, 12.0], 0.1),
            Err(AnalysisError::LengthMismatch { .. })
        ));
    }

    #[test]
    fn jitter_at_the_mean_adds_no_crossing() {
        let mut s = Synthetic::new(1.0, 0.02, 12.0);
        // a 1 mm, 47.3 Hz ripple, steeper than the flapping at the mean: without the
        // hysteresis 16 upward crossings of the mean in [2, 12] s, with it the 10 of 9 periods
        for (y, t) in s.y.iter_mut().zip(&s.t) {
            *y += 1e-3 * (TAU * 47.3 * t).sin();
        }
        let m = swim_metrics(&s.signals(), [2.0, 12.0], 0.1).unwrap();
        assert_eq!(m.flapping_periods, 9, "{m:?}");
        // each crossing shifted by at most the ripple over the slope, 8 ms, over a 9 s span
        assert!(rel(m.flapping_frequency_hz, 1.0) < 2e-3, "{m:?}");
    }
}
