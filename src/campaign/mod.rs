//! A campaign: the paper's protocol as a list of trials, each assembled from the scenario
//! (controller block, plant, flow model) with its own seeds, run by the co-simulation loop.
//!
//! Trials are independent, so they may run on several threads; every trial's numbers depend
//! only on the scenario and its seeds (same seed, same bits).

pub mod results;
pub mod seeds;

use crate::scenario::{
    FlowModelKind, LoadedScenario, ResolvedController, ScenarioError, TrialOrder,
};
use flowtank_controller::block::EnvelopeController;
use flowtank_controller::build::build_tracking;
use flowtank_controller::valves::ValveRhythm;
use flowtank_cosim::{Observer, PlantSchedule, Trial, TrialError};
use flowtank_fsi::coupling::LbmTank;
use flowtank_fsi::flow::{FlowModel, NoFlow};
use flowtank_fsi::lbm::{BackendChoice, Placement};
use flowtank_fsi::rom::{ReducedOrderFlow, RomParams};
use flowtank_sim::SimError;
use flowtank_sim::plant::{FishPlant, FishPlantParams};
use serde::Serialize;

pub use results::{ConditionSummary, TrialResult};

/// Most trials a campaign may hold.
pub const MAX_TRIALS: usize = 100_000;

/// One trial of the campaign.
#[derive(Debug, Clone, Serialize)]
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
    pub sensor_seed: u64,
    pub force_torque_seed: u64,
    pub turbulence_seed: u64,
}

/// The assembled campaign.
#[derive(Debug, Clone)]
pub struct Campaign {
    pub scenario: LoadedScenario,
    pub controllers: Vec<ResolvedController>,
    pub trials: Vec<TrialSpec>,
    /// Where the lattice runs (`flow.model = "lbm"` only).
    pub placement: Option<Placement>,
    /// What [`Self::placement`] is, in words ("cpu (f32)", the GPU adapter).
    pub backend: Option<String>,
}

fn sim_key(name: &str) -> String {
    let known = [
        "body.",
        "pneumatics.",
        "sensor.",
        "rigid.",
        "flow.",
        "protocol.",
    ];
    if known.iter().any(|k| name.starts_with(k)) {
        name.to_owned()
    } else if name.starts_with("regulator") || name.starts_with("valves") {
        format!("pneumatics.{name}")
    } else {
        format!("body.{name}")
    }
}

impl Campaign {
    /// Resolves the scenario and lays out the trials in the protocol's order.
    pub fn new(scenario: LoadedScenario) -> Result<Self, ScenarioError> {
        Self::with_backend(scenario, None)
    }

    /// As [`Self::new`], with the lattice's backend `backend` (`--backend`) instead of the
    /// scenario's `flow.lbm.backend`.
    pub fn with_backend(
        scenario: LoadedScenario,
        backend: Option<BackendChoice>,
    ) -> Result<Self, ScenarioError> {
        let controllers = scenario.resolve_controllers()?;
        let s = &scenario.scenario;
        for (i, v) in s.flow.speeds_cm_s.iter().enumerate() {
            if !(v.is_finite() && *v >= 0.0 && *v <= plant_limits::MAX_SPEED_CM_S) {
                return Err(scenario.error_at(
                    &format!("flow.speeds_cm_s[{i}]"),
                    format!(
                        "{v} cm/s is outside the tank's range [0, {}] cm/s",
                        plant_limits::MAX_SPEED_CM_S
                    ),
                ));
            }
        }
        if s.flow.speeds_cm_s.is_empty() {
            return Err(scenario.error_at("flow.speeds_cm_s", "give at least one flow speed"));
        }
        let p = &s.protocol;
        if p.trials_per_condition == 0 {
            return Err(scenario.error_at("protocol.trials_per_condition", "must be at least 1"));
        }
        if !(p.closed_loop_s.is_finite() && p.closed_loop_s > 0.0) {
            return Err(scenario.error_at(
                "protocol.closed_loop_s",
                format!("{} s: must be > 0", p.closed_loop_s),
            ));
        }
        let [t1, t2] = p.rmse_window_s;
        if !(t1.is_finite() && t2.is_finite() && 0.0 <= t1 && t1 < t2 && t2 <= p.closed_loop_s) {
            return Err(scenario.error_at(
                "protocol.rmse_window_s",
                format!(
                    "[{t1}, {t2}] s must satisfy 0 <= t1 < t2 <= protocol.closed_loop_s = {}",
                    p.closed_loop_s
                ),
            ));
        }
        p.warmup.validate().map_err(|e| sim_error(&scenario, e))?;
        if s.flow.model == FlowModelKind::Lbm && s.flow.lbm.obstacle.is_some() {
            return Err(scenario.error_at(
                "flow.lbm.obstacle",
                "trials put the fish in the lattice: remove the fixed obstacle (with an obstacle \
                 `flowtank run` runs the channel-flow study instead)",
            ));
        }
        // Check the plant and flow parameters once, before any trial runs.
        let plant_params = plant_params(&scenario, 0, 0);
        if s.flow.model == FlowModelKind::Rom {
            ReducedOrderFlow::new(rom_params(&scenario), s.flow.water, 0.0, 0)
                .map_err(|e| flow_error(&scenario, e))?;
        }
        let (placement, backend) = if s.flow.model == FlowModelKind::Lbm {
            let choice = backend.unwrap_or(s.flow.lbm.backend);
            let selected = flowtank_fsi::lbm::gpu::select_backend(choice).map_err(|e| {
                scenario.error_at(
                    "flow.lbm.backend",
                    format!("backend `{}` was asked for: {e}", choice.name()),
                )
            })?;
            let placement = selected
                .placement(s.flow.lbm.precision)
                .map_err(|e| scenario.error_at("flow.lbm.precision", e.to_string()))?;
            // every speed's tank once, so a bad lattice or body setting stops the campaign
            // before any trial runs
            for &v in &s.flow.speeds_cm_s {
                LbmTank::new(
                    &placement,
                    &s.flow.lbm,
                    s.flow.immersed,
                    v / 100.0,
                    s.flow.water,
                    s.body.time_step_s,
                )
                .map_err(|e| flow_error(&scenario, e))?;
            }
            (Some(placement), Some(selected.describe()))
        } else {
            (None, None)
        };
        let total = s.flow.speeds_cm_s.len() * p.trials_per_condition * controllers.len();
        if total > MAX_TRIALS {
            return Err(scenario.error_at(
                "protocol.trials_per_condition",
                format!("{total} trials in all; a campaign may have at most {MAX_TRIALS}"),
            ));
        }
        for (key, rate) in [
            ("outputs.signal_rate_hz", s.outputs.signal_rate_hz),
            ("outputs.scene_rate_hz", s.outputs.scene_rate_hz),
        ] {
            if !(rate.is_finite() && rate > 0.0) {
                return Err(
                    scenario.error_at(key, format!("{rate} Hz: a recording rate must be > 0"))
                );
            }
        }
        // The flow-field frames of a trial whose flow model resolves the field (0: none).
        let snapshot_rate_hz = s.outputs.snapshot_rate_hz;
        if !(snapshot_rate_hz.is_finite() && snapshot_rate_hz >= 0.0) {
            return Err(scenario.error_at(
                "outputs.snapshot_rate_hz",
                format!("{snapshot_rate_hz} Hz: the snapshot rate must be >= 0 (0: no snapshots)"),
            ));
        }
        // Build every block once now, so that a setting every trial would fail on is refused
        // before anything runs, with its key.
        let plant = FishPlant::new(&plant_params).map_err(|e| sim_error(&scenario, e))?;
        for (i, c) in controllers.iter().enumerate() {
            let entry = format!("controllers[{i}]");
            let tracking = build_tracking(&c.gains, c.reference, c.settings).map_err(|e| {
                scenario.error_at(
                    &crate::scenario::controller::key_of(&e, &entry),
                    e.to_string(),
                )
            })?;
            EnvelopeController::new(tracking, c.rhythm)
                .map_err(|e| scenario.error_at("control.rate_hz", e.to_string()))?;
            PlantSchedule::new(c.settings.dt_s, &plant)
                .map_err(|e| scenario.error_at("body.time_step_s", e.to_string()))?;
        }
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
                    turbulence_seed: seed(seeds::TURBULENCE),
                });
            }
        }
        Ok(Self {
            scenario,
            controllers,
            trials,
            placement,
            backend,
        })
    }

    /// Assembles the blocks of one trial.
    pub fn build_trial(&self, spec: &TrialSpec) -> Result<Trial, TrialError> {
        let s = &self.scenario.scenario;
        let resolved = &self.controllers[spec.controller];
        let tracking = build_tracking(&resolved.gains, resolved.reference, resolved.settings)
            .map_err(|e| TrialError::Setup(e.to_string()))?;
        let rhythm = ValveRhythm {
            start_time_s: spec.start_phase_s,
            ..resolved.rhythm
        };
        let controller = EnvelopeController::new(tracking, rhythm)
            .map_err(|e| TrialError::Setup(e.to_string()))?;
        let plant = FishPlant::new(&plant_params(
            &self.scenario,
            spec.sensor_seed,
            spec.sensor_seed ^ 0x5eed,
        ))
        .map_err(|e| TrialError::Setup(e.to_string()))?;
        let speed_m_s = spec.flow_speed_cm_s / 100.0;
        let flow: Box<dyn FlowModel + Send> = match s.flow.model {
            FlowModelKind::Rom => Box::new(
                ReducedOrderFlow::new(
                    rom_params(&self.scenario),
                    s.flow.water,
                    speed_m_s,
                    spec.turbulence_seed,
                )
                .map_err(|e| TrialError::Setup(e.to_string()))?,
            ),
            FlowModelKind::Lbm => {
                let placement = self.placement.as_ref().ok_or_else(|| {
                    TrialError::Setup("the lattice's backend was not chosen".into())
                })?;
                Box::new(
                    LbmTank::new(
                        placement,
                        &s.flow.lbm,
                        s.flow.immersed,
                        speed_m_s,
                        s.flow.water,
                        s.body.time_step_s,
                    )
                    .map_err(|e| TrialError::Setup(e.to_string()))?,
                )
            }
            FlowModelKind::None => Box::new(NoFlow),
        };
        Ok(Trial {
            controller,
            plant,
            flow,
            warmup: s.protocol.warmup,
            closed_loop_s: s.protocol.closed_loop_s,
        })
    }

    /// Runs one trial and analyses it.
    pub fn run_trial(&self, spec: &TrialSpec, observer: &mut dyn Observer) -> TrialResult {
        let outcome = self.build_trial(spec).and_then(|mut t| t.run(observer));
        TrialResult::from_outcome(
            spec.clone(),
            outcome,
            self.scenario.scenario.protocol.rmse_window_s,
        )
    }
}

/// Limits the scenario checks before running.
pub mod plant_limits {
    /// The tank's pump range ends at 1.5 m/s [cm/s].
    pub const MAX_SPEED_CM_S: f64 = 150.0;
}

fn rom_params(scenario: &LoadedScenario) -> RomParams {
    RomParams {
        // The body carries the strip added mass (see FishBodyParams::hydrodynamic_added_mass).
        added_mass_in_body: scenario.scenario.flow.rom.reactive,
        ..scenario.scenario.flow.rom.clone()
    }
}

fn plant_params(scenario: &LoadedScenario, sensor_seed: u64, ft_seed: u64) -> FishPlantParams {
    let s = &scenario.scenario;
    let mut body = s.body.clone();
    // The body carries the strip added mass for the ROM's implicit reactive force, or as the
    // lattice coupling's stabilisation (`flow.immersed.added_mass_stabilisation`).
    body.hydrodynamic_added_mass = match s.flow.model {
        FlowModelKind::Rom => s.flow.rom.reactive,
        FlowModelKind::Lbm => s.flow.immersed.added_mass_stabilisation,
        FlowModelKind::None => false,
    };
    if s.flow.model == FlowModelKind::Lbm {
        body.hydrodynamic_added_mass_factor = s.flow.immersed.added_mass_factor;
    }
    body.water_density_kg_m3 = s.flow.water.density_kg_m3;
    let mut bend = s.sensor.bend;
    bend.seed = sensor_seed;
    let mut ft = s.sensor.force_torque;
    ft.seed = ft_seed;
    FishPlantParams {
        body,
        pneumatics: s.pneumatics,
        bend_sensor: bend,
        force_torque_sensor: ft,
        mount: s.rigid,
    }
}

fn sim_error(scenario: &LoadedScenario, e: SimError) -> ScenarioError {
    match &e {
        SimError::InvalidParameter { name, .. } => scenario.error_at(&sim_key(name), e.to_string()),
        SimError::Diverged { .. } => scenario.error_at("body", e.to_string()),
    }
}

fn flow_error(scenario: &LoadedScenario, e: flowtank_fsi::FlowError) -> ScenarioError {
    match &e {
        flowtank_fsi::FlowError::InvalidParameter { name, .. } => {
            scenario.error_at(name, e.to_string())
        }
        _ => scenario.error_at("flow", e.to_string()),
    }
}
