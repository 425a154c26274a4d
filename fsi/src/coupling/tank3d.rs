//! The fish in the 3D lattice-Boltzmann tank (issue 20): a [`FlowModel`] whose flow is the
//! tank in three dimensions ([`ChannelFlow3`], `[flow.lbm]` with `depth_m`) with the body's
//! surface immersed in it ([`ImmersedRod3`]: the rod's sections swept along its deforming
//! midline with the elements' frames, loads back as force per node and couple per element).
//!
//! It follows the 2D tank ([`super::tank`]) step for step: the lattice step tied to the body
//! step ([`sub_cycle`], at least two lattice steps per body step, the body step at most
//! [`MAX_BODY_STEP_S`]), the body read at the interval's start and the interval's mean loads
//! held over it (explicit, staggered), the strip added-mass stabilisation ([`AddedMassCorrection`]
//! with `k rho pi h^2 / 4` per length: the strip value overstates the 3D added mass 3.8 to 6.8
//! times (docs/ibm3d.md §4), which is the stable side, `|m_true - m_a| < m_body + m_a`, at the
//! cost of lagging a larger difference), the divergence check every `check_every_steps`.
//!
//! **Frame.** The body frame has its origin at the head clamp on the mast, x downstream, y
//! lateral, z up; `mount_m` places that point in the tank (from the inlet, from the lower side
//! wall, from the floor).

use serde::{Deserialize, Serialize};

use super::immersed3::CouplingError3;
use super::rod3d::{Coupling3Report, ElementSection, Immersed3Params, ImmersedRod3, LatticeFrame3};
use super::tank::{HeldLoads, check_body_step, check_stabilisation, coupled_channel};
use crate::flow::{
    BodyView, FieldChannel, FieldFrame, FieldGrid, FlowError, FlowModel, Loads, check_body,
};
use crate::fluid::Water;
use crate::ibm::IbmError;
use crate::lbm::domain::WallRule;
use crate::lbm::{ChannelFlowParams, LatticeUnits, LbmError};
use crate::lbm3d::{ChannelFlow3, LatticeMut3, Lbm3Error, PLANE_FIELDS, Plane3, Shape3};
use crate::profile::{self, Part};

/// The body in the 3D tank: placement, checks, stabilisation, forcing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Tank3Params {
    /// Where the head clamp sits in the tank: from the inlet, from the lower side wall, from
    /// the floor [m]. Default: 0.3 m behind the inlet (at most half the tank), centred across,
    /// at mid-depth.
    pub mount_m: Option<[f64; 3]>,
    /// Lattice steps between divergence checks (a full pass over the lattice each).
    pub check_every_steps: u64,
    /// The strip added-mass stabilisation of the 2D tank ([`super::tank::TankParams`]); the
    /// body must carry the same added mass (`body.hydrodynamic_added_mass`).
    pub added_mass_stabilisation: bool,
    /// The modelled added mass as a multiple of the strip value (the body's
    /// `hydrodynamic_added_mass_factor` must be the same).
    pub added_mass_factor: f64,
    /// The share `chi` of the body's carried rotary inertia the flow gives back
    /// ([`TankBody3::rotary_added_inertia_kg_m`], `chi I_a (alpha . d) d`). 1 cancels it for
    /// the long roll and pitch modes, whose water the body carries, but leaves the short ones
    /// (an element's wavelength, whose water escapes round the edges) with only the sheet's own
    /// inertia against a lagged correction: the 2,0 preset fin diverged at 0.19 s with 1. 0
    /// leaves the long modes twice as heavy. 1/2 gives both an amplification of about 1/2 per
    /// body step (docs/ibm3d.md §5).
    pub rotary_correction: f64,
    /// The mast that holds the head clamp: a vertical cylinder of this diameter [m] from the
    /// clamp's height up through the surface, its downstream face [`MAST_GAP_CELLS`] cells
    /// upstream of the clamp (the immersed surface's kernel keeps clear of the solid cells).
    /// None: no mast (the fish alone in the stream).
    pub mast_diameter_m: Option<f64>,
    /// The surface's forcing.
    pub forcing: Immersed3Params,
}

/// The gap between the mast's downstream face and the head clamp [cells]: the 4-point
/// kernel's half-width, so that no marker forces a solid cell.
pub const MAST_GAP_CELLS: f64 = 2.0;

impl Default for Tank3Params {
    fn default() -> Self {
        Self {
            mount_m: None,
            check_every_steps: 500,
            added_mass_stabilisation: true,
            added_mass_factor: 1.0,
            rotary_correction: 0.5,
            mast_diameter_m: None,
            forcing: Immersed3Params::default(),
        }
    }
}

/// The channel with the mast's solid cells and links set (Bouzidi's interpolated bounce-back).
fn with_mast(
    flow: Result<ChannelFlow3, Lbm3Error>,
    mast: Option<Shape3>,
) -> Result<ChannelFlow3, Lbm3Error> {
    let mut flow = flow?;
    if let Some(shape) = mast {
        match flow.lattice_mut() {
            LatticeMut3::F32(l) => l.set_obstacles(&[shape], WallRule::Bouzidi)?,
            LatticeMut3::F64(l) => l.set_obstacles(&[shape], WallRule::Bouzidi)?,
        }
    }
    Ok(flow)
}

fn lattice_error(time_s: f64, e: Lbm3Error) -> FlowError {
    match e {
        Lbm3Error::InvalidParameter {
            name,
            value,
            expected,
        } => FlowError::InvalidParameter {
            name,
            value,
            expected,
        },
        Lbm3Error::Units(LbmError::InvalidParameter {
            name,
            value,
            expected,
        }) => FlowError::InvalidParameter {
            name,
            value,
            expected,
        },
        Lbm3Error::Diverged { .. } => FlowError::Diverged {
            time_s,
            cause: e.to_string(),
        },
        other => FlowError::Setup(other.to_string()),
    }
}

/// What the 3D tank needs of the body beyond its view: its cross-sections and the rotary
/// inertia it carries for the stabilisation (both one per element; `flowtank_sim`'s
/// `FishBody::element_sections` and `FishBody::rotary_added_inertia_kg_m`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TankBody3 {
    /// The elements' cross-sections.
    pub sections: Vec<ElementSection>,
    /// The added moments of inertia per length about each element's directors `[d1, d2, d3]`
    /// the body carries [kg m].
    pub rotary_added_inertia_kg_m: Vec<[f64; 3]>,
}

/// The 3D lattice-Boltzmann tank as a flow model.
///
/// Like the 2D tank it keeps [`FlowModel::set_free_stream_m_s`]'s refusal (its inflow, start
/// field and layers are set up for one speed).
pub struct LbmTank3 {
    channel: ChannelFlowParams,
    units: LatticeUnits,
    tank: Tank3Params,
    sections: Vec<ElementSection>,
    rotary_inertia_kg_m: Vec<[f64; 3]>,
    water: Water,
    flow_speed_m_s: f64,
    memory_limit_bytes: u64,
    lattice_steps_per_body_step: u64,
    mount_m: [f64; 3],
    flow: ChannelFlow3,
    rod: Option<ImmersedRod3>,
    held: HeldLoads,
    report: Option<Coupling3Report>,
    pending: Option<FlowError>,
    rotary: RotaryCorrection,
    /// The mast's shape in cell coordinates, set again on every reset.
    mast: Option<Shape3>,
}

/// The rotations' half of the stabilisation: the body carries added moments of inertia per
/// length about each element's directors (`FishBody::rotary_added_inertia_kg_m`: the sheets'
/// roll, and the water the diffuse interface drags along a sheet in pitch), and the flow hands
/// it the lattice's couple plus `chi L sum_j I_j (alpha . d_j) d_j`, `alpha` the element's angular
/// acceleration over the previous body step. A thin fin is a hundredth as heavy in roll as the
/// water it turns: without this its explicit coupling diverges.
#[derive(Debug, Clone, Default)]
struct RotaryCorrection {
    previous: Option<(f64, Vec<[f64; 3]>)>,
}

impl RotaryCorrection {
    fn apply(
        &mut self,
        body: &BodyView<'_>,
        share: f64,
        inertia_kg_m: &[[f64; 3]],
        couples: &mut [[f64; 3]],
    ) {
        let Some(frames) = body.frames else {
            return;
        };
        if let Some((t0, w0)) = &self.previous
            && body.time_s > *t0
            && w0.len() == frames.len()
            && couples.len() == frames.len()
            && inertia_kg_m.len() == frames.len()
        {
            let dt = body.time_s - t0;
            for (k, f) in frames.iter().enumerate() {
                let w = f.angular_velocity_rad_s;
                let alpha: [f64; 3] = core::array::from_fn(|i| (w[i] - w0[k][i]) / dt);
                let (x0, x1) = (body.positions_m[k], body.positions_m[k + 1]);
                let len = (0..3).map(|i| (x1[i] - x0[i]).powi(2)).sum::<f64>().sqrt();
                for (d, inertia) in f.directors.iter().zip(inertia_kg_m[k]) {
                    let about = (0..3).map(|i| alpha[i] * d[i]).sum::<f64>();
                    for i in 0..3 {
                        couples[k][i] += share * inertia * len * about * d[i];
                    }
                }
            }
        }
        self.previous = Some((
            body.time_s,
            frames.iter().map(|f| f.angular_velocity_rad_s).collect(),
        ));
    }
}

impl std::fmt::Debug for LbmTank3 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LbmTank3")
            .field("dims", &self.flow.dims())
            .field(
                "lattice_steps_per_body_step",
                &self.lattice_steps_per_body_step,
            )
            .field("mount_m", &self.mount_m)
            .finish_non_exhaustive()
    }
}

impl LbmTank3 {
    /// The tank of `channel` (with `depth_m`) at `flow_speed_m_s` for `body` stepping at
    /// `body_dt_s`, its lattices within `memory_limit_bytes`.
    ///
    /// # Errors
    /// [`FlowError::InvalidParameter`] naming the key (`body.time_step_s`, `flow.immersed.*`,
    /// the lattice's `depth_m`, `cells_across`, ...); [`FlowError::Setup`] for a tank that does
    /// not fit the memory limit or the units' checks.
    pub fn new(
        channel: &ChannelFlowParams,
        tank: Tank3Params,
        body: TankBody3,
        flow_speed_m_s: f64,
        water: Water,
        body_dt_s: f64,
        memory_limit_bytes: u64,
    ) -> Result<Self, FlowError> {
        let bad =
            |name: &'static str, value: f64, expected: &'static str| FlowError::InvalidParameter {
                name,
                value,
                expected,
            };
        check_body_step(body_dt_s)?;
        tank.forcing.validate().map_err(|e| match e {
            IbmError::InvalidParameter {
                name,
                value,
                expected,
            } => bad(name, value, expected),
            other => FlowError::Setup(other.to_string()),
        })?;
        check_stabilisation(
            tank.added_mass_factor,
            tank.check_every_steps,
            "in (0, 10] (1 is the default in 3D)",
        )?;
        let chi = tank.rotary_correction;
        if !(chi.is_finite() && (0.0..=1.0).contains(&chi)) {
            return Err(bad(
                "flow.immersed.rotary_correction",
                chi,
                "in [0, 1] (1/2 is the default)",
            ));
        }
        let TankBody3 {
            sections,
            rotary_added_inertia_kg_m: rotary_inertia_kg_m,
        } = body;
        if rotary_inertia_kg_m.len() != sections.len() {
            return Err(FlowError::BadBody(format!(
                "{} rotary inertias for {} cross-sections: one per element",
                rotary_inertia_kg_m.len(),
                sections.len()
            )));
        }
        if let Some(bad_value) = rotary_inertia_kg_m
            .iter()
            .flatten()
            .copied()
            .find(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(bad(
                "body rotary added inertia [kg m]",
                bad_value,
                "finite and >= 0",
            ));
        }
        let depth_m = channel.depth_m.unwrap_or(f64::NAN);
        if !(depth_m.is_finite() && depth_m > 0.0) {
            return Err(bad("depth_m", depth_m, "set and > 0 for the 3D tank"));
        }
        let (lattice_steps_per_body_step, physical) =
            coupled_channel(channel, flow_speed_m_s, water, body_dt_s)?;
        let units = physical
            .lattice_units(channel.operator_kind())
            .map_err(|e| lattice_error(0.0, Lbm3Error::Units(e)))?;
        let mount_m = tank.mount_m.unwrap_or([
            0.3_f64.min(0.5 * channel.length_m),
            0.5 * channel.width_m,
            0.5 * depth_m,
        ]);
        let names = [
            "flow.immersed.mount_m[0]",
            "flow.immersed.mount_m[1]",
            "flow.immersed.mount_m[2]",
        ];
        for ((&m, extent), name) in mount_m
            .iter()
            .zip([channel.length_m, channel.width_m, depth_m])
            .zip(names)
        {
            if !(m.is_finite() && m > 0.0 && m < extent) {
                return Err(bad(
                    name,
                    m,
                    "inside the tank (0 < x < length_m, 0 < y < width_m, 0 < z < depth_m)",
                ));
            }
        }
        let dx = channel.width_m / channel.cells_across as f64;
        let mast = match tank.mast_diameter_m {
            None => None,
            Some(d) => {
                let r = 0.5 * d;
                let x = mount_m[0] - r - MAST_GAP_CELLS * dx;
                let across = mount_m[1] - r > 0.0 && mount_m[1] + r < channel.width_m;
                if !(d.is_finite() && d > 0.0 && x - r > 0.0 && across) {
                    return Err(bad(
                        "flow.immersed.mast_diameter_m",
                        d,
                        "> 0, the mast inside the tank (clear of the inlet and both side walls) \
                         upstream of the head clamp",
                    ));
                }
                // cell coordinates: cell centres at integers, x_cell = x / dx - 1/2
                Some(Shape3::MastZ {
                    centre: [x / dx - 0.5, mount_m[1] / dx - 0.5],
                    radius: r / dx,
                    bottom: mount_m[2] / dx - 0.5,
                })
            }
        };
        let flow = with_mast(
            ChannelFlow3::with_units(channel, units, flow_speed_m_s, water, memory_limit_bytes),
            mast,
        )
        .map_err(|e| lattice_error(0.0, e))?;
        Ok(Self {
            channel: channel.clone(),
            units,
            tank,
            sections,
            rotary_inertia_kg_m,
            water,
            flow_speed_m_s,
            memory_limit_bytes,
            lattice_steps_per_body_step,
            mount_m,
            flow,
            rod: None,
            held: HeldLoads::default(),
            report: None,
            pending: None,
            rotary: RotaryCorrection::default(),
            mast,
        })
    }

    /// The lattice units (after the sub-cycling adjustment of the time step).
    #[must_use]
    pub const fn units(&self) -> &LatticeUnits {
        self.flow.units()
    }

    /// Lattice steps per body step.
    #[must_use]
    pub const fn lattice_steps_per_body_step(&self) -> u64 {
        self.lattice_steps_per_body_step
    }

    /// The last coupled interval's report.
    #[must_use]
    pub const fn last_report(&self) -> Option<Coupling3Report> {
        self.report
    }

    /// The largest no-slip error (relative) and momentum-balance error since the last reset.
    #[must_use]
    pub const fn worst_errors(&self) -> (f64, f64) {
        self.held.worst_errors()
    }

    /// The head clamp's position in the tank [m].
    #[must_use]
    pub const fn mount_m(&self) -> [f64; 3] {
        self.mount_m
    }

    /// The tank's flow (time, fields, volumes).
    pub fn channel_flow(&mut self) -> &mut ChannelFlow3 {
        &mut self.flow
    }

    /// The immersed rod (its sections and last loads), once the first body step has built it.
    #[must_use]
    pub const fn rod(&self) -> Option<&ImmersedRod3> {
        self.rod.as_ref()
    }

    fn frame(&self) -> LatticeFrame3 {
        let u = self.flow.units();
        LatticeFrame3 {
            origin_m: self.mount_m.map(|m| -m),
            dx_m: u.dx_m,
            dt_s: u.dt_s,
            density_kg_m3: self.water.density_kg_m3,
        }
    }

    fn coupling_error(time_s: f64, e: CouplingError3) -> FlowError {
        match e {
            CouplingError3::Lattice(e) => lattice_error(time_s, e),
            CouplingError3::Ibm(_) => FlowError::BadBody(format!(
                "at t = {time_s:.4} s the immersed surface could not be forced: {e} (is the \
                 body inside the tank? see flow.immersed.mount_m and flow.lbm.length_m, \
                 width_m, depth_m)"
            )),
        }
    }

    fn advance_rod(&mut self, body: &BodyView<'_>) -> Result<(), FlowError> {
        let steps = self.lattice_steps_per_body_step;
        let Some(rod) = self.rod.as_mut() else {
            return Err(FlowError::BadBody("the immersed rod is missing".into()));
        };
        let result = match self.flow.lattice_mut() {
            LatticeMut3::F32(l) => rod.advance(l, body, steps),
            LatticeMut3::F64(l) => rod.advance(l, body, steps),
        };
        let report = result.map_err(|e| Self::coupling_error(body.time_s, e))?;
        self.report = Some(report);
        let due = self.held.keep(
            rod.loads(),
            report.no_slip_error,
            report.momentum_balance_error,
            steps,
            self.tank.check_every_steps,
        );
        if due {
            let _t = profile::span(Part::FiniteCheck);
            self.flow
                .check_finite()
                .map_err(|e| lattice_error(body.time_s, e))?;
        }
        Ok(())
    }
}

impl FlowModel for LbmTank3 {
    fn name(&self) -> &'static str {
        "lbm3d"
    }

    fn free_stream_m_s(&self) -> f64 {
        self.flow_speed_m_s
    }

    fn compute_loads(&mut self, body: &BodyView<'_>, loads: &mut Loads) -> Result<(), FlowError> {
        if let Some(e) = self.pending.take() {
            return Err(e);
        }
        check_body(body, loads)?;
        if self.rod.is_none() {
            let elements = body.positions_m.len() - 1;
            if self.sections.len() != elements {
                return Err(FlowError::BadBody(format!(
                    "{} cross-sections for a body of {elements} elements: one per element",
                    self.sections.len()
                )));
            }
            let mut rod = ImmersedRod3::new(self.sections.clone(), self.tank.forcing, self.frame())
                .map_err(|e| Self::coupling_error(body.time_s, e.into()))?;
            rod.set_reference_speed(self.flow_speed_m_s);
            self.rod = Some(rod);
        }
        self.advance_rod(body)?;
        let stabilisation = self
            .tank
            .added_mass_stabilisation
            .then_some(self.tank.added_mass_factor);
        self.held
            .hand_over(body, loads, stabilisation, self.water.density_kg_m3)?;
        if self.tank.added_mass_stabilisation {
            self.rotary.apply(
                body,
                self.tank.rotary_correction,
                &self.rotary_inertia_kg_m,
                &mut loads.couple_n_m,
            );
        }
        Ok(())
    }

    fn reset(&mut self) {
        if self.flow.steps() > 0 {
            match with_mast(
                ChannelFlow3::with_units(
                    &self.channel,
                    self.units,
                    self.flow_speed_m_s,
                    self.water,
                    self.memory_limit_bytes,
                ),
                self.mast,
            ) {
                Ok(flow) => self.flow = flow,
                Err(e) => self.pending = Some(lattice_error(0.0, e)),
            }
        }
        self.rod = None;
        self.held = HeldLoads::default();
        self.report = None;
        self.rotary = RotaryCorrection::default();
    }

    /// The horizontal plane through the head clamp (velocity, pressure, the vorticity vector
    /// with its vertical component as `vorticity_1_s`, Q): the whole volume is the `.vti`
    /// snapshots' job.
    fn flow_field(&mut self) -> Result<Option<FieldFrame>, FlowError> {
        let time_s = self.flow.time_s();
        let Some(z) = self.flow.layer_of(self.mount_m[2]) else {
            return Ok(None);
        };
        let volume = self.flow.volume();
        let plane = volume
            .plane_fields(Plane3::Xy { z })
            .map_err(|e| lattice_error(time_s, e))?;
        let [nx, ny, _] = volume.dims;
        let dx = volume.dx_m;
        Ok(Some(FieldFrame {
            time_s,
            grid: FieldGrid {
                cells: [nx, ny, 1],
                spacing_m: dx,
                origin_m: [
                    -self.mount_m[0],
                    -self.mount_m[1],
                    z as f64 * dx - self.mount_m[2],
                ],
            },
            channels: PLANE_FIELDS
                .iter()
                .zip(plane)
                .map(|(&name, values)| FieldChannel {
                    // the plane's normal vorticity under the 2D tank's name, which the wake
                    // analysis reads
                    name: if name == "vorticity_z_1_s" {
                        "vorticity_1_s"
                    } else {
                        name
                    },
                    values,
                })
                .collect(),
        }))
    }
}
