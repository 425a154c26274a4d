//! Local force densities on chosen cells of the 3D lattice: how an immersed surface's spread
//! forces enter it (the 2D lattice's `set_local_forces`, `crate::lbm::Lbm`, in three
//! dimensions).
//!
//! A cell with a local force is recomputed after the bulk sweep from the same streamed
//! populations (every rule of the walls, open ends and obstacles applied, as the sweep and the
//! read-out gather them) and collided by the operator built for its total force (uniform plus
//! local) with Guo's forcing: the one collision implementation, so the cell's momentum gains
//! exactly the total force per step (Guo, Zheng & Shi, PRE 65, 046308, 2002). The absorbing
//! layers then relax it as any other cell (they act on each cell's final value).
//!
//! Each cell is computed on its own from the source lattice, in parallel, and written back in
//! cell order: the result does not depend on the thread count.

use super::Lbm3Error;
use super::boundaries::Walls3;
use super::collision::{Collide3, Operator3, WithCollider3, with_collider};
use super::cpu::Lbm3;
use super::kernel::{self, Extras};
use super::lattice::Q;
use super::moments::Fields3;
use super::moments::cell_moments;
use super::storage::Populations3;
use crate::lbm::storage::Real;
use rayon::prelude::*;

/// Collides one cell's populations in place with the collision it is given.
struct CollideCell<'a, T>(&'a mut [T; Q]);

impl<T: Real> WithCollider3<T> for CollideCell<'_, T> {
    type Output = ();
    fn apply<C: Collide3<T>>(self, c: &C) {
        c.collide(self.0);
    }
}

/// Checks `forces` (cell `[x, y, z]`, force density) against a `dims` lattice whose solid
/// cells `is_solid` reports, and returns them by linear cell index, ascending, one entry per
/// cell (forces on the same cell add up).
pub(super) fn checked_local_forces(
    dims: [usize; 3],
    forces: &[([usize; 3], [f64; 3])],
    is_solid: impl Fn(usize) -> bool,
) -> Result<Vec<(usize, [f64; 3])>, Lbm3Error> {
    let [nx, ny, nz] = dims;
    let mut cells = Vec::with_capacity(forces.len());
    for &([x, y, z], f) in forces {
        if x >= nx || y >= ny || z >= nz {
            return Err(Lbm3Error::InvalidParameter {
                name: "local force cell",
                value: ((z.saturating_mul(ny).saturating_add(y)).saturating_mul(nx))
                    .saturating_add(x) as f64,
                expected: "a cell inside the lattice",
            });
        }
        for (name, v) in [
            ("local force x", f[0]),
            ("local force y", f[1]),
            ("local force z", f[2]),
        ] {
            if !v.is_finite() {
                return Err(Lbm3Error::InvalidParameter {
                    name,
                    value: v,
                    expected: "finite (lattice units)",
                });
            }
        }
        let c = (z * ny + y) * nx + x;
        if is_solid(c) {
            return Err(Lbm3Error::InvalidParameter {
                name: "local force cell",
                value: c as f64,
                expected: "a fluid cell (not inside an obstacle)",
            });
        }
        cells.push((c, f));
    }
    cells.sort_by_key(|e| e.0);
    let mut merged: Vec<(usize, [f64; 3])> = Vec::with_capacity(cells.len());
    for (c, f) in cells {
        match merged.last_mut() {
            Some(last) if last.0 == c => {
                for (sum, v) in last.1.iter_mut().zip(f) {
                    *sum += v;
                }
            }
            _ => merged.push((c, f)),
        }
    }
    Ok(merged)
}

/// Recomputes the cells of `local` in `dst` after the bulk sweep from `src`: each cell's
/// streamed populations under every rule of `extras`, collided by `operator` under `force`
/// plus its local force.
pub(super) fn recollide<T: Real>(
    src: &Populations3<T>,
    dst: &mut Populations3<T>,
    walls: Walls3,
    extras: Extras<'_>,
    operator: Operator3,
    force: [f64; 3],
    local: &[(usize, [f64; 3])],
) {
    if local.is_empty() {
        return;
    }
    let [nx, ny, _] = src.dims();
    let done: Vec<[T; Q]> = local
        .par_iter()
        .map(|&(c, lf)| {
            let r = [c % nx, (c / nx) % ny, c / (nx * ny)];
            let mut g = kernel::gather_extras(src, walls, extras, r);
            let total = [force[0] + lf[0], force[1] + lf[1], force[2] + lf[2]];
            with_collider(operator, total, CollideCell(&mut g));
            g
        })
        .collect();
    for (&(c, _), g) in local.iter().zip(done) {
        for (i, v) in g.into_iter().enumerate() {
            dst.set(i, c, v);
        }
    }
}

/// `[rho, ux, uy, uz]` at each of `cells` from `src` under the uniform `force` only: the
/// velocity before any local force of the coming step, `u* = (j + F / 2) / rho`, which the
/// immersed boundary's forcing starts from.
pub(super) fn moments_without_local<T: Real>(
    src: &Populations3<T>,
    walls: Walls3,
    extras: Extras<'_>,
    force: [f64; 3],
    cells: &[usize],
) -> Vec<[f64; 4]> {
    let [nx, ny, _] = src.dims();
    cells
        .par_iter()
        .map(|&c| {
            let r = [c % nx, (c / nx) % ny, c / (nx * ny)];
            let g = kernel::gather_extras(src, walls, extras, r);
            cell_moments(&g.map(T::to_f64), force)
        })
        .collect()
}

impl<T: Real> Lbm3<T> {
    /// Sets local force densities (lattice units) added to the uniform one at the given cells
    /// (`[x, y, z]`) from the next step on, replacing the previous set (an empty list removes
    /// them; forces on the same cell add up). See the module's notes for how they enter.
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] naming `local force cell` for a cell outside the
    /// lattice or inside an obstacle, `local force x|y|z` for a non-finite component, and
    /// `streaming` for an in-place lattice (its sweep has no second lattice to recompute a
    /// cell from); nothing is changed then.
    pub fn set_local_forces(&mut self, forces: &[([usize; 3], [f64; 3])]) -> Result<(), Lbm3Error> {
        if self.scratch.is_none() && !forces.is_empty() {
            return Err(Lbm3Error::InvalidParameter {
                name: "streaming",
                value: 1.0,
                expected: "two lattices for local forces (in place recomputes no cell)",
            });
        }
        let solid = self.obstacles.as_deref().map(|t| &t.solid);
        let merged = checked_local_forces(self.dims(), forces, |c| solid.is_some_and(|s| s[c]))?;
        self.local_force = merged;
        Ok(())
    }

    /// The local force densities set by [`Self::set_local_forces`] (linear cell, force),
    /// ascending by cell.
    #[must_use]
    pub fn local_forces(&self) -> &[(usize, [f64; 3])] {
        &self.local_force
    }

    /// `[rho, ux, uy, uz]` at each of `cells` (linear indices `(z ny + y) nx + x`) with the
    /// velocity under the uniform force only, `u* = (j + F / 2) / rho`: what the immersed
    /// boundary's forcing starts from (the next step's local forces not yet chosen).
    /// [`Self::macroscopic`] adds the local half force at those cells.
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] naming `cell` for an index outside the lattice or
    /// `streaming` for an in-place lattice after an odd number of steps (its swapped layout).
    pub fn moments_at(&self, cells: &[usize]) -> Result<Vec<[f64; 4]>, Lbm3Error> {
        if let Some(&bad) = cells.iter().find(|&&c| c >= self.cells()) {
            return Err(Lbm3Error::InvalidParameter {
                name: "cell",
                value: bad as f64,
                expected: "a linear index inside the lattice",
            });
        }
        if !self.natural_layout() {
            return Err(Lbm3Error::InvalidParameter {
                name: "streaming",
                value: self.steps() as f64,
                expected: "the natural layout (two lattices, or in place after an even step)",
            });
        }
        let plane = self.fluctuation_now();
        let extras = self.extras(plane.as_deref());
        Ok(moments_without_local(
            &self.f, self.walls, extras, self.force, cells,
        ))
    }

    /// Adds `F_local / (2 rho)` to the velocity of every cell with a local force (the Guo
    /// velocity under the total force).
    pub(super) fn add_local_half_force(&self, fields: &mut Fields3) {
        for &(c, lf) in &self.local_force {
            let half_inv_rho = 0.5 / fields.rho[c];
            fields.ux[c] += lf[0] * half_inv_rho;
            fields.uy[c] += lf[1] * half_inv_rho;
            fields.uz[c] += lf[2] * half_inv_rho;
        }
    }
}
