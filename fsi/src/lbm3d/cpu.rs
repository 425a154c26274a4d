//! [`Lbm3`]: the D3Q19 lattice-Boltzmann flow on the CPU.
//!
//! Per step, the fused stream-collide sweep under the box's walls ([`Walls3`]) and a uniform
//! Guo body force: two lattices ([`kernel::stream_collide`], rayon over z-slabs) or one
//! ([`Streaming::InPlace`], the AA pattern of [`in_place`], the same results in half the
//! memory). As in the 2D lattice, the state after `n` steps holds the post-collision
//! populations of step `n - 1`; [`Lbm3::macroscopic`] streams them (without colliding) to
//! report the fields at time `n`.

use super::Lbm3Error;
use super::boundaries::Walls3;
use super::collision::{Collide3, Operator3, WithCollider3, with_collider};
use super::in_place::{self, Streaming};
use super::kernel;
use super::kernel::Extras;
use super::lattice::{self, C as C3, OPP as OPP3, Q};
use super::local_force;
use super::moments::{Fields3, fields_with};
use super::obstacle::{ObstacleTables, Shape3};
use super::open::{INCOMING_AT_OUTLET, InletProfile3, OpenStep, OpenX};
use super::sponge::SpongeLayers3;
use super::storage::{Populations3, populations_bytes};
use super::turbulence::InflowTurbulence3;
use crate::lbm::domain::{Sponge, WallRule};
use crate::lbm::storage::{Real, deterministic_sum};
use crate::lbm::{Outlet, Turbulence};
use rayon::prelude::*;

/// Cells per chunk of the deterministic mass reduction (the 2D lattice's).
pub const REDUCTION_CHUNK: usize = crate::lbm::REDUCTION_CHUNK;

/// The memory [`Lbm3::new`] allows for its population lattices (16 GiB); larger lattices go
/// through [`Lbm3::with_memory_limit`].
pub const DEFAULT_MEMORY_LIMIT_BYTES: u64 = 16 << 30;

/// Fewest cells per direction.
pub const MIN_CELLS: usize = 3;

/// Bytes the population lattices of an `nx` x `ny` x `nz` [`Lbm3`] of `T` streaming as
/// `streaming` need (two lattices, or one in place), or `None` when the size overflows.
#[must_use]
pub fn lattice_bytes<T>(nx: usize, ny: usize, nz: usize, streaming: Streaming) -> Option<u128> {
    populations_bytes::<T>(nx, ny, nz).map(|b| streaming.lattices() * b)
}

/// A D3Q19 lattice-Boltzmann simulation on the CPU.
#[derive(Debug, Clone)]
pub struct Lbm3<T: Real> {
    pub(super) f: Populations3<T>,
    /// The second lattice of two-lattice streaming (`None` in place).
    pub(super) scratch: Option<Populations3<T>>,
    pub(super) operator: Operator3,
    pub(super) walls: Walls3,
    pub(super) force: [f64; 3],
    steps: u64,
    /// A velocity inlet and a pressure outlet at the x ends ([`Lbm3::set_open_x`]).
    open: Option<OpenX>,
    /// Fixed obstacles ([`Lbm3::set_obstacles`]).
    pub(super) obstacles: Option<Box<ObstacleTables>>,
    /// The force on each obstacle over the last step.
    obstacle_forces: Vec<[f64; 3]>,
    /// Absorbing layers at the open ends ([`Lbm3::set_sponge`]).
    sponge: Option<SpongeLayers3>,
    /// Seeded inflow turbulence ([`Lbm3::set_inflow_turbulence`]).
    turbulence: Option<InflowTurbulence3>,
    /// Its fluctuation on the inlet plane at the step being taken.
    inflow_plane: Vec<[f64; 3]>,
    /// The convective outlet's incoming populations at the current time, `[z * ny + y]`
    /// ([`super::open::OpenStep::outlet_memory`]); empty for a pressure outlet.
    outlet_memory: Vec<[f64; 5]>,
    /// Local force densities by cell, ascending ([`Lbm3::set_local_forces`]).
    pub(super) local_force: Vec<(usize, [f64; 3])>,
}

fn check_force(force: [f64; 3]) -> Result<(), Lbm3Error> {
    for (name, v) in [
        ("force_x", force[0]),
        ("force_y", force[1]),
        ("force_z", force[2]),
    ] {
        if !v.is_finite() {
            return Err(Lbm3Error::InvalidParameter {
                name,
                value: v,
                expected: "a finite force density (lattice units)",
            });
        }
    }
    Ok(())
}

impl<T: Real> Lbm3<T> {
    /// A lattice at rest with unit density, within [`DEFAULT_MEMORY_LIMIT_BYTES`].
    ///
    /// # Errors
    /// As [`Self::with_memory_limit`].
    pub fn new(
        nx: usize,
        ny: usize,
        nz: usize,
        operator: Operator3,
        walls: Walls3,
        force: [f64; 3],
    ) -> Result<Self, Lbm3Error> {
        Self::with_memory_limit(
            nx,
            ny,
            nz,
            operator,
            walls,
            force,
            DEFAULT_MEMORY_LIMIT_BYTES,
        )
    }

    /// A two-lattice lattice at rest with unit density whose population lattices take at most
    /// `limit_bytes`.
    ///
    /// # Errors
    /// As [`Self::with_streaming`].
    pub fn with_memory_limit(
        nx: usize,
        ny: usize,
        nz: usize,
        operator: Operator3,
        walls: Walls3,
        force: [f64; 3],
        limit_bytes: u64,
    ) -> Result<Self, Lbm3Error> {
        Self::with_streaming(
            [nx, ny, nz],
            operator,
            walls,
            force,
            Streaming::TwoLattices,
            limit_bytes,
        )
    }

    /// A lattice at rest with unit density streaming as `streaming`, whose population
    /// lattices take at most `limit_bytes`.
    ///
    /// # Errors
    /// [`Lbm3Error::Resolution`] for fewer than [`MIN_CELLS`] cells along an axis; the
    /// operator's checks ([`Operator3::validate`]); [`Lbm3Error::InvalidParameter`] for a
    /// non-finite force component; [`Lbm3Error::SizeOverflow`] when `nx * ny * nz * 19`
    /// overflows; [`Lbm3Error::TooLarge`] (naming the bytes needed) above `limit_bytes`;
    /// [`Lbm3Error::Allocation`] when the allocator refuses the memory.
    pub fn with_streaming(
        dims: [usize; 3],
        operator: Operator3,
        walls: Walls3,
        force: [f64; 3],
        streaming: Streaming,
        limit_bytes: u64,
    ) -> Result<Self, Lbm3Error> {
        let [nx, ny, nz] = dims;
        for (name, cells) in [("nx", nx), ("ny", ny), ("nz", nz)] {
            if cells < MIN_CELLS {
                return Err(Lbm3Error::Resolution {
                    name,
                    cells,
                    min: MIN_CELLS,
                });
            }
        }
        operator.validate()?;
        check_force(force)?;
        let bytes = lattice_bytes::<T>(nx, ny, nz, streaming).ok_or(Lbm3Error::SizeOverflow {
            nx,
            ny,
            nz,
        })?;
        if bytes > u128::from(limit_bytes) {
            return Err(Lbm3Error::TooLarge {
                nx,
                ny,
                nz,
                bytes,
                lattices: streaming.lattices(),
                limit: limit_bytes,
            });
        }
        let mut lbm = Self {
            f: Populations3::new(nx, ny, nz)?,
            scratch: match streaming {
                Streaming::TwoLattices => Some(Populations3::new(nx, ny, nz)?),
                Streaming::InPlace => None,
            },
            operator,
            walls,
            force,
            steps: 0,
            open: None,
            obstacles: None,
            obstacle_forces: Vec::new(),
            sponge: None,
            turbulence: None,
            inflow_plane: Vec::new(),
            outlet_memory: Vec::new(),
            local_force: Vec::new(),
        };
        lbm.init_equilibrium(|_| (1.0, [0.0; 3]));
        Ok(lbm)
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

    /// Cells along z.
    #[must_use]
    pub const fn nz(&self) -> usize {
        self.f.nz()
    }

    /// `[nx, ny, nz]`.
    #[must_use]
    pub const fn dims(&self) -> [usize; 3] {
        self.f.dims()
    }

    /// Number of cells.
    #[must_use]
    pub const fn cells(&self) -> usize {
        self.f.cells()
    }

    /// Steps taken since the last initialisation.
    #[must_use]
    pub const fn steps(&self) -> u64 {
        self.steps
    }

    /// The collision operator.
    #[must_use]
    pub const fn operator(&self) -> Operator3 {
        self.operator
    }

    /// The walls of the box.
    #[must_use]
    pub const fn walls(&self) -> Walls3 {
        self.walls
    }

    /// The uniform body-force density (lattice units).
    #[must_use]
    pub const fn force(&self) -> [f64; 3] {
        self.force
    }

    /// Opens the x ends: a velocity inlet below the first layer and a pressure outlet above
    /// the last ([`OpenX`]; for the pull map the ends become no-slip walls, whose bounced
    /// populations the inlet and outlet rules correct). Takes effect from the next step.
    ///
    /// # Errors
    /// [`OpenX::validate`]'s; [`Lbm3Error::InvalidParameter`] naming `streaming` for a lattice
    /// streaming in place (the inlet and outlet rules are not reversible pulls) and `nx` below 4
    /// cells (the outlet extrapolates from two layers, the inlet is a third).
    pub fn set_open_x(&mut self, open: OpenX) -> Result<(), Lbm3Error> {
        open.validate()?;
        if self.scratch.is_none() {
            return Err(Lbm3Error::InvalidParameter {
                name: "streaming",
                value: 1.0,
                expected: "two lattices with open ends (their rules are not reversible pulls)",
            });
        }
        if self.nx() < 4 {
            return Err(Lbm3Error::InvalidParameter {
                name: "nx",
                value: self.nx() as f64,
                expected: "at least 4 cells with open ends",
            });
        }
        self.walls.x = super::AxisBoundary::NO_SLIP;
        self.open = Some(open);
        // the convective outlet starts from the inflow's equilibrium (init_populations sets
        // it from the initial state)
        self.outlet_memory = if open.outlet == Outlet::Convective {
            let u = open.ramp(self.steps) * open.inlet.max_speed();
            let e = lattice::equilibrium(1.0, [u, 0.0, 0.0]);
            vec![INCOMING_AT_OUTLET.map(|i| e[i]); self.ny() * self.nz()]
        } else {
            Vec::new()
        };
        // the obstacles' links no longer wrap in x
        if let Some(t) = self.obstacles.take() {
            self.set_obstacles(&t.shapes, t.wall_rule)?;
        }
        Ok(())
    }

    /// Places fixed obstacles (cut links under `wall_rule`, forces by momentum exchange,
    /// [`super::obstacle`]); their cells start at rest. Takes effect from the next step.
    ///
    /// # Errors
    /// [`ObstacleTables::new`]'s; [`Lbm3Error::InvalidParameter`] naming `streaming` for a
    /// lattice streaming in place (interpolated links are not reversible pulls).
    pub fn set_obstacles(
        &mut self,
        shapes: &[Shape3],
        wall_rule: WallRule,
    ) -> Result<(), Lbm3Error> {
        if self.scratch.is_none() {
            return Err(Lbm3Error::InvalidParameter {
                name: "streaming",
                value: 1.0,
                expected: "two lattices with obstacles (their links are not reversible pulls)",
            });
        }
        let periodic = self.walls.axes().map(super::AxisBoundary::is_periodic);
        let t = ObstacleTables::new(shapes, wall_rule, self.dims(), periodic)?;
        for &c in &t.solid_cells {
            for (i, w) in lattice::W.iter().enumerate() {
                self.f.set(i, c as usize, T::from_f64(*w));
            }
        }
        self.obstacle_forces = vec![[0.0; 3]; t.len()];
        self.obstacles = Some(Box::new(t));
        Ok(())
    }

    /// Absorbing layers at the open ends ([`Sponge`], the 2D tank's): after each step the
    /// post-collision populations of the layers' columns relax towards the inflow's
    /// equilibrium ([`super::sponge`]). `None` removes them. Takes effect from the next step.
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] naming `sponge` without open ends
    /// ([`Self::set_open_x`] first: the layers relax towards the inflow), and the 2D
    /// channel's checks of the strength and the widths.
    pub fn set_sponge(&mut self, sponge: Option<Sponge>) -> Result<(), Lbm3Error> {
        let Some(sponge) = sponge else {
            self.sponge = None;
            return Ok(());
        };
        if self.open.is_none() {
            return Err(Lbm3Error::InvalidParameter {
                name: "sponge",
                value: 1.0,
                expected: "open x ends (the layers relax towards the inflow; set them first)",
            });
        }
        self.sponge = Some(SpongeLayers3::new(sponge, self.nx())?);
        Ok(())
    }

    /// The absorbing layers, if any.
    #[must_use]
    pub fn sponge(&self) -> Option<Sponge> {
        self.sponge.as_ref().map(|s| s.sponge)
    }

    /// The obstacles' tables (solid cells, cut links), if any.
    #[must_use]
    pub fn obstacles(&self) -> Option<&ObstacleTables> {
        self.obstacles.as_deref()
    }

    /// The force of the fluid on each obstacle over the last step (lattice units: momentum
    /// per step), in the order they were given.
    #[must_use]
    pub fn obstacle_forces(&self) -> &[[f64; 3]] {
        &self.obstacle_forces
    }

    /// What the sweep adds to the bulk (open ends at the step being taken with the inflow's
    /// fluctuation `plane` at that step, obstacles).
    pub(super) fn extras<'a>(&'a self, plane: Option<&'a [[f64; 3]]>) -> Extras<'a> {
        Extras {
            open: self.open.as_ref().map(|open| OpenStep {
                open,
                step: self.steps,
                fluctuation: plane,
                outlet_memory: self.memory(),
            }),
            obstacles: self.obstacles.as_deref(),
        }
    }

    /// Seeded turbulence on the inflow ([`super::turbulence`], the 2D tank's settings with
    /// the length scale in cells), convected at the inlet's mean speed; `None` removes it.
    /// Takes effect from the next step.
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] naming `turbulence` without open ends
    /// ([`Self::set_open_x`] first), and the generator's checks of the intensity and length.
    pub fn set_inflow_turbulence(
        &mut self,
        turbulence: Option<Turbulence>,
    ) -> Result<(), Lbm3Error> {
        let Some(t) = turbulence else {
            self.turbulence = None;
            return Ok(());
        };
        let Some(open) = self.open else {
            return Err(Lbm3Error::InvalidParameter {
                name: "turbulence",
                value: 1.0,
                expected: "open x ends (the fluctuation enters through the inlet; set them first)",
            });
        };
        let mean = match open.inlet {
            InletProfile3::Uniform { u } => u,
            InletProfile3::Duct { u_max } => 4.0 / 9.0 * u_max,
        };
        let state = InflowTurbulence3::new(t, mean, self.ny(), self.nz())?;
        self.inflow_plane = vec![[0.0; 3]; self.ny() * self.nz()];
        self.turbulence = Some(state);
        Ok(())
    }

    /// The convective outlet's memory, if the outlet is convective.
    fn memory(&self) -> Option<&[[f64; 5]]> {
        (!self.outlet_memory.is_empty()).then_some(self.outlet_memory.as_slice())
    }

    /// The convective outlet's step (2D: `lbm::domain`): each incoming population of the last
    /// layer at the step's end, `(f_i(N - 1, t) + U f_i(N - 2, t + 1)) / (1 + U)`, with
    /// `f_i(N - 2, t + 1)` pulled from the post-collision populations `f` (walls included) and
    /// `U` the inflow's mean speed; in parallel over z-layers, each cell on its own.
    fn advance_outlet_memory(&mut self) {
        let Some(open) = self.open else { return };
        if self.outlet_memory.is_empty() {
            return;
        }
        let lambda = match open.inlet {
            InletProfile3::Uniform { u } => u,
            InletProfile3::Duct { u_max } => 4.0 / 9.0 * u_max,
        };
        let dims = self.dims();
        let [nx, ny, _] = dims;
        let (f, walls) = (&self.f, self.walls);
        self.outlet_memory
            .par_chunks_mut(ny)
            .enumerate()
            .for_each(|(z, row)| {
                for (y, m) in row.iter_mut().enumerate() {
                    for (k, &i) in INCOMING_AT_OUTLET.iter().enumerate() {
                        let s = walls.source(i, [nx - 2, y, z], dims);
                        let nb = f
                            .get(s.plane, f.index(s.cell[0], s.cell[1], s.cell[2]))
                            .to_f64();
                        m[k] = (m[k] + lambda * nb) / (1.0 + lambda);
                    }
                }
            });
    }

    /// The inflow's fluctuation at the step about to be taken (none without turbulence).
    pub(super) fn fluctuation_now(&self) -> Option<Vec<[f64; 3]>> {
        self.turbulence.as_ref().map(|t| {
            let mut plane = vec![[0.0; 3]; self.ny() * self.nz()];
            t.plane(self.steps, &mut plane);
            plane
        })
    }

    /// The open x ends, if any.
    #[must_use]
    pub const fn open_x(&self) -> Option<&OpenX> {
        self.open.as_ref()
    }

    /// Changes the uniform body-force density; takes effect from the next step.
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] for a non-finite component (the force is unchanged).
    pub fn set_force(&mut self, force: [f64; 3]) -> Result<(), Lbm3Error> {
        check_force(force)?;
        self.force = force;
        Ok(())
    }

    /// How the lattice streams.
    #[must_use]
    pub const fn streaming(&self) -> Streaming {
        if self.scratch.is_some() {
            Streaming::TwoLattices
        } else {
            Streaming::InPlace
        }
    }

    /// Whether the populations are in the two-lattice layout (always with two lattices; in
    /// place after an even number of steps, [`in_place`]).
    #[must_use]
    pub const fn natural_layout(&self) -> bool {
        self.scratch.is_some() || self.steps.is_multiple_of(2)
    }

    /// The populations (post-collision of the last step) as stored: in place after an odd
    /// number of steps they are in the swapped layout ([`Self::natural_layout`]).
    #[must_use]
    pub const fn populations(&self) -> &Populations3<T> {
        &self.f
    }

    /// The populations and the step count, for the device path's read-back
    /// ([`super::gpu::GpuLbm3::to_cpu`]).
    #[cfg(feature = "gpu")]
    pub(crate) fn state_mut(&mut self) -> (&mut Populations3<T>, &mut u64) {
        (&mut self.f, &mut self.steps)
    }

    /// Bytes allocated per cell for the population lattices (pads included): the real
    /// memory footprint of the solver's state.
    #[must_use]
    pub fn bytes_per_cell(&self) -> f64 {
        let scratch = self
            .scratch
            .as_ref()
            .map_or(0, Populations3::allocated_bytes);
        (self.f.allocated_bytes() + scratch) as f64 / self.cells() as f64
    }

    /// Sets the pre-collision populations at time 0 from `init([x, y, z])`. They are stored
    /// where the sweep pulls them from (the inverse of the pull map, walls included), so that
    /// [`Self::macroscopic`] returns exactly their moments.
    pub fn init_populations(&mut self, init: impl Fn([usize; 3]) -> [f64; Q]) {
        let dims = self.dims();
        let [nx, ny, nz] = dims;
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let g = init([x, y, z]);
                    for (i, gi) in g.iter().enumerate() {
                        let s = self.walls.source(i, [x, y, z], dims);
                        let c = self.f.index(s.cell[0], s.cell[1], s.cell[2]);
                        // through an open end the slot holds the cell's own outgoing
                        // population (what the inlet and outlet rules correct), not the
                        // incoming one a closed wall would bounce into it
                        let through_end = self.open.is_some()
                            && ((x == 0 && C3[i][0] > 0) || (x + 1 == nx && C3[i][0] < 0));
                        let v = if through_end { g[OPP3[i]] } else { *gi };
                        self.f.set(s.plane, c, T::from_f64(v));
                    }
                    if x + 1 == nx && !self.outlet_memory.is_empty() {
                        self.outlet_memory[z * ny + y] = INCOMING_AT_OUTLET.map(|i| g[i]);
                    }
                }
            }
        }
        self.steps = 0;
    }

    /// Equilibrium initial state from `init([x, y, z]) = (rho, u)`. The equilibrium is taken
    /// at `u - F / (2 rho)`, so that the Guo velocity [`Self::macroscopic`] reports at time 0
    /// is exactly `u`.
    pub fn init_equilibrium(&mut self, init: impl Fn([usize; 3]) -> (f64, [f64; 3])) {
        let force = self.force;
        self.init_populations(|r| {
            let (rho, u) = init(r);
            lattice::equilibrium(rho, core::array::from_fn(|a| u[a] - 0.5 * force[a] / rho))
        });
    }

    /// One time step.
    pub fn step(&mut self) {
        struct Sweep<'a, T> {
            src: &'a Populations3<T>,
            dst: &'a mut Populations3<T>,
            walls: Walls3,
            extras: Extras<'a>,
        }
        impl<T: Real> WithCollider3<T> for Sweep<'_, T> {
            type Output = Vec<[f64; 3]>;
            fn apply<C: Collide3<T>>(self, c: &C) -> Vec<[f64; 3]> {
                kernel::stream_collide_open(self.src, self.dst, c, self.walls, self.extras)
            }
        }
        struct InPlace<'a, T> {
            f: &'a mut Populations3<T>,
            walls: Walls3,
            natural: bool,
        }
        impl<T: Real> WithCollider3<T> for InPlace<'_, T> {
            type Output = ();
            fn apply<C: Collide3<T>>(self, c: &C) {
                in_place::step(self.f, c, self.walls, self.natural);
            }
        }
        let natural = self.natural_layout();
        // the open ends' state for this step (only two lattices have open ends)
        if let Some(t) = &self.turbulence {
            t.plane(self.steps, &mut self.inflow_plane);
        }
        self.advance_outlet_memory();
        match self.scratch.as_mut() {
            Some(scratch) => {
                let plane = self
                    .turbulence
                    .as_ref()
                    .map(|_| self.inflow_plane.as_slice());
                let extras = Extras {
                    open: self.open.as_ref().map(|open| OpenStep {
                        open,
                        step: self.steps,
                        fluctuation: plane,
                        outlet_memory: (!self.outlet_memory.is_empty())
                            .then_some(self.outlet_memory.as_slice()),
                    }),
                    obstacles: self.obstacles.as_deref(),
                };
                let sweep = Sweep {
                    src: &self.f,
                    dst: scratch,
                    walls: self.walls,
                    extras,
                };
                self.obstacle_forces = with_collider(self.operator, self.force, sweep);
                local_force::recollide(
                    &self.f,
                    scratch,
                    self.walls,
                    extras,
                    self.operator,
                    self.force,
                    &self.local_force,
                );
                core::mem::swap(&mut self.f, scratch);
                if let (Some(layers), Some(open)) = (&self.sponge, &self.open) {
                    let plane = self
                        .turbulence
                        .as_ref()
                        .map(|_| self.inflow_plane.as_slice());
                    layers.relax(
                        &mut self.f,
                        open,
                        self.steps,
                        plane,
                        self.obstacles.as_deref(),
                    );
                }
            }
            None => {
                let sweep = InPlace {
                    f: &mut self.f,
                    walls: self.walls,
                    natural,
                };
                with_collider(self.operator, self.force, sweep);
            }
        }
        self.steps += 1;
    }

    /// `n` time steps.
    pub fn run(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Density and velocity at the current time (the Guo velocity, `u = (j + F/2) / rho`).
    #[must_use]
    pub fn macroscopic(&self) -> Fields3 {
        if self.natural_layout() {
            let plane = self.fluctuation_now();
            let (f, walls, extras) = (&self.f, self.walls, self.extras(plane.as_deref()));
            let mut fields = fields_with(self.dims(), self.force, |r| {
                kernel::gather_extras(f, walls, extras, r)
            });
            self.add_local_half_force(&mut fields);
            fields
        } else {
            let (f, walls) = (&self.f, self.walls);
            fields_with(self.dims(), self.force, |r| {
                in_place::gather(f, walls, r, false)
            })
        }
    }

    /// Total mass `sum_cells sum_i f_i`, in f64, reduced deterministically: fixed chunks of
    /// [`REDUCTION_CHUNK`] cells per plane, summed in parallel, combined in a fixed order (the
    /// result is bit-identical for any thread count; a rayon float `sum()` is not, its
    /// splitting depends on the threads). In place after an odd number of steps the same
    /// values lie in another order: equal to the two-lattice sum to round-off.
    #[must_use]
    pub fn total_mass(&self) -> f64 {
        deterministic_sum(&self.f.planes(), REDUCTION_CHUNK)
    }

    /// The largest difference between a population of this lattice and the same one of
    /// `other` (same size, both in the natural layout): how the tests compare two paths.
    #[must_use]
    pub fn max_population_difference<U: Real>(&self, other: &Lbm3<U>) -> f64 {
        let (a, b) = (self.f.planes(), other.f.planes());
        a.iter()
            .zip(b.iter())
            .flat_map(|(p, q)| p.iter().zip(q.iter()))
            .map(|(x, y)| (x.to_f64() - y.to_f64()).abs())
            .fold(0.0, f64::max)
    }

    /// Whether every population is finite (a cheap divergence check between steps).
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.f
            .planes()
            .par_iter()
            .all(|p| p.iter().all(|v| v.to_f64().is_finite()))
    }
}
