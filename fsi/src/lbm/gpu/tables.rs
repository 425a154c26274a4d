//! The channel's boundary pass as flat tables for the device ([`DeviceTables`]): the CPU's
//! precomputed rules ([`Domain`]), geometry and absorbing layers flattened into the buffers
//! `shaders/lbm_d2q9.wgsl` reads, so that both paths run one precomputation.

use crate::lbm::domain::{Domain, Outlet, Rule};
use crate::lbm::lattice::{CX, CY, Q, W};

/// One population rule of a boundary cell as the GPU reads it (`Rule` in
/// `shaders/lbm_d2q9.wgsl`, 32 bytes): kind 0 pull, 1 interpolated link, 2 inlet, 3 outlet.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct DeviceRule {
    /// 0 pull, 1 link, 2 inlet, 3 outlet.
    pub kind: u32,
    /// Source plane.
    pub plane: u32,
    /// Source cell.
    pub cell: u32,
    /// Obstacle of a link.
    pub obstacle: u32,
    /// Coefficient of `f*_opp(i)(x_f)`.
    pub a: f32,
    /// Coefficient of `f*_plane(cell)`.
    pub b: f32,
    /// Coefficient of `f*_i(x_f)`.
    pub c: f32,
    /// Padding.
    pub pad: u32,
}

/// The channel's boundary pass as flat tables ([`DeviceTables::of`]; the default: a plain box
/// without boundary cells, obstacles or layers).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DeviceTables {
    /// Row-major index of each boundary cell.
    pub cells: Vec<u32>,
    /// Nine rules per boundary cell.
    pub rules: Vec<DeviceRule>,
    /// Cells inside obstacles.
    pub solid_cells: Vec<u32>,
    /// Absorbing-layer cells: (cell, row, sigma as f32 bits, 0).
    pub sponge: Vec<[u32; 4]>,
    /// The outlet is convective (else anti-bounce-back pressure).
    pub convective: bool,
    /// Convective outlet speed (the inflow's mean).
    pub outlet_speed: f64,
    /// Whether there is an inlet.
    pub has_inlet: bool,
    /// Per obstacle, the rest part `-sum_links 2 w_i c_i` of the momentum exchange.
    pub rest_momentum: Vec<[f64; 2]>,
}

impl DeviceTables {
    /// The boundary pass of `domain` flattened for the GPU path: the same rules, geometry and
    /// layers.
    #[must_use]
    pub fn of(domain: &Domain) -> Self {
        let cells = domain.boundary_cells();
        let (nx, ny) = (domain.nx(), domain.ny());
        let mut rules = Vec::with_capacity(cells.len() * Q);
        let mut rest_momentum = vec![[0.0; 2]; domain.forces().len()];
        for c in cells {
            for (i, r) in c.rules.iter().enumerate() {
                rules.push(match *r {
                    Rule::Pull { plane, cell } => DeviceRule {
                        kind: 0,
                        plane: u32::from(plane),
                        cell,
                        ..DeviceRule::default()
                    },
                    Rule::Link {
                        a,
                        b,
                        plane,
                        cell,
                        c,
                        obstacle,
                    } => {
                        // the device sums the deviation from rest of f_i + f*_opp; its rest
                        // part 2 w_i, summed here in f64, is added back on the host
                        let k = usize::from(obstacle);
                        rest_momentum[k][0] -= f64::from(CX[i]) * 2.0 * W[i];
                        rest_momentum[k][1] -= f64::from(CY[i]) * 2.0 * W[i];
                        DeviceRule {
                            kind: 1,
                            plane: u32::from(plane),
                            cell,
                            obstacle: u32::from(obstacle),
                            a: a as f32,
                            b: b as f32,
                            c: c as f32,
                            pad: 0,
                        }
                    }
                    Rule::Inlet => DeviceRule {
                        kind: 2,
                        ..DeviceRule::default()
                    },
                    Rule::Outlet => DeviceRule {
                        kind: 3,
                        ..DeviceRule::default()
                    },
                });
            }
        }
        let sponge = if domain.inlet_state().is_some() {
            (0..ny)
                .flat_map(|y| domain.sponge_columns().iter().map(move |&(x, s)| (x, y, s)))
                .filter(|&(x, y, _)| !domain.is_solid(x, y))
                .map(|(x, y, sigma)| [(y * nx + x) as u32, y as u32, (sigma as f32).to_bits(), 0])
                .collect()
        } else {
            Vec::new()
        };
        Self {
            cells: cells.iter().map(|c| c.y * nx as u32 + c.x).collect(),
            rules,
            solid_cells: domain.solid_cells().to_vec(),
            sponge,
            convective: domain.channel().outlet == Outlet::Convective,
            outlet_speed: domain
                .inlet_state()
                .map_or(0.0, |s| s.inlet().profile.mean()),
            has_inlet: domain.inlet_state().is_some(),
            rest_momentum,
        }
    }
}
