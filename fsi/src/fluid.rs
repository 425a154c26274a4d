//! Fluid properties.

use serde::{Deserialize, Serialize};

/// Water at the tank's temperature.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Water {
    /// Density [kg/m^3] (998 at 20 degC).
    pub density_kg_m3: f64,
    /// Kinematic viscosity [m^2/s] (1.0e-6, the paper's value for its Reynolds numbers).
    pub kinematic_viscosity_m2_s: f64,
}

impl Default for Water {
    fn default() -> Self {
        Self {
            density_kg_m3: 998.0,
            kinematic_viscosity_m2_s: 1.0e-6,
        }
    }
}
