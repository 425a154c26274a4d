//! One D3Q19 lattice step with an immersed surface of prescribed marker velocities: the 2D
//! [`super::immersed`] step in three dimensions. The velocity before forcing is read at the
//! cells under the markers' kernels (`u* = (j + F_uniform / 2) / rho`,
//! [`Lbm3::moments_at`]), multi-direct forcing ([`crate::ibm3d::forcing`]) finds the force
//! density that brings the markers to their velocities, the lattice takes it as local force
//! densities for the step, and the body receives the opposite force (Newton's third law,
//! exact: the fluid's total force is minus the markers'). Force spread onto cells inside a
//! fixed obstacle goes into the obstacle ([`ImmersedStep3::absorbed_by_obstacles`]).
//!
//! Lattice units.

use crate::ibm::{DeltaKernel, IbmError};
use crate::ibm3d::{Grid3, Surface, Transfer3, multi_direct_forcing3};
use crate::lbm::storage::Real;
use crate::lbm3d::{Lbm3, Lbm3Error};

/// Why a 3D coupled step failed.
#[derive(Debug, thiserror::Error)]
pub enum CouplingError3 {
    /// The lattice refused its input.
    #[error(transparent)]
    Lattice(#[from] Lbm3Error),
    /// The immersed boundary refused its input.
    #[error(transparent)]
    Ibm(#[from] IbmError),
}

/// An immersed surface and how it is forced.
#[derive(Debug, Clone, PartialEq)]
pub struct ImmersedSurface {
    /// Markers with their areas and velocities (lattice units).
    pub surface: Surface,
    /// Interpolation and spreading kernel.
    pub kernel: DeltaKernel,
    /// Forcing iterations per step.
    pub iterations: usize,
    /// Multi-direct forcing's relaxation (1: Wang, Fan & Luo's scheme).
    pub relaxation: f64,
}

/// What one coupled step gave.
#[derive(Debug, Clone, PartialEq)]
pub struct ImmersedStep3 {
    /// Hydrodynamic force on the body (lattice units): minus what the fluid and the fixed
    /// obstacles received.
    pub force_on_body: [f64; 3],
    /// The part of the spread force that fell on cells inside fixed obstacles.
    pub absorbed_by_obstacles: [f64; 3],
    /// Hydrodynamic force per unit area at each marker.
    pub force_per_area: Vec<[f64; 3]>,
    /// Largest no-slip error `|U - I u|` at the markers after the forcing.
    pub no_slip_error: f64,
}

/// One lattice step of `lbm` with `body` moving at its markers' velocities.
///
/// # Errors
/// [`CouplingError3`] from the lattice (a refused force cell, an in-place lattice) or the
/// immersed boundary (a marker outside the box, a bad relaxation).
pub fn step_with_surface<T: Real>(
    lbm: &mut Lbm3<T>,
    body: &ImmersedSurface,
) -> Result<ImmersedStep3, CouplingError3> {
    let dims = lbm.dims();
    let grid = Grid3::for_walls(dims, lbm.walls(), lbm.open_x().is_some())?;
    let transfer = Transfer3::new(body.kernel, grid, &body.surface)?;
    let touched = transfer.cells();
    let moments = lbm.moments_at(touched)?;
    let forcing = multi_direct_forcing3(
        &transfer,
        &moments,
        body.surface.velocities(),
        body.iterations,
        body.relaxation,
    )?;
    let [nx, ny, _] = dims;
    let mut absorbed = [0.0; 3];
    let mut cells: Vec<([usize; 3], [f64; 3])> = Vec::with_capacity(touched.len());
    for (&c, &f) in touched.iter().zip(&forcing.fluid_force_density) {
        if f == [0.0; 3] {
            continue;
        }
        if lbm.obstacles().is_some_and(|t| t.is_solid(c)) {
            for a in 0..3 {
                absorbed[a] += f[a];
            }
        } else {
            cells.push(([c % nx, (c / nx) % ny, c / (nx * ny)], f));
        }
    }
    let mut total = absorbed;
    for (_, f) in &cells {
        for a in 0..3 {
            total[a] += f[a];
        }
    }
    lbm.set_local_forces(&cells)?;
    lbm.step();
    Ok(ImmersedStep3 {
        force_on_body: total.map(|v| -v),
        absorbed_by_obstacles: absorbed,
        force_per_area: forcing.body_force_per_area,
        no_slip_error: forcing
            .no_slip_error
            .last()
            .copied()
            .unwrap_or(forcing.initial_no_slip_error),
    })
}
