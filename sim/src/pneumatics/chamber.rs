//! A soft pneumatic chamber as a compliant gas volume.
//!
//! The Dragon Skin 20 chamber (100 mm long, 20 mm high, paper section "Compliant body and soft
//! pneumatic actuation") plus the tube between its valves and itself is a volume that grows
//! linearly with gauge pressure,
//!
//! ```text
//! V(p) = V0 + c (p - p_atm),     V0 = cavity volume + dead (tube) volume,
//! ```
//!
//! with `c` [m^3/Pa] a lumped compliance of the elastomer walls. With a polytropic gas of index
//! `n` (1 = isothermal) at temperature `T`, mass inflow `q_m` and the energy balance of an open
//! volume (e.g. Beater, "Pneumatic Drives", 2007, ch. 4):
//!
//! ```text
//! dp/dt = (n / V) (R T q_m - p dV/dt)   =>   dp/dt = n R T q_m / (V + n c p).
//! ```
//!
//! The update integrates `dG/dt = q_m` for the storage function
//! `G(p) = [(V0 - c p_atm) p + (1 + n) c p^2 / 2] / (n R T)`, whose derivative
//! `G'(p) = (V + n c p) / (n R T)` is the capacitance above; for `n = 1`, `G = p V / (R T)` is
//! the gas mass itself, so the implicit update conserves mass exactly.

use serde::{Deserialize, Serialize};

use super::network::GasStorage;
use crate::SimError;

/// Geometry and wall compliance of one chamber (both chambers share it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChamberParams {
    /// Air cavity volume at zero gauge pressure [m^3]. Default 5 cm^3: a PneuNet-style
    /// Dragon Skin 20 actuator of 100 mm x 20 mm x ~10 mm (outer envelope ~20 cm^3) whose ribbed
    /// channels take roughly a quarter of it (Mosadegh et al. 2014 geometry class).
    pub cavity_volume_m3: f64,
    /// Dead volume between the valves and the chamber [m^3]. Default 2.5 cm^3: 0.5 m of
    /// 4 mm OD / 2.5 mm bore tube (pi 1.25e-3^2 0.5 = 2.45e-6 m^3).
    pub dead_volume_m3: f64,
    /// Wall compliance dV/dp_gauge [m^3/Pa]. Default 2.5e-11: the cavity grows by half
    /// (2.5 cm^3) at 1 bar gauge, the order of a constrained Dragon Skin 20 PneuNet. A
    /// calibration parameter.
    pub compliance_m3_per_pa: f64,
}

impl Default for ChamberParams {
    fn default() -> Self {
        Self {
            cavity_volume_m3: 5.0e-6,
            dead_volume_m3: 2.5e-6,
            compliance_m3_per_pa: 2.5e-11,
        }
    }
}

impl ChamberParams {
    /// V0 = cavity + dead volume [m^3].
    pub fn rest_volume_m3(&self) -> f64 {
        self.cavity_volume_m3 + self.dead_volume_m3
    }

    /// V(p) [m^3] at absolute pressure `pressure_pa`.
    pub fn volume_m3(&self, pressure_pa: f64, atmospheric_pressure_pa: f64) -> f64 {
        self.rest_volume_m3() + self.compliance_m3_per_pa * (pressure_pa - atmospheric_pressure_pa)
    }

    /// The gas storage seen by the network solver.
    pub(crate) fn storage(&self, atmospheric_pressure_pa: f64) -> GasStorage {
        GasStorage {
            rest_volume_m3: self.rest_volume_m3(),
            compliance_m3_per_pa: self.compliance_m3_per_pa,
            reference_pressure_pa: atmospheric_pressure_pa,
        }
    }

    /// Checks positive volumes and that the volume stays positive down to vacuum,
    /// V0 - c p_atm > 0 (so the capacitance never vanishes).
    pub fn validate(&self, prefix: &str, atmospheric_pressure_pa: f64) -> Result<(), SimError> {
        let name = |field: &str| format!("{prefix}.{field}");
        if !(self.cavity_volume_m3.is_finite() && self.cavity_volume_m3 > 0.0) {
            return Err(SimError::invalid(
                &name("cavity_volume_m3"),
                self.cavity_volume_m3,
                "> 0 m^3",
            ));
        }
        if !(self.dead_volume_m3.is_finite() && self.dead_volume_m3 >= 0.0) {
            return Err(SimError::invalid(
                &name("dead_volume_m3"),
                self.dead_volume_m3,
                ">= 0 m^3",
            ));
        }
        let c = self.compliance_m3_per_pa;
        if !(c.is_finite() && c >= 0.0 && self.rest_volume_m3() - c * atmospheric_pressure_pa > 0.0)
        {
            return Err(SimError::invalid(
                &name("compliance_m3_per_pa"),
                c,
                "in [0, (cavity + dead volume) / p_atm) m^3/Pa, so the volume stays positive",
            ));
        }
        Ok(())
    }
}
