//! The controller as one block of the co-simulation: sensor sample in, regulator command and
//! valve pattern out, stepped at its own fixed rate (1 kHz in the paper).
//!
//! Per tick, in this order: (1) push the sensor's current sample into the envelope estimator
//! (ignored if not new), (2) read the envelope, (3) step the tracking law, (4) coerce the
//! command into the drive range of the output stage (what reaches the regulator), (5) read
//! the valve rhythm at the tick time. Before closed loop starts (warm-up) the block runs steps
//! 1, 2, 4 and 5 with an open-loop command.
//!
//! The drive range models the lab's target, which coerces the controller's output into
//! [0.71, 2.0] before its analogue output while it logs, and integrates, the raw value
//! (docs/signal-chain.md §3); by default the range is unbounded and the drive is the command.

use crate::envelope::{Envelope, EnvelopeKind};
use crate::error::ControllerError;
use crate::tracking::{TrackingController, TrackingOutput};
use crate::valves::{ValvePattern, ValveRhythm};

/// A bend-sensor reading as the loop sees it: the held value and when it was sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSample {
    /// Time the sensor took this sample [s].
    pub sample_time_s: f64,
    /// Signed bending angle [rad].
    pub angle_rad: f64,
}

/// What the controller block emits each tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerOutput {
    /// Reconstructed envelope q [rad].
    pub envelope_rad: f64,
    /// The tracking law's signals (zero during open loop).
    pub tracking: TrackingOutput,
    /// The controller's command, as logged [command units].
    pub command: f64,
    /// What reaches the regulator: the command coerced into the drive range.
    pub drive: f64,
    /// Valve states.
    pub valves: ValvePattern,
    /// Whether the tracking law produced the command.
    pub closed_loop: bool,
}

/// Envelope estimator + tracking law + output stage + valve rhythm.
#[derive(Debug, Clone)]
pub struct EnvelopeController {
    envelope: Envelope,
    tracking: TrackingController,
    rhythm: ValveRhythm,
    drive_range: [f64; 2],
}

impl EnvelopeController {
    /// The paper's envelope (the sliding maximum over one flapping period of `rhythm`) and an
    /// unbounded drive range.
    pub fn new(tracking: TrackingController, rhythm: ValveRhythm) -> Result<Self, ControllerError> {
        Self::with_envelope(tracking, rhythm, EnvelopeKind::SlidingMax)
    }

    /// As [`Self::new`] with the envelope estimator `kind`.
    pub fn with_envelope(
        tracking: TrackingController,
        rhythm: ValveRhythm,
        kind: EnvelopeKind,
    ) -> Result<Self, ControllerError> {
        let envelope = Envelope::new(kind, rhythm.period_s(), tracking.dt_s())?;
        Ok(Self {
            envelope,
            tracking,
            rhythm,
            drive_range: [f64::NEG_INFINITY, f64::INFINITY],
        })
    }

    /// Coerces the drive into `[min, max]` (the output stage of the target).
    pub fn with_drive_range(mut self, min: f64, max: f64) -> Result<Self, ControllerError> {
        if min.is_nan() || max.is_nan() || min >= max {
            return Err(ControllerError::OutOfRange {
                name: "command.drive_min",
                value: min,
                expected: "below command.drive_max",
            });
        }
        self.drive_range = [min, max];
        Ok(self)
    }

    fn drive(&self, command: f64) -> f64 {
        command.clamp(self.drive_range[0], self.drive_range[1])
    }

    /// The tracking law.
    pub fn tracking(&self) -> &TrackingController {
        &self.tracking
    }

    /// Mutable tracking law (for a bumpless preload at the switch to closed loop).
    pub fn tracking_mut(&mut self) -> &mut TrackingController {
        &mut self.tracking
    }

    /// Forgets every sample of the envelope estimator: it starts again from zero (a target
    /// whose estimator starts shortly before its loop closes).
    pub fn reset_envelope(&mut self) {
        self.envelope.reset();
    }

    /// The valve rhythm.
    pub fn rhythm(&self) -> &ValveRhythm {
        &self.rhythm
    }

    /// Open-loop tick (warm-up): fixed command, envelope still reconstructed.
    pub fn step_open_loop(
        &mut self,
        time_s: f64,
        sensor: SensorSample,
        command: f64,
    ) -> ControllerOutput {
        self.envelope.push(sensor.sample_time_s, sensor.angle_rad);
        let command = self.tracking.limits().clamp(command);
        ControllerOutput {
            envelope_rad: self.envelope.value_rad(time_s),
            tracking: TrackingOutput::default(),
            command,
            drive: self.drive(command),
            valves: self.rhythm.pattern_at(time_s),
            closed_loop: false,
        }
    }

    /// Closed-loop tick. `tracking_time_s` is the time on the reference's clock (the paper's
    /// trial time, zero at the start of the closed-loop stage).
    pub fn step_closed_loop(
        &mut self,
        time_s: f64,
        tracking_time_s: f64,
        sensor: SensorSample,
    ) -> ControllerOutput {
        self.envelope.push(sensor.sample_time_s, sensor.angle_rad);
        let envelope_rad = self.envelope.value_rad(time_s);
        let tracking = self.tracking.step(tracking_time_s, envelope_rad);
        ControllerOutput {
            envelope_rad,
            tracking,
            command: tracking.command,
            drive: self.drive(tracking.command),
            valves: self.rhythm.pattern_at(time_s),
            closed_loop: true,
        }
    }

    /// Replay tick: a closed-loop tick whose command is `command` (a recorded one) instead of
    /// the tracking law's. The envelope and the tracking law still step, so the logged error
    /// is the one the loop would see; the drive goes through the same output stage. Opening
    /// the loop this way separates the plant's response to the recorded drive from the
    /// feedback (docs/signal-chain.md §6).
    pub fn step_replay(
        &mut self,
        time_s: f64,
        tracking_time_s: f64,
        sensor: SensorSample,
        command: f64,
    ) -> ControllerOutput {
        let mut out = self.step_closed_loop(time_s, tracking_time_s, sensor);
        out.command = command;
        out.drive = self.drive(command);
        out
    }
}
