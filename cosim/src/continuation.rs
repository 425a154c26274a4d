//! A continuation in the flow speed U: the whole system stepped once through a list of speeds,
//! each speed started from the state the previous one left (body, pneumatics, controller,
//! flow history), so that a response with several branches shows which one it is on and,
//! swept up and then down, any hysteresis. A campaign's trials each start from rest and cannot.
//!
//! Step order (each tick as the crate documents it; one [`PlantSchedule`] for the whole run):
//! 1. checks: the speeds, settle and dwell times, the warm-up; the flow is reset and set to
//!    the first speed;
//! 2. closed loop only: the open-loop warm-up at the first speed and `warmup.command` until
//!    the envelope is steady (as a trial's, [`crate::warmup`]), then the loop closes as the
//!    warm-up's `closing` says; the reference's clock starts there. The open loop needs no
//!    warm-up: the first speed's settle is one;
//! 3. for each speed in order: the flow's speed is changed between two ticks
//!    ([`FlowModel::set_free_stream_m_s`], nothing else is touched), then `settle_s` of ticks
//!    unrecorded (the transient to the new speed's state), then `dwell_s` of ticks recorded;
//! 4. after each tick, the blow-up check and the observer (tick, flow field where asked,
//!    then cancellation); a cancelled or diverged run returns the speeds it finished (the
//!    failure beside them), the one under way is dropped.
//!
//! The runner neither analyses, prints nor writes: it returns one [`SpeedRecord`] per speed.

use flowtank_controller::block::{ControllerOutput, EnvelopeController};
use flowtank_fsi::FlowModel;
use flowtank_sim::plant::FishPlant;

use crate::error::TrialError;
use crate::observer::{Observer, Stage, Tick};
use crate::schedule::PlantSchedule;
use crate::trial::{check_blow_up, hand_flow_field};
use crate::warmup::{LoopClosing, WarmupMonitor, WarmupParams};

/// Most speed steps one continuation may take (a guard on the plan's size, not a physical
/// limit).
pub const MAX_SPEED_STEPS: usize = 10_000;

/// What drives the chambers during the continuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// A fixed regulator command: the plant's own response to U, free of the feedback's
    /// answer (the envelope estimator still runs and is recorded).
    OpenLoop { command: f64 },
    /// The tracking law on its reference, after an open-loop warm-up at the first speed.
    ClosedLoop,
}

impl Drive {
    fn stage(self) -> Stage {
        match self {
            Drive::OpenLoop { .. } => Stage::WarmUp,
            Drive::ClosedLoop => Stage::ClosedLoop,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Drive::OpenLoop { .. } => "open-loop continuation",
            Drive::ClosedLoop => "closed-loop continuation",
        }
    }
}

/// The speeds and times of a continuation.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationPlan {
    /// The free-stream speeds in the order visited [m/s] (an up sweep then a down sweep is
    /// one list).
    pub speeds_m_s: Vec<f64>,
    /// Unrecorded time after each speed change [s].
    pub settle_s: f64,
    /// Recorded time after the settle [s].
    pub dwell_s: f64,
    pub drive: Drive,
}

impl ContinuationPlan {
    /// Checks the plan; the messages name the plan's fields.
    ///
    /// # Errors
    /// [`TrialError::Setup`]: no speed, too many, a negative or non-finite speed or time, a
    /// dwell shorter than one control tick, a non-finite open-loop command.
    pub fn validate(&self, control_dt_s: f64) -> Result<(), TrialError> {
        let setup = |m: String| Err(TrialError::Setup(m));
        if self.speeds_m_s.is_empty() || self.speeds_m_s.len() > MAX_SPEED_STEPS {
            return setup(format!(
                "the continuation has {} speeds: it needs 1 to {MAX_SPEED_STEPS}",
                self.speeds_m_s.len()
            ));
        }
        if let Some((i, u)) = self
            .speeds_m_s
            .iter()
            .enumerate()
            .find(|(_, u)| !(u.is_finite() && **u >= 0.0))
        {
            return setup(format!("continuation speed {i} = {u} m/s must be >= 0"));
        }
        if !(self.settle_s.is_finite() && self.settle_s >= 0.0) {
            return setup(format!("settle_s = {} must be >= 0 s", self.settle_s));
        }
        if !(self.dwell_s.is_finite() && self.dwell_s >= control_dt_s) {
            return setup(format!(
                "dwell_s = {} must be at least one control tick ({control_dt_s} s)",
                self.dwell_s
            ));
        }
        if let Drive::OpenLoop { command } = self.drive
            && !command.is_finite()
        {
            return setup(format!("the open-loop command {command} must be finite"));
        }
        Ok(())
    }
}

/// The recorded dwell of one speed, one sample per control tick.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SpeedRecord {
    /// Position in the plan's speed list.
    pub step: usize,
    pub flow_speed_m_s: f64,
    /// Simulation time at the tick's start (0 at the run's start) [s]; every signal is the
    /// one at that time.
    pub time_s: Vec<f64>,
    /// The bend sensor's held angle (what the controller reads) [rad].
    pub bending_angle_rad: Vec<f64>,
    /// The true bending angle over the sensor's span (no offset, noise nor hold) [rad].
    pub true_bending_angle_rad: Vec<f64>,
    pub envelope_rad: Vec<f64>,
    /// The reference q* (closed loop; empty in open loop, which has none) [rad].
    pub reference_rad: Vec<f64>,
    pub command: Vec<f64>,
    /// Lateral position `y` of the rod's tail node in the rod's frame [m].
    pub tail_lateral_m: Vec<f64>,
}

/// What a continuation returns.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationOutcome {
    /// Length of the closed loop's warm-up [s] (0 in open loop).
    pub warmup_s: f64,
    /// Whether that warm-up ended on its steadiness criterion (true in open loop).
    pub warmup_steady: bool,
    /// The speeds finished, in the plan's order.
    pub steps: Vec<SpeedRecord>,
    /// False when an observer cancelled the run or the solver failed.
    pub completed: bool,
    /// The solver's failure ([`TrialError::Diverged`]) during the speed after the last one
    /// finished: a long continuation keeps what it had.
    pub failure: Option<TrialError>,
}

/// The blocks of a continuation (those of a [`crate::Trial`]).
pub struct Continuation {
    pub controller: EnvelopeController,
    pub plant: FishPlant,
    pub flow: Box<dyn FlowModel + Send>,
    /// The closed loop's warm-up (its command is also the open loop's usual one).
    pub warmup: WarmupParams,
}

/// Ticks in `duration_s` at `dt_s` (nearest whole tick).
fn ticks(duration_s: f64, dt_s: f64) -> u64 {
    (duration_s / dt_s).round() as u64
}

/// Where the loop is: the tick counter and the reference clock's start (0 in open loop).
struct Clock {
    dt_s: f64,
    k: u64,
    closed_loop_start_s: f64,
}

impl Continuation {
    /// Runs the plan to its end (or cancellation, or failure).
    ///
    /// # Errors
    /// A plan or block that does not fit ([`TrialError::Setup`], a flow model that cannot
    /// change its speed included). A solver that fails ends the run with the speeds finished
    /// and the failure in [`ContinuationOutcome::failure`] (with the speed in its cause).
    pub fn run(
        &mut self,
        plan: &ContinuationPlan,
        observer: &mut dyn Observer,
    ) -> Result<ContinuationOutcome, TrialError> {
        let dt_s = self.controller.tracking().dt_s();
        let mut schedule = PlantSchedule::new(dt_s, &self.plant)?;
        plan.validate(dt_s)?;
        self.warmup
            .validate()
            .map_err(|e| TrialError::Setup(e.to_string()))?;
        self.flow.reset();
        self.set_speed(plan.speeds_m_s[0])?;
        let mut clock = Clock {
            dt_s,
            k: 0,
            // as a trial's: the reference clock reads negative (-inf) until the loop closes
            closed_loop_start_s: match plan.drive {
                Drive::OpenLoop { .. } => 0.0,
                Drive::ClosedLoop => f64::INFINITY,
            },
        };
        let mut outcome = ContinuationOutcome {
            warmup_s: 0.0,
            warmup_steady: true,
            steps: Vec::new(),
            completed: false,
            failure: None,
        };
        match self.sweep(plan, &mut schedule, &mut clock, &mut outcome, observer) {
            Ok(completed) => outcome.completed = completed,
            Err(e @ TrialError::Diverged { .. }) => outcome.failure = Some(e),
            Err(e) => return Err(e),
        }
        Ok(outcome)
    }

    /// Steps 2 and 3 of the module's order; true when every speed was finished.
    fn sweep(
        &mut self,
        plan: &ContinuationPlan,
        schedule: &mut PlantSchedule,
        clock: &mut Clock,
        outcome: &mut ContinuationOutcome,
        observer: &mut dyn Observer,
    ) -> Result<bool, TrialError> {
        if plan.drive == Drive::ClosedLoop {
            let (steady, cancelled) = self.warm_up(schedule, clock, observer)?;
            if clock.closed_loop_start_s.is_finite() {
                outcome.warmup_s = clock.closed_loop_start_s;
            }
            outcome.warmup_steady = steady;
            if cancelled {
                return Ok(false);
            }
        }
        let (settle, dwell) = (
            ticks(plan.settle_s, clock.dt_s),
            ticks(plan.dwell_s, clock.dt_s),
        );
        for (step, &u) in plan.speeds_m_s.iter().enumerate() {
            if step > 0 {
                self.set_speed(u)?;
            }
            let mut record = SpeedRecord {
                step,
                flow_speed_m_s: u,
                ..SpeedRecord::default()
            };
            for n in 0..settle + dwell {
                let keep = (n >= settle).then_some(&mut record);
                if self.tick(schedule, clock, plan.drive, u, keep, observer)? {
                    return Ok(false);
                }
            }
            outcome.steps.push(record);
        }
        Ok(true)
    }

    fn set_speed(&mut self, u_m_s: f64) -> Result<(), TrialError> {
        self.flow.set_free_stream_m_s(u_m_s).map_err(|e| {
            TrialError::Setup(format!(
                "the continuation cannot set U = {:.4} m/s: {e}",
                u_m_s
            ))
        })
    }

    /// The closed loop's warm-up; returns (steady, cancelled).
    fn warm_up(
        &mut self,
        schedule: &mut PlantSchedule,
        clock: &mut Clock,
        observer: &mut dyn Observer,
    ) -> Result<(bool, bool), TrialError> {
        let mut monitor = WarmupMonitor::new(self.warmup, self.controller.rhythm().period_s());
        let mut estimator_restart_s = monitor.estimator_restart_s();
        loop {
            let time_s = clock.k as f64 * clock.dt_s;
            if let Some(t) = estimator_restart_s
                && time_s + 0.5 * clock.dt_s >= t
            {
                self.controller.reset_envelope();
                estimator_restart_s = None;
            }
            let sensor = self.plant.outputs().bend_sample;
            let out = self
                .controller
                .step_open_loop(time_s, sensor, self.warmup.command);
            let u = self.flow.free_stream_m_s();
            let stage = (Stage::WarmUp, "open-loop warm-up");
            let cancelled = self.advance(schedule, clock, &out, stage, u, observer)?;
            if monitor.update(time_s, out.envelope_rad) {
                clock.closed_loop_start_s = time_s + clock.dt_s;
                if self.warmup.closing == LoopClosing::Bumpless {
                    let reference = self.controller.tracking().reference().value_rad(0.0);
                    self.controller
                        .tracking_mut()
                        .preload_for_command(self.warmup.command, out.envelope_rad - reference);
                }
                return Ok((monitor.steady(), cancelled));
            }
            if cancelled {
                return Ok((monitor.steady(), true));
            }
        }
    }

    /// One tick at speed `u_m_s`, recorded into `record` when given; true when cancelled.
    fn tick(
        &mut self,
        schedule: &mut PlantSchedule,
        clock: &mut Clock,
        drive: Drive,
        u_m_s: f64,
        record: Option<&mut SpeedRecord>,
        observer: &mut dyn Observer,
    ) -> Result<bool, TrialError> {
        let time_s = clock.k as f64 * clock.dt_s;
        let sensor = self.plant.outputs().bend_sample;
        let out = match drive {
            Drive::OpenLoop { command } => self.controller.step_open_loop(time_s, sensor, command),
            Drive::ClosedLoop => {
                self.controller
                    .step_closed_loop(time_s, time_s - clock.closed_loop_start_s, sensor)
            }
        };
        if let Some(r) = record {
            r.time_s.push(time_s);
            r.bending_angle_rad.push(sensor.angle_rad);
            r.true_bending_angle_rad
                .push(self.plant.outputs().true_bending_angle_rad);
            r.envelope_rad.push(out.envelope_rad);
            if drive == Drive::ClosedLoop {
                r.reference_rad.push(out.tracking.signals.reference_rad);
            }
            r.command.push(out.command);
            r.tail_lateral_m
                .push(self.plant.body().rod().tip_position_m()[1]);
        }
        let stage = (drive.stage(), drive.name());
        self.advance(schedule, clock, &out, stage, u_m_s, observer)
    }

    /// Steps the plant through the tick under `out`, checks it, shows the observer; true when
    /// the observer cancelled. `stage` is the observer's stage and the stage's name in errors.
    fn advance(
        &mut self,
        schedule: &mut PlantSchedule,
        clock: &mut Clock,
        out: &ControllerOutput,
        (stage, name): (Stage, &'static str),
        u_m_s: f64,
        observer: &mut dyn Observer,
    ) -> Result<bool, TrialError> {
        let time_s = clock.k as f64 * clock.dt_s;
        let at_speed = |e: TrialError| match e {
            TrialError::Diverged {
                time_s,
                stage,
                cause,
            } => TrialError::Diverged {
                time_s,
                stage,
                cause: format!("at U = {:.2} cm/s: {cause}", 100.0 * u_m_s),
            },
            other => other,
        };
        let sensor = self.plant.outputs().bend_sample;
        schedule
            .advance_tick(&mut self.plant, self.flow.as_mut(), out.drive, out.valves)
            .map_err(|(time_s, cause)| {
                at_speed(TrialError::Diverged {
                    time_s,
                    stage: name,
                    cause,
                })
            })?;
        check_blow_up(&self.plant, time_s + clock.dt_s, name).map_err(at_speed)?;
        let plant_out = self.plant.outputs();
        observer.tick(&Tick {
            stage,
            time_s,
            trial_time_s: time_s - clock.closed_loop_start_s,
            sensor,
            controller: out,
            plant: &plant_out,
            midline_m: &self.plant.body().rod().state().positions_m,
        });
        hand_flow_field(self.flow.as_mut(), observer, time_s, clock.dt_s, name)
            .map_err(at_speed)?;
        clock.k += 1;
        Ok(observer.cancelled())
    }
}
