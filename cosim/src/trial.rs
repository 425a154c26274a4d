//! One trial: the blocks, the open-loop warm-up, the closed loop, and what the trial returns.
//! The step order of a tick is written at the top of the crate.

use flowtank_controller::block::EnvelopeController;
use flowtank_fsi::FlowModel;
use flowtank_fsi::profile::{self, Part};
use flowtank_sim::plant::FishPlant;

use crate::error::TrialError;
use crate::observer::{Observer, Stage, Tick};
use crate::schedule::PlantSchedule;
use crate::warmup::{LoopClosing, WarmupMonitor, WarmupParams};

/// Node speed beyond which the body is considered to have blown up [m/s] (the tail moves at
/// well under 1 m/s; 50 m/s is not a physical state of the fish).
pub const BLOW_UP_SPEED_M_S: f64 = 50.0;

/// Closed-loop signals at the controller rate: what the analysis needs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClosedLoopRecord {
    /// Trial time (0 at the start of the closed loop) [s].
    pub time_s: Vec<f64>,
    /// The bend sensor's held angle [rad].
    pub bending_angle_rad: Vec<f64>,
    pub envelope_rad: Vec<f64>,
    pub reference_rad: Vec<f64>,
    /// e = q - q* [rad].
    pub error_rad: Vec<f64>,
    pub command: Vec<f64>,
    /// Lateral position `y` of the rod's tail node (its free end) [m]: the rod's frame has the
    /// mount frame's axes with its origin at the clamp, so this is the mount-frame `y` less the
    /// clamp's (the carriage's sway, when enabled, is not in it).
    pub tail_lateral_m: Vec<f64>,
    /// The body's torsion angle from the head clamp to the tail [rad]: the integral of the
    /// rod's twist curvature along its length, positive for a right-handed turn about the
    /// body's axis (downstream). The paper names body torsion as a confound of the mast's
    /// pitch torque; this separates the two (issue 20).
    pub body_twist_rad: Vec<f64>,
    /// The F/T sensor's held reading rotated from the sensor frame into the mount frame
    /// (`x` downstream, `y` lateral, `z` up): the force the fish and cuff exert on the mast [N]
    /// and its torque about the sensor origin [N m].
    pub mast_force_mount_n: Vec<[f64; 3]>,
    pub mast_torque_mount_n_m: Vec<[f64; 3]>,
    /// Whether that reading had any of its six axes clipped to the sensor's range.
    pub force_torque_saturated: Vec<bool>,
}

/// Result of a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialOutcome {
    /// Length of the open-loop warm-up [s].
    pub warmup_s: f64,
    /// Whether the warm-up ended on the steadiness criterion (false: on its time cap).
    pub warmup_steady: bool,
    pub record: ClosedLoopRecord,
    /// False when an observer cancelled the trial before its end.
    pub completed: bool,
}

/// The blocks of one trial.
pub struct Trial {
    pub controller: EnvelopeController,
    pub plant: FishPlant,
    pub flow: Box<dyn FlowModel + Send>,
    pub warmup: WarmupParams,
    /// Length of the closed-loop stage [s] (30 s in the paper).
    pub closed_loop_s: f64,
    /// Open-loop replay: when set, the closed-loop stage takes its command from this series
    /// (one value per control tick from the loop's closing, the last one held) instead of the
    /// tracking law (`EnvelopeController::step_replay`).
    pub command_replay: Option<Vec<f64>>,
}

impl Trial {
    /// Runs the trial to its end (or cancellation, or failure).
    pub fn run(&mut self, observer: &mut dyn Observer) -> Result<TrialOutcome, TrialError> {
        let dt_c = self.controller.tracking().dt_s();
        let mut schedule = PlantSchedule::new(dt_c, &self.plant)?;
        if !(self.closed_loop_s.is_finite() && self.closed_loop_s > 0.0) {
            return Err(TrialError::Setup(format!(
                "protocol.closed_loop_s = {} must be > 0 s",
                self.closed_loop_s
            )));
        }
        self.warmup
            .validate()
            .map_err(|e| TrialError::Setup(e.to_string()))?;
        self.flow.reset();
        let mut monitor = WarmupMonitor::new(self.warmup, self.controller.rhythm().period_s());
        let mut estimator_restart_s = monitor.estimator_restart_s();
        let mut stage = Stage::WarmUp;
        let mut closed_loop_start = f64::INFINITY;
        let mut record = ClosedLoopRecord::default();
        let mut outcome_warmup = (0.0, false);
        let mut k: u64 = 0;
        loop {
            let time_s = k as f64 * dt_c;
            let sensor = self.plant.outputs().bend_sample;
            if stage == Stage::WarmUp
                && let Some(t) = estimator_restart_s
                && time_s + 0.5 * dt_c >= t
            {
                self.controller.reset_envelope();
                estimator_restart_s = None;
            }
            let controller_span = profile::span(Part::Controller);
            let out = match stage {
                Stage::WarmUp => {
                    self.controller
                        .step_open_loop(time_s, sensor, self.warmup.command)
                }
                Stage::ClosedLoop => match self.command_replay.as_deref() {
                    Some(series) if !series.is_empty() => {
                        let i = (record.time_s.len()).min(series.len() - 1);
                        self.controller.step_replay(
                            time_s,
                            time_s - closed_loop_start,
                            sensor,
                            series[i],
                        )
                    }
                    _ => {
                        self.controller
                            .step_closed_loop(time_s, time_s - closed_loop_start, sensor)
                    }
                },
            };
            drop(controller_span);
            schedule
                .advance_tick(&mut self.plant, self.flow.as_mut(), out.drive, out.valves)
                .map_err(|(time_s, cause)| TrialError::Diverged {
                    time_s,
                    stage: stage.name(),
                    cause,
                })?;
            check_blow_up(&self.plant, time_s + dt_c, stage.name())?;
            let observers_span = profile::span(Part::Observers);
            let plant_out = self.plant.outputs();
            let trial_time_s = time_s - closed_loop_start;
            observer.tick(&Tick {
                stage,
                time_s,
                trial_time_s,
                sensor,
                controller: &out,
                plant: &plant_out,
                midline_m: &self.plant.body().rod().state().positions_m,
            });
            hand_flow_field(self.flow.as_mut(), observer, time_s, dt_c, stage.name())?;
            drop(observers_span);
            match stage {
                Stage::WarmUp => {
                    if monitor.update(time_s, out.envelope_rad) {
                        stage = Stage::ClosedLoop;
                        closed_loop_start = time_s + dt_c;
                        outcome_warmup = (closed_loop_start, monitor.steady());
                        if self.warmup.closing == LoopClosing::Bumpless {
                            // the first closed-loop command equals the warm-up command
                            let reference = self.controller.tracking().reference().value_rad(0.0);
                            let warm = self.warmup.command;
                            self.controller
                                .tracking_mut()
                                .preload_for_command(warm, out.envelope_rad - reference);
                        }
                    }
                }
                Stage::ClosedLoop => {
                    // The closed loop covers [0, closed_loop_s): one sample per tick.
                    if trial_time_s + 0.5 * dt_c >= self.closed_loop_s {
                        return Ok(TrialOutcome {
                            warmup_s: outcome_warmup.0,
                            warmup_steady: outcome_warmup.1,
                            record,
                            completed: true,
                        });
                    }
                    record.time_s.push(trial_time_s);
                    record.bending_angle_rad.push(sensor.angle_rad);
                    record.envelope_rad.push(out.envelope_rad);
                    record
                        .reference_rad
                        .push(out.tracking.signals.reference_rad);
                    record.error_rad.push(out.tracking.signals.error_rad);
                    record.command.push(out.command);
                    record
                        .tail_lateral_m
                        .push(self.plant.body().rod().tip_position_m()[1]);
                    let rod = self.plant.body().rod();
                    record.body_twist_rad.push(
                        rod.integrated_curvature(0.0, rod.length_m())
                            .map_or(f64::NAN, |k| k[2]),
                    );
                    let mast = self.plant.held_wrench_in_mount_frame();
                    record.mast_force_mount_n.push(mast.force_n);
                    record.mast_torque_mount_n_m.push(mast.torque_n_m);
                    record
                        .force_torque_saturated
                        .push(plant_out.wrench.saturated);
                }
            }
            if observer.cancelled() {
                return Ok(TrialOutcome {
                    warmup_s: outcome_warmup.0,
                    warmup_steady: outcome_warmup.1,
                    record,
                    completed: false,
                });
            }
            k += 1;
        }
    }
}

/// The body has blown up when a node moves at [`BLOW_UP_SPEED_M_S`] or faster (or at NaN): the
/// solver's failure at `time_s`, not a state to step on from (a trial's and a continuation's).
pub(crate) fn check_blow_up(
    plant: &FishPlant,
    time_s: f64,
    stage: &'static str,
) -> Result<(), TrialError> {
    let state = plant.body().rod().state();
    for (i, v) in state.velocities_m_s.iter().enumerate() {
        let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if speed.is_nan() || speed >= BLOW_UP_SPEED_M_S {
            return Err(TrialError::Diverged {
                time_s,
                stage,
                cause: format!("node {i} moves at {speed:.3e} m/s: the body solution blew up"),
            });
        }
    }
    Ok(())
}

/// Hands the flow model's resolved field after the tick that started at `time_s` to the
/// observer when it asks for one (step 5 of the crate's tick order); a field that cannot be
/// read ends the run.
pub(crate) fn hand_flow_field(
    flow: &mut dyn FlowModel,
    observer: &mut dyn Observer,
    time_s: f64,
    dt_s: f64,
    stage: &'static str,
) -> Result<(), TrialError> {
    if observer.wants_flow_field(time_s) {
        match flow.flow_field() {
            Ok(Some(snapshot)) => observer.flow_field(time_s, &snapshot),
            Ok(None) => {}
            Err(e) => {
                return Err(TrialError::Diverged {
                    time_s: time_s + dt_s,
                    stage,
                    cause: format!("the {} flow field could not be read: {e}", flow.name()),
                });
            }
        }
    }
    Ok(())
}
