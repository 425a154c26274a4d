//! The plant and flow parts of a scenario: `[body]`, `[pneumatics]`, `[sensor.bend]`,
//! `[sensor.force_torque]`, `[rigid]` and `[flow]`. The tables deserialize straight into the
//! parameter structs of `flowtank-sim` and `flowtank-fsi`, whose defaults carry their sources;
//! only the flow speeds are in the paper's unit (cm/s) and converted here.

use flowtank_fsi::Water;
use flowtank_fsi::coupling::TankParams;
use flowtank_fsi::lbm::ChannelFlowParams;
use flowtank_fsi::rom::RomParams;
use flowtank_sim::sensor::{BendSensorParams, ForceTorqueSensorParams};
use serde::Deserialize;

/// `[sensor]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    pub bend: BendSensorParams,
    pub force_torque: ForceTorqueSensorParams,
}

/// Which flow model drives the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FlowModelKind {
    /// The reduced-order model (elongated-body theory, drag, turbulence).
    #[default]
    Rom,
    /// No fluid loads (the body in air; gravity and buoyancy still act).
    None,
    /// The lattice-Boltzmann channel of `[flow.lbm]`: the fish immersed in it
    /// (`[flow.immersed]`) for the campaign's trials, or, with a fixed `[flow.lbm.obstacle]`,
    /// a channel-flow study (forces and snapshots per speed, no body).
    Lbm,
}

/// `[flow]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlowSpec {
    pub model: FlowModelKind,
    /// Bulk flow speeds of the campaign [cm/s] (the paper's 0, 5.10, 13.6, 22.7, 32.6).
    pub speeds_cm_s: Vec<f64>,
    pub water: Water,
    pub rom: RomParams,
    /// The lattice-Boltzmann channel (`model = "lbm"`).
    pub lbm: ChannelFlowParams,
    /// The body in the lattice (`model = "lbm"` without an obstacle): where the mast holds
    /// it, the forcing, the coupling's stabilisation.
    pub immersed: TankParams,
}

impl Default for FlowSpec {
    fn default() -> Self {
        Self {
            model: FlowModelKind::Rom,
            speeds_cm_s: vec![0.0, 5.10, 13.6, 22.7, 32.6],
            water: Water::default(),
            rom: RomParams::default(),
            lbm: ChannelFlowParams::default(),
            immersed: TankParams::default(),
        }
    }
}

/// Largest speed of the tank (the pump's range is 0.02-1.5 m/s; the paper's body keeps
/// undulating up to 32.6 cm/s) [cm/s].
pub const MAX_TANK_SPEED_CM_S: f64 = 150.0;

/// A flow speed of the scenario (the paper's cm/s) in SI [m/s]: the one conversion at this edge.
#[must_use]
pub fn speed_m_s(speed_cm_s: f64) -> f64 {
    speed_cm_s / 100.0
}
