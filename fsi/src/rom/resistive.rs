//! Resistive strip forces: quadratic normal drag and laminar skin friction (Taylor 1952,
//! Proc. R. Soc. A 214:158, the resistive model of slender swimmers).
//!
//! Per unit length: f_n = -1/2 rho C_D h |w| w n (lateral, the plate broadside),
//! f_z = -1/2 rho C_D,z t_b |v_z| v_z e_z (heave, on the thin edge of thickness t_b),
//! f_t = -1/2 rho C_f (2 h) |u| u t (friction on both sides), with C_f = 1.328 / sqrt(Re_L)
//! (Blasius, laminar: Re_L = U L / nu <= 7.5e4 in the tank) floored at Re_L = 1e3 so that a body
//! at rest in still water keeps a finite friction coefficient.

use super::{NodeFrame, add_to, scale};
use crate::flow::{BodyView, FlowError, Vec3};
use crate::fluid::Water;
use serde::{Deserialize, Serialize};

/// Resistive coefficients (the scenario's `[flow.rom.resistive]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ResistiveParams {
    /// Broadside drag coefficient of the body strip (Hoerner 1965: ~1.2 for a flat plate of
    /// aspect ratio ~5; 1.98 is the 2D limit).
    pub normal_drag_coefficient: f64,
    /// Multiplier on the Blasius friction coefficient (1: laminar flat plate).
    pub friction_factor: f64,
    /// Drag coefficient for vertical (heave) motion of the thin edge.
    pub vertical_drag_coefficient: f64,
    /// Body thickness for heave drag [m].
    pub body_thickness_m: f64,
}

impl Default for ResistiveParams {
    fn default() -> Self {
        Self {
            normal_drag_coefficient: 1.2,
            friction_factor: 1.0,
            vertical_drag_coefficient: 1.2,
            body_thickness_m: 0.01,
        }
    }
}

impl ResistiveParams {
    /// Non-negative finite coefficients.
    pub fn validate(&self) -> Result<(), FlowError> {
        for (name, value) in [
            (
                "flow.rom.resistive.normal_drag_coefficient",
                self.normal_drag_coefficient,
            ),
            ("flow.rom.resistive.friction_factor", self.friction_factor),
            (
                "flow.rom.resistive.vertical_drag_coefficient",
                self.vertical_drag_coefficient,
            ),
            ("flow.rom.resistive.body_thickness_m", self.body_thickness_m),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(FlowError::InvalidParameter {
                    name,
                    value,
                    expected: ">= 0",
                });
            }
        }
        Ok(())
    }

    /// Blasius laminar friction coefficient at length Reynolds number `re` (floored at 1e3).
    pub fn friction_coefficient(&self, re: f64) -> f64 {
        self.friction_factor * 1.328 / re.max(1e3).sqrt()
    }

    /// Adds the resistive forces [N].
    pub(crate) fn add_forces(
        &self,
        body: &BodyView<'_>,
        frames: &[NodeFrame],
        water: &Water,
        body_length_m: f64,
        forces: &mut [Vec3],
    ) {
        let rho = water.density_kg_m3;
        // Reynolds number of the mean tangential relative speed over the body.
        let mean_u = frames
            .iter()
            .map(|f| f.tangential_velocity_m_s.abs() * f.cell_length_m)
            .sum::<f64>()
            / body_length_m.max(f64::MIN_POSITIVE);
        let cf = self.friction_coefficient(mean_u * body_length_m / water.kinematic_viscosity_m2_s);
        for ((force, f), &h) in forces.iter_mut().zip(frames).zip(body.heights_m) {
            let ds = f.cell_length_m;
            let w = f.normal_velocity_m_s;
            let u = f.tangential_velocity_m_s;
            let vz = f.vertical_velocity_m_s;
            add_to(
                force,
                scale(
                    f.normal,
                    -0.5 * rho * self.normal_drag_coefficient * h * w.abs() * w * ds,
                ),
            );
            add_to(
                force,
                scale(f.tangent, -0.5 * rho * cf * 2.0 * h * u.abs() * u * ds),
            );
            force[2] += -0.5
                * rho
                * self.vertical_drag_coefficient
                * self.body_thickness_m
                * vz.abs()
                * vz
                * ds;
        }
    }
}
