//! The moments of a D3Q19 state: [`Fields3`] (density and the Guo velocity of every cell) and
//! the one per-cell read-out both [`Lbm3::macroscopic`](super::Lbm3::macroscopic) and the tests
//! use.

use super::boundaries::Walls3;
use super::kernel;
use super::lattice::{C, Q};
use super::storage::Populations3;
use crate::lbm::storage::Real;
use rayon::prelude::*;

/// Macroscopic fields, `x` fastest then `y` then `z`, lattice units.
#[derive(Debug, Clone, PartialEq)]
pub struct Fields3 {
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Cells along z.
    pub nz: usize,
    /// Density.
    pub rho: Vec<f64>,
    /// Velocity x (Guo: including half the force).
    pub ux: Vec<f64>,
    /// Velocity y.
    pub uy: Vec<f64>,
    /// Velocity z.
    pub uz: Vec<f64>,
}

impl Fields3 {
    /// `[nx, ny, nz]`.
    #[must_use]
    pub const fn dims(&self) -> [usize; 3] {
        [self.nx, self.ny, self.nz]
    }

    /// Number of cells.
    #[must_use]
    pub const fn cells(&self) -> usize {
        self.nx * self.ny * self.nz
    }

    /// Linear index of cell (`x`, `y`, `z`).
    #[must_use]
    #[inline]
    pub const fn index(&self, x: usize, y: usize, z: usize) -> usize {
        (z * self.ny + y) * self.nx + x
    }

    /// The velocity of cell `c` (linear index).
    #[must_use]
    #[inline]
    pub fn velocity(&self, c: usize) -> [f64; 3] {
        [self.ux[c], self.uy[c], self.uz[c]]
    }
}

/// `[rho, ux, uy, uz]` of streamed populations `g` under the uniform force `force`:
/// `u = (sum_i c_i g_i + F/2) / rho` (Guo et al. 2002).
#[must_use]
pub fn cell_moments(g: &[f64; Q], force: [f64; 3]) -> [f64; 4] {
    let mut m = [0.0; 4];
    for (i, gi) in g.iter().enumerate() {
        m[0] += gi;
        for a in 0..3 {
            m[a + 1] += gi * f64::from(C[i][a]);
        }
    }
    let rho = m[0];
    for a in 0..3 {
        m[a + 1] = (m[a + 1] + 0.5 * force[a]) / rho;
    }
    m
}

/// Density and velocity of the state `f`: the streamed populations of every cell (pulled
/// through `walls` as the sweep pulls them), their density and Guo velocity. Cells in
/// parallel, collected in order: the same numbers for any thread count.
#[must_use]
pub fn fields_of<T: Real>(f: &Populations3<T>, walls: Walls3, force: [f64; 3]) -> Fields3 {
    fields_with(f.dims(), force, |r| kernel::gather(f, walls, r))
}

/// [`fields_of`] with the streamed populations of cell `r` from `gather(r)` (the in-place
/// lattice's swapped layout keeps them elsewhere).
#[must_use]
pub fn fields_with<T: Real>(
    dims: [usize; 3],
    force: [f64; 3],
    gather: impl Fn([usize; 3]) -> [T; Q] + Sync,
) -> Fields3 {
    let [nx, ny, nz] = dims;
    let moments: Vec<[f64; 4]> = (0..nx * ny * nz)
        .into_par_iter()
        .map(|c| {
            let r = [c % nx, (c / nx) % ny, c / (nx * ny)];
            cell_moments(&gather(r).map(T::to_f64), force)
        })
        .collect();
    let column = |k: usize| moments.iter().map(|m| m[k]).collect::<Vec<f64>>();
    Fields3 {
        nx,
        ny,
        nz,
        rho: column(0),
        ux: column(1),
        uy: column(2),
        uz: column(3),
    }
}
