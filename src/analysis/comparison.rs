//! A simulated trial beside a recorded one, over the same window of the recording's clock:
//! the RMSE, the make-up of the tracking error ([`super::decomposition`]), the envelope's
//! dominant slow oscillation, the command's statistics, and the agreement targets of the
//! reproduction (the RMSE within 15 %, each part of the error within 30 % or 0.003 rad, the
//! slow oscillation's frequency within 20 %).

use super::decomposition::{Bands, Decomposition, DecompositionError, decompose};
use serde::Serialize;

/// One trial's signals on a uniform clock (file time of the recording) [s].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrialSignals {
    pub time_s: Vec<f64>,
    pub envelope_rad: Vec<f64>,
    pub reference_rad: Vec<f64>,
    /// The controller's output (before any clamp downstream) [command units].
    pub command: Vec<f64>,
}

impl TrialSignals {
    /// The part within `[from_s, to_s)`.
    #[must_use]
    pub fn window(&self, from_s: f64, to_s: f64) -> Self {
        let keep: Vec<usize> = (0..self.time_s.len())
            .filter(|&i| self.time_s[i] >= from_s && self.time_s[i] < to_s)
            .collect();
        let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect();
        Self {
            time_s: pick(&self.time_s),
            envelope_rad: pick(&self.envelope_rad),
            reference_rad: pick(&self.reference_rad),
            command: pick(&self.command),
        }
    }

    /// error = reference - envelope (the recording's sign) [rad].
    #[must_use]
    pub fn error_rad(&self) -> Vec<f64> {
        self.reference_rad
            .iter()
            .zip(&self.envelope_rad)
            .map(|(r, q)| r - q)
            .collect()
    }
}

/// What the command did over the window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CommandStatistics {
    pub mean: f64,
    pub std: f64,
    pub min: f64,
    pub max: f64,
    /// RMS of the sample-to-sample change: large when the command spikes at each sensor
    /// update (a raw derivative on a held signal), small when it is smooth.
    pub step_rms: f64,
}

/// One trial's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialSummary {
    /// RMSE of the error over the window (eq. 10) [rad].
    pub rmse_rad: f64,
    /// The error's parts [rad].
    pub error: Decomposition,
    pub command: CommandStatistics,
}

/// One agreement target: the simulated value against the recorded one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Agreement {
    pub quantity: &'static str,
    pub unit: &'static str,
    pub recorded: f64,
    pub simulated: f64,
    /// Relative tolerance; `absolute` passes too.
    pub relative: f64,
    pub absolute: f64,
    pub pass: bool,
}

/// The comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The window of file time [s].
    pub window_s: [f64; 2],
    pub recorded: TrialSummary,
    pub simulated: TrialSummary,
    pub agreement: Vec<Agreement>,
}

/// Summarises one trial's window.
///
/// # Errors
/// The decomposition's refusal (too short, non-uniform, non-finite).
pub fn summarize(signals: &TrialSignals, bands: Bands) -> Result<TrialSummary, DecompositionError> {
    let e = signals.error_rad();
    let n = e.len().max(1) as f64;
    let rmse_rad = (e.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    let error = decompose(&signals.time_s, &e, bands)?;
    let u = &signals.command;
    let mean = u.iter().sum::<f64>() / n;
    let std = (u.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    let step_rms = (u.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>()
        / (u.len().saturating_sub(1)).max(1) as f64)
        .sqrt();
    Ok(TrialSummary {
        rmse_rad,
        error,
        command: CommandStatistics {
            mean,
            std,
            min: u.iter().copied().fold(f64::INFINITY, f64::min),
            max: u.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            step_rms,
        },
    })
}

/// Compares a simulated trial with a recorded one over `[from_s, to_s)` of file time.
///
/// # Errors
/// Either trial's window cannot be decomposed.
pub fn compare(
    recorded: &TrialSignals,
    simulated: &TrialSignals,
    window_s: [f64; 2],
    bands: Bands,
) -> Result<Comparison, DecompositionError> {
    let rec = summarize(&recorded.window(window_s[0], window_s[1]), bands)?;
    let sim = summarize(&simulated.window(window_s[0], window_s[1]), bands)?;
    let agreement = agreement(&rec, &sim);
    Ok(Comparison {
        window_s,
        recorded: rec,
        simulated: sim,
        agreement,
    })
}

/// The reproduction's targets: the RMSE within 15 %; the mean, each harmonic's amplitude, the
/// flapping band, the low band and the rest within 30 % or 0.003 rad; the low band's dominant
/// oscillation within 20 % in frequency.
fn agreement(rec: &TrialSummary, sim: &TrialSummary) -> Vec<Agreement> {
    let row = |quantity, unit, recorded: f64, simulated: f64, relative: f64, absolute: f64| {
        let pass = (simulated - recorded).abs() <= (relative * recorded.abs()).max(absolute);
        Agreement {
            quantity,
            unit,
            recorded,
            simulated,
            relative,
            absolute,
            pass,
        }
    };
    const NAMES: [&str; 6] = [
        "harmonic 1 amplitude",
        "harmonic 2 amplitude",
        "harmonic 3 amplitude",
        "harmonic 4 amplitude",
        "harmonic 5 amplitude",
        "harmonic 6 amplitude",
    ];
    let mut rows = vec![
        row("rmse", "rad", rec.rmse_rad, sim.rmse_rad, 0.15, 0.0),
        row("mean", "rad", rec.error.mean, sim.error.mean, 0.30, 0.003),
    ];
    for (k, (hr, hs)) in rec
        .error
        .harmonics
        .iter()
        .zip(&sim.error.harmonics)
        .enumerate()
    {
        rows.push(row(
            NAMES.get(k).copied().unwrap_or("harmonic amplitude"),
            "rad",
            hr.amplitude,
            hs.amplitude,
            0.30,
            0.003,
        ));
    }
    for (quantity, recorded, simulated) in [
        (
            "flapping band rms",
            rec.error.flapping_band_rms,
            sim.error.flapping_band_rms,
        ),
        (
            "low band rms",
            rec.error.low_band_rms,
            sim.error.low_band_rms,
        ),
        ("rest rms", rec.error.rest_rms, sim.error.rest_rms),
    ] {
        rows.push(row(quantity, "rad", recorded, simulated, 0.30, 0.003));
    }
    rows.push(row(
        "slow oscillation frequency",
        "Hz",
        rec.error.low_band_peak.frequency_hz,
        sim.error.low_band_peak.frequency_hz,
        0.20,
        0.0,
    ));
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(offset: f64, bump_hz: f64) -> TrialSignals {
        let t: Vec<f64> = (0..60_000).map(|i| i as f64 * 1e-3).collect();
        let r: Vec<f64> = t
            .iter()
            .map(|&t| 0.6 + 0.1 * (std::f64::consts::TAU * t / 30.0).sin())
            .collect();
        let q: Vec<f64> = t
            .iter()
            .zip(&r)
            .map(|(&t, r)| r - offset - 0.01 * (std::f64::consts::TAU * bump_hz * t).sin())
            .collect();
        let u = t.iter().map(|&t| 0.8 + 0.01 * (t * 3.0).sin()).collect();
        TrialSignals {
            time_s: t,
            envelope_rad: q,
            reference_rad: r,
            command: u,
        }
    }

    #[test]
    fn a_trial_agrees_with_itself_and_a_shifted_one_fails_on_its_mean_and_rmse() {
        let rec = trial(0.02, 0.25);
        let same = compare(&rec, &rec, [0.0, 60.0], Bands::paper()).unwrap();
        assert!(
            same.agreement.iter().all(|a| a.pass),
            "{:?}",
            same.agreement
        );
        let shifted = trial(0.04, 0.25);
        let c = compare(&rec, &shifted, [0.0, 60.0], Bands::paper()).unwrap();
        let failed: Vec<&str> = c
            .agreement
            .iter()
            .filter(|a| !a.pass)
            .map(|a| a.quantity)
            .collect();
        assert_eq!(failed, ["rmse", "mean"]);
        // a slow oscillation at another frequency: only its frequency row fails
        let other = trial(0.02, 0.4);
        let c = compare(&rec, &other, [0.0, 60.0], Bands::paper()).unwrap();
        let failed: Vec<&str> = c
            .agreement
            .iter()
            .filter(|a| !a.pass)
            .map(|a| a.quantity)
            .collect();
        assert_eq!(failed, ["slow oscillation frequency"]);
    }

    #[test]
    fn the_window_keeps_half_open_file_time() {
        let t = trial(0.02, 0.25).window(10.0, 20.0);
        assert_eq!(t.time_s.len(), 10_000);
        assert!((t.time_s[0] - 10.0).abs() < 1e-9);
    }
}
