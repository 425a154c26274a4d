//! The absorbing layers at the inlet and the outlet ([`Sponge`]): their checks, their columns
//! and rates, and the relaxation of one step.

use crate::lbm::LbmError;
use crate::lbm::lattice::{Q, equilibrium};
use crate::lbm::storage::{Populations, Real};

/// Absorbing ("sponge") layers: in the first `inlet_cells` and last `outlet_cells` columns the
/// post-collision populations relax towards the equilibrium of the inflow state (density 1,
/// the inlet velocity of the row), `f <- f + sigma(s) (f^eq - f)` with
/// `sigma = strength s^2` rising from 0 to `strength` across the layer (Israeli & Orszag, J.
/// Comput. Phys. 41, 115, 1981; for lattice Boltzmann Xu & Sagaut, J. Comput. Phys. 245, 14,
/// 2013). At the tank's Reynolds numbers the molecular viscosity damps almost nothing, and
/// the pressure waves that the start and the shedding send out (the lattice's sound speed is
/// `dx / (sqrt 3 dt)`, a few m/s, not water's 1500) would otherwise resonate between the
/// reflecting inlet and outlet and destabilise the run; the layers absorb them and the wake.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sponge {
    /// Layer width at the inlet (cells).
    pub inlet_cells: usize,
    /// Layer width at the outlet (cells).
    pub outlet_cells: usize,
    /// Largest relaxation rate per step, in (0, 1].
    pub strength: f64,
}

impl Sponge {
    /// Checks the strength and the layers' widths against an `nx`-cell channel.
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`] for a strength outside (0, 1] or layers that take half the
    /// channel's length or more.
    pub(super) fn validate(&self, nx: usize) -> Result<(), LbmError> {
        if !(self.strength > 0.0 && self.strength <= 1.0) {
            return Err(LbmError::InvalidParameter {
                name: "sponge.strength",
                value: self.strength,
                expected: "in (0, 1]",
            });
        }
        if self.inlet_cells + self.outlet_cells >= nx / 2 {
            return Err(LbmError::InvalidParameter {
                name: "sponge width (cells)",
                value: (self.inlet_cells + self.outlet_cells) as f64,
                expected: "less than half the channel's length",
            });
        }
        Ok(())
    }

    /// The layers' columns of an `nx`-cell channel with their rates `strength s^2`, `s` the
    /// depth of the column centre into the layer (0 at its inner edge, 1 at the channel's end).
    pub(super) fn columns(&self, nx: usize) -> Vec<(usize, f64)> {
        (0..self.inlet_cells)
            .map(|x| (x, 1.0 - (x as f64 + 0.5) / self.inlet_cells as f64))
            .chain((nx - self.outlet_cells..nx).map(|x| {
                let depth =
                    (x as f64 + 0.5 - (nx - self.outlet_cells) as f64) / self.outlet_cells as f64;
                (x, depth)
            }))
            .map(|(x, depth)| (x, self.strength * depth * depth))
            .collect()
    }
}

/// Relaxes the populations of the sponge columns towards the inflow equilibrium of their
/// row (rows in parallel).
pub(super) fn relax<T: Real>(
    dst: &mut Populations<T>,
    columns: &[(usize, f64)],
    inflow: &[(f64, f64)],
    solid: &[bool],
) {
    use rayon::prelude::*;
    let (nx, ny) = (dst.nx(), dst.ny());
    let mut rows = dst.planes_mut().map(|p| p.chunks_mut(nx));
    let rows: Vec<[&mut [T]; Q]> = (0..ny)
        .map(|_| core::array::from_fn(|i| rows[i].next().unwrap_or_default()))
        .collect();
    rows.into_par_iter().enumerate().for_each(|(y, row)| {
        let (ux, uy) = inflow[y];
        let feq = equilibrium(1.0, ux, uy);
        for &(x, sigma) in columns {
            if solid[y * nx + x] {
                continue;
            }
            for i in 0..Q {
                let f = row[i][x].to_f64();
                row[i][x] = T::from_f64(f + sigma * (feq[i] - f));
            }
        }
    });
}
