//! One lattice step with an immersed body: the velocity before forcing is read from the lattice
//! (its local forces of the previous step removed: `u* = (j + F_uniform / 2) / rho`),
//! multi-direct forcing finds the force density that brings the markers to their velocities
//! (Wang, Fan & Luo, J. Comput. Phys. 227, 2008; with Guo's `u = u* + f / (2 rho)`), the lattice
//! takes it as local force densities for the step, and the body receives the opposite force
//! (Newton's third law, exact: the fluid's total force is minus the markers').
//!
//! Lattice units. A marker's kernel may reach the cells next to the inlet, the outlet or a
//! Bouzidi obstacle (the lattice's boundary pass collides them under their local force, on the
//! CPU and the GPU alike), and cells inside a fixed obstacle: those read the obstacle's rest and
//! the force spread onto them goes into the obstacle ([`ImmersedStep::absorbed_by_obstacles`]).
//! So a beam clamped to a cylinder is closed up to the cylinder's surface; dropping the
//! markers there leaves a slot through the beam's root, a base bleed that damped the
//! Turek-Hron FSI3 flapping by 16 % (docs/validation/turek-hron.md §4).

use crate::ibm::{
    DeltaKernel, ForcingScheme, Grid, IbmError, Markers, Transfer, multi_direct_forcing,
};
use crate::lbm::{LatticeSolver, LbmError};
use crate::profile::{self, Part};

/// Why a coupled step failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CouplingError {
    /// The lattice refused or diverged.
    #[error(transparent)]
    Lattice(#[from] LbmError),
    /// The immersed boundary refused its input.
    #[error(transparent)]
    Ibm(#[from] IbmError),
}

/// An immersed body: its markers and how it is forced.
#[derive(Debug, Clone, PartialEq)]
pub struct ImmersedBody {
    /// Markers (positions in lattice units, about a cell apart).
    pub markers: Markers,
    /// Interpolation and spreading kernel.
    pub kernel: DeltaKernel,
    /// Forcing iterations per step.
    pub iterations: usize,
    /// Forcing scheme.
    pub scheme: ForcingScheme,
}

/// What one coupled step gave.
#[derive(Debug, Clone, PartialEq)]
pub struct ImmersedStep {
    /// Hydrodynamic force on the body (lattice units, per unit depth): minus what the
    /// fluid and the fixed obstacles received.
    pub force_on_body: [f64; 2],
    /// The part of the spread force that fell on cells inside fixed obstacles (lattice units,
    /// per unit depth): the body pushes the obstacle there, not the fluid.
    pub absorbed_by_obstacles: [f64; 2],
    /// Hydrodynamic force per unit length at each marker.
    pub force_per_length: Vec<[f64; 2]>,
    /// Largest no-slip error `|U - I u|` at the markers after the forcing.
    pub no_slip_error: f64,
}

/// Reusable full-size fields for [`step_with_body_in`]: only the cells under the markers'
/// kernels are written each step (from [`LatticeSolver::macroscopic_at`], so a GPU lattice
/// sends back those cells, not the whole field).
#[derive(Debug, Clone, Default)]
pub struct ImmersedScratch {
    ux: Vec<f64>,
    uy: Vec<f64>,
    rho: Vec<f64>,
}

/// One lattice step with `body` moving at `marker_velocities` (one per marker).
///
/// # Errors
/// [`CouplingError`] from the lattice (a refused force cell, a device error) or the immersed
/// boundary (a marker outside the grid, wrong lengths).
pub fn step_with_body(
    lattice: &mut dyn LatticeSolver,
    body: &ImmersedBody,
    marker_velocities: &[[f64; 2]],
) -> Result<ImmersedStep, CouplingError> {
    step_with_body_in(
        lattice,
        body,
        marker_velocities,
        &mut ImmersedScratch::default(),
    )
}

/// [`step_with_body`] with reusable `scratch` (what a long coupled run uses).
///
/// # Errors
/// As [`step_with_body`].
pub fn step_with_body_in(
    lattice: &mut dyn LatticeSolver,
    body: &ImmersedBody,
    marker_velocities: &[[f64; 2]],
    scratch: &mut ImmersedScratch,
) -> Result<ImmersedStep, CouplingError> {
    let (nx, ny) = (lattice.nx(), lattice.ny());
    let placement = profile::span(Part::MarkerPlacement);
    let walls = lattice
        .domain()
        .map_or(crate::lbm::Boundaries::Periodic, |d| d.channel().walls);
    let grid = Grid::for_boundaries(nx, ny, walls)?;
    let transfer = Transfer::new(body.kernel, grid, &body.markers)?;
    drop(placement);
    let interpolation = profile::span(Part::Interpolation);
    // the velocity before this step's forcing: without the previous step's local forces
    lattice.set_local_forces(&[])?;
    let touched = transfer.cells();
    let moments = lattice.macroscopic_at(touched)?;
    if scratch.ux.len() != nx * ny {
        scratch.ux = vec![0.0; nx * ny];
        scratch.uy = vec![0.0; nx * ny];
        scratch.rho = vec![1.0; nx * ny];
    }
    for (&c, m) in touched.iter().zip(&moments) {
        scratch.rho[c] = m[0];
        scratch.ux[c] = m[1];
        scratch.uy[c] = m[2];
    }
    // Guo's half-force velocity shift is F / (2 rho) with the lattice's density, but
    // F / 2 for He & Luo's incompressible model (its velocity is j, not j / rho): dividing by
    // the density field there over-forces wherever rho > 1 (a bar started at rho = 1.05
    // diverged in 400 steps; docs/validation/turek-hron.md §9)
    drop(interpolation);
    let forcing_span = profile::span(Part::Forcing);
    let density = if lattice.operator().is_incompressible() {
        crate::ibm::Density::Uniform(1.0)
    } else {
        crate::ibm::Density::Field(&scratch.rho)
    };
    let forcing = multi_direct_forcing(
        &transfer,
        &scratch.ux,
        &scratch.uy,
        density,
        marker_velocities,
        body.iterations,
        body.scheme,
    )?;
    drop(forcing_span);
    let spreading = profile::span(Part::Spreading);
    let mut absorbed = [0.0; 2];
    let mut cells: Vec<((usize, usize), [f64; 2])> = Vec::with_capacity(touched.len());
    for (&c, &f) in touched.iter().zip(&forcing.fluid_force_density) {
        if f[0] == 0.0 && f[1] == 0.0 {
            continue;
        }
        let (x, y) = (c % nx, c / nx);
        if lattice.domain().is_some_and(|d| d.is_solid(x, y)) {
            absorbed[0] += f[0];
            absorbed[1] += f[1];
        } else {
            cells.push(((x, y), f));
        }
    }
    let mut total = absorbed;
    for (_, f) in &cells {
        total[0] += f[0];
        total[1] += f[1];
    }
    lattice.set_local_forces(&cells)?;
    drop(spreading);
    lattice.step()?;
    Ok(ImmersedStep {
        force_on_body: [-total[0], -total[1]],
        absorbed_by_obstacles: absorbed,
        force_per_length: forcing.body_force_per_length,
        no_slip_error: forcing
            .no_slip_error
            .last()
            .copied()
            .unwrap_or(forcing.initial_no_slip_error),
    })
}
