//! Absorbing layers at the open x ends of the 3D lattice: the 2D tank's [`Sponge`] (the same
//! widths, rate profile `strength s^2` and relaxation `f <- f + sigma (f^eq - f)` towards the
//! inflow's equilibrium; Israeli & Orszag 1981, Xu & Sagaut 2013), applied to every `(y, z)`
//! row of the layers' columns after the sweep, in the storage precision.
//!
//! The pass is pointwise, so it runs in parallel over the nineteen planes and gives the same
//! bits for any thread count. Solid cells (an obstacle reaching into a layer) are skipped.

use super::Lbm3Error;
use super::lattice::{Q, equilibrium};
use super::obstacle::ObstacleTables;
use super::open::OpenX;
use super::storage::Populations3;
use crate::lbm::domain::Sponge;
use crate::lbm::storage::Real;
use rayon::prelude::*;

/// The layers laid out for the pass: contiguous column runs with their rates.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct SpongeLayers3 {
    pub(super) sponge: Sponge,
    runs: Vec<(usize, Vec<f64>)>,
}

impl SpongeLayers3 {
    /// The layers of `sponge` over an `nx`-cell-long lattice.
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] naming `sponge.strength` or `sponge width (cells)`, as
    /// the 2D channel refuses them.
    pub(super) fn new(sponge: Sponge, nx: usize) -> Result<Self, Lbm3Error> {
        sponge.validate(nx).map_err(|e| match e {
            crate::lbm::LbmError::InvalidParameter {
                name,
                value,
                expected,
            } => Lbm3Error::InvalidParameter {
                name,
                value,
                expected,
            },
            _ => Lbm3Error::InvalidParameter {
                name: "sponge",
                value: f64::NAN,
                expected: "valid absorbing layers",
            },
        })?;
        let mut runs: Vec<(usize, Vec<f64>)> = Vec::new();
        for (x, sigma) in sponge.columns(nx) {
            match runs.last_mut() {
                Some((x0, rates)) if *x0 + rates.len() == x => rates.push(sigma),
                _ => runs.push((x, vec![sigma])),
            }
        }
        Ok(Self { sponge, runs })
    }

    /// Relaxes the post-collision populations `f` of the step taken at `step` towards the
    /// equilibrium of `open`'s inflow (density 1, the inlet's ramped velocity on the row's
    /// `(y, z)`), skipping `obstacles`' solid cells.
    pub(super) fn relax<T: Real>(
        &self,
        f: &mut Populations3<T>,
        open: &OpenX,
        step: u64,
        fluctuation: Option<&[[f64; 3]]>,
        obstacles: Option<&ObstacleTables>,
    ) {
        let [nx, ny, nz] = f.dims();
        let ramp = open.ramp(step);
        let uniform =
            matches!(open.inlet, super::InletProfile3::Uniform { .. }) && fluctuation.is_none();
        // the row's inflow: the mean profile plus the inlet's fluctuation on it (as the 2D
        // layers relax towards the row's turbulent inflow)
        let feq_at = |y: usize, z: usize| -> [T; Q] {
            let du = fluctuation.map_or([0.0; 3], |p| p[z * ny + y]);
            let u = [
                ramp * (open.inlet.at(y as f64, z as f64, ny, nz) + du[0]),
                ramp * du[1],
                ramp * du[2],
            ];
            equilibrium(1.0, u).map(T::from_f64)
        };
        let feq_uniform = feq_at(0, 0);
        let rates: Vec<(usize, Vec<T>)> = self
            .runs
            .iter()
            .map(|(x0, r)| (*x0, r.iter().map(|&s| T::from_f64(s)).collect()))
            .collect();
        // rows whose layer cells include a solid one are relaxed cell by cell, the others
        // as vectorisable runs
        let solid_rows: Vec<bool> = match obstacles {
            None => Vec::new(),
            Some(t) => (0..ny * nz)
                .map(|r| {
                    self.runs
                        .iter()
                        .any(|(x0, rt)| (*x0..x0 + rt.len()).any(|x| t.is_solid(r * nx + x)))
                })
                .collect(),
        };
        let planes = f.planes_mut();
        planes.into_par_iter().enumerate().for_each(|(i, plane)| {
            for z in 0..nz {
                for y in 0..ny {
                    let e = if uniform {
                        feq_uniform[i]
                    } else {
                        feq_at(y, z)[i]
                    };
                    let row = (z * ny + y) * nx;
                    for (x0, sigma) in &rates {
                        let cells = &mut plane[row + x0..row + x0 + sigma.len()];
                        match obstacles.filter(|_| solid_rows[z * ny + y]) {
                            Some(t) => {
                                for (k, (v, &s)) in cells.iter_mut().zip(sigma).enumerate() {
                                    if !t.is_solid(row + x0 + k) {
                                        *v = *v + s * (e - *v);
                                    }
                                }
                            }
                            None => {
                                for (v, &s) in cells.iter_mut().zip(sigma) {
                                    *v = *v + s * (e - *v);
                                }
                            }
                        }
                    }
                }
            }
        });
    }
}
