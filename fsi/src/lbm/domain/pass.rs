//! The channel's part of one step: inside the bulk sweep, on each row just written
//! ([`Domain::sweep_row`]), the row's boundary cells recomputed from the sweep's source
//! populations through their rules and collided (under their total force where they carry a
//! local one), the row relaxed in the absorbing layers and its solid cells reset; after the
//! sweep, on one thread ([`Domain::exchange_momentum`]), the obstacle forces by momentum
//! exchange and the convective outlet's memory; and the read-out of one cell through the same
//! rules ([`Domain::gather_cell`]). The inflow is evaluated once per step for every row and
//! row edge.

use super::{BoundaryCell, Domain, INCOMING_OUTLET, Outlet, Rule};
use crate::lbm::boundaries::wrap_x;
use crate::lbm::collision::{Collide, CollideInPlace, Operator, with_collider};
use crate::lbm::lattice::{CX, CY, OPP, Q, W};
use crate::lbm::storage::{Populations, Real};
use crate::profile::{self, Part};

impl Domain {
    /// The inflow velocity of row `y` at step `step` (zero without an inlet).
    #[must_use]
    pub fn inflow(&self, y: usize, step: u64) -> (f64, f64) {
        if self.inflow_step == Some(step) {
            return self.inflow_rows[y];
        }
        self.inlet
            .as_ref()
            .map_or((0.0, 0.0), |s| s.velocity(y as f64 + 0.5, step))
    }

    /// The inflow velocity at the edge `y = edge` between rows `edge - 1` and `edge`.
    fn inflow_at_edge(&self, edge: usize, step: u64) -> (f64, f64) {
        if self.inflow_step == Some(step) {
            return self.inflow_edges[edge];
        }
        self.inlet
            .as_ref()
            .map_or((0.0, 0.0), |s| s.velocity(edge as f64, step))
    }

    /// The inflow velocity for population `i` entering row `y` through the inlet: at the
    /// point where its link crosses the inlet plane (the row's centre for `c_y = 0`, the edge
    /// below it for `c_y = 1`, above it for `c_y = -1`).
    fn inflow_on_link(&self, i: usize, y: usize, step: u64) -> (f64, f64) {
        match CY[i] {
            0 => self.inflow(y, step),
            1 => self.inflow_at_edge(y, step),
            _ => self.inflow_at_edge(y + 1, step),
        }
    }

    /// Evaluates the inflow of every row and row edge at `step` once (the step's first
    /// call does the work; the lattice calls it before the bulk sweep, whose rows the
    /// absorbing layers relax towards it).
    pub(crate) fn refresh_inflow(&mut self, step: u64) {
        if self.inlet.is_none() || self.inflow_step == Some(step) {
            return;
        }
        let _t = profile::span(Part::InflowRefresh);
        self.inflow_step = None;
        let (Some(inlet), Some(basis)) = (self.inlet.as_ref(), self.inflow_basis.as_ref()) else {
            return;
        };
        let mut all = vec![(0.0, 0.0); 2 * self.ny + 1];
        inlet.velocities(basis, step, &mut all);
        self.inflow_edges = all.split_off(self.ny);
        self.inflow_rows = all;
        self.inflow_step = Some(step);
    }

    /// The streamed (pre-collision) populations of a boundary cell at the next time level.
    /// The inlet's density and the pressure outlet's wall velocity are the cell's, taken once
    /// for all its populations (the same sums [`Self::gather_population`] takes).
    fn gather<T: Real>(&self, src: &[&[T]; Q], c: &BoundaryCell, step: u64) -> [f64; Q] {
        let here = c.y as usize * self.nx + c.x as usize;
        let mut cell = CellTerms::default();
        if c.rules.iter().any(|r| matches!(r, Rule::Inlet)) {
            cell.inlet_rho = Some(self.inlet_density(src, here));
        }
        if self.channel.outlet == Outlet::Pressure
            && c.rules.iter().any(|r| matches!(r, Rule::Outlet))
        {
            cell.outlet_velocity = Some(extrapolated_velocity(
                src,
                self.nx,
                c.x as usize,
                c.y as usize,
                self.incompressible,
            ));
        }
        core::array::from_fn(|i| self.population(src, c, i, step, &cell))
    }

    /// Population `i` of [`Self::gather`].
    fn gather_population<T: Real>(
        &self,
        src: &[&[T]; Q],
        c: &BoundaryCell,
        i: usize,
        step: u64,
    ) -> f64 {
        self.population(src, c, i, step, &CellTerms::default())
    }

    /// The density the inlet's moving-wall rule takes at cell `here` (1 for the
    /// incompressible model).
    fn inlet_density<T: Real>(&self, src: &[&[T]; Q], here: usize) -> f64 {
        if self.incompressible {
            1.0
        } else {
            (0..Q).map(|k| src[k][here].to_f64()).sum()
        }
    }

    /// Population `i` of boundary cell `c` through its rule, with the cell's terms where
    /// `cell` holds them (else computed here).
    #[inline]
    fn population<T: Real>(
        &self,
        src: &[&[T]; Q],
        c: &BoundaryCell,
        i: usize,
        step: u64,
        cell: &CellTerms,
    ) -> f64 {
        let nx = self.nx;
        let (x, y) = (c.x as usize, c.y as usize);
        let here = y * nx + x;
        let star = |plane: usize, cell: usize| src[plane][cell].to_f64();
        match c.rules[i] {
            Rule::Pull { plane, cell } => star(plane as usize, cell as usize),
            Rule::Link {
                a,
                b,
                plane,
                cell,
                c,
                ..
            } => {
                a * star(OPP[i], here) + b * star(plane as usize, cell as usize) + c * star(i, here)
            }
            Rule::Inlet => {
                let rho = cell
                    .inlet_rho
                    .unwrap_or_else(|| self.inlet_density(src, here));
                let (ux, uy) = self.inflow_on_link(i, y, step);
                let cu = f64::from(CX[i]) * ux + f64::from(CY[i]) * uy;
                star(OPP[i], here) + 6.0 * W[i] * rho * cu
            }
            Rule::Outlet => match self.channel.outlet {
                Outlet::Pressure => {
                    let (ux, uy) = cell.outlet_velocity.unwrap_or_else(|| {
                        extrapolated_velocity(src, nx, x, y, self.incompressible)
                    });
                    let cu = f64::from(CX[i]) * ux + f64::from(CY[i]) * uy;
                    let usq = ux * ux + uy * uy;
                    -star(OPP[i], here) + 2.0 * W[i] * (1.0 + 4.5 * cu * cu - 1.5 * usq)
                }
                Outlet::Convective => {
                    // f_i(N - 1, t + 1): the bulk pull rule of the neighbour
                    let s = self.channel.walls.source(i, y, self.ny);
                    let nb = star(s.plane, s.row * nx + wrap_x(x - 1, s.dx, nx));
                    let lambda = self
                        .inlet
                        .as_ref()
                        .map_or(0.0, |s| s.inlet().profile.mean());
                    let k = INCOMING_OUTLET.iter().position(|&d| d == i).unwrap_or(0);
                    (self.outlet_memory[y][k] + lambda * nb) / (1.0 + lambda)
                }
            },
        }
    }

    /// The channel's part of the sweep on destination row `y`, just written by the bulk
    /// kernel from `src` (the post-collision populations of the step before) and still in
    /// cache: the row's boundary cells recomputed through their rules and collided by `op`
    /// (the operator under the uniform `force`), or, where `local_force` (sorted by cell, as
    /// [`Lbm::set_local_forces`](crate::lbm::Lbm::set_local_forces) keeps it) names the cell,
    /// by the operator built for the total force; then the row relaxed in the absorbing layers
    /// and its solid cells reset to rest. `step` is the index of the step being taken, whose
    /// inflow [`Self::refresh_inflow`] must have evaluated. Each cell is computed on its own
    /// from `src`, so rows may run in any order and on any thread.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn sweep_row<T: Real, C: Collide<T>>(
        &self,
        op: &C,
        src: &[&[T]; Q],
        y: usize,
        row: &mut [&mut [T]; Q],
        operator: Operator,
        force: [f64; 2],
        local_force: &[(usize, [f64; 2])],
        step: u64,
    ) {
        let cells =
            &self.cells[self.cell_row_start[y] as usize..self.cell_row_start[y + 1] as usize];
        for c in cells {
            let f = self.gather(src, c, step);
            let x = c.x as usize;
            let mut g: [T; Q] = core::array::from_fn(|i| T::from_f64(f[i]));
            match local_force.binary_search_by_key(&(y * self.nx + x), |e| e.0) {
                Ok(k) => {
                    let lf = local_force[k].1;
                    let total = [force[0] + lf[0], force[1] + lf[1]];
                    // a boundary cell with a local force (an immersed body's kernel reaching
                    // an obstacle) collides under its total force: the one collision, built
                    // for that force
                    with_collider(operator, total, CollideInPlace(&mut g));
                }
                Err(_) => op.collide(&mut g),
            }
            for (plane, v) in row.iter_mut().zip(g) {
                plane[x] = v;
            }
        }
        self.relax_sponge_row(y, row);
        let solid = &self.solid_cells
            [self.solid_row_start[y] as usize..self.solid_row_start[y + 1] as usize];
        for &s in solid {
            let x = s as usize % self.nx;
            for (plane, w) in row.iter_mut().zip(W) {
                plane[x] = T::from_f64(w);
            }
        }
    }

    /// What the sweep's rows leave to one thread, in cell order (the same sums in the same
    /// order for any thread count): the obstacle forces by momentum exchange along the cut
    /// links and the convective outlet's memory (a pressure outlet keeps none), from the same
    /// `src` the sweep pulled and before the next step's sweep reads the memory.
    pub(crate) fn exchange_momentum<T: Real>(&mut self, src: &Populations<T>, step: u64) {
        let _t = profile::span(Part::BoundaryForces);
        let planes = src.planes();
        self.previous_forces.clone_from(&self.forces);
        for f in &mut self.forces {
            *f = [0.0; 2];
        }
        let convective = self.channel.outlet == Outlet::Convective;
        for &(k, i) in &self.exchange {
            let (c, i) = (&self.cells[k as usize], usize::from(i));
            match c.rules[i] {
                Rule::Link { obstacle, .. } => {
                    let here = c.y as usize * self.nx + c.x as usize;
                    let m =
                        planes[OPP[i]][here].to_f64() + self.gather_population(&planes, c, i, step);
                    // the fluid gains c_i (f_i + f*_opp): the obstacle the opposite
                    self.forces[obstacle as usize][0] -= f64::from(CX[i]) * m;
                    self.forces[obstacle as usize][1] -= f64::from(CY[i]) * m;
                }
                // only the convective outlet reads its memory
                Rule::Outlet if convective => {
                    if let Some(j) = INCOMING_OUTLET.iter().position(|&d| d == i) {
                        let f = self.gather_population(&planes, c, i, step);
                        self.outlet_memory[c.y as usize][j] = f;
                    }
                }
                _ => {}
            }
        }
    }

    /// The streamed populations of cell (`x`, `y`) from `src` (the state after `step` steps),
    /// applying the boundary rules where they differ from the bulk: `None` for a solid cell.
    #[must_use]
    pub fn gather_cell<T: Real>(
        &self,
        src: &Populations<T>,
        x: usize,
        y: usize,
        step: u64,
    ) -> Option<[f64; Q]> {
        if self.solid[y * self.nx + x] {
            return None;
        }
        let planes = src.planes();
        if let Some(c) = self.cells.get(self.index[y * self.nx + x] as usize) {
            return Some(self.gather(&planes, c, step));
        }
        let walls = self.channel.walls;
        Some(core::array::from_fn(|i| {
            let s = walls.source(i, y, self.ny);
            planes[s.plane][s.row * self.nx + wrap_x(x, s.dx, self.nx)].to_f64()
        }))
    }
}

/// What a boundary cell's rules share: the inlet's density, the pressure outlet's wall
/// velocity.
#[derive(Default)]
struct CellTerms {
    inlet_rho: Option<f64>,
    outlet_velocity: Option<(f64, f64)>,
}

/// `u_w = u(N) + (u(N) - u(N-1)) / 2` from the post-collision moments of the last two columns
/// (collision conserves mass and momentum, so these are the moments at the current time).
fn extrapolated_velocity<T: Real>(
    src: &[&[T]; Q],
    nx: usize,
    x: usize,
    y: usize,
    incompressible: bool,
) -> (f64, f64) {
    let u = |x: usize| {
        let c = y * nx + x;
        let (mut rho, mut jx, mut jy) = (0.0, 0.0, 0.0);
        for i in 0..Q {
            let v = src[i][c].to_f64();
            rho += v;
            jx += v * f64::from(CX[i]);
            jy += v * f64::from(CY[i]);
        }
        let m = if incompressible { 1.0 } else { rho };
        (jx / m, jy / m)
    };
    let (a, b) = (u(x), u(x - 1));
    (1.5 * a.0 - 0.5 * b.0, 1.5 * a.1 - 0.5 * b.1)
}
