//! A campaign: the paper's protocol as a list of trials, each assembled from the scenario
//! (controller block, plant, flow model) with its own seeds, run by the co-simulation loop.
//!
//! Trials are independent, so they may run on several threads; every trial's numbers depend
//! only on the scenario and its seeds (same seed, same bits).

pub mod bumps_study;
pub mod journal;
pub mod results;
pub mod seeds;

use crate::analysis::wake::WakeProbe;
use crate::scenario::{
    CheckedScenario, FlowModelKind, LoadedScenario, ScenarioError, Study, TrialOrder, speed_m_s,
};
use flowtank_controller::block::EnvelopeController;
use flowtank_controller::build::build_tracking;
use flowtank_controller::valves::ValveRhythm;
use flowtank_cosim::{Observer, Stage, Tick, Trial, TrialError};
use flowtank_fsi::flow::FieldFrame;
use flowtank_fsi::flow::{FlowModel, NoFlow};
use flowtank_fsi::lbm::BackendChoice;
use flowtank_fsi::rom::ReducedOrderFlow;
use flowtank_sim::plant::FishPlant;
use serde::{Deserialize, Serialize};

pub use results::{ConditionSummary, TrialAnalysis, TrialResult};

/// One trial of the campaign: everything that sets it apart from the others (a recording's
/// metadata and `summary.json` carry it, so that a trial can be rebuilt and run again).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialSpec {
    /// Position in the run order (0-based).
    pub index: usize,
    /// Flow condition index and speed.
    pub condition: usize,
    pub flow_speed_cm_s: f64,
    /// Controller index (scenario order) and name.
    pub controller: usize,
    pub controller_name: String,
    /// Repetition within the condition (0-based).
    pub repetition: usize,
    /// Start phase of the flapping rhythm [s].
    pub start_phase_s: f64,
    /// Seed of the bend sensor's noise.
    pub sensor_seed: u64,
    /// Seed of the F/T sensor's noise.
    pub force_torque_seed: u64,
    /// Seed of the regulator's pressure disturbance.
    pub pressure_disturbance_seed: u64,
    /// Seed of the inflow turbulence.
    pub turbulence_seed: u64,
}

impl TrialSpec {
    /// The trial's flow speed [m/s].
    #[must_use]
    pub fn flow_speed_m_s(&self) -> f64 {
        speed_m_s(self.flow_speed_cm_s)
    }
}

/// The campaign: a checked scenario and its trials in the protocol's order.
#[derive(Debug, Clone)]
pub struct Campaign {
    pub scenario: CheckedScenario,
    pub trials: Vec<TrialSpec>,
}

impl Campaign {
    /// Checks the scenario and lays out the trials in the protocol's order.
    ///
    /// # Errors
    /// The scenario's first failing check; a channel-flow study (no trials).
    pub fn new(scenario: LoadedScenario) -> Result<Self, ScenarioError> {
        Self::with_backend(scenario, None)
    }

    /// As [`Self::new`], with the lattice's backend `backend` (`--backend`) instead of the
    /// scenario's `flow.lbm.backend`.
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn with_backend(
        scenario: LoadedScenario,
        backend: Option<BackendChoice>,
    ) -> Result<Self, ScenarioError> {
        let checked = scenario.check(backend)?;
        if checked.study != Study::Trials {
            return Err(checked.error_at(
                "flow.lbm.obstacle",
                "trials put the fish in the lattice: remove the fixed obstacle (with an obstacle \
                 `flowtank run` runs the channel-flow study instead)",
            ));
        }
        Ok(Self::plan(checked))
    }

    /// Lays out the trials of a checked scenario in the protocol's order, each with its seeds.
    #[must_use]
    pub fn plan(scenario: CheckedScenario) -> Self {
        let s = scenario.scenario();
        let p = &s.protocol;
        let controllers = &scenario.controllers;
        let mut trials = Vec::new();
        let base = s.seeds.base;
        for (condition, &speed) in s.flow.speeds_cm_s.iter().enumerate() {
            let mut order = Vec::new();
            match p.order {
                TrialOrder::Interleaved => {
                    for repetition in 0..p.trials_per_condition {
                        for controller in 0..controllers.len() {
                            order.push((controller, repetition));
                        }
                    }
                }
                TrialOrder::Blocked => {
                    for controller in 0..controllers.len() {
                        for repetition in 0..p.trials_per_condition {
                            order.push((controller, repetition));
                        }
                    }
                }
            }
            for (controller, repetition) in order {
                // Physical variability is seeded per (condition, repetition): paired trials of
                // the two controllers see the same start phase, sensor noise and inflow.
                let seed = |stream| seeds::trial_seed(base, condition, 0, repetition, stream);
                let period = controllers[controller].rhythm.period_s();
                let start_phase_s = if p.random_start_phase {
                    seeds::unit_interval(seed(seeds::START_PHASE)) * period
                } else {
                    0.0
                };
                trials.push(TrialSpec {
                    index: trials.len(),
                    condition,
                    flow_speed_cm_s: speed,
                    controller,
                    controller_name: controllers[controller].name.clone(),
                    repetition,
                    start_phase_s,
                    sensor_seed: seed(seeds::SENSOR_NOISE),
                    force_torque_seed: seed(seeds::FORCE_TORQUE_NOISE),
                    pressure_disturbance_seed: seed(seeds::PRESSURE_DISTURBANCE),
                    turbulence_seed: seed(seeds::TURBULENCE),
                });
            }
        }
        Self { scenario, trials }
    }

    /// The backend the lattice runs on, in words (`flow.model = "lbm"` only).
    #[must_use]
    pub fn backend(&self) -> Option<&str> {
        self.scenario
            .lattice
            .as_ref()
            .map(|l| l.description.as_str())
    }

    /// Assembles the blocks of one trial from its spec (its seeds included: a spec read back
    /// from `summary.json` rebuilds the same trial).
    ///
    /// # Errors
    /// A block that cannot be built ([`TrialError::Setup`]).
    pub fn build_trial(&self, spec: &TrialSpec) -> Result<Trial, TrialError> {
        let setup = |e: &dyn std::fmt::Display| TrialError::Setup(e.to_string());
        let s = self.scenario.scenario();
        let resolved = self
            .scenario
            .controllers
            .get(spec.controller)
            .ok_or_else(|| setup(&format!("no controller {}", spec.controller)))?;
        let tracking = build_tracking(&resolved.gains, resolved.reference, resolved.settings)
            .map_err(|e| setup(&e))?;
        let rhythm = ValveRhythm {
            start_time_s: spec.start_phase_s,
            ..resolved.rhythm
        };
        let controller = EnvelopeController::with_envelope(tracking, rhythm, resolved.envelope)
            .and_then(|c| c.with_drive_range(resolved.drive_range[0], resolved.drive_range[1]))
            .map_err(|e| setup(&e))?;
        let plant = FishPlant::new(&self.scenario.plant_params(
            spec.sensor_seed,
            spec.force_torque_seed,
            spec.pressure_disturbance_seed,
        ))
        .map_err(|e| setup(&e))?;
        Ok(Trial {
            controller,
            plant,
            flow: self.flow_model(spec)?,
            warmup: s.protocol.warmup,
            closed_loop_s: s.protocol.closed_loop_s,
            command_replay: None,
        })
    }

    /// The flow model of one trial.
    fn flow_model(&self, spec: &TrialSpec) -> Result<Box<dyn FlowModel + Send>, TrialError> {
        let s = self.scenario.scenario();
        let setup = |e: &dyn std::fmt::Display| TrialError::Setup(e.to_string());
        Ok(match s.flow.model {
            FlowModelKind::Rom => Box::new(
                ReducedOrderFlow::new(
                    self.scenario.rom_params(),
                    s.flow.water,
                    spec.flow_speed_m_s(),
                    spec.turbulence_seed,
                )
                .map_err(|e| setup(&e))?,
            ),
            FlowModelKind::Lbm if self.scenario.is_fish_3d() => Box::new(
                self.scenario
                    .tank3(spec.flow_speed_m_s())
                    .map_err(|e| setup(&e))?,
            ),
            FlowModelKind::Lbm => Box::new(
                self.scenario
                    .tank(spec.flow_speed_m_s())
                    .map_err(|e| setup(&e))?,
            ),
            FlowModelKind::None => Box::new(NoFlow),
        })
    }

    /// Runs one trial and analyses it.
    pub fn run_trial(&self, spec: &TrialSpec, observer: &mut dyn Observer) -> TrialResult {
        if self.scenario.lattice.is_none() {
            let outcome = self.build_trial(spec).and_then(|mut t| t.run(observer));
            return TrialResult::from_outcome(spec.clone(), outcome, &self.trial_analysis(spec));
        }
        // a resolved flow: the wake's frames are taken beside whatever the observer records
        let mut wake = WakeObserver {
            inner: observer,
            probe: WakeProbe::new(self.scenario.scenario().protocol.rmse_window_s),
        };
        let outcome = self.build_trial(spec).and_then(|mut t| t.run(&mut wake));
        let mut result =
            TrialResult::from_outcome(spec.clone(), outcome, &self.trial_analysis(spec));
        if result.status == "completed" {
            // the harmonics of the tail's measured beat, else of the valve rhythm
            let f_flap = result
                .swim
                .flapping_frequency_hz
                .unwrap_or(self.trial_analysis(spec).flapping_frequency_hz);
            result.wake = wake.probe.metrics(spec.flow_speed_m_s(), Some(f_flap));
        }
        result
    }

    /// What the analysis of `spec`'s trial takes from the scenario: the RMSE window, its
    /// controller's reference and flapping frequencies.
    #[must_use]
    pub fn trial_analysis(&self, spec: &TrialSpec) -> TrialAnalysis {
        let window_s = self.scenario.scenario().protocol.rmse_window_s;
        let resolved = self.scenario.controllers.get(spec.controller);
        TrialAnalysis {
            window_s,
            reference_frequency_hz: resolved.map_or(f64::NAN, |c| 1.0 / c.reference.period_s),
            flapping_frequency_hz: resolved.map_or(f64::NAN, |c| 1.0 / c.rhythm.period_s()),
        }
    }
}

/// Passes every call to the trial's observer and feeds the wake probe; the observer sees
/// only the flow fields it asked for, so its recording does not change.
struct WakeObserver<'a> {
    inner: &'a mut dyn Observer,
    probe: WakeProbe,
}

impl Observer for WakeObserver<'_> {
    fn tick(&mut self, tick: &Tick<'_>) {
        let closed = (tick.stage == Stage::ClosedLoop).then_some(tick.trial_time_s);
        self.probe.tick(closed, tick.midline_m);
        self.inner.tick(tick);
    }

    fn wants_flow_field(&self, time_s: f64) -> bool {
        self.inner.wants_flow_field(time_s) || self.probe.wants()
    }

    fn flow_field(&mut self, time_s: f64, field: &FieldFrame) {
        if self.probe.wants() {
            self.probe.frame(field);
        }
        if self.inner.wants_flow_field(time_s) {
            self.inner.flow_field(time_s, field);
        }
    }

    fn cancelled(&self) -> bool {
        self.inner.cancelled()
    }
}
