//! Set-up shared by the loop's tests.

use flowtank_controller::block::EnvelopeController;
use flowtank_controller::build::{LoopSettings, build_tracking};
use flowtank_controller::presets::preset;
use flowtank_controller::reference::EnvelopeReference;
use flowtank_controller::valves::ValveRhythm;

/// The controller block of a Table 2 preset (`paper-pid`, `paper-pid-lrles`) on the paper's
/// flow-study reference and valve rhythm.
pub fn paper_controller(preset_name: &str) -> EnvelopeController {
    let gains = preset(preset_name).expect("a Table 2 preset").gains;
    let tracking = build_tracking(
        &gains,
        EnvelopeReference::paper_flow_study(),
        LoopSettings::default(),
    )
    .expect("the preset builds");
    EnvelopeController::new(tracking, ValveRhythm::paper()).expect("the paper's rhythm")
}
