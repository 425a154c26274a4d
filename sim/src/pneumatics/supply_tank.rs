//! The intermediate air tank between the regulator and the supply valves.
//!
//! The paper (section "Compliant body and soft pneumatic actuation") says only that an
//! intermediate tank "buffers the supply against transient pressure drops"; it is a rigid
//! volume whose pressure the regulator restores and the chambers draw down.

use serde::{Deserialize, Serialize};

use super::network::GasStorage;
use crate::SimError;

/// The supply tank.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupplyTankParams {
    /// Internal volume including the supply manifold [m^3]. Default 0.25 L: about 30 times a
    /// chamber at working pressure, so one chamber fill from a full tank draws it down by a few
    /// per cent (the buffering the paper describes). Not given in the paper: calibrate.
    pub volume_m3: f64,
}

impl Default for SupplyTankParams {
    fn default() -> Self {
        Self { volume_m3: 2.5e-4 }
    }
}

impl SupplyTankParams {
    /// The gas storage seen by the network solver (rigid: no compliance).
    pub(crate) fn storage(&self, atmospheric_pressure_pa: f64) -> GasStorage {
        GasStorage {
            rest_volume_m3: self.volume_m3,
            compliance_m3_per_pa: 0.0,
            reference_pressure_pa: atmospheric_pressure_pa,
        }
    }

    /// Checks V > 0.
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        if !(self.volume_m3.is_finite() && self.volume_m3 > 0.0) {
            return Err(SimError::invalid(
                &format!("{prefix}.volume_m3"),
                self.volume_m3,
                "> 0 m^3",
            ));
        }
        Ok(())
    }
}
