//! The bending-angle envelope q(t) the loop tracks, reconstructed from the bend sensor.
//!
//! - [`sliding_max`]: the paper's definition, the maximum of |angle| over the last flapping
//!   period (sec. "Protocol": "the cycle-wise maximum of the absolute bending angle"), defined
//!   at every tick; the default;
//! - [`peak_filter`]: what the lab's real-time target computes (the newest peak of |angle|,
//!   low-pass filtered and averaged over 0.5 s): smooth, with a ripple at the flapping
//!   frequency and a lag of about 1 s, as the recorded envelope is (docs/signal-chain.md §1).
//!
//! The sensor may deliver samples more slowly than the control loop (the real capacitive
//! sensor updates about every 10 ms under a 1 kHz loop): only new samples are pushed, and
//! between them the envelope is held.

pub mod peak_filter;
pub mod sliding_max;

pub use peak_filter::{PeakFilterEnvelope, PeakFilterParams};
pub use sliding_max::EnvelopeReconstructor;

use crate::error::ControllerError;

/// Which estimator the block runs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "std",
    serde(tag = "estimator", rename_all = "kebab-case", deny_unknown_fields)
)]
pub enum EnvelopeKind {
    /// The sliding maximum over one flapping period.
    #[default]
    SlidingMax,
    /// The lab's target: the newest peak, smoothed.
    PeakFilter(PeakFilterParams),
}

/// An envelope estimator.
#[derive(Debug, Clone)]
pub enum Envelope {
    SlidingMax(EnvelopeReconstructor),
    PeakFilter(PeakFilterEnvelope),
}

impl Envelope {
    /// `kind` for a flapping period `period_s` (the sliding maximum's window) and a loop
    /// period `min_sample_interval_s` (the shortest interval between sensor samples).
    pub fn new(
        kind: EnvelopeKind,
        period_s: f64,
        min_sample_interval_s: f64,
    ) -> Result<Self, ControllerError> {
        Ok(match kind {
            EnvelopeKind::SlidingMax => {
                Self::SlidingMax(EnvelopeReconstructor::new(period_s, min_sample_interval_s)?)
            }
            EnvelopeKind::PeakFilter(p) => Self::PeakFilter(PeakFilterEnvelope::new(p)?),
        })
    }

    /// Pushes a sensor sample (ignored unless newer than the last).
    pub fn push(&mut self, time_s: f64, angle_rad: f64) {
        match self {
            Self::SlidingMax(e) => e.push(time_s, angle_rad),
            Self::PeakFilter(e) => e.push(time_s, angle_rad),
        }
    }

    /// The envelope at `time_s` [rad].
    pub fn value_rad(&mut self, time_s: f64) -> f64 {
        match self {
            Self::SlidingMax(e) => e.value_rad(time_s),
            Self::PeakFilter(e) => e.value_rad(),
        }
    }

    /// Forgets every sample.
    pub fn reset(&mut self) {
        match self {
            Self::SlidingMax(e) => e.reset(),
            Self::PeakFilter(e) => e.reset(),
        }
    }
}
