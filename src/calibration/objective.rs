//! What a calibration minimises: how far simulated trials are from the recorded one over a
//! window of the recording's clock, start-up included.
//!
//! `cost = E + w_u U + w_m M + w_o O`, averaged over the simulated realisations (the same
//! plant with other start phases and sensor noise, see [`super::Calibration::realisations`]):
//! - E: the mean square difference of the simulated and recorded envelopes [rad^2];
//! - U: the mean square difference of the commands, each averaged over 0.1 s first (the
//!   target's irregular stepping makes its command's spikes a poor thing to match sample by
//!   sample) [command^2];
//! - M: the squared differences of the error's parts ([`crate::analysis::decomposition`]:
//!   mean, the reference's harmonics, the flapping band, the 0.1-0.6 Hz band, the rest),
//!   the simulated parts averaged over the realisations [rad^2];
//! - O: the mean square difference of the recorded envelope and the envelope of the plant
//!   driven by the recorded command, the loop opened ([`super::replay::Loop`]) [rad^2]. The
//!   closed loop hides the plant: its integrator makes up for a wrong gain and its answer to
//!   a wrong lag looks like the recorded one, so E, U and M leave the regulator's lag with two
//!   basins (docs/signal-chain.md §5). The recorded drive in and the recorded envelope out
//!   measure the plant itself (§6): output-error identification, which a feedback biases only
//!   through the disturbance the command answers, small beside the plant's own response.
//!
//! Which of the terms a fit uses is its [`super::Objective`]: the terms of a loop that was not
//! simulated are 0 (the loop opened alone, `cost = w_o O`, is an output-error fit).
//!
//! Averaging realisations is what makes the cost depend smoothly on the parameters: one
//! 60 s closed-loop trial does not contract a perturbation of its trajectory (a change of
//! `body.damping_time_s` in the 16th digit moves its RMSE by 4 %), so a single trial's cost is
//! one draw from a spread; the spread is reported with the cost.

use crate::analysis::comparison::TrialSignals;
use crate::analysis::decomposition::{Bands, Decomposition, decompose};
use serde::Serialize;

/// Weight of the command term (command units ~0.8 against envelopes ~0.6 rad).
pub const COMMAND_WEIGHT: f64 = 0.25;
/// Weight of the make-up term.
pub const MAKE_UP_WEIGHT: f64 = 1.0;
/// Weight of the open-loop term (the same units as E).
pub const OPEN_LOOP_WEIGHT: f64 = 1.0;
/// Length of the commands' moving average [s].
pub const COMMAND_AVERAGE_S: f64 = 0.1;

/// The cost of one parameter set, with its parts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cost {
    pub cost: f64,
    /// Mean square envelope difference [rad^2].
    pub envelope_ms: f64,
    /// Mean square averaged-command difference.
    pub command_ms: f64,
    /// Sum of the squared part differences [rad^2].
    pub make_up: f64,
    /// Mean square difference of the recorded envelope and the open-loop one (0 when no
    /// open-loop realisation was simulated) [rad^2].
    pub open_loop_ms: f64,
    /// RMSE of each realisation's error over the window [rad].
    pub realisation_rmse_rad: Vec<f64>,
}

/// The recorded side of the cost over a window.
#[derive(Debug, Clone)]
pub struct Target {
    pub window_s: [f64; 2],
    recorded: TrialSignals,
    recorded_command_avg: Vec<f64>,
    recorded_parts: Vec<f64>,
}

fn moving_average(x: &[f64], n: usize) -> Vec<f64> {
    let n = n.max(1);
    let mut out = Vec::with_capacity(x.len());
    let mut sum = 0.0;
    for (i, &v) in x.iter().enumerate() {
        sum += v;
        if i >= n {
            sum -= x[i - n];
        }
        out.push(sum / (i + 1).min(n) as f64);
    }
    out
}

fn parts(d: &Decomposition) -> Vec<f64> {
    let mut p = vec![d.mean];
    p.extend(d.harmonics.iter().map(|h| h.amplitude));
    p.extend([d.flapping_band_rms, d.low_band_rms, d.rest_rms]);
    p
}

impl Target {
    /// The recorded closed-loop signals' part within `window_s` (file time).
    ///
    /// # Errors
    /// The window holds too little of the recording to decompose.
    pub fn new(recorded: &TrialSignals, window_s: [f64; 2]) -> Result<Self, String> {
        let w = recorded.window(window_s[0], window_s[1]);
        let d = decompose(&w.time_s, &w.error_rad(), Bands::paper()).map_err(|e| {
            format!(
                "the fit window {:.3}..{:.3} s of the recording: {e}",
                window_s[0], window_s[1]
            )
        })?;
        let n = average_samples(&w);
        Ok(Self {
            window_s,
            recorded_command_avg: moving_average(&w.command, n),
            recorded_parts: parts(&d),
            recorded: w,
        })
    }

    /// The cost of `simulated` realisations (each on the recording's clock).
    ///
    /// # Errors
    /// A realisation that does not cover the window, or cannot be decomposed.
    pub fn cost(&self, simulated: &Realisations) -> Result<Cost, String> {
        let open_loop_ms = self.open_loop_ms(&simulated.open_loop)?;
        let simulated = &simulated.closed_loop[..];
        if simulated.is_empty() {
            // the loop opened only (an output-error fit): E, U and M are not compared
            let o = open_loop_ms.ok_or("no simulated realisation")?;
            return Ok(Cost {
                cost: OPEN_LOOP_WEIGHT * o,
                envelope_ms: 0.0,
                command_ms: 0.0,
                make_up: 0.0,
                open_loop_ms: o,
                realisation_rmse_rad: Vec::new(),
            });
        }
        let open_loop_ms = open_loop_ms.unwrap_or(0.0);
        let n = self.recorded.time_s.len();
        let avg = average_samples(&self.recorded);
        let (mut e_ms, mut u_ms) = (0.0, 0.0);
        let mut part_sums = vec![0.0; self.recorded_parts.len()];
        let mut rmse = Vec::with_capacity(simulated.len());
        for s in simulated {
            let w = self.windowed(s, "a realisation")?;
            let mse = |a: &[f64], b: &[f64]| {
                a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n as f64
            };
            e_ms += mse(&w.envelope_rad, &self.recorded.envelope_rad);
            u_ms += mse(&moving_average(&w.command, avg), &self.recorded_command_avg);
            let err = w.error_rad();
            rmse.push((err.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt());
            let d = decompose(&w.time_s, &err, Bands::paper()).map_err(|e| e.to_string())?;
            for (acc, p) in part_sums.iter_mut().zip(parts(&d)) {
                *acc += p;
            }
        }
        let k = simulated.len() as f64;
        let make_up: f64 = part_sums
            .iter()
            .zip(&self.recorded_parts)
            .map(|(s, r)| (s / k - r).powi(2))
            .sum();
        let (envelope_ms, command_ms) = (e_ms / k, u_ms / k);
        Ok(Cost {
            cost: envelope_ms
                + COMMAND_WEIGHT * command_ms
                + MAKE_UP_WEIGHT * make_up
                + OPEN_LOOP_WEIGHT * open_loop_ms,
            envelope_ms,
            command_ms,
            make_up,
            open_loop_ms,
            realisation_rmse_rad: rmse,
        })
    }

    /// `s` within the window, which must hold as many samples as the recording's.
    fn windowed(&self, s: &TrialSignals, what: &str) -> Result<TrialSignals, String> {
        let n = self.recorded.time_s.len();
        let w = s.window(self.window_s[0], self.window_s[1]);
        if w.time_s.len() == n {
            Ok(w)
        } else {
            Err(format!(
                "{what} has {} samples in the window, the recording {n}",
                w.time_s.len()
            ))
        }
    }

    /// O: the open-loop realisations' mean square envelope difference (None for none).
    fn open_loop_ms(&self, open_loop: &[TrialSignals]) -> Result<Option<f64>, String> {
        if open_loop.is_empty() {
            return Ok(None);
        }
        let n = self.recorded.time_s.len();
        let mut sum = 0.0;
        for s in open_loop {
            let w = self.windowed(s, "an open-loop realisation")?;
            sum += w
                .envelope_rad
                .iter()
                .zip(&self.recorded.envelope_rad)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                / n as f64;
        }
        Ok(Some(sum / open_loop.len() as f64))
    }

    /// A realisation's envelope residual (recorded minus simulated) over the window, closed or
    /// opened: what the uncertainty's correlation time is read from.
    ///
    /// # Errors
    /// The realisation does not cover the window.
    pub fn residual(&self, s: &TrialSignals) -> Result<Vec<f64>, String> {
        let w = self.windowed(s, "a realisation")?;
        Ok(self
            .recorded
            .envelope_rad
            .iter()
            .zip(&w.envelope_rad)
            .map(|(r, x)| r - x)
            .collect())
    }
}

/// One evaluation's simulated trials: the closed loop's realisations and, where the
/// calibration opens the loop too, the same realisations driven by the recorded command.
#[derive(Debug, Clone, Default)]
pub struct Realisations {
    pub closed_loop: Vec<TrialSignals>,
    pub open_loop: Vec<TrialSignals>,
}

impl Realisations {
    /// Closed-loop realisations only.
    #[must_use]
    pub fn closed(closed_loop: Vec<TrialSignals>) -> Self {
        Self {
            closed_loop,
            open_loop: Vec::new(),
        }
    }
}

/// Samples of the commands' moving average at the window's sample rate.
fn average_samples(w: &TrialSignals) -> usize {
    let n = w.time_s.len();
    if n < 2 {
        return 1;
    }
    let dt = (w.time_s[n - 1] - w.time_s[0]) / (n - 1) as f64;
    ((COMMAND_AVERAGE_S / dt).round() as usize).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signals(offset: f64) -> TrialSignals {
        let t: Vec<f64> = (0..40_000).map(|i| 4.0 + i as f64 * 1e-3).collect();
        let r: Vec<f64> = t
            .iter()
            .map(|&t| 0.6 + 0.1 * (std::f64::consts::TAU * t / 30.0).sin())
            .collect();
        let q = r.iter().map(|r| r - offset).collect();
        let u = t.iter().map(|&t| 0.8 + 0.02 * (t * 7.0).sin()).collect();
        TrialSignals {
            time_s: t,
            envelope_rad: q,
            reference_rad: r,
            command: u,
        }
    }

    #[test]
    fn the_cost_of_the_recording_itself_is_zero_and_grows_with_an_offset() {
        let rec = signals(0.02);
        let target = Target::new(&rec, [10.0, 40.0]).unwrap();
        let zero = target
            .cost(&Realisations::closed(vec![rec.clone()]))
            .unwrap();
        assert!(zero.cost < 1e-20, "{zero:?}");
        // an envelope 0.01 rad lower everywhere: E = 1e-4, M = the mean's change squared
        let off = target
            .cost(&Realisations::closed(vec![signals(0.03)]))
            .unwrap();
        assert!((off.envelope_ms - 1e-4).abs() < 1e-12);
        assert!((off.make_up - 1e-4).abs() < 1e-8, "{off:?}");
        assert!((off.cost - 2e-4).abs() < 1e-8);
    }

    #[test]
    fn realisations_are_averaged() {
        let rec = signals(0.02);
        let target = Target::new(&rec, [10.0, 40.0]).unwrap();
        // two realisations 0.01 above and below: E averages their squares, the parts cancel
        let c = target
            .cost(&Realisations::closed(vec![signals(0.01), signals(0.03)]))
            .unwrap();
        assert!((c.envelope_ms - 1e-4).abs() < 1e-12);
        assert!(c.make_up < 1e-12, "{c:?}");
        assert_eq!(c.realisation_rmse_rad.len(), 2);
    }

    #[test]
    fn the_open_loop_term_is_the_mean_square_envelope_difference_of_its_realisations() {
        let rec = signals(0.02);
        let target = Target::new(&rec, [10.0, 40.0]).unwrap();
        // closed loop exact; open loop 0.01 and 0.03 rad off: O = (1e-4 + 9e-4) / 2
        let c = target
            .cost(&Realisations {
                closed_loop: vec![rec.clone()],
                open_loop: vec![signals(0.03), signals(0.05)],
            })
            .unwrap();
        assert!((c.open_loop_ms - 5e-4).abs() < 1e-12, "{c:?}");
        assert!((c.cost - OPEN_LOOP_WEIGHT * 5e-4).abs() < 1e-12);
    }

    #[test]
    fn the_loop_opened_alone_costs_its_open_loop_term_and_nothing_is_an_error() {
        let rec = signals(0.02);
        let target = Target::new(&rec, [10.0, 40.0]).unwrap();
        let c = target
            .cost(&Realisations {
                closed_loop: Vec::new(),
                open_loop: vec![signals(0.03), signals(0.05)],
            })
            .unwrap();
        assert!((c.open_loop_ms - 5e-4).abs() < 1e-12, "{c:?}");
        assert!((c.cost - OPEN_LOOP_WEIGHT * 5e-4).abs() < 1e-12);
        assert_eq!(c.envelope_ms + c.command_ms + c.make_up, 0.0);
        assert!(target.cost(&Realisations::default()).is_err());
    }
}
