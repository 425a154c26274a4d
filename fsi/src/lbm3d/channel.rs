//! The tank in three dimensions as a channel-flow study: the 2D channel's scenario keys
//! (`[flow.lbm]`, [`ChannelFlowParams`]) with the water's depth (`depth_m`), a floor and a
//! surface, on the D3Q19 lattice ([`Lbm3`]): a velocity inlet and a pressure outlet at the x
//! ends ([`OpenX`]), the side walls of `walls`, the floor (`floor`, no-slip by default) and
//! the free surface as a lid (`surface`, free-slip), absorbing layers ([`Sponge`]) and one
//! fixed obstacle ([`Shape3`], Bouzidi links, momentum-exchange force).
//!
//! A 2D obstacle means the same in 3D where it can: a `circle` is a vertical cylinder from the
//! floor to the surface (the tank's mast), a `plate` a plate of the same section spanning the
//! depth; `sphere` exists only here. Lengths are from the inlet (`x`), the lower side wall
//! (`y`) and the floor (`z`).
//!
//! Units are the 2D channel's ([`ChannelFlowParams::lattice_units`]: `dx` from
//! `cells_across`, `dt` from `lattice_velocity`), so that a 2D and a 3D run of one scenario
//! share their lattice and differ only by the third dimension; the inflow turbulence is the 2D
//! tank's generator in 3D ([`super::turbulence`]), and so is the convective outlet. Not yet in
//! 3D, and refused by key: a rotated plate, `smagorinsky-bgk` (use
//! `regularized-smagorinsky-bgk`, the 3D lattice's high-Reynolds operator) and the GPU.

use super::boundaries::{AxisBoundary, Wall, Walls3};
use super::collision::Operator3;
use super::fields::vorticity_and_q;
use super::moments::Fields3;
use super::vti::{Field, FieldData, ImageGeometry, VtiOptions, write_vti};
use super::{InletProfile3, Lbm3, Lbm3Error, OpenX, Shape3, Streaming};
use crate::fluid::Water;
use crate::lbm::channel_flow::{ChannelFlowParams, ObstacleSpec, OutletChoice, WallChoice};
use crate::lbm::domain::{Sponge, WallRule};
use crate::lbm::units::LatticeUnits;
use crate::lbm::{Operator, Outlet, Precision, Turbulence};
use std::io::Write;

/// The tank's lattice in its precision, to step it from outside.
#[derive(Debug)]
pub enum LatticeMut3<'a> {
    /// f32 populations.
    F32(&'a mut Lbm3<f32>),
    /// f64 populations.
    F64(&'a mut Lbm3<f64>),
}

/// The lattice in its storage precision.
#[derive(Debug, Clone)]
enum Lattice3 {
    F32(Lbm3<f32>),
    F64(Lbm3<f64>),
}

macro_rules! each {
    ($l:expr, $v:ident => $e:expr) => {
        match $l {
            Lattice3::F32($v) => $e,
            Lattice3::F64($v) => $e,
        }
    };
}

/// The obstacle with what its coefficients are normalised by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle3 {
    /// The shape in cell coordinates.
    pub shape: Shape3,
    /// Area facing the flow [m^2] (cylinder: diameter x depth; plate: thickness x depth;
    /// sphere: `pi d^2 / 4`).
    pub frontal_area_m2: f64,
    /// Reference length of its Reynolds number [m] (diameter, plate length).
    pub length_m: f64,
    /// Its centre [m] (from the inlet, the lower side wall, the floor; a cylinder's and a
    /// plate's at mid-depth).
    pub centre_m: [f64; 3],
}

/// The fields of one snapshot in physical units, `x` fastest then `y` then `z`, one value per
/// cell centre; zero in solid cells.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowVolume {
    /// Time of the snapshot [s].
    pub time_s: f64,
    /// Cells along x, y, z.
    pub dims: [usize; 3],
    /// Cell size [m].
    pub dx_m: f64,
    /// Velocity components [m/s].
    pub velocity_m_s: [Vec<f64>; 3],
    /// Pressure relative to the outlet's [Pa] (`c_s^2 (rho - 1)` in water's units).
    pub pressure_pa: Vec<f64>,
    /// Vorticity `curl u` [1/s].
    pub vorticity_1_s: [Vec<f64>; 3],
    /// Q-criterion `(|Omega|^2 - |S|^2) / 2` [1/s^2] (vortex cores where positive).
    pub q_criterion_1_s2: Vec<f64>,
}

/// A plane of the volume through cell centres.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane3 {
    /// The horizontal plane of layer `z` (`nx` x `ny` values).
    Xy {
        /// Layer index.
        z: usize,
    },
    /// The vertical plane of row `y` along the flow (`nx` x `nz` values).
    Xz {
        /// Row index.
        y: usize,
    },
}

/// Names of [`FlowVolume::plane_fields`]' fields, in order.
pub const PLANE_FIELDS: [&str; 8] = [
    "ux_m_s",
    "uy_m_s",
    "uz_m_s",
    "pressure_pa",
    "vorticity_x_1_s",
    "vorticity_y_1_s",
    "vorticity_z_1_s",
    "q_criterion_1_s2",
];

impl FlowVolume {
    /// The scalar fields in [`PLANE_FIELDS`]' order (the vectors by component).
    #[must_use]
    pub fn scalars(&self) -> [&[f64]; 8] {
        let [u, v, w] = &self.velocity_m_s;
        let [a, b, c] = &self.vorticity_1_s;
        [u, v, w, &self.pressure_pa, a, b, c, &self.q_criterion_1_s2]
    }

    /// The size of `plane` (columns along x, rows along y or z).
    #[must_use]
    pub const fn plane_size(&self, plane: Plane3) -> [usize; 2] {
        match plane {
            Plane3::Xy { .. } => [self.dims[0], self.dims[1]],
            Plane3::Xz { .. } => [self.dims[0], self.dims[2]],
        }
    }

    /// The fields of [`PLANE_FIELDS`] on `plane`, row-major with x fastest (rows: y for an
    /// x-y plane, z for an x-z one).
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] naming the plane for an index outside the volume.
    pub fn plane_fields(&self, plane: Plane3) -> Result<Vec<Vec<f32>>, Lbm3Error> {
        let [nx, ny, nz] = self.dims;
        let (name, index, n) = match plane {
            Plane3::Xy { z } => ("plane z", z, nz),
            Plane3::Xz { y } => ("plane y", y, ny),
        };
        if index >= n {
            return Err(Lbm3Error::InvalidParameter {
                name,
                value: index as f64,
                expected: "a layer inside the lattice",
            });
        }
        let cell = |x: usize, r: usize| match plane {
            Plane3::Xy { z } => (z * ny + r) * nx + x,
            Plane3::Xz { y } => (r * ny + y) * nx + x,
        };
        let rows = self.plane_size(plane)[1];
        Ok(self
            .scalars()
            .iter()
            .map(|f| {
                (0..rows)
                    .flat_map(|r| (0..nx).map(move |x| (x, r)))
                    .map(|(x, r)| f[cell(x, r)] as f32)
                    .collect()
            })
            .collect())
    }

    /// The volume as a `.vti` file: point data at the cell centres (origin `dx / 2` from the
    /// inlet, the lower side wall and the floor, spacing `dx`), `velocity_m_s`,
    /// `vorticity_1_s` (vectors), `pressure_pa`, `q_criterion_1_s2`.
    ///
    /// # Errors
    /// As [`write_vti`].
    pub fn write_vti<W: Write>(&self, w: &mut W, options: VtiOptions) -> Result<(), Lbm3Error> {
        let [u, v, ww] = &self.velocity_m_s;
        let [a, b, c] = &self.vorticity_1_s;
        let fields = [
            Field {
                name: "velocity_m_s",
                data: FieldData::Vector([u, v, ww]),
            },
            Field {
                name: "pressure_pa",
                data: FieldData::Scalar(&self.pressure_pa),
            },
            Field {
                name: "vorticity_1_s",
                data: FieldData::Vector([a, b, c]),
            },
            Field {
                name: "q_criterion_1_s2",
                data: FieldData::Scalar(&self.q_criterion_1_s2),
            },
        ];
        let h = 0.5 * self.dx_m;
        let geometry = ImageGeometry {
            points: self.dims,
            origin: [h, h, h],
            spacing: [self.dx_m; 3],
        };
        write_vti(w, &geometry, &fields, &[], options)
    }
}

/// The channel-flow study's tank in three dimensions (see the module documentation).
#[derive(Debug, Clone)]
pub struct ChannelFlow3 {
    params: ChannelFlowParams,
    units: LatticeUnits,
    nz: usize,
    depth_m: f64,
    water: Water,
    flow_speed_m_s: f64,
    lattice: Lattice3,
    obstacle: Option<Obstacle3>,
    /// The obstacle's force of the previous step (lattice units), for the two-step mean.
    previous_force: Option<[f64; 3]>,
}

fn invalid(name: &'static str, value: f64, expected: &'static str) -> Lbm3Error {
    Lbm3Error::InvalidParameter {
        name,
        value,
        expected,
    }
}

/// A wall of the choice, `None` when periodic.
const fn wall(choice: WallChoice) -> Option<Wall> {
    match choice {
        WallChoice::FreeSlip => Some(Wall::FreeSlip),
        WallChoice::NoSlip => Some(Wall::NoSlip),
        WallChoice::Periodic => None,
    }
}

/// The box's boundaries: side walls from `walls`, floor and surface from `floor`/`surface`
/// (both periodic or neither); x is opened by [`OpenX`].
fn walls3(p: &ChannelFlowParams) -> Result<Walls3, Lbm3Error> {
    let y = match p.walls {
        WallChoice::FreeSlip => AxisBoundary::FREE_SLIP,
        WallChoice::NoSlip => AxisBoundary::NO_SLIP,
        WallChoice::Periodic => AxisBoundary::Periodic,
    };
    let z = match (wall(p.floor), wall(p.surface)) {
        (Some(low), Some(high)) => AxisBoundary::Walls { low, high },
        (None, None) => AxisBoundary::Periodic,
        _ => {
            return Err(invalid(
                "floor",
                1.0,
                "periodic together with the surface, or neither periodic",
            ));
        }
    };
    Ok(Walls3 {
        x: AxisBoundary::NO_SLIP,
        y,
        z,
    })
}

/// The 2D operator of the units in 3D (the same relaxation time).
fn operator3(op: Operator) -> Result<Operator3, Lbm3Error> {
    match op {
        Operator::Bgk { tau } => Ok(Operator3::Bgk { tau }),
        Operator::Trt { tau, magic } => Ok(Operator3::Trt { tau, magic }),
        Operator::RegularizedBgk { tau } => Ok(Operator3::RegularizedBgk { tau }),
        Operator::RegularizedSmagorinskyBgk {
            tau,
            smagorinsky_constant,
        } => Ok(Operator3::RegularizedSmagorinskyBgk {
            tau,
            smagorinsky_constant,
        }),
        Operator::SmagorinskyBgk { .. } | Operator::IncompressibleTrt { .. } => Err(invalid(
            "operator",
            1.0,
            "bgk, trt, regularized-bgk or regularized-smagorinsky-bgk in 3D (the high-Reynolds \
             operator there is regularized-smagorinsky-bgk)",
        )),
    }
}

/// The obstacle in cell coordinates (cell centres at integers, `x_cell = x / dx - 1/2`),
/// checked to lie inside the tank.
fn obstacle3(
    o: ObstacleSpec,
    dx: f64,
    p: &ChannelFlowParams,
    depth_m: f64,
) -> Result<Obstacle3, Lbm3Error> {
    let cell = |m: f64| m / dx - 0.5;
    let inside = |c: [f64; 2], half: f64| {
        c[0] - half > 0.0
            && c[0] + half < p.length_m
            && c[1] - half > 0.0
            && c[1] + half < p.width_m
    };
    let positive = |name: &'static str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(invalid(name, v, "> 0"))
        }
    };
    match o {
        ObstacleSpec::Circle {
            center_m,
            diameter_m,
        } => {
            let d = positive("obstacle.diameter_m", diameter_m)?;
            if !inside(center_m, 0.5 * d) {
                return Err(invalid(
                    "obstacle.center_m",
                    center_m[0],
                    "a position that keeps the whole cylinder inside the tank",
                ));
            }
            Ok(Obstacle3 {
                shape: Shape3::CylinderZ {
                    centre: [cell(center_m[0]), cell(center_m[1])],
                    radius: 0.5 * d / dx,
                },
                frontal_area_m2: d * depth_m,
                length_m: d,
                centre_m: [center_m[0], center_m[1], 0.5 * depth_m],
            })
        }
        ObstacleSpec::Plate {
            center_m,
            length_m,
            thickness_m,
            angle_deg,
        } => {
            let l = positive("obstacle.length_m", length_m)?;
            let t = positive("obstacle.thickness_m", thickness_m)?;
            if angle_deg != 0.0 {
                return Err(invalid(
                    "obstacle.angle_deg",
                    angle_deg,
                    "0 in 3D (the 3D lattice's plate is a box aligned with the flow)",
                ));
            }
            if !inside(center_m, 0.5 * l.hypot(t)) {
                return Err(invalid(
                    "obstacle.center_m",
                    center_m[0],
                    "a position that keeps the whole plate inside the tank",
                ));
            }
            let nz = (depth_m / dx).round();
            Ok(Obstacle3 {
                shape: Shape3::Cuboid {
                    min: [
                        cell(center_m[0] - 0.5 * l),
                        cell(center_m[1] - 0.5 * t),
                        -1.0,
                    ],
                    max: [cell(center_m[0] + 0.5 * l), cell(center_m[1] + 0.5 * t), nz],
                },
                frontal_area_m2: t * depth_m,
                length_m: l,
                centre_m: [center_m[0], center_m[1], 0.5 * depth_m],
            })
        }
        ObstacleSpec::Sphere {
            center_m,
            diameter_m,
        } => {
            let d = positive("obstacle.diameter_m", diameter_m)?;
            let z = center_m[2];
            let fits = inside([center_m[0], center_m[1]], 0.5 * d)
                && z.is_finite()
                && z - 0.5 * d > 0.0
                && z + 0.5 * d < depth_m;
            if !fits {
                return Err(invalid(
                    "obstacle.center_m",
                    center_m[0],
                    "a position that keeps the whole sphere inside the tank (x from the inlet, \
                     y from the lower side wall, z from the floor)",
                ));
            }
            Ok(Obstacle3 {
                shape: Shape3::Sphere {
                    centre: [cell(center_m[0]), cell(center_m[1]), cell(z)],
                    radius: 0.5 * d / dx,
                },
                frontal_area_m2: core::f64::consts::FRAC_PI_4 * d * d,
                length_m: d,
                centre_m: center_m,
            })
        }
    }
}

/// The keys the tank checks before its units: the depth (returned), the speed, the duration
/// and the ramp.
fn check_keys(params: &ChannelFlowParams, flow_speed_m_s: f64) -> Result<f64, Lbm3Error> {
    let depth_m = params
        .depth_m
        .ok_or_else(|| invalid("depth_m", f64::NAN, "set for the 3D tank"))?;
    if !(depth_m.is_finite() && depth_m > 0.0) {
        return Err(invalid("depth_m", depth_m, "finite and > 0"));
    }
    if !(flow_speed_m_s.is_finite() && flow_speed_m_s >= 0.0) {
        return Err(invalid("flow speed [m/s]", flow_speed_m_s, ">= 0"));
    }
    if !(params.duration_s.is_finite() && params.duration_s > 0.0) {
        return Err(invalid("duration_s", params.duration_s, "> 0"));
    }
    if !(params.ramp_s.is_finite() && params.ramp_s >= 0.0) {
        return Err(invalid("ramp_s", params.ramp_s, ">= 0"));
    }
    Ok(depth_m)
}

impl ChannelFlow3 {
    /// Sets the tank up for one flow speed on the CPU in `params.precision`, its two
    /// population lattices within `memory_limit_bytes`, starting in uniform flow (or at rest,
    /// ramped over `ramp_s`).
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] naming the key (`depth_m`, `floor`, `operator`,
    /// `turbulence`, `outlet`, `obstacle.*`, `duration_s`, `ramp_s`, `sponge_m`, ...); the 2D
    /// units' Mach, tau and resolution checks ([`Lbm3Error::Units`]); the lattice's own
    /// checks (tau for the 3D operator, memory: [`Lbm3Error::TooLarge`]).
    pub fn new(
        params: &ChannelFlowParams,
        flow_speed_m_s: f64,
        water: Water,
        memory_limit_bytes: u64,
    ) -> Result<Self, Lbm3Error> {
        check_keys(params, flow_speed_m_s)?;
        let units = params.lattice_units(flow_speed_m_s, water)?;
        Self::with_units(params, units, flow_speed_m_s, water, memory_limit_bytes)
    }

    /// [`Self::new`] on lattice units decided by the caller (the fish tank ties the lattice
    /// step to the body step, [`crate::coupling::tank3d`]).
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn with_units(
        params: &ChannelFlowParams,
        units: LatticeUnits,
        flow_speed_m_s: f64,
        water: Water,
        memory_limit_bytes: u64,
    ) -> Result<Self, Lbm3Error> {
        let depth_m = check_keys(params, flow_speed_m_s)?;
        let operator = operator3(units.operator)?;
        let dx = units.dx_m;
        let nz_f = (depth_m / dx).round();
        if !(3.0..1e9).contains(&nz_f) {
            return Err(Lbm3Error::Resolution {
                name: "depth_m / dx",
                cells: nz_f.max(0.0) as usize,
                min: 3,
            });
        }
        let nz = nz_f as usize;
        let walls = walls3(params)?;
        let obstacle = params
            .obstacle
            .map(|o| obstacle3(o, dx, params, depth_m))
            .transpose()?;
        let sponge = {
            let [a, b] = params.sponge_m;
            if !(a.is_finite() && b.is_finite() && a >= 0.0 && b >= 0.0) {
                return Err(invalid("sponge_m", a.min(b), ">= 0"));
            }
            let cells = |m: f64| (m / dx).round() as usize;
            let (a, b) = (cells(a), cells(b));
            (a + b > 0).then_some(Sponge {
                inlet_cells: a,
                outlet_cells: b,
                strength: params.sponge_strength,
            })
        };
        let u_in = units.velocity_to_lattice(flow_speed_m_s);
        let open = OpenX {
            inlet: InletProfile3::Uniform { u: u_in },
            ramp_steps: units.steps_for(params.ramp_s),
            outlet: match params.outlet {
                OutletChoice::Pressure => Outlet::Pressure,
                OutletChoice::Convective => Outlet::Convective,
            },
        };
        let u0 = if params.ramp_s > 0.0 { 0.0 } else { u_in };
        let turbulence = match params.turbulence {
            None => None,
            Some(t) => {
                if !(t.length_scale_m.is_finite() && t.length_scale_m > 0.0) {
                    return Err(invalid(
                        "turbulence.length_scale_m",
                        t.length_scale_m,
                        "> 0",
                    ));
                }
                Some(Turbulence {
                    intensity: t.intensity,
                    length_scale: t.length_scale_m / dx,
                    seed: t.seed,
                })
            }
        };
        let dims = [units.nx, units.ny, nz];
        macro_rules! build {
            ($t:ty) => {{
                let mut l = Lbm3::<$t>::with_streaming(
                    dims,
                    operator,
                    walls,
                    [0.0; 3],
                    Streaming::TwoLattices,
                    memory_limit_bytes,
                )?;
                l.set_open_x(open)?;
                // a tank already running: uniform flow (an impulsive start of the obstacle,
                // whose cells set_obstacles puts at rest)
                l.init_equilibrium(|_| (1.0, [u0, 0.0, 0.0]));
                if let Some(o) = &obstacle {
                    l.set_obstacles(&[o.shape], WallRule::Bouzidi)?;
                }
                l.set_sponge(sponge)?;
                l.set_inflow_turbulence(turbulence)?;
                l
            }};
        }
        let lattice = match params.precision {
            Precision::F32 => Lattice3::F32(build!(f32)),
            Precision::F64 => Lattice3::F64(build!(f64)),
            Precision::F16 => {
                return Err(invalid(
                    "precision",
                    16.0,
                    "f32 or f64 in 3D (packed f16 is a GPU storage, and the 3D tank runs on \
                     the CPU)",
                ));
            }
        };
        Ok(Self {
            params: params.clone(),
            units,
            nz,
            depth_m,
            water,
            flow_speed_m_s,
            lattice,
            obstacle,
            previous_force: None,
        })
    }

    /// The lattice units (`nx`, `ny` and the step; `nz` is [`Self::dims`]' third).
    #[must_use]
    pub const fn units(&self) -> &LatticeUnits {
        &self.units
    }

    /// Cells along x, y, z.
    #[must_use]
    pub const fn dims(&self) -> [usize; 3] {
        [self.units.nx, self.units.ny, self.nz]
    }

    /// The scenario's channel keys.
    #[must_use]
    pub const fn params(&self) -> &ChannelFlowParams {
        &self.params
    }

    /// The water's depth [m].
    #[must_use]
    pub const fn depth_m(&self) -> f64 {
        self.depth_m
    }

    /// The inflow speed [m/s].
    #[must_use]
    pub const fn flow_speed_m_s(&self) -> f64 {
        self.flow_speed_m_s
    }

    /// The obstacle, if any.
    #[must_use]
    pub const fn obstacle(&self) -> Option<&Obstacle3> {
        self.obstacle.as_ref()
    }

    /// The 3D operator the lattice runs.
    #[must_use]
    pub fn operator(&self) -> Operator3 {
        each!(&self.lattice, l => l.operator())
    }

    /// Bytes per cell of the population lattices.
    #[must_use]
    pub fn bytes_per_cell(&self) -> f64 {
        each!(&self.lattice, l => l.bytes_per_cell())
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        each!(&self.lattice, l => l.steps())
    }

    /// Simulated time [s].
    #[must_use]
    pub fn time_s(&self) -> f64 {
        self.steps() as f64 * self.units.dt_s
    }

    /// Steps of `duration_s`.
    #[must_use]
    pub fn total_steps(&self) -> u64 {
        self.units.steps_for(self.params.duration_s).max(1)
    }

    /// Advances `n` steps and returns the obstacle's force of each [N] (the mean of the step
    /// and the one before, as the 2D channel reports it: the momentum exchange of one step
    /// carries the lattice's period-2 oscillation); zeros without an obstacle.
    pub fn advance_recording_forces(&mut self, n: u64) -> Vec<[f64; 3]> {
        let (dx, dt) = (self.units.dx_m, self.units.dt_s);
        let scale = self.water.density_kg_m3 * dx.powi(4) / (dt * dt);
        let mut out = Vec::with_capacity(usize::try_from(n).unwrap_or(0));
        for _ in 0..n {
            let f = each!(&mut self.lattice, l => {
                l.step();
                l.obstacle_forces().first().copied().unwrap_or([0.0; 3])
            });
            let mean = self
                .previous_force
                .map_or(f, |p| core::array::from_fn(|a| 0.5 * (f[a] + p[a])));
            self.previous_force = Some(f);
            out.push(mean.map(|v| v * scale));
        }
        out
    }

    /// The lattice itself, in its precision (the fish tank steps it with the body's surface).
    pub fn lattice_mut(&mut self) -> LatticeMut3<'_> {
        match &mut self.lattice {
            Lattice3::F32(l) => LatticeMut3::F32(l),
            Lattice3::F64(l) => LatticeMut3::F64(l),
        }
    }

    /// Refuses a lattice that has diverged.
    ///
    /// # Errors
    /// [`Lbm3Error::Diverged`] with the time when a population is not finite.
    pub fn check_finite(&self) -> Result<(), Lbm3Error> {
        if each!(&self.lattice, l => l.is_finite()) {
            Ok(())
        } else {
            Err(Lbm3Error::Diverged {
                time_s: self.time_s(),
            })
        }
    }

    /// `(c_D, c_L, c_Z)` of a force [N]: `2 F / (rho U^2 A)` on the obstacle's frontal area
    /// (NaN at rest or without an obstacle); `c_L` across the tank (y), `c_Z` upwards.
    #[must_use]
    pub fn coefficients_of(&self, f: [f64; 3]) -> [f64; 3] {
        let area = self.obstacle.map_or(0.0, |o| o.frontal_area_m2);
        let q = 0.5 * self.water.density_kg_m3 * self.flow_speed_m_s.powi(2) * area;
        if q > 0.0 {
            f.map(|v| v / q)
        } else {
            [f64::NAN; 3]
        }
    }

    /// The lattice's density and velocity now (lattice units).
    #[must_use]
    pub fn fields(&self) -> Fields3 {
        each!(&self.lattice, l => l.macroscopic())
    }

    /// The flow now in physical units, with the vorticity and the Q-criterion (central
    /// differences under the box's walls, [`super::fields`]); solid cells zeroed.
    #[must_use]
    pub fn volume(&self) -> FlowVolume {
        let fields = self.fields();
        let walls = each!(&self.lattice, l => l.walls());
        let (omega, q) = vorticity_and_q(&fields, walls);
        let (dx, dt) = (self.units.dx_m, self.units.dt_s);
        let v = dx / dt;
        let p_scale = super::lattice::CS2 * self.water.density_kg_m3 * v * v;
        let solid =
            |c: usize| each!(&self.lattice, l => l.obstacles().is_some_and(|t| t.is_solid(c)));
        let mask: Vec<bool> = (0..fields.cells()).map(solid).collect();
        let scaled = |a: &[f64], s: f64| -> Vec<f64> {
            a.iter()
                .zip(&mask)
                .map(|(x, &m)| if m { 0.0 } else { x * s })
                .collect()
        };
        let p: Vec<f64> = fields.rho.iter().map(|r| r - 1.0).collect();
        FlowVolume {
            time_s: self.time_s(),
            dims: fields.dims(),
            dx_m: dx,
            velocity_m_s: [
                scaled(&fields.ux, v),
                scaled(&fields.uy, v),
                scaled(&fields.uz, v),
            ],
            pressure_pa: scaled(&p, p_scale),
            vorticity_1_s: [
                scaled(&omega[0], 1.0 / dt),
                scaled(&omega[1], 1.0 / dt),
                scaled(&omega[2], 1.0 / dt),
            ],
            q_criterion_1_s2: scaled(&q, 1.0 / (dt * dt)),
        }
    }

    /// The layer index of height `z_m` above the floor, or `None` outside the water.
    #[must_use]
    pub fn layer_of(&self, z_m: f64) -> Option<usize> {
        index_of(z_m, self.units.dx_m, self.nz)
    }

    /// The row index of distance `y_m` from the lower side wall, or `None` outside the tank.
    #[must_use]
    pub fn row_of(&self, y_m: f64) -> Option<usize> {
        index_of(y_m, self.units.dx_m, self.units.ny)
    }
}

/// The cell of coordinate `m` on an axis of `n` cells of `dx` from 0.
fn index_of(m: f64, dx: f64, n: usize) -> Option<usize> {
    let i = (m / dx).floor();
    (m.is_finite() && i >= 0.0 && i < n as f64).then_some(i as usize)
}
