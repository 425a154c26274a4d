//! The open-loop warm-up of each trial: the chambers alternate at fixed timing and a fixed
//! regulator command until the bending-angle envelope is steady.
//!
//! Criterion: the envelope (sliding max of |angle| over one flapping period) is sampled at the
//! end of every flapping period; the warm-up ends once `steady_periods` consecutive samples
//! differ from their predecessor by less than `tolerance_rad`, but not before `min_s`; if that
//! never happens it ends at `max_s` and the trial records that the cap was hit.

use serde::{Deserialize, Serialize};

use flowtank_sim::SimError;

/// `[protocol.warmup]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WarmupParams {
    /// Open-loop regulator command [command units].
    pub command: f64,
    /// Shortest warm-up [s].
    pub min_s: f64,
    /// Longest warm-up [s] (the time cap).
    pub max_s: f64,
    /// Largest period-to-period envelope change that counts as steady [rad].
    pub tolerance_rad: f64,
    /// Consecutive steady periods required.
    pub steady_periods: usize,
    /// How the loop closes at the end of the warm-up.
    pub closing: LoopClosing,
    /// Where set, the envelope estimator forgets every sample this long before the loop
    /// closes and starts again from zero, so that it is still filling when the loop closes.
    /// The recorded static-water trial's was: its envelope reads 0.435 rad at the closing and
    /// climbs to 0.59 rad over the next 1.1 s while the drive sits at its floor, the rise of
    /// a first-order filter (Tf2 = 0.8 s) started before the closing (fitted: 1.75 s,
    /// docs/signal-chain.md §8). The restart falls on the tick nearest `max_s` minus this,
    /// the closing one tick after `max_s`. Needs a warm-up of fixed length (`min_s = max_s`) at least this long.
    pub estimator_start_before_closing_s: Option<f64>,
}

/// How the loop closes after the warm-up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoopClosing {
    /// The integrator is preloaded so that the first closed-loop command equals the warm-up
    /// command (the default: a trial that starts on its operating point).
    #[default]
    Bumpless,
    /// Every controller state starts at zero, as on the lab's target, whose controller starts
    /// after the warm-up with its integrator at 0 (docs/signal-chain.md §2): the command jumps
    /// to the law's output (0.979 -> 0.355 in the recorded static-water trial).
    FromZero,
}

impl Default for WarmupParams {
    fn default() -> Self {
        Self {
            command: 0.6,
            min_s: 3.0,
            max_s: 20.0,
            tolerance_rad: 0.005,
            steady_periods: 3,
            closing: LoopClosing::Bumpless,
            estimator_start_before_closing_s: None,
        }
    }
}

impl WarmupParams {
    /// Checks the ranges (`protocol.warmup.<field>`).
    pub fn validate(&self) -> Result<(), SimError> {
        let finite = |name: &str, v: f64, ok: bool, expected: &str| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(SimError::invalid(name, v, expected))
            }
        };
        finite("protocol.warmup.command", self.command, true, "finite")?;
        finite(
            "protocol.warmup.min_s",
            self.min_s,
            self.min_s >= 0.0,
            ">= 0 s",
        )?;
        finite(
            "protocol.warmup.max_s",
            self.max_s,
            self.max_s >= self.min_s,
            ">= min_s",
        )?;
        finite(
            "protocol.warmup.tolerance_rad",
            self.tolerance_rad,
            self.tolerance_rad > 0.0,
            "> 0 rad",
        )?;
        if let Some(lead) = self.estimator_start_before_closing_s {
            finite(
                "protocol.warmup.estimator_start_before_closing_s",
                lead,
                lead > 0.0 && lead <= self.min_s && self.min_s == self.max_s,
                "> 0 s and <= the warm-up's length, with min_s = max_s (a warm-up of fixed length)",
            )?;
        }
        if self.steady_periods == 0 {
            return Err(SimError::invalid(
                "protocol.warmup.steady_periods",
                0.0,
                ">= 1",
            ));
        }
        Ok(())
    }
}

/// Tracks the steadiness criterion.
#[derive(Debug, Clone)]
pub struct WarmupMonitor {
    params: WarmupParams,
    period_s: f64,
    next_check_s: f64,
    previous: Option<f64>,
    steady: usize,
}

impl WarmupMonitor {
    /// For a rhythm of flapping period `period_s`.
    pub fn new(params: WarmupParams, period_s: f64) -> Self {
        Self {
            params,
            period_s,
            next_check_s: period_s,
            previous: None,
            steady: 0,
        }
    }

    /// Feeds the envelope at `time_s` (since the warm-up began); true once the warm-up is over.
    pub fn update(&mut self, time_s: f64, envelope_rad: f64) -> bool {
        if time_s >= self.next_check_s {
            self.next_check_s += self.period_s;
            if let Some(prev) = self.previous {
                if (envelope_rad - prev).abs() < self.params.tolerance_rad {
                    self.steady += 1;
                } else {
                    self.steady = 0;
                }
            }
            self.previous = Some(envelope_rad);
        }
        (time_s >= self.params.min_s && self.steady >= self.params.steady_periods)
            || time_s >= self.params.max_s
    }

    /// Time since the warm-up began at which the envelope estimator restarts, if it does.
    pub fn estimator_restart_s(&self) -> Option<f64> {
        self.params
            .estimator_start_before_closing_s
            .map(|lead| self.params.max_s - lead)
    }

    /// Whether the steadiness criterion (not the cap) was met.
    pub fn steady(&self) -> bool {
        self.steady >= self.params.steady_periods
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_settling_envelope_ends_the_warmup_and_a_drifting_one_hits_the_cap() {
        let p = WarmupParams::default();
        let mut settling = WarmupMonitor::new(p, 1.0 / 1.2);
        let mut end = None;
        for k in 0..30_000 {
            let t = k as f64 * 1e-3;
            if settling.update(t, 0.6 * (1.0 - (-t / 1.5).exp())) {
                end = Some(t);
                break;
            }
        }
        // The change over one period, 0.6/1.5 e^{-t/1.5} / 1.2, falls below 0.005 rad at
        // t = 6.3 s; three steady periods (2.5 s) later the warm-up ends, near 8.8-9.2 s.
        let end = end.unwrap();
        assert!(
            settling.steady() && end > 8.0 && end < 10.0,
            "ended at {end}"
        );
        let mut drifting = WarmupMonitor::new(p, 1.0 / 1.2);
        let mut capped = None;
        for k in 0..30_000 {
            let t = k as f64 * 1e-3;
            if drifting.update(t, 0.05 * t) {
                capped = Some(t);
                break;
            }
        }
        assert!(!drifting.steady() && (capped.unwrap() - 20.0).abs() < 1e-9);
    }
}
