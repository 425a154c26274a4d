//! What the loop shows the outside each tick: recording, progress and cancellation hooks.

use flowtank_controller::block::{ControllerOutput, SensorSample};
use flowtank_seam::{FieldFrame, Vec3};
use flowtank_sim::plant::PlantOutputs;

/// What an observer sees each controller tick.
#[derive(Debug, Clone, Copy)]
pub struct Tick<'a> {
    pub stage: Stage,
    /// Simulation time at the start of the tick [s].
    pub time_s: f64,
    /// Time on the reference clock (closed loop only; negative during warm-up) [s].
    pub trial_time_s: f64,
    /// The sample the controller read.
    pub sensor: SensorSample,
    /// What the controller emitted.
    pub controller: &'a ControllerOutput,
    /// The plant after the tick's body steps.
    pub plant: &'a PlantOutputs,
    /// The rod's node positions after the tick [m].
    pub midline_m: &'a [Vec3],
}

/// Recording, progress and cancellation hooks. All methods have defaults.
pub trait Observer {
    /// Called once per controller tick.
    fn tick(&mut self, _tick: &Tick<'_>) {}
    /// Polled once per tick, after [`Observer::tick`] with the same `time_s` (the tick's start,
    /// as [`Tick::time_s`]): true asks for the flow model's resolved field after this tick.
    /// The default never asks. Asking costs nothing with a model that has no field; with one
    /// it may cost a device read-back, so ask at the rate you record.
    fn wants_flow_field(&self, _time_s: f64) -> bool {
        false
    }
    /// The resolved flow field after the tick that started at `time_s`, when
    /// [`Observer::wants_flow_field`] asked for it and the model has one
    /// (`field.time_s` is the flow model's own clock).
    fn flow_field(&mut self, _time_s: f64, _field: &FieldFrame) {}
    /// Polled once per tick; true stops the trial cleanly (the outcome says it is incomplete).
    fn cancelled(&self) -> bool {
        false
    }
}

/// An observer that does nothing.
pub struct NoObserver;

impl Observer for NoObserver {}

/// Which stage a tick belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    WarmUp,
    ClosedLoop,
}

impl Stage {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Stage::WarmUp => "open-loop warm-up",
            Stage::ClosedLoop => "closed loop",
        }
    }
}
