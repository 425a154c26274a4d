//! [`Lbm`]: the D2Q9 lattice-Boltzmann flow on the CPU, the oracle of the GPU path.
//!
//! Per step, in this order: the inflow of the step (a channel with an inlet); the fused bulk
//! stream-collide ([`kernel::stream_collide_rows`], rayon over row blocks), which on each row
//! it has just written, while the row is in cache, recomputes the cells with a local force from
//! the same pulled populations under their total force, then the channel's boundary cells
//! through their rules ([`Domain::sweep_row`]), relaxes the row in the absorbing layers and
//! resets its solid cells; then, on one thread, the obstacle forces and the outlet's memory
//! ([`Domain::exchange_momentum`]). The state after `n` steps holds the
//! post-collision populations of step `n - 1`; [`Lbm::macroscopic`] streams them (without
//! colliding) to report the fields at time `n`.

use super::LbmError;
use super::boundaries::{self, Boundaries};
use super::collision::{Collide, CollideInPlace, Operator, WithCollider, with_collider};
use super::domain::{Channel, Domain};
use super::kernel;
use super::lattice::{self, CX, CY, Q};
use super::lattice_solver::{self, LatticeSolver};
use super::moments::{Fields, MomentRule, add_half_force, fields_of, moments_at};
use super::storage::{Populations, Precision, Real, deterministic_sum};
use crate::profile::{self, Part};

/// Cells per chunk of the deterministic mass reduction.
pub const REDUCTION_CHUNK: usize = 4096;

/// A D2Q9 lattice-Boltzmann simulation on the CPU.
#[derive(Debug, Clone)]
pub struct Lbm<T: Real> {
    f: Populations<T>,
    scratch: Populations<T>,
    operator: Operator,
    boundaries: Boundaries,
    force: [f64; 2],
    steps: u64,
    domain: Option<Box<Domain>>,
    /// Local force densities added to `force` at a few cells (row-major index, sorted): the
    /// immersed boundary's spread forces.
    local_force: Vec<(usize, [f64; 2])>,
}

impl<T: Real> Lbm<T> {
    /// A lattice at rest with unit density.
    ///
    /// # Errors
    /// [`LbmError::Resolution`] for fewer than 3 cells in a direction, the operator's own
    /// checks ([`Operator::validate`]), [`LbmError::InvalidParameter`] for a non-finite force.
    pub fn new(
        nx: usize,
        ny: usize,
        operator: Operator,
        boundaries: Boundaries,
        force: [f64; 2],
    ) -> Result<Self, LbmError> {
        if nx < 3 {
            return Err(LbmError::Resolution {
                name: "nx",
                cells: nx,
                min: 3,
            });
        }
        if ny < 3 {
            return Err(LbmError::Resolution {
                name: "ny",
                cells: ny,
                min: 3,
            });
        }
        operator.validate()?;
        for (name, v) in [("force_x", force[0]), ("force_y", force[1])] {
            if !v.is_finite() {
                return Err(LbmError::InvalidParameter {
                    name,
                    value: v,
                    expected: "finite",
                });
            }
        }
        let mut lbm = Self {
            f: Populations::new(nx, ny),
            scratch: Populations::new(nx, ny),
            operator,
            boundaries,
            force,
            steps: 0,
            domain: None,
            local_force: Vec::new(),
        };
        lbm.init_equilibrium(|_, _| (1.0, 0.0, 0.0));
        Ok(lbm)
    }

    /// A channel with an optional inlet/outlet pair and obstacles ([`Channel`]), at rest.
    ///
    /// # Errors
    /// As [`Self::new`], plus the channel's own checks ([`Domain::new`]).
    pub fn channel(
        nx: usize,
        ny: usize,
        operator: Operator,
        channel: Channel,
        force: [f64; 2],
    ) -> Result<Self, LbmError> {
        let walls = channel.walls;
        let mut lbm = Self::new(nx, ny, operator, walls, force)?;
        let mut domain = Domain::new(channel, nx, ny)?;
        domain.set_incompressible(operator.is_incompressible());
        lbm.domain = Some(Box::new(domain));
        lbm.init_equilibrium(|_, _| (1.0, 0.0, 0.0));
        Ok(lbm)
    }

    /// The channel around the bulk (`None` for a plain box).
    #[must_use]
    pub fn domain(&self) -> Option<&Domain> {
        self.domain.as_deref()
    }

    /// Hydrodynamic force on each obstacle during the last step (lattice units, per unit
    /// depth); empty without obstacles.
    #[must_use]
    pub fn obstacle_forces(&self) -> &[[f64; 2]] {
        self.domain.as_deref().map_or(&[], Domain::forces)
    }

    /// The mean of the last two steps' obstacle forces ([`Domain::mean_forces`]; lattice
    /// units); empty without obstacles.
    #[must_use]
    pub fn mean_obstacle_forces(&self) -> Vec<[f64; 2]> {
        self.domain
            .as_deref()
            .map_or_else(Vec::new, Domain::mean_forces)
    }

    /// The channel, mutable (the GPU path copies its device state back into it).
    #[cfg(feature = "gpu")]
    pub(crate) fn domain_mut(&mut self) -> Option<&mut Domain> {
        self.domain.as_deref_mut()
    }

    /// The populations, mutable, and the step count (the GPU path's download, the in-place
    /// benchmark).
    pub(crate) fn state_mut(&mut self) -> (&mut Populations<T>, &mut u64) {
        (&mut self.f, &mut self.steps)
    }

    /// Cells along x.
    #[must_use]
    pub const fn nx(&self) -> usize {
        self.f.nx()
    }

    /// Cells along y.
    #[must_use]
    pub const fn ny(&self) -> usize {
        self.f.ny()
    }

    /// Steps taken since the last initialisation.
    #[must_use]
    pub const fn steps(&self) -> u64 {
        self.steps
    }

    /// The walls of the bulk sweep.
    #[must_use]
    pub const fn boundaries(&self) -> Boundaries {
        self.boundaries
    }

    /// The collision operator.
    #[must_use]
    pub const fn operator(&self) -> Operator {
        self.operator
    }

    /// The populations (post-collision of the last step).
    #[must_use]
    pub const fn populations(&self) -> &Populations<T> {
        &self.f
    }

    /// Sets the pre-collision populations at time 0 from `init(x, y)` (stored shifted by one
    /// streaming step, so that [`Self::macroscopic`] returns exactly these moments). Periodic
    /// wrap is used for the shift; with walls the rows next to them should start at rest.
    /// Cells inside obstacles start at rest whatever `init` says.
    pub fn init_populations(&mut self, init: impl Fn(usize, usize) -> [f64; Q]) {
        let (nx, ny) = (self.nx(), self.ny());
        let rest = lattice::equilibrium(1.0, 0.0, 0.0);
        let solid = |x: usize, y: usize| self.domain.as_ref().is_some_and(|d| d.is_solid(x, y));
        let grid: Vec<[f64; Q]> = (0..ny)
            .flat_map(|y| (0..nx).map(move |x| (x, y)))
            .map(|(x, y)| if solid(x, y) { rest } else { init(x, y) })
            .collect();
        if let Some(d) = self.domain.as_mut() {
            d.set_outlet_memory(|y| grid[y * nx + nx - 1]);
        }
        for y in 0..ny {
            for x in 0..nx {
                let g = grid[y * nx + x];
                for (i, gi) in g.iter().enumerate() {
                    // stored f*_i(x) streams to x + c_i; so f*_i(x - c_i) = g_i(x)
                    let sx = boundaries::wrap_x(x, -CX[i], nx);
                    let sy = boundaries::wrap_x(y, -CY[i], ny);
                    self.f.set(i, sx, sy, T::from_f64(*gi));
                }
            }
        }
        self.steps = 0;
    }

    /// Equilibrium initial state from `init(x, y) = (rho, ux, uy)`.
    pub fn init_equilibrium(&mut self, init: impl Fn(usize, usize) -> (f64, f64, f64)) {
        self.init_populations(|x, y| {
            let (rho, ux, uy) = init(x, y);
            lattice::equilibrium(rho, ux, uy)
        });
    }

    /// The uniform body-force density (lattice units).
    #[must_use]
    pub const fn force(&self) -> [f64; 2] {
        self.force
    }

    /// Changes the uniform body-force density (time-dependent forcing, e.g. an oscillating
    /// pressure gradient); takes effect from the next step.
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`] for a non-finite component (the force is unchanged).
    pub fn set_force(&mut self, force: [f64; 2]) -> Result<(), LbmError> {
        for (name, v) in [("force_x", force[0]), ("force_y", force[1])] {
            if !v.is_finite() {
                return Err(LbmError::InvalidParameter {
                    name,
                    value: v,
                    expected: "finite",
                });
            }
        }
        self.force = force;
        Ok(())
    }

    /// One time step.
    pub fn step(&mut self) {
        struct Sweep<'a, T> {
            src: &'a Populations<T>,
            dst: &'a mut Populations<T>,
            boundaries: Boundaries,
            domain: Option<&'a Domain>,
            operator: Operator,
            force: [f64; 2],
            local_force: &'a [(usize, [f64; 2])],
            step: u64,
        }
        impl<T: Real> WithCollider<T> for Sweep<'_, T> {
            type Output = ();
            fn apply<C: Collide<T>>(self, c: &C) {
                let (nx, ny) = (self.src.nx(), self.src.ny());
                let (domain, local_force) = (self.domain, self.local_force);
                if domain.is_none() && local_force.is_empty() {
                    return kernel::stream_collide(self.src, self.dst, c, self.boundaries);
                }
                let planes = self.src.planes();
                let (operator, force, boundaries, step) =
                    (self.operator, self.force, self.boundaries, self.step);
                // each row, while it is in cache: its cells with a local force, then the
                // channel's boundary cells (under their local force where they have one), the
                // absorbing layers and the solid reset
                let fix_row = |y: usize, row: &mut [&mut [T]; Q]| {
                    let first = local_force.partition_point(|e| e.0 < y * nx);
                    let last = local_force.partition_point(|e| e.0 < (y + 1) * nx);
                    for &(cell, lf) in &local_force[first..last] {
                        let x = cell - y * nx;
                        if domain.is_some_and(|d| d.is_boundary_cell(x, y)) {
                            continue;
                        }
                        let total = [force[0] + lf[0], force[1] + lf[1]];
                        let mut f = kernel::gather(&planes, nx, ny, boundaries, x, y);
                        with_collider(operator, total, CollideInPlace(&mut f));
                        for (plane, v) in row.iter_mut().zip(f) {
                            plane[x] = v;
                        }
                    }
                    if let Some(d) = domain {
                        d.sweep_row(c, &planes, y, row, operator, force, local_force, step);
                    }
                };
                kernel::stream_collide_rows(self.src, self.dst, c, self.boundaries, &fix_row);
            }
        }
        if let Some(d) = self.domain.as_mut() {
            d.refresh_inflow(self.steps);
        }
        let sweep = Sweep {
            src: &self.f,
            dst: &mut self.scratch,
            boundaries: self.boundaries,
            domain: self.domain.as_deref(),
            operator: self.operator,
            force: self.force,
            local_force: &self.local_force,
            step: self.steps,
        };
        {
            let _t = profile::span(Part::StreamCollide);
            with_collider(self.operator, self.force, sweep);
        }
        if let Some(d) = self.domain.as_mut() {
            d.exchange_momentum(&self.f, self.steps);
        }
        core::mem::swap(&mut self.f, &mut self.scratch);
        self.steps += 1;
    }

    /// Sets local force densities (lattice units) added to the uniform one at the given cells
    /// (`(x, y)`) from the next step on, replacing the previous set; an empty list removes them.
    /// Each such cell is recomputed after the bulk sweep from the same pulled populations,
    /// collided with Guo forcing under its own total force (the one collision implementation,
    /// built per cell): its momentum gains exactly the local force per step. This is how the
    /// immersed boundary's spread forces enter the lattice.
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`] for a cell outside the lattice, a non-finite force, or a
    /// cell inside an obstacle (reset to rest every step); nothing is changed then. A cell next
    /// to the inlet, the outlet or an obstacle takes the force too: the boundary pass collides
    /// it under its total force (so an immersed body may touch a fixed obstacle, as a beam
    /// clamped to a cylinder does).
    pub fn set_local_forces(
        &mut self,
        forces: &[((usize, usize), [f64; 2])],
    ) -> Result<(), LbmError> {
        let (nx, ny) = (self.nx(), self.ny());
        let mut cells = Vec::with_capacity(forces.len());
        for &((x, y), f) in forces {
            if x >= nx || y >= ny {
                return Err(LbmError::InvalidParameter {
                    name: "local force cell",
                    value: (y * nx + x) as f64,
                    expected: "a cell inside the lattice",
                });
            }
            for (name, v) in [("local force x", f[0]), ("local force y", f[1])] {
                if !v.is_finite() {
                    return Err(LbmError::InvalidParameter {
                        name,
                        value: v,
                        expected: "finite",
                    });
                }
            }
            if let Some(d) = self.domain.as_deref()
                && d.is_solid(x, y)
            {
                return Err(LbmError::InvalidParameter {
                    name: "local force cell",
                    value: (y * nx + x) as f64,
                    expected: "a fluid cell (not inside an obstacle)",
                });
            }
            cells.push((y * nx + x, f));
        }
        cells.sort_by_key(|c| c.0);
        // one entry per cell: forces on the same cell add up
        let mut merged: Vec<(usize, [f64; 2])> = Vec::with_capacity(cells.len());
        for (c, f) in cells {
            match merged.last_mut() {
                Some(last) if last.0 == c => {
                    last.1[0] += f[0];
                    last.1[1] += f[1];
                }
                _ => merged.push((c, f)),
            }
        }
        self.local_force = merged;
        Ok(())
    }

    /// The local force densities set by [`Self::set_local_forces`] (row-major cell, force).
    #[must_use]
    pub fn local_forces(&self) -> &[(usize, [f64; 2])] {
        &self.local_force
    }

    /// `n` time steps.
    pub fn run(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// How [`Self::macroscopic`] reads the moments of the state.
    pub(crate) fn moment_rule(&self) -> MomentRule<'_> {
        MomentRule {
            domain: self.domain.as_deref(),
            boundaries: self.boundaries,
            operator: self.operator,
            force: self.force,
            steps: self.steps,
        }
    }

    /// Density and velocity at the current time (the Guo velocity, `u = (j + F/2) / rho`).
    #[must_use]
    pub fn macroscopic(&self) -> Fields {
        let mut out = fields_of(&self.f, self.moment_rule());
        self.add_local_half_force(&mut out);
        out
    }

    /// `[rho, ux, uy]` at each of `cells` (row-major `y * nx + x`), bit for bit what
    /// [`Self::macroscopic`] gives there, computed at those cells only.
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`] for a cell index outside the lattice.
    pub fn macroscopic_at(&self, cells: &[usize]) -> Result<Vec<[f64; 3]>, LbmError> {
        lattice_solver::check_cells(cells, self.nx() * self.ny())?;
        let mut out = moments_at(&self.f, self.moment_rule(), cells);
        self.add_local_half_force_at(cells, &mut out);
        Ok(out)
    }

    /// The Guo velocity's `F/2` of the local forces (`u = (j + F/2)/rho` with the cell's total
    /// force).
    pub(crate) fn add_local_half_force(&self, out: &mut Fields) {
        let incompressible = self.operator.is_incompressible();
        for &(c, f) in &self.local_force {
            let mut m = [out.rho[c], out.ux[c], out.uy[c]];
            add_half_force(&mut m, f, incompressible);
            out.ux[c] = m[1];
            out.uy[c] = m[2];
        }
    }

    /// [`Self::add_local_half_force`] on the moments of `cells` (`out[k]` at `cells[k]`).
    pub(crate) fn add_local_half_force_at(&self, cells: &[usize], out: &mut [[f64; 3]]) {
        if self.local_force.is_empty() {
            return;
        }
        let incompressible = self.operator.is_incompressible();
        for (&c, m) in cells.iter().zip(out.iter_mut()) {
            // sorted, one entry per cell (`set_local_forces`)
            if let Ok(k) = self.local_force.binary_search_by_key(&c, |e| e.0) {
                add_half_force(m, self.local_force[k].1, incompressible);
            }
        }
    }

    /// Total mass `sum_cells sum_i f_i`, in f64, reduced deterministically: fixed chunks of
    /// [`REDUCTION_CHUNK`] cells per plane, summed in parallel, combined in a fixed order (the
    /// result is bit-identical for any thread count).
    #[must_use]
    pub fn total_mass(&self) -> f64 {
        deterministic_sum(&self.f.planes(), REDUCTION_CHUNK)
    }

    /// Whether every population is finite (a cheap divergence check between steps).
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.f
            .planes()
            .iter()
            .all(|p| p.iter().all(|v| v.to_f64().is_finite()))
    }
}

impl<T: Real> LatticeSolver for Lbm<T> {
    fn nx(&self) -> usize {
        Self::nx(self)
    }
    fn ny(&self) -> usize {
        Self::ny(self)
    }
    fn steps(&self) -> u64 {
        Self::steps(self)
    }
    fn operator(&self) -> Operator {
        Self::operator(self)
    }
    fn domain(&self) -> Option<&Domain> {
        Self::domain(self)
    }
    fn describe(&self) -> String {
        format!(
            "cpu ({})",
            match T::PRECISION {
                Precision::F64 => "f64",
                _ => "f32",
            }
        )
    }
    fn init_populations(
        &mut self,
        init: &dyn Fn(usize, usize) -> [f64; Q],
    ) -> Result<(), LbmError> {
        Self::init_populations(self, init);
        Ok(())
    }
    fn step(&mut self) -> Result<(), LbmError> {
        Self::step(self);
        Ok(())
    }
    fn run(&mut self, n: u64) -> Result<(), LbmError> {
        Self::run(self, n);
        Ok(())
    }
    fn set_force(&mut self, force: [f64; 2]) -> Result<(), LbmError> {
        Self::set_force(self, force)
    }
    fn set_local_forces(&mut self, forces: &[((usize, usize), [f64; 2])]) -> Result<(), LbmError> {
        Self::set_local_forces(self, forces)
    }

    fn macroscopic(&mut self) -> Result<Fields, LbmError> {
        Ok(Self::macroscopic(self))
    }
    fn macroscopic_at(&mut self, cells: &[usize]) -> Result<Vec<[f64; 3]>, LbmError> {
        Self::macroscopic_at(self, cells)
    }
    fn obstacle_forces(&mut self) -> Result<Vec<[f64; 2]>, LbmError> {
        Ok(Self::obstacle_forces(self).to_vec())
    }
    fn mean_obstacle_forces(&mut self) -> Result<Vec<[f64; 2]>, LbmError> {
        Ok(Self::mean_obstacle_forces(self))
    }
    fn is_finite(&mut self) -> Result<bool, LbmError> {
        Ok(Self::is_finite(self))
    }
    fn total_mass(&mut self) -> Result<f64, LbmError> {
        Ok(Self::total_mass(self))
    }
    fn checkpoint(&mut self) -> Result<lattice_solver::Checkpoint, LbmError> {
        // the scratch lattice is rewritten by every step before it is read: not saved
        let saved = Self {
            f: self.f.clone(),
            scratch: Populations::new(1, 1),
            operator: self.operator,
            boundaries: self.boundaries,
            force: self.force,
            steps: self.steps,
            domain: self.domain.clone(),
            local_force: self.local_force.clone(),
        };
        Ok(lattice_solver::Checkpoint(Box::new(saved)))
    }
    fn save_into(&mut self, checkpoint: &mut lattice_solver::Checkpoint) -> Result<(), LbmError> {
        let (nx, ny) = (self.f.nx(), self.f.ny());
        let saved = checkpoint
            .0
            .downcast_mut::<Self>()
            .filter(|s| s.f.nx() == nx && s.f.ny() == ny)
            .ok_or(LbmError::InvalidParameter {
                name: "checkpoint",
                value: f64::NAN,
                expected: "taken by this lattice (same precision and size)",
            })?;
        saved.f.clone_from(&self.f);
        saved.operator = self.operator;
        saved.boundaries = self.boundaries;
        saved.force = self.force;
        saved.steps = self.steps;
        saved.domain.clone_from(&self.domain);
        saved.local_force.clone_from(&self.local_force);
        Ok(())
    }
    fn restore(&mut self, checkpoint: &lattice_solver::Checkpoint) -> Result<(), LbmError> {
        let saved = checkpoint
            .0
            .downcast_ref::<Self>()
            .filter(|s| s.f.nx() == self.f.nx() && s.f.ny() == self.f.ny())
            .ok_or(LbmError::InvalidParameter {
                name: "checkpoint",
                value: f64::NAN,
                expected: "taken by this lattice (same precision and size)",
            })?;
        self.f.clone_from(&saved.f);
        self.operator = saved.operator;
        self.boundaries = saved.boundaries;
        self.force = saved.force;
        self.steps = saved.steps;
        self.domain.clone_from(&saved.domain);
        self.local_force.clone_from(&saved.local_force);
        Ok(())
    }
}
