//! The reduced-order flow model: per-node hydrodynamic force from the body's motion and the
//! free stream, at well over real time.
//!
//! Force per unit length on the midline = reactive + resistive, with the relative velocity
//! v_rel = v_body - (U + u') of each section against the local inflow (U along +x, u' the
//! optional inflow turbulence):
//! - [`reactive`]: Lighthill's large-amplitude elongated-body theory (Lighthill 1971, Proc. R.
//!   Soc. B 179:125; local form as in Candelier, Boyer & Leroyer 2011, J. Fluid Mech. 674:196),
//!   added mass per unit length m_a = rho pi h^2 / 4 for local height h;
//! - [`resistive`]: quadratic normal drag and laminar skin friction (Taylor 1952's resistive
//!   strip model with Hoerner's plate coefficients and Blasius friction);
//! - [`turbulence`]: seeded inflow turbulence, an Ornstein-Uhlenbeck velocity with the given
//!   intensity and integral length scale, convected past the body (Taylor's frozen turbulence).
//!
//! Limits: no vortex wake memory beyond the trailing-edge momentum flux, no 3D effects beyond
//! the strip added mass; the lattice-Boltzmann model (issues 5-7) is the check on both.

pub mod reactive;
pub mod resistive;
pub mod turbulence;

use crate::flow::{BodyView, FlowError, FlowModel, Loads, Vec3, check_body};
use crate::fluid::Water;
use serde::{Deserialize, Serialize};

pub use resistive::ResistiveParams;
pub use turbulence::{InflowTurbulence, TurbulenceParams};

/// Parameters of the reduced-order model (the scenario's `[flow.rom]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RomParams {
    /// Reactive (added-mass) forces on.
    pub reactive: bool,
    /// Resistive drag and friction.
    pub resistive: ResistiveParams,
    /// Inflow turbulence (None: a clean free stream).
    pub turbulence: Option<TurbulenceParams>,
    /// The body carries the strip added mass rho pi h^2 / 4 per length as inertia (set by the
    /// co-simulation together with the body's `hydrodynamic_added_mass`); the model then leaves
    /// the -m_a (a . n) n part of the reactive force to the body's implicit step. Off for
    /// prescribed kinematics.
    pub added_mass_in_body: bool,
}

impl Default for RomParams {
    fn default() -> Self {
        Self {
            reactive: true,
            resistive: ResistiveParams::default(),
            turbulence: None,
            added_mass_in_body: false,
        }
    }
}

/// Per-node kinematics in the body's local frame (tangent t, in-plane normal n = e_z x t).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct NodeFrame {
    pub tangent: Vec3,
    pub normal: Vec3,
    /// Length of the node's dual cell (half of each adjacent segment) [m].
    pub cell_length_m: f64,
    /// Normal relative velocity w = v_rel . n [m/s].
    pub normal_velocity_m_s: f64,
    /// Tangential relative velocity u = v_rel . t [m/s].
    pub tangential_velocity_m_s: f64,
    /// |v_rel| along z (heave), treated by drag only [m/s].
    pub vertical_velocity_m_s: f64,
}

pub(crate) fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn scale(a: Vec3, k: f64) -> Vec3 {
    [a[0] * k, a[1] * k, a[2] * k]
}

pub(crate) fn add_to(a: &mut Vec3, b: Vec3) {
    a[0] += b[0];
    a[1] += b[1];
    a[2] += b[2];
}

fn check_speed(free_stream_m_s: f64) -> Result<(), FlowError> {
    if free_stream_m_s.is_finite() && free_stream_m_s >= 0.0 {
        Ok(())
    } else {
        Err(FlowError::InvalidParameter {
            name: "flow.speed",
            value: free_stream_m_s,
            expected: ">= 0 m/s",
        })
    }
}

/// The reduced-order flow model.
#[derive(Debug, Clone)]
pub struct ReducedOrderFlow {
    params: RomParams,
    water: Water,
    free_stream_m_s: f64,
    /// The turbulence's seed, kept so that a speed change draws the same inflow.
    seed: u64,
    turbulence: Option<InflowTurbulence>,
    reactive: reactive::ReactiveState,
    frames: Vec<NodeFrame>,
    body_length_m: f64,
}

impl ReducedOrderFlow {
    /// A model with free stream `free_stream_m_s` along +x; `seed` drives the turbulence.
    pub fn new(
        params: RomParams,
        water: Water,
        free_stream_m_s: f64,
        seed: u64,
    ) -> Result<Self, FlowError> {
        check_speed(free_stream_m_s)?;
        if !(water.density_kg_m3 > 0.0 && water.density_kg_m3.is_finite()) {
            return Err(FlowError::InvalidParameter {
                name: "flow.water.density_kg_m3",
                value: water.density_kg_m3,
                expected: "> 0 kg/m^3",
            });
        }
        if !(water.kinematic_viscosity_m2_s > 0.0 && water.kinematic_viscosity_m2_s.is_finite()) {
            return Err(FlowError::InvalidParameter {
                name: "flow.water.kinematic_viscosity_m2_s",
                value: water.kinematic_viscosity_m2_s,
                expected: "> 0 m^2/s",
            });
        }
        params.resistive.validate()?;
        let turbulence = match &params.turbulence {
            Some(t) => Some(InflowTurbulence::new(*t, free_stream_m_s, seed)?),
            None => None,
        };
        Ok(Self {
            params,
            water,
            free_stream_m_s,
            seed,
            turbulence,
            reactive: reactive::ReactiveState::default(),
            frames: Vec::new(),
            body_length_m: 0.0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &RomParams {
        &self.params
    }

    fn update_frames(&mut self, body: &BodyView<'_>) {
        let n = body.positions_m.len();
        self.frames.resize(n, NodeFrame::default());
        let x = body.positions_m;
        let mut length = 0.0;
        for i in 0..n {
            let (a, b) = (
                if i == 0 { 0 } else { i - 1 },
                if i + 1 == n { n - 1 } else { i + 1 },
            );
            let chord = sub(x[b], x[a]);
            let planar = (chord[0] * chord[0] + chord[1] * chord[1])
                .sqrt()
                .max(f64::MIN_POSITIVE);
            let tangent = [chord[0] / planar, chord[1] / planar, 0.0];
            let normal = [-tangent[1], tangent[0], 0.0];
            let seg = |j: usize, k: usize| dot(sub(x[k], x[j]), sub(x[k], x[j])).sqrt();
            let cell = 0.5
                * (if i > 0 { seg(i - 1, i) } else { 0.0 }
                    + if i + 1 < n { seg(i, i + 1) } else { 0.0 });
            length += cell;
            let inflow = self.inflow_at(body.time_s, x[i]);
            let v_rel = sub(body.velocities_m_s[i], inflow);
            self.frames[i] = NodeFrame {
                tangent,
                normal,
                cell_length_m: cell,
                normal_velocity_m_s: dot(v_rel, normal),
                tangential_velocity_m_s: dot(v_rel, tangent),
                vertical_velocity_m_s: v_rel[2],
            };
        }
        self.body_length_m = length;
    }

    /// Local inflow velocity (free stream plus turbulence) at `point_m` [m/s].
    pub fn inflow_at(&self, time_s: f64, point_m: Vec3) -> Vec3 {
        let mut u = [self.free_stream_m_s, 0.0, 0.0];
        if let Some(t) = &self.turbulence {
            let (ux, uy) = t.fluctuation_at(time_s, point_m[0]);
            u[0] += ux;
            u[1] += uy;
        }
        u
    }
}

impl FlowModel for ReducedOrderFlow {
    fn name(&self) -> &'static str {
        "rom"
    }

    fn free_stream_m_s(&self) -> f64 {
        self.free_stream_m_s
    }

    fn compute_loads(&mut self, body: &BodyView<'_>, loads: &mut Loads) -> Result<(), FlowError> {
        check_body(body, loads)?;
        if let Some(t) = &mut self.turbulence {
            t.advance_to(body.time_s);
        }
        self.update_frames(body);
        // forces only: the strip theories give no couple per element
        loads.clear();
        let forces_n = &mut loads.force_n;
        let density = self.water.density_kg_m3;
        if self.params.reactive {
            let in_body = self.params.added_mass_in_body;
            self.reactive
                .add_forces(body, &self.frames, density, in_body, forces_n);
        }
        let reynolds_length = self.body_length_m;
        self.params.resistive.add_forces(
            body,
            &self.frames,
            &self.water,
            reynolds_length,
            forces_n,
        );
        if let Some(bad) = forces_n.iter().flatten().find(|v| !v.is_finite()) {
            return Err(FlowError::Diverged {
                time_s: body.time_s,
                cause: format!("non-finite hydrodynamic force {bad}"),
            });
        }
        Ok(())
    }

    fn reset(&mut self) {
        self.reactive = reactive::ReactiveState::default();
        if let Some(t) = &mut self.turbulence {
            t.reset();
        }
    }

    /// The resistive forces have no memory; the reactive history is kept, so the first flow
    /// step after the change sees the jump of the sections' normal inflow as a rate of
    /// momentum over one step: the added-mass impulse of a stream changed at once. The
    /// turbulence is drawn again for the new speed from the same seed (its intensity and
    /// integral time scale with U), so the inflow is the one a model built at the new speed
    /// would see at the same time.
    fn set_free_stream_m_s(&mut self, u_m_s: f64) -> Result<(), FlowError> {
        check_speed(u_m_s)?;
        if let Some(t) = &self.params.turbulence {
            self.turbulence = Some(InflowTurbulence::new(*t, u_m_s, self.seed)?);
        }
        self.free_stream_m_s = u_m_s;
        Ok(())
    }
}

#[cfg(test)]
mod tests;
