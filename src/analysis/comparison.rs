//! A simulated trial beside a recorded one, over the same window of the recording's clock:
//! the RMSE, the make-up of the tracking error ([`super::decomposition`]), the envelope's
//! dominant slow oscillation, the command's statistics, and the agreement targets of the
//! reproduction (the RMSE within 15 %, each part of the error within 30 % or 0.003 rad, the
//! slow oscillation's frequency within 20 %).

use super::decomposition::{
    Bands, Decomposition, DecompositionError, SpectralPeak, decompose, low_band_spectrum,
    strongest_mean_line,
};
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

/// One simulated realisation's headline figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RealisationFigures {
    pub rmse_rad: f64,
    pub low_band_rms: f64,
    /// Its own strongest low-band line.
    pub low_band_peak: SpectralPeak,
}

/// The comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The window of file time [s].
    pub window_s: [f64; 2],
    pub recorded: TrialSummary,
    /// The simulated realisations' mean: every figure averaged, the harmonics' phases the
    /// first realisation's, and the slow line the peak of the mean power spectrum.
    pub simulated: TrialSummary,
    /// Each realisation's own figures (one realisation's slow line is one draw: the
    /// recording's is one draw too).
    pub realisations: Vec<RealisationFigures>,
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

/// Compares simulated realisations of a trial with a recorded one over `[from_s, to_s)` of
/// file time; the targets are judged on the realisations' mean.
///
/// # Errors
/// No realisation; a trial's window cannot be decomposed.
pub fn compare(
    recorded: &TrialSignals,
    simulated: &[TrialSignals],
    window_s: [f64; 2],
    bands: Bands,
) -> Result<Comparison, DecompositionError> {
    let rec = summarize(&recorded.window(window_s[0], window_s[1]), bands)?;
    let mut summaries = Vec::with_capacity(simulated.len());
    let mut spectra = Vec::with_capacity(simulated.len());
    for s in simulated {
        let w = s.window(window_s[0], window_s[1]);
        summaries.push(summarize(&w, bands)?);
        spectra.push(low_band_spectrum(&w.time_s, &w.error_rad(), bands)?);
    }
    let realisations = summaries
        .iter()
        .map(|s| RealisationFigures {
            rmse_rad: s.rmse_rad,
            low_band_rms: s.error.low_band_rms,
            low_band_peak: s.error.low_band_peak,
        })
        .collect();
    let sim = mean_summary(&summaries, strongest_mean_line(&spectra))
        .ok_or(DecompositionError::TooShort(0, 16, bands.harmonics))?;
    let agreement = agreement(&rec, &sim);
    Ok(Comparison {
        window_s,
        recorded: rec,
        simulated: sim,
        realisations,
        agreement,
    })
}

/// The mean of several summaries (None for none), with `peak` as the slow line.
fn mean_summary(all: &[TrialSummary], peak: SpectralPeak) -> Option<TrialSummary> {
    let first = all.first()?;
    let k = all.len() as f64;
    let avg = |f: &dyn Fn(&TrialSummary) -> f64| all.iter().map(f).sum::<f64>() / k;
    let mut m = first.clone();
    m.rmse_rad = avg(&|s| s.rmse_rad);
    m.error.total_rms = avg(&|s| s.error.total_rms);
    m.error.mean = avg(&|s| s.error.mean);
    for (i, h) in m.error.harmonics.iter_mut().enumerate() {
        h.amplitude = avg(&|s| s.error.harmonics.get(i).map_or(0.0, |h| h.amplitude));
    }
    m.error.flapping_band_rms = avg(&|s| s.error.flapping_band_rms);
    m.error.low_band_rms = avg(&|s| s.error.low_band_rms);
    m.error.rest_rms = avg(&|s| s.error.rest_rms);
    m.error.low_band_peak = peak;
    m.command = CommandStatistics {
        mean: avg(&|s| s.command.mean),
        std: avg(&|s| s.command.std),
        min: all
            .iter()
            .map(|s| s.command.min)
            .fold(f64::INFINITY, f64::min),
        max: all
            .iter()
            .map(|s| s.command.max)
            .fold(f64::NEG_INFINITY, f64::max),
        step_rms: avg(&|s| s.command.step_rms),
    };
    Some(m)
}

/// The make-up of what the recording has and the simulation lacks: recorded envelope minus
/// simulated envelope over `[from_s, to_s)` of file time, decomposed into the same bands.
/// With the loop opened (the plant driven by the recorded command) this is the plant's model
/// error plus the disturbance the recorded stroke carried, with no feedback answering it.
///
/// # Errors
/// The two trials do not share their samples over the window, or the residual cannot be
/// decomposed.
pub fn envelope_residual(
    recorded: &TrialSignals,
    simulated: &TrialSignals,
    window_s: [f64; 2],
    bands: Bands,
) -> Result<Decomposition, DecompositionError> {
    let rec = recorded.window(window_s[0], window_s[1]);
    let sim = simulated.window(window_s[0], window_s[1]);
    let n = rec.time_s.len().min(sim.time_s.len());
    let dt = if n > 1 {
        (rec.time_s[n - 1] - rec.time_s[0]) / (n - 1) as f64
    } else {
        0.0
    };
    if let Some(index) = (0..n).find(|&i| (rec.time_s[i] - sim.time_s[i]).abs() > 0.5 * dt) {
        return Err(DecompositionError::NotUniform {
            index,
            time_s: sim.time_s[index],
            dt_s: dt,
        });
    }
    let residual: Vec<f64> = (0..n)
        .map(|i| rec.envelope_rad[i] - sim.envelope_rad[i])
        .collect();
    decompose(&rec.time_s[..n], &residual, bands)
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
        let same = compare(
            &rec,
            std::slice::from_ref(&rec),
            [0.0, 60.0],
            Bands::paper(),
        )
        .unwrap();
        assert!(
            same.agreement.iter().all(|a| a.pass),
            "{:?}",
            same.agreement
        );
        let shifted = trial(0.04, 0.25);
        let c = compare(&rec, &[shifted], [0.0, 60.0], Bands::paper()).unwrap();
        let failed: Vec<&str> = c
            .agreement
            .iter()
            .filter(|a| !a.pass)
            .map(|a| a.quantity)
            .collect();
        assert_eq!(failed, ["rmse", "mean"]);
        // a slow oscillation at another frequency: only its frequency row fails
        let other = trial(0.02, 0.4);
        let c = compare(&rec, &[other], [0.0, 60.0], Bands::paper()).unwrap();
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

    #[test]
    fn realisations_are_judged_on_their_mean_and_the_slow_line_on_their_mean_spectrum() {
        let rec = trial(0.02, 0.25);
        // offsets 0.01 and 0.03 average to the recorded 0.02; each alone misses the mean
        let c = compare(
            &rec,
            &[trial(0.01, 0.25), trial(0.03, 0.25)],
            [0.0, 60.0],
            Bands::paper(),
        )
        .unwrap();
        assert!((c.simulated.error.mean - rec_mean(&c)).abs() < 1e-9);
        let alone = compare(&rec, &[trial(0.01, 0.25)], [0.0, 60.0], Bands::paper()).unwrap();
        assert!(!alone.agreement[1].pass && c.agreement[1].pass);
        assert_eq!(c.realisations.len(), 2);
        // two realisations with lines at 0.25 and 0.40 Hz, the first twice as strong: the
        // mean power spectrum peaks at 0.25 Hz, with the amplitude (0.02^2 / 2)^(1/2)
        let strong = |f: f64, a: f64| {
            let mut t = trial(0.02, f);
            for (q, (&time, r)) in t
                .envelope_rad
                .iter_mut()
                .zip(t.time_s.iter().zip(&rec.reference_rad))
            {
                *q = r - 0.02 - a * (std::f64::consts::TAU * f * time).sin();
            }
            t
        };
        let c = compare(
            &rec,
            &[strong(0.25, 0.02), strong(0.4, 0.01)],
            [0.0, 60.0],
            Bands::paper(),
        )
        .unwrap();
        let p = c.simulated.error.low_band_peak;
        assert!((p.frequency_hz - 0.25).abs() < 0.003, "{p:?}");
        assert!((p.amplitude - 0.02 / 2f64.sqrt()).abs() < 1e-3, "{p:?}");
    }

    fn rec_mean(c: &Comparison) -> f64 {
        c.recorded.error.mean
    }
}
