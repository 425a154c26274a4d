//! The regulator-output disturbance that explains what the fitted plant, driven by the
//! recorded command, leaves of the recorded envelope ([`crate::analysis::disturbance`],
//! docs/signal-chain.md §8), simulated on the recording's clock.
//!
//! An opened-loop fit identifies the plant without the disturbance the real stroke carried;
//! the closed loop it predicts rings only if that disturbance is put back. Sizing it needs the
//! trial twice with the loop opened: without a disturbance and with a reference one of the
//! scenario's correlation time.

use super::Calibration;
use super::parameters::{self, COUNT};
use super::replay::{Loop, simulate};
use crate::analysis::comparison::TrialSignals;
use crate::analysis::disturbance::{DisturbanceSizing, size_disturbance};
use crate::campaign::Campaign;
use crate::measured::{Events, RecordedTrial};
use crate::scenario::LoadedScenario;

/// Spread of the reference disturbance the sizing simulates [Pa]: the response scales with it
/// (the plant is driven open-loop, so only the regulator's saturation bends that), and 1000 Pa
/// is the size found (1.3–1.5 kPa on the shipped plant).
pub const REFERENCE_DISTURBANCE_PA: f64 = 1000.0;

/// The first trial of `controller` in `base` driven by the recorded command, without a
/// disturbance and with the reference one, and the disturbance that would explain the
/// residual over `window_s` of file time.
///
/// # Errors
/// The scenario is refused, a trial fails, or the window is too short to decompose.
pub fn sized_disturbance(
    base: &LoadedScenario,
    controller: Option<&str>,
    recording: &RecordedTrial,
    events: &Events,
    recorded: &TrialSignals,
    window_s: [f64; 2],
) -> Result<DisturbanceSizing, String> {
    let correlation_time_s = base
        .scenario
        .pneumatics
        .regulator
        .disturbance
        .correlation_time_s;
    let run = |std_pa: f64| -> Result<TrialSignals, String> {
        let mut s = base.clone();
        s.scenario.pneumatics.regulator.disturbance.std_pa = std_pa;
        let campaign = Campaign::new(s).map_err(|e| e.to_string())?;
        simulate(
            &campaign,
            controller,
            recording,
            events,
            Loop::RecordedCommand,
        )
    };
    let (deterministic, disturbed) = (run(0.0)?, run(REFERENCE_DISTURBANCE_PA)?);
    size_disturbance(
        recorded,
        &deterministic,
        &disturbed,
        window_s,
        REFERENCE_DISTURBANCE_PA,
        correlation_time_s,
    )
    .map_err(|e| e.to_string())
}

impl Calibration {
    /// The disturbance that would explain the opened residual of the plant `values` over
    /// `window_s`: the base scenario's trial as written (not the realisations), as
    /// `flowtank compare --open-loop --size-disturbance --realisations 1` sizes it.
    ///
    /// # Errors
    /// As [`sized_disturbance`].
    pub fn size_disturbance(
        &self,
        values: &[f64; COUNT],
        window_s: [f64; 2],
    ) -> Result<DisturbanceSizing, String> {
        let mut s = self.base.clone();
        parameters::set_values(&mut s.scenario, values);
        sized_disturbance(
            &s,
            None,
            &self.recording,
            &self.events,
            &self.recorded(),
            window_s,
        )
    }

    /// The same experiment with the regulator's output disturbed by `std_pa` (the base's
    /// correlation time).
    #[must_use]
    pub fn with_disturbance(&self, std_pa: f64) -> Self {
        let mut c = self.clone();
        c.base.scenario.pneumatics.regulator.disturbance.std_pa = std_pa;
        c
    }
}
