//! Assembles a tracking law from gains (std: the LRLES design needs the root finder).

use crate::error::ControllerError;
use crate::feedback::DEFAULT_DERIVATIVE_FILTER_S;
use crate::lrles::LrlesParams;
use crate::lrles::design::LrlesDesign;
use crate::presets::PresetGains;
use crate::reference::EnvelopeReference;
use crate::saturation::CommandLimits;
use crate::tracking::{LearningSign, TrackingController};

/// Loop settings shared by both laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSettings {
    /// Control step [s] (1 ms in the paper).
    pub dt_s: f64,
    /// Derivative filter time constant tau_f [s].
    pub derivative_filter_s: f64,
    /// Command bias and saturation.
    pub limits: CommandLimits,
    /// Sign of the learning term (always `Corrected` outside the sign demonstration).
    pub learning_sign: LearningSign,
}

impl Default for LoopSettings {
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            derivative_filter_s: DEFAULT_DERIVATIVE_FILTER_S,
            limits: CommandLimits::regulator_default(),
            learning_sign: LearningSign::Corrected,
        }
    }
}

/// Builds the tracking law for `gains` on `reference`. The learning filter's period T is the
/// reference period.
pub fn build_tracking(
    gains: &PresetGains,
    reference: EnvelopeReference,
    settings: LoopSettings,
) -> Result<TrackingController, ControllerError> {
    match gains {
        PresetGains::Pid(g) => TrackingController::pid(
            reference,
            *g,
            settings.derivative_filter_s,
            settings.limits,
            settings.dt_s,
        ),
        PresetGains::PidLrles { feedback, learning } => {
            let params = LrlesParams {
                period_s: reference.period_s,
                ..learning.clone()
            };
            let filter = LrlesDesign::new(&params)?.realise(settings.dt_s)?;
            TrackingController::pid_lrles(
                reference,
                *feedback,
                filter,
                settings.learning_sign,
                settings.derivative_filter_s,
                settings.limits,
                settings.dt_s,
            )
        }
    }
}
