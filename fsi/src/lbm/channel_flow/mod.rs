//! The tank's horizontal mid-plane as a lattice-Boltzmann channel, set up in physical units:
//! the test section (width across, a length of it along the flow), a uniform inflow at the
//! run's flow speed with the tank's turbulence, an outflow, side walls, and an optional fixed
//! obstacle (a plate of the fish's size, a cylinder). This is what `[flow.lbm]` of a scenario
//! describes; the CLI steps it, records its forces and snapshots.
//!
//! Time step: `lattice_velocity` is the lattice velocity of `velocity_scale_m_s` (the tank's
//! top speed by default), so every flow speed of a campaign runs with the same `dx` and `dt`
//! and lower speeds at a lower Mach number.

mod params;
mod snapshot;

pub use params::{
    ChannelFlowParams, ObstacleSpec, OperatorChoice, OutletChoice, TurbulenceSpec, WallChoice,
};
pub use snapshot::{FlowSnapshot, channel_names};

use super::Fields;
use super::LbmError;
use super::boundaries::Boundaries;
use super::domain::{Channel, Outlet, Sponge, WallRule};
use super::inlet::{Inlet, Profile, Turbulence};
use super::obstacle::Shape;
use super::units::LatticeUnits;
use super::{LatticeSolver, Placement};
use crate::fluid::Water;

/// A running channel flow, on the CPU or a GPU ([`Placement`]).
pub struct ChannelFlow {
    params: ChannelFlowParams,
    units: LatticeUnits,
    water: Water,
    flow_speed_m_s: f64,
    lattice: Box<dyn LatticeSolver>,
}

impl std::fmt::Debug for ChannelFlow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChannelFlow")
            .field("params", &self.params)
            .field("units", &self.units)
            .field("flow_speed_m_s", &self.flow_speed_m_s)
            .field("lattice", &self.lattice.describe())
            .finish_non_exhaustive()
    }
}

fn check_flow_speed(flow_speed_m_s: f64) -> Result<f64, LbmError> {
    check(
        "flow speed [m/s]",
        flow_speed_m_s,
        flow_speed_m_s >= 0.0,
        ">= 0",
    )
}

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<f64, LbmError> {
    if value.is_finite() && ok {
        Ok(value)
    } else {
        Err(LbmError::InvalidParameter {
            name,
            value,
            expected,
        })
    }
}

impl ChannelFlow {
    /// Sets the channel up for one flow speed on the CPU, in `params.precision`, starting at
    /// rest (the inflow ramps up over `ramp_s`).
    ///
    /// # Errors
    /// A named parameter out of range, the Mach/tau/resolution checks of the units, an
    /// obstacle outside the channel or too thin for the grid.
    pub fn new(
        params: &ChannelFlowParams,
        flow_speed_m_s: f64,
        water: Water,
    ) -> Result<Self, LbmError> {
        Self::on(
            &Placement::Cpu(params.precision),
            params,
            flow_speed_m_s,
            water,
        )
    }

    /// As [`Self::new`], on `placement` (the CPU, or a GPU device).
    ///
    /// # Errors
    /// As [`Self::new`]; device errors.
    pub fn on(
        placement: &Placement,
        params: &ChannelFlowParams,
        flow_speed_m_s: f64,
        water: Water,
    ) -> Result<Self, LbmError> {
        check_flow_speed(flow_speed_m_s)?;
        let units = params.lattice_units(flow_speed_m_s, water)?;
        Self::with_units(placement, params, units, flow_speed_m_s, water)
    }

    /// As [`Self::on`], in lattice units decided by the caller (the fish tank ties the
    /// lattice's time step to the body's: [`crate::coupling::tank`]); `units` must come from
    /// `params`' channel ([`ChannelFlowParams::physical_channel`]).
    ///
    /// # Errors
    /// As [`Self::new`]; device errors.
    pub fn with_units(
        placement: &Placement,
        params: &ChannelFlowParams,
        units: LatticeUnits,
        flow_speed_m_s: f64,
        water: Water,
    ) -> Result<Self, LbmError> {
        check_flow_speed(flow_speed_m_s)?;
        check(
            "duration_s",
            params.duration_s,
            params.duration_s > 0.0,
            "> 0",
        )?;
        check("ramp_s", params.ramp_s, params.ramp_s >= 0.0, ">= 0")?;
        if let Some(depth) = params.depth_m {
            return Err(LbmError::InvalidParameter {
                name: "depth_m",
                value: depth,
                expected: "absent for the 2D mid-plane (with a depth the tank is \
                           three-dimensional: lbm3d::ChannelFlow3)",
            });
        }
        let dx = units.dx_m;
        let turbulence = match params.turbulence {
            None => None,
            Some(t) => Some(Turbulence {
                intensity: t.intensity,
                length_scale: check(
                    "turbulence.length_scale_m",
                    t.length_scale_m,
                    t.length_scale_m > 0.0,
                    "> 0",
                )? / dx,
                seed: t.seed,
            }),
        };
        let obstacles = match params.obstacle {
            None => vec![],
            Some(o) => vec![obstacle_shape(o, dx, params)?],
        };
        let channel = Channel {
            walls: match params.walls {
                WallChoice::FreeSlip => Boundaries::FreeSlipWalls,
                WallChoice::NoSlip => Boundaries::ChannelWalls,
                WallChoice::Periodic => Boundaries::Periodic,
            },
            inlet: Some(Inlet {
                profile: Profile::Uniform {
                    velocity: units.velocity_to_lattice(flow_speed_m_s),
                },
                ramp_steps: units.steps_for(params.ramp_s),
                turbulence,
            }),
            outlet: match params.outlet {
                OutletChoice::Pressure => Outlet::Pressure,
                OutletChoice::Convective => Outlet::Convective,
            },
            obstacles,
            sponge: {
                check(
                    "sponge_m",
                    params.sponge_m[0].min(params.sponge_m[1]),
                    params.sponge_m[0].min(params.sponge_m[1]) >= 0.0,
                    ">= 0",
                )?;
                let cells = |m: f64| (m / dx).round() as usize;
                let (a, b) = (cells(params.sponge_m[0]), cells(params.sponge_m[1]));
                (a + b > 0).then_some(Sponge {
                    inlet_cells: a,
                    outlet_cells: b,
                    strength: params.sponge_strength,
                })
            },
            wall_rule: WallRule::Bouzidi,
        };
        let (nx, ny, op) = (units.nx, units.ny, units.operator);
        // start in uniform flow (ramped: from rest), as in a tank already running: an inflow
        // ramped up from rest accelerates the whole water column, whose pressure transient
        // (rho L dU/dt) travels at the lattice's sound speed
        let u0 = if params.ramp_s > 0.0 {
            0.0
        } else {
            units.velocity_to_lattice(flow_speed_m_s)
        };
        let mut lattice = placement.channel(nx, ny, op, channel, [0.0; 2])?;
        let rest_then_flow = move |_: usize, _: usize| super::lattice::equilibrium(1.0, u0, 0.0);
        lattice.init_populations(&rest_then_flow)?;
        Ok(Self {
            params: params.clone(),
            units,
            water,
            flow_speed_m_s,
            lattice,
        })
    }

    /// The lattice units (dx, dt, tau, Mach, ...).
    #[must_use]
    pub const fn units(&self) -> &LatticeUnits {
        &self.units
    }

    /// The parameters.
    #[must_use]
    pub const fn params(&self) -> &ChannelFlowParams {
        &self.params
    }

    /// The inflow speed [m/s].
    #[must_use]
    pub const fn flow_speed_m_s(&self) -> f64 {
        self.flow_speed_m_s
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.lattice.steps()
    }

    /// The lattice itself (lattice units), for a coupled body's forcing.
    pub fn lattice_mut(&mut self) -> &mut dyn LatticeSolver {
        self.lattice.as_mut()
    }

    /// The fluid.
    #[must_use]
    pub const fn water(&self) -> Water {
        self.water
    }

    /// Which backend runs the lattice (`"cpu (f32)"`, `"gpu (f32) on <adapter>"`).
    #[must_use]
    pub fn backend(&self) -> String {
        self.lattice.describe()
    }

    /// Simulated time [s].
    #[must_use]
    pub fn time_s(&self) -> f64 {
        self.steps() as f64 * self.units.dt_s
    }

    /// Steps of the whole run.
    #[must_use]
    pub fn total_steps(&self) -> u64 {
        self.units.steps_for(self.params.duration_s)
    }

    /// Advances `n` steps, then checks that the state is finite ([`Self::check_finite`]).
    ///
    /// # Errors
    /// [`LbmError::Diverged`] with the time and the likely fix; what the caller recorded
    /// before is not lost.
    pub fn advance(&mut self, n: u64) -> Result<(), LbmError> {
        self.lattice.run(n)?;
        self.check_finite()
    }

    /// One step without the divergence check (a full pass over the lattice); call
    /// [`Self::check_finite`] every so often. On a GPU the step is queued (submitted in
    /// batches), so this returns before it has run.
    ///
    /// # Errors
    /// Device errors (GPU path).
    pub fn advance_unchecked(&mut self) -> Result<(), LbmError> {
        self.lattice.step()
    }

    /// Whether the populations are finite.
    ///
    /// # Errors
    /// [`LbmError::Diverged`] naming the operator and tau.
    pub fn check_finite(&mut self) -> Result<(), LbmError> {
        if self.lattice.is_finite()? {
            Ok(())
        } else {
            Err(LbmError::Diverged {
                time_s: self.time_s(),
                cause: format!(
                    "non-finite populations with the {} operator at tau = {:.6}",
                    self.units.operator.name(),
                    self.units.operator.tau()
                ),
            })
        }
    }

    /// The force of the fluid on the obstacle per unit depth [N/m], the mean of the last two
    /// steps ([`super::Domain::mean_forces`]: without the period-2 oscillation of the momentum
    /// exchange near tau = 1/2); zero without an obstacle. On a GPU this waits for the queued
    /// steps and reads the device-reduced forces back.
    ///
    /// # Errors
    /// Device errors (GPU path).
    pub fn obstacle_force_n_per_m(&mut self) -> Result<[f64; 2], LbmError> {
        let f = self
            .lattice
            .mean_obstacle_forces()?
            .first()
            .copied()
            .unwrap_or([0.0; 2]);
        let (dx, dt) = (self.units.dx_m, self.units.dt_s);
        let scale = self.water.density_kg_m3 * dx * dx * dx / (dt * dt);
        Ok([f[0] * scale, f[1] * scale])
    }

    /// Advances `n` steps and returns the obstacle force of each (the two-step mean, as
    /// [`Self::obstacle_force_n_per_m`]) [N/m]; on a GPU the forces come back from the
    /// device's ring in blocks, not once per step.
    ///
    /// # Errors
    /// Device errors (GPU path).
    pub fn advance_recording_forces(&mut self, n: u64) -> Result<Vec<[f64; 2]>, LbmError> {
        let (dx, dt) = (self.units.dx_m, self.units.dt_s);
        let scale = self.water.density_kg_m3 * dx * dx * dx / (dt * dt);
        Ok(self
            .lattice
            .run_recording_forces(n)?
            .into_iter()
            .map(|f| {
                let f = f.first().copied().unwrap_or([0.0; 2]);
                [f[0] * scale, f[1] * scale]
            })
            .collect())
    }

    /// `(c_D, c_L)` of the obstacle on its frontal width: `2 F / (rho U^2 w)` (NaN at rest or
    /// without an obstacle).
    ///
    /// # Errors
    /// Device errors (GPU path).
    pub fn force_coefficients(&mut self) -> Result<(f64, f64), LbmError> {
        let f = self.obstacle_force_n_per_m()?;
        Ok(self.coefficients_of(f))
    }

    /// `(c_D, c_L)` of a force per unit depth [N/m] (see [`Self::force_coefficients`]).
    #[must_use]
    pub fn coefficients_of(&self, f: [f64; 2]) -> (f64, f64) {
        let w = self.obstacle_frontal_width_m();
        let q = 0.5 * self.water.density_kg_m3 * self.flow_speed_m_s * self.flow_speed_m_s * w;
        if q > 0.0 {
            (f[0] / q, f[1] / q)
        } else {
            (f64::NAN, f64::NAN)
        }
    }

    /// The obstacle's frontal width across the flow [m] (0 without one).
    #[must_use]
    pub fn obstacle_frontal_width_m(&self) -> f64 {
        self.lattice
            .domain()
            .and_then(|d| d.channel().obstacles.first())
            .map_or(0.0, |s| s.frontal_width() * self.units.dx_m)
    }

    /// The obstacle's reference length (plate length, cylinder diameter) [m] (0 without one).
    #[must_use]
    pub fn obstacle_length_m(&self) -> f64 {
        self.lattice
            .domain()
            .and_then(|d| d.channel().obstacles.first())
            .map_or(0.0, |s| s.reference_length() * self.units.dx_m)
    }

    /// The velocity, vorticity and pressure fields now, in physical units (on a GPU: after
    /// downloading the populations; the moments are the CPU's).
    ///
    /// # Errors
    /// Device errors (GPU path).
    pub fn snapshot(&mut self) -> Result<FlowSnapshot, LbmError> {
        let fields: Fields = self.lattice.macroscopic()?;
        let solid = self.lattice.domain().map_or_else(
            || vec![false; fields.nx * fields.ny],
            |d| d.solid_mask().to_vec(),
        );
        let (nx, ny) = (fields.nx, fields.ny);
        let (dx, dt) = (self.units.dx_m, self.units.dt_s);
        let v = dx / dt;
        let p_scale = super::lattice::CS2 * self.water.density_kg_m3 * v * v;
        let ux: Vec<f64> = fields.ux.iter().map(|u| u * v).collect();
        let uy: Vec<f64> = fields.uy.iter().map(|u| u * v).collect();
        let at = |a: &[f64], x: usize, y: usize| {
            if solid[y * nx + x] {
                0.0
            } else {
                a[y * nx + x]
            }
        };
        let mut vort = vec![0.0_f32; nx * ny];
        for y in 0..ny {
            for x in 0..nx {
                if solid[y * nx + x] {
                    continue;
                }
                // central differences, one-sided at the edges
                let (x0, x1) = (x.saturating_sub(1), (x + 1).min(nx - 1));
                let (y0, y1) = (y.saturating_sub(1), (y + 1).min(ny - 1));
                let dvdx = (at(&uy, x1, y) - at(&uy, x0, y)) / ((x1 - x0) as f64 * dx);
                let dudy = (at(&ux, x, y1) - at(&ux, x, y0)) / ((y1 - y0) as f64 * dx);
                vort[y * nx + x] = (dvdx - dudy) as f32;
            }
        }
        let f32s = |a: &[f64]| a.iter().map(|&v| v as f32).collect::<Vec<f32>>();
        Ok(FlowSnapshot {
            time_s: self.time_s(),
            nx,
            ny,
            dx_m: dx,
            origin_m: [0.0, 0.0],
            ux_m_s: f32s(&ux),
            uy_m_s: f32s(&uy),
            vorticity_1_s: vort,
            pressure_pa: fields
                .rho
                .iter()
                .map(|r| ((r - 1.0) * p_scale) as f32)
                .collect(),
        })
    }
}

/// The obstacle in lattice coordinates, checked to lie inside the channel.
fn obstacle_shape(o: ObstacleSpec, dx: f64, p: &ChannelFlowParams) -> Result<Shape, LbmError> {
    let inside = |c: [f64; 2], half: f64| {
        c[0] - half > 0.0
            && c[0] + half < p.length_m
            && c[1] - half > 0.0
            && c[1] + half < p.width_m
    };
    match o {
        ObstacleSpec::Plate {
            center_m,
            length_m,
            thickness_m,
            angle_deg,
        } => {
            check("obstacle.length_m", length_m, length_m > 0.0, "> 0")?;
            check(
                "obstacle.thickness_m",
                thickness_m,
                thickness_m > 0.0,
                "> 0",
            )?;
            check("obstacle.angle_deg", angle_deg, true, "finite")?;
            if !inside(center_m, 0.5 * length_m.hypot(thickness_m)) {
                return Err(LbmError::InvalidParameter {
                    name: "obstacle.center_m",
                    value: center_m[0],
                    expected: "a position that keeps the whole plate inside the channel",
                });
            }
            Ok(Shape::Plate {
                center: [center_m[0] / dx, center_m[1] / dx],
                length: length_m / dx,
                thickness: thickness_m / dx,
                angle_rad: angle_deg.to_radians(),
            })
        }
        ObstacleSpec::Circle {
            center_m,
            diameter_m,
        } => {
            check("obstacle.diameter_m", diameter_m, diameter_m > 0.0, "> 0")?;
            if !inside(center_m, 0.5 * diameter_m) {
                return Err(LbmError::InvalidParameter {
                    name: "obstacle.center_m",
                    value: center_m[0],
                    expected: "a position that keeps the whole cylinder inside the channel",
                });
            }
            Ok(Shape::Circle {
                center: [center_m[0] / dx, center_m[1] / dx],
                radius: 0.5 * diameter_m / dx,
            })
        }
        ObstacleSpec::Sphere { diameter_m, .. } => Err(LbmError::InvalidParameter {
            name: "obstacle.shape",
            value: diameter_m,
            expected: "a plate or a circle in the 2D mid-plane (a sphere needs the 3D tank: \
                       set flow.lbm.depth_m)",
        }),
    }
}
