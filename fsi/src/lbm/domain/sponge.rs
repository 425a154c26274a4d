//! The absorbing layers at the inlet and the outlet ([`Sponge`]): their checks, their columns
//! and rates, and the relaxation of one step.

use crate::lbm::LbmError;
use crate::lbm::lattice::{Q, equilibrium};
use crate::lbm::storage::Real;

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
    pub(crate) fn validate(&self, nx: usize) -> Result<(), LbmError> {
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
    pub(crate) fn columns(&self, nx: usize) -> Vec<(usize, f64)> {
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

/// The layers' columns laid out for the sweep: contiguous runs with their rates (so that a
/// row's relaxation is a vectorisable loop per population, inside the bulk sweep while the
/// row is in cache) and the rows where a solid cell lies inside a layer (relaxed cell by
/// cell, skipping it).
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct SpongeLayers {
    runs: Vec<(usize, Vec<f64>)>,
    solid_rows: Vec<bool>,
}

impl SpongeLayers {
    /// From [`Sponge::columns`] over an `nx` x `ny` channel with its solid mask.
    pub(super) fn new(columns: &[(usize, f64)], nx: usize, ny: usize, solid: &[bool]) -> Self {
        let mut runs: Vec<(usize, Vec<f64>)> = Vec::new();
        for &(x, sigma) in columns {
            match runs.last_mut() {
                Some((x0, rates)) if *x0 + rates.len() == x => rates.push(sigma),
                _ => runs.push((x, vec![sigma])),
            }
        }
        let solid_rows = (0..ny)
            .map(|y| columns.iter().any(|&(x, _)| solid[y * nx + x]))
            .collect();
        Self { runs, solid_rows }
    }

    pub(super) fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// Relaxes row `y` of the post-collision populations (`row[i]` the row of plane `i`)
    /// towards the equilibrium of the row's inflow, `f <- f + sigma (f^eq - f)` in the storage
    /// precision (the GPU's sponge pass does the same in f32): with f64 arithmetic on f32
    /// storage the two conversions per value kept the loop at half the vector width, 6.5 % of
    /// a coupled run's time (docs/lbm.md §6).
    pub(super) fn relax_row<T: Real>(
        &self,
        y: usize,
        row: &mut [&mut [T]; Q],
        inflow: (f64, f64),
        solid: &[bool],
    ) {
        /// Rates converted per block, on the stack.
        const BLOCK: usize = 64;
        let feq = equilibrium(1.0, inflow.0, inflow.1).map(T::from_f64);
        let nx = row[0].len();
        for (x0, rates) in &self.runs {
            let x1 = x0 + rates.len();
            if self.solid_rows[y] {
                for (x, &sigma) in (*x0..x1).zip(rates) {
                    if !solid[y * nx + x] {
                        let sigma = T::from_f64(sigma);
                        for (plane, &e) in row.iter_mut().zip(&feq) {
                            let f = plane[x];
                            plane[x] = f + sigma * (e - f);
                        }
                    }
                }
                continue;
            }
            for (b, block) in rates.chunks(BLOCK).enumerate() {
                let mut sigma = [T::ZERO; BLOCK];
                for (s, &r) in sigma.iter_mut().zip(block) {
                    *s = T::from_f64(r);
                }
                let start = x0 + b * BLOCK;
                for (plane, &e) in row.iter_mut().zip(&feq) {
                    for (v, &s) in plane[start..start + block.len()].iter_mut().zip(&sigma) {
                        let f = *v;
                        *v = f + s * (e - f);
                    }
                }
            }
        }
    }
}
