//! The controller as one block of the co-simulation: sensor sample in, regulator command and
//! valve pattern out, stepped at its own fixed rate (1 kHz in the paper).
//!
//! Per tick, in this order: (1) push the sensor's current sample into the envelope
//! reconstructor (ignored if not new), (2) read the envelope, (3) step the tracking law,
//! (4) read the valve rhythm at the tick time. Before closed loop starts (warm-up) the block
//! runs steps 1, 2 and 4 with an open-loop command.

use crate::envelope::EnvelopeReconstructor;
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
    /// Regulator command [command units].
    pub command: f64,
    /// Valve states.
    pub valves: ValvePattern,
    /// Whether the tracking law produced the command.
    pub closed_loop: bool,
}

/// Envelope reconstructor + tracking law + valve rhythm.
#[derive(Debug, Clone)]
pub struct EnvelopeController {
    envelope: EnvelopeReconstructor,
    tracking: TrackingController,
    rhythm: ValveRhythm,
}

impl EnvelopeController {
    /// The envelope window is one flapping period of `rhythm`.
    pub fn new(tracking: TrackingController, rhythm: ValveRhythm) -> Result<Self, ControllerError> {
        let envelope = EnvelopeReconstructor::new(rhythm.period_s(), tracking.dt_s())?;
        Ok(Self {
            envelope,
            tracking,
            rhythm,
        })
    }

    /// The tracking law.
    pub fn tracking(&self) -> &TrackingController {
        &self.tracking
    }

    /// Mutable tracking law (for a bumpless preload at the switch to closed loop).
    pub fn tracking_mut(&mut self) -> &mut TrackingController {
        &mut self.tracking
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
        ControllerOutput {
            envelope_rad: self.envelope.value_rad(time_s),
            tracking: TrackingOutput::default(),
            command: self.tracking.limits().clamp(command),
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
            valves: self.rhythm.pattern_at(time_s),
            closed_loop: true,
        }
    }
}
