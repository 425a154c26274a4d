//! Calibration of the plant against a recorded trial of the real fish: the parameters of
//! [`parameters`] are fitted so that the simulated trials, replayed on the recording's clock
//! ([`replay`]) with the recorded signal chain of the base scenario, match the recording over
//! a window that includes the start-up ([`objective`]); [`fit`] minimises the cost (Nelder-Mead
//! on the parameters' logarithms, within bounds), estimates each parameter's uncertainty from
//! the cost's curvature and says which the recording does not determine.
//!
//! The stages: a [`Calibration`] (the base scenario, the recording, its events, the number of
//! realisations per evaluation) -> [`objective::Target`] (the recorded side of a window) ->
//! [`fit::fit`] -> [`fit::uncertainty`]; the command (`flowtank calibrate`) adds the
//! cross-validation (fit the first half, predict the second) and writes the scenario.

pub mod disturbance;
pub mod fit;
pub mod nelder_mead;
pub mod objective;
pub mod parameters;
pub mod replay;

use crate::analysis::comparison::TrialSignals;
use crate::campaign::{Campaign, TrialSpec};
use crate::measured::{Events, RecordedTrial};
use crate::scenario::LoadedScenario;
use objective::Realisations;
use parameters::COUNT;
use rayon::prelude::*;
use replay::Loop;
use serde::Serialize;

/// Base seed of the realisations' start phases and sensor noise.
pub const REALISATION_SEED: u64 = 2026;

/// The experiment: a base scenario and a recording.
#[derive(Debug, Clone)]
pub struct Calibration {
    pub base: LoadedScenario,
    pub recording: RecordedTrial,
    pub events: Events,
    /// Simulated trials per evaluation of the cost (start phase and sensor noise seeded
    /// differently; 1 simulates the base scenario's trial as written).
    pub realisations: usize,
    /// Which loops the cost compares with the recording ([`Objective`]).
    pub objective: Objective,
}

/// What a calibration fits the plant to ([`objective`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// The closed loop only: envelope, command and the error's make-up (E, U, M).
    Closed,
    /// The closed loop and the loop opened (E, U, M and O): each realisation run twice.
    ClosedAndOpened,
    /// The loop opened only (O): output-error identification of the plant from the recorded
    /// command in and the recorded envelope out. The closed loop is not fitted, so its
    /// agreement with the recording is a prediction (docs/signal-chain.md §8).
    Opened,
}

impl Objective {
    /// The loops an evaluation of the cost simulates.
    #[must_use]
    pub fn loops(self) -> &'static [Loop] {
        match self {
            Self::Closed => &[Loop::Closed],
            Self::ClosedAndOpened => &[Loop::Closed, Loop::RecordedCommand],
            Self::Opened => &[Loop::RecordedCommand],
        }
    }

    /// The flag of `flowtank calibrate` that selects it.
    #[must_use]
    pub fn flag(self) -> &'static str {
        match self {
            Self::Closed => "--objective closed",
            Self::ClosedAndOpened => "--objective closed-and-opened",
            Self::Opened => "--objective opened",
        }
    }
}

impl Calibration {
    /// The recording's events read from its signals.
    ///
    /// # Errors
    /// The recording shows no reference start or loop closing; `realisations` is 0.
    pub fn new(
        base: LoadedScenario,
        recording: RecordedTrial,
        realisations: usize,
    ) -> Result<Self, String> {
        if realisations == 0 {
            return Err("at least one realisation per evaluation is needed".into());
        }
        let events = recording.events().map_err(|e| e.to_string())?;
        Ok(Self {
            base,
            recording,
            events,
            realisations,
            objective: Objective::Closed,
        })
    }

    /// The fitted parameters' values in the base scenario.
    #[must_use]
    pub fn initial(&self) -> [f64; COUNT] {
        parameters::values_of(&self.base.scenario)
    }

    /// The base scenario with `values`, as many trials as realisations.
    #[must_use]
    pub fn scenario_with(&self, values: &[f64; COUNT]) -> LoadedScenario {
        let mut s = self.base.clone();
        parameters::set_values(&mut s.scenario, values);
        if self.realisations > 1 {
            s.scenario.protocol.trials_per_condition = self.realisations;
            s.scenario.protocol.random_start_phase = true;
            s.scenario.seeds.base = REALISATION_SEED;
        }
        s
    }

    /// The recorded signals from the loop's closing on.
    #[must_use]
    pub fn recorded(&self) -> TrialSignals {
        replay::recorded_signals(&self.recording, &self.events)
    }

    /// From the loop's closing to the end of the recording (file time) [s].
    #[must_use]
    pub fn closed_loop_window_s(&self) -> [f64; 2] {
        [self.events.loop_closed_s, self.events.end_s]
    }

    /// The realisations of `values` that the objective compares, each on the recording's clock
    /// (run in parallel).
    ///
    /// # Errors
    /// The scenario is refused or a trial fails.
    pub fn simulate(&self, values: &[f64; COUNT]) -> Result<Realisations, String> {
        self.simulate_loops(values, self.objective.loops())
    }

    /// The realisations of `values` with the loop closed and opened, whatever the objective:
    /// what a fit's report and its cross-validation judge.
    ///
    /// # Errors
    /// As [`Self::simulate`].
    pub fn simulate_both(&self, values: &[f64; COUNT]) -> Result<Realisations, String> {
        self.simulate_loops(values, Objective::ClosedAndOpened.loops())
    }

    /// The realisations of `values` with the loop closed only.
    ///
    /// # Errors
    /// As [`Self::simulate`].
    pub fn simulate_closed(&self, values: &[f64; COUNT]) -> Result<Realisations, String> {
        self.simulate_loops(values, Objective::Closed.loops())
    }

    fn simulate_loops(
        &self,
        values: &[f64; COUNT],
        modes: &[Loop],
    ) -> Result<Realisations, String> {
        let campaign = Campaign::new(self.scenario_with(values)).map_err(|e| e.to_string())?;
        // the first controller's trials (a recording is one controller's)
        let runs: Vec<(Loop, &TrialSpec)> = modes
            .iter()
            .flat_map(|&m| {
                campaign
                    .trials
                    .iter()
                    .filter(|spec| spec.controller == 0)
                    .map(move |spec| (m, spec))
            })
            .collect();
        let signals: Vec<TrialSignals> = runs
            .par_iter()
            .map(|&(mode, spec)| {
                replay::run_on_clock(&campaign, spec, &self.recording, &self.events, mode)
            })
            .collect::<Result<_, _>>()?;
        let mut out = Realisations::default();
        for ((mode, _), s) in runs.iter().zip(signals) {
            match mode {
                Loop::Closed => out.closed_loop.push(s),
                Loop::RecordedCommand => out.open_loop.push(s),
            }
        }
        Ok(out)
    }
}
