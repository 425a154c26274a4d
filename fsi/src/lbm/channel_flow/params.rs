//! `[flow.lbm]`: the channel in physical units, as a scenario writes it, and the lattice units
//! it maps to.

use super::super::collision::DEFAULT_SMAGORINSKY_CONSTANT;
use super::super::storage::Precision;
use super::super::units::{LatticeUnits, OperatorKind, PhysicalChannel};
use super::super::{BackendChoice, LbmError};
use crate::fluid::Water;
use serde::{Deserialize, Serialize};

/// `[flow.lbm]`: the channel in physical units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChannelFlowParams {
    /// Length of the simulated test section along the flow [m].
    pub length_m: f64,
    /// Width of the test section across the flow (the mid-plane's extent) [m].
    pub width_m: f64,
    /// Cells across the width (sets `dx`).
    pub cells_across: usize,
    /// Lattice velocity of `velocity_scale_m_s` (Mach = lattice velocity * sqrt 3).
    pub lattice_velocity: f64,
    /// The physical velocity that maps to `lattice_velocity` [m/s].
    pub velocity_scale_m_s: f64,
    /// Collision operator.
    pub operator: OperatorChoice,
    /// Smagorinsky constant (for `smagorinsky-bgk`, `regularized-smagorinsky-bgk`).
    pub smagorinsky_constant: f64,
    /// TRT magic parameter (for `trt`).
    pub magic: f64,
    /// Storage precision of the populations: `f32`, `f64` (CPU only) or `f16` (GPU only).
    pub precision: Precision,
    /// Side walls.
    pub walls: WallChoice,
    /// Outflow condition.
    pub outlet: OutletChoice,
    /// Smooth start of the inflow from rest over this time [s]; 0 (default): the channel
    /// starts in uniform flow at the inflow speed (the obstacle starts impulsively).
    pub ramp_s: f64,
    /// Inflow turbulence (none when absent).
    pub turbulence: Option<TurbulenceSpec>,
    /// A fixed obstacle (none when absent).
    pub obstacle: Option<ObstacleSpec>,
    /// Simulated time per run [s].
    pub duration_s: f64,
    /// Absorbing layer widths at the inlet and the outlet [m] (0 disables a layer).
    pub sponge_m: [f64; 2],
    /// Largest relaxation rate of the absorbing layers per step.
    pub sponge_strength: f64,
    /// Where the lattice runs: `auto` (a hardware GPU if there is one), `cpu`, `gpu`
    /// (overridden by `--backend`).
    pub backend: BackendChoice,
    /// The water's depth [m]: set, the tank is three-dimensional
    /// ([`crate::lbm3d::ChannelFlow3`], the channel-flow study only); absent, the lattice is
    /// the tank's horizontal mid-plane.
    pub depth_m: Option<f64>,
    /// The tank's floor in 3D (no-slip by default; periodic only with a periodic surface).
    pub floor: WallChoice,
    /// The free surface in 3D, as a lid (free-slip by default: no shear, no flux).
    pub surface: WallChoice,
}

impl Default for ChannelFlowParams {
    fn default() -> Self {
        Self {
            length_m: 1.6,
            width_m: 0.6,
            cells_across: 300,
            lattice_velocity: 0.05,
            velocity_scale_m_s: 0.326,
            operator: OperatorChoice::SmagorinskyBgk,
            smagorinsky_constant: DEFAULT_SMAGORINSKY_CONSTANT,
            magic: 0.25,
            precision: Precision::F32,
            walls: WallChoice::FreeSlip,
            outlet: OutletChoice::Pressure,
            ramp_s: 0.0,
            turbulence: None,
            obstacle: None,
            duration_s: 5.0,
            sponge_m: [0.05, 0.2],
            sponge_strength: 0.1,
            backend: BackendChoice::Auto,
            depth_m: None,
            floor: WallChoice::NoSlip,
            surface: WallChoice::FreeSlip,
        }
    }
}

impl ChannelFlowParams {
    /// The channel in physical units for a run at `flow_speed_m_s`: `lattice_velocity` is the
    /// lattice velocity of the larger of `velocity_scale_m_s` and the flow speed.
    #[must_use]
    pub fn physical_channel(&self, flow_speed_m_s: f64, water: Water) -> PhysicalChannel {
        PhysicalChannel {
            length_m: self.length_m,
            height_m: self.width_m,
            cells_across: self.cells_across,
            viscosity_m2_s: water.kinematic_viscosity_m2_s,
            velocity_m_s: self.velocity_scale_m_s.max(flow_speed_m_s),
            lattice_velocity: self.lattice_velocity,
        }
    }

    /// The collision operator the units are checked for.
    #[must_use]
    pub fn operator_kind(&self) -> OperatorKind {
        match self.operator {
            OperatorChoice::Bgk => OperatorKind::Bgk,
            OperatorChoice::Trt => OperatorKind::Trt { magic: self.magic },
            OperatorChoice::SmagorinskyBgk => OperatorKind::SmagorinskyBgk {
                smagorinsky_constant: self.smagorinsky_constant,
            },
            OperatorChoice::RegularizedBgk => OperatorKind::RegularizedBgk,
            OperatorChoice::RegularizedSmagorinskyBgk => OperatorKind::RegularizedSmagorinskyBgk {
                smagorinsky_constant: self.smagorinsky_constant,
            },
        }
    }

    /// The lattice units of a plain channel run at `flow_speed_m_s` (dx from
    /// `cells_across`, dt from `lattice_velocity`), with their checks.
    ///
    /// # Errors
    /// The Mach, tau and resolution checks of [`PhysicalChannel::lattice_units`].
    pub fn lattice_units(
        &self,
        flow_speed_m_s: f64,
        water: Water,
    ) -> Result<LatticeUnits, LbmError> {
        self.physical_channel(flow_speed_m_s, water)
            .lattice_units(self.operator_kind())
    }
}

/// Collision operator names of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OperatorChoice {
    /// BGK (blows up at the tank's Reynolds numbers at useful resolutions).
    Bgk,
    /// TRT.
    Trt,
    /// Smagorinsky LES-BGK.
    SmagorinskyBgk,
    /// Recursive-regularised BGK.
    RegularizedBgk,
    /// Recursive-regularised BGK with the Smagorinsky eddy viscosity.
    RegularizedSmagorinskyBgk,
}

/// Side walls of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallChoice {
    /// Specular reflection (the walls' thin boundary layers are not resolved).
    FreeSlip,
    /// Half-way bounce-back.
    NoSlip,
    /// Periodic across (an unbounded row of bodies).
    Periodic,
}

/// Outflow of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OutletChoice {
    /// Anti-bounce-back at the reference pressure.
    Pressure,
    /// Convective outflow.
    Convective,
}

/// `[flow.lbm.turbulence]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TurbulenceSpec {
    /// Intensity `u'_rms / U`.
    pub intensity: f64,
    /// Integral length scale [m].
    pub length_scale_m: f64,
    /// Seed of the random modes.
    #[serde(default)]
    pub seed: u64,
}

/// `[flow.lbm.obstacle]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, tag = "shape", rename_all = "kebab-case")]
pub enum ObstacleSpec {
    /// A rectangular plate.
    Plate {
        /// Centre from the inlet and the lower wall [m].
        center_m: [f64; 2],
        /// Length along its axis [m].
        length_m: f64,
        /// Thickness [m].
        thickness_m: f64,
        /// Angle of its axis to the flow [deg].
        #[serde(default)]
        angle_deg: f64,
    },
    /// A circular cylinder (in the 3D tank: vertical, from the floor to the surface).
    Circle {
        /// Centre [m].
        center_m: [f64; 2],
        /// Diameter [m].
        diameter_m: f64,
    },
    /// A sphere (the 3D tank only).
    Sphere {
        /// Centre from the inlet, the lower side wall and the floor [m].
        center_m: [f64; 3],
        /// Diameter [m].
        diameter_m: f64,
    },
}
