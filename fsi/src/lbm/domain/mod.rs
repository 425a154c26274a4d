//! The channel around the bulk sweep: velocity inlet, outflow, and solid obstacles with
//! interpolated bounce-back and momentum-exchange forces.
//!
//! The fused kernel ([`super::kernel`]) streams and collides every cell as if the box were
//! periodic in x. Afterwards the cells next to an inlet, an outlet or an obstacle (a few
//! percent of the lattice) are recomputed here from the same source populations with their
//! own pull rules, and collided again with the same operator; solid cells are reset to rest.
//! Each rule is precomputed once per geometry:
//!
//! - inlet (left edge, the wall half a cell before column 0): moving-wall bounce-back (Ladd,
//!   J. Fluid Mech. 271, 285, 1994), `f_i = f*_opp(i) + 6 w_i rho c_i . u_in`, with `u_in`
//!   taken where the link crosses the inlet plane, `x_f - c_i / 2` (Krüger et al. 2017, sec.
//!   5.3.3): for the diagonal links half a row below or above the cell centre. The cell
//!   centre's velocity there is an O(dx) error, `(c_i / 2) . grad u`, that injects a spurious
//!   cross-flow towards the centre line of a parabolic inflow: it cost Schäfer-Turek 2D-1
//!   4-13 % of its lift at 20-60 cells per diameter (first-order convergence of c_L);
//! - outlet (right edge): anti-bounce-back at the reference density (Izquierdo & Fueyo, PRE
//!   78, 046707, 2008; Krüger et al., "The Lattice Boltzmann Method", 2017, eq. 5.53),
//!   `f_i = -f*_opp(i) + 2 w_i rho_0 [1 + 9/2 (c_i . u_w)^2 - 3/2 u_w^2]` with `u_w`
//!   extrapolated from the last two columns; or a convective (Orlanski-type) outflow,
//!   `f_i(N, t+1) = (f_i(N, t) + U f_i(N-1, t+1)) / (1 + U)` (Yang, PRE 87, 023305, 2013);
//! - obstacles: Bouzidi, Firdaouss & Lallemand (Phys. Fluids 13, 3452, 2001) linear
//!   interpolated bounce-back with the wall at the exact fraction `q` of the link, and the
//!   force by momentum exchange along every cut link (Mei, Yu, Shyy & Luo, PRE 65, 041203,
//!   2002): `F = sum_links -c_i (f*_opp(i)(x_f) + f_i(x_f))`.
//!
//! The parts: this file holds the channel's description ([`Channel`], [`Outlet`], [`WallRule`])
//! and [`Domain`], built by [`Domain::new`] as a pipeline of named stages; `rules.rs` the
//! per-population rules of the boundary cells and their set-up (open edges, bulk pulls,
//! obstacle links); `pass.rs` the boundary pass of one step ([`Domain::apply`]) and the read-out
//! of one cell through the rules; `sponge.rs` the absorbing layers ([`Sponge`]).

mod pass;
mod rules;
mod sponge;

pub(crate) use rules::{BoundaryCell, Rule};
pub use sponge::Sponge;

use super::LbmError;
use super::boundaries::Boundaries;
use super::inlet::{FluctuationBasis, Inlet, InletState};
use super::lattice::Q;
use super::obstacle::Shape;
use super::storage::Real;

/// Fewest cells across an obstacle's thinnest dimension.
pub const MIN_OBSTACLE_CELLS: f64 = 2.0;

/// What leaves the channel at its right edge.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum Outlet {
    /// Anti-bounce-back at the reference density 1 (fixes the pressure level).
    #[default]
    Pressure,
    /// Convective outflow at the mean inflow speed (lets vortices leave with less
    /// reflection; the pressure level floats).
    Convective,
}

/// The channel: walls in y, an optional inlet/outlet pair in x, obstacles.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Channel {
    /// Walls (or periodicity) in y.
    pub walls: Boundaries,
    /// The inlet at the left edge (with `outlet` at the right); `None`: periodic in x.
    pub inlet: Option<Inlet>,
    /// The outflow (used with an inlet).
    pub outlet: Outlet,
    /// Solid obstacles (lattice coordinates).
    pub obstacles: Vec<Shape>,
    /// Absorbing layers at the inlet and the outlet (with an inlet only).
    pub sponge: Option<Sponge>,
    /// The interpolated bounce-back rule on obstacles.
    #[serde(default)]
    pub wall_rule: WallRule,
}

/// Interpolated bounce-back on a link cut at the fraction `q` (fluid node `x_f`, population
/// `f_i` entering from the wall, `f*` post-collision):
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum WallRule {
    /// Bouzidi, Firdaouss & Lallemand 2001 linear ("BFL"): `q < 1/2`:
    /// `f_i = 2q f*_opp(x_f) + (1 - 2q) f*_opp(x_f + c_i)`; `q >= 1/2`:
    /// `f_i = f*_opp(x_f) / 2q + (2q - 1)/(2q) f*_i(x_f)`.
    #[default]
    Bouzidi,
    /// Ginzburg & d'Humières' central linear interpolation ("CLI", PRE 68, 066614, 2003),
    /// `f_i = f*_opp(x_f) + k (f*_opp(x_f + c_i) - f*_i(x_f))`, `k = (1 - 2q)/(1 + 2q)`.
    CentralLinear,
}

/// The precomputed channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    channel: Channel,
    nx: usize,
    ny: usize,
    solid: Vec<bool>,
    solid_cells: Vec<u32>,
    cells: Vec<BoundaryCell>,
    inlet: Option<InletState>,
    /// Convective outlet memory: the pre-collision incoming populations of the last column.
    outlet_memory: Vec<[f64; 3]>,
    forces: Vec<[f64; 2]>,
    /// The forces of the step before.
    previous_forces: Vec<[f64; 2]>,
    cut_links: Vec<usize>,
    /// Position of each cell in `cells` (`u32::MAX`: not a boundary cell).
    index: Vec<u32>,
    /// Where each row's boundary cells start in `cells` (`ny + 1` offsets, row-major): the
    /// sweep recomputes a row's cells right after writing the row.
    cell_row_start: Vec<u32>,
    /// The same offsets into `solid_cells`.
    solid_row_start: Vec<u32>,
    /// The (boundary cell, population) pairs the momentum exchange visits after the sweep, in
    /// cell then population order: the cut links and the outlet's incoming populations.
    exchange: Vec<(u32, u8)>,
    /// Momentum is `rho_0 u` (incompressible equilibrium) rather than `rho u`.
    incompressible: bool,
    /// The inflow velocity of every row at step `inflow_step` (evaluated once per step for the
    /// inlet cells and the absorbing layers, through `inflow_basis`).
    inflow_rows: Vec<(f64, f64)>,
    /// The inflow velocity at the row edges `y = 0, 1, ..., ny` at step `inflow_step`, where
    /// the diagonal links cross the inlet plane.
    inflow_edges: Vec<(f64, f64)>,
    inflow_step: Option<u64>,
    /// The inlet's height-only parts at the rows' centres then the edges.
    inflow_basis: Option<FluctuationBasis>,
    /// Absorbing-layer columns and their relaxation rates.
    sponge_columns: Vec<(usize, f64)>,
    /// The same layers laid out for the sweep (empty without an inlet: they relax towards
    /// the inflow).
    sponge: sponge::SpongeLayers,
}

/// The directions that enter through the inlet (`c_x = +1`) and the outlet (`c_x = -1`).
const INCOMING_OUTLET: [usize; 3] = [3, 6, 7];

impl Domain {
    /// Precomputes the rules of an `nx` x `ny` channel, in stages: the channel's checks, the
    /// inflow state, the solid cells, the boundary cells' rules (open edges, obstacle links),
    /// their index, the absorbing layers.
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`] / [`LbmError::Resolution`] for bad obstacles or inlet,
    /// periodic walls with an inlet that is not allowed, or an obstacle that leaves no fluid.
    pub fn new(channel: Channel, nx: usize, ny: usize) -> Result<Self, LbmError> {
        validate_channel(&channel, nx)?;
        let inlet = channel
            .inlet
            .map(|i| InletState::new(i, ny as f64))
            .transpose()?;
        let (solid, solid_cells) = rules::rasterise(&channel.obstacles, nx, ny)?;
        let (cells, cut_links) = rules::boundary_cells(&channel, &solid, nx, ny, inlet.is_some());
        let index = rules::boundary_index(&cells, nx, ny);
        let cell_row_start = rules::row_starts(cells.iter().map(|c| c.y as usize), ny);
        let solid_row_start = rules::row_starts(solid_cells.iter().map(|&s| s as usize / nx), ny);
        let exchange = rules::exchanged(&cells);
        let sponge_columns = channel.sponge.map(|sp| sp.columns(nx)).unwrap_or_default();
        let n_obstacles = channel.obstacles.len();
        Ok(Self {
            incompressible: false,
            inflow_rows: vec![(0.0, 0.0); ny],
            inflow_edges: vec![(0.0, 0.0); ny + 1],
            inflow_step: None,
            inflow_basis: inlet.as_ref().map(|s| {
                let rows = (0..ny).map(|y| y as f64 + 0.5);
                let edges = (0..=ny).map(|e| e as f64);
                s.fluctuation_basis(&rows.chain(edges).collect::<Vec<f64>>())
            }),
            sponge: if inlet.is_some() {
                sponge::SpongeLayers::new(&sponge_columns, nx, ny, &solid)
            } else {
                sponge::SpongeLayers::default()
            },
            sponge_columns,
            index,
            cell_row_start,
            solid_row_start,
            exchange,
            channel,
            nx,
            ny,
            solid,
            solid_cells,
            cells,
            inlet,
            outlet_memory: vec![[0.0; 3]; ny],
            forces: vec![[0.0; 2]; n_obstacles],
            previous_forces: vec![[0.0; 2]; n_obstacles],
            cut_links,
        })
    }

    /// Uses the incompressible momentum `rho_0 u` in the inlet and outlet rules (set by
    /// [`super::Lbm::channel`] from the operator).
    pub fn set_incompressible(&mut self, incompressible: bool) {
        self.incompressible = incompressible;
    }

    /// The channel description.
    #[must_use]
    pub const fn channel(&self) -> &Channel {
        &self.channel
    }

    /// Whether cell (`x`, `y`) is inside an obstacle.
    #[must_use]
    pub fn is_solid(&self, x: usize, y: usize) -> bool {
        self.solid[y * self.nx + x]
    }

    /// Whether cell (`x`, `y`) is recomputed by the boundary pass (next to the inlet, the
    /// outlet or an obstacle).
    #[must_use]
    pub fn is_boundary_cell(&self, x: usize, y: usize) -> bool {
        self.index[y * self.nx + x] != u32::MAX
    }

    /// The solid mask, row-major.
    #[must_use]
    pub fn solid_mask(&self) -> &[bool] {
        &self.solid
    }

    /// Number of fluid cells recomputed by the boundary pass.
    #[must_use]
    pub fn boundary_cell_count(&self) -> usize {
        self.cells.len()
    }

    /// Lattice links cut by each obstacle.
    #[must_use]
    pub fn cut_links(&self) -> &[usize] {
        &self.cut_links
    }

    /// The hydrodynamic force on each obstacle during the last step (lattice units: force
    /// per unit depth, `rho_0 = 1`, `dx = dt = 1`), momentum exchange.
    #[must_use]
    pub fn forces(&self) -> &[[f64; 2]] {
        &self.forces
    }

    /// The mean of the last two steps' forces (lattice units). Near `tau = 1/2` the
    /// non-equilibrium populations flip sign every step, and so does part of the momentum
    /// exchange: the instantaneous force of the tank's plate carried a period-2 oscillation
    /// larger than its shedding lift (c_L rms 3.35 raw, 2.0 without it). The two-step mean
    /// removes that oscillation and keeps everything slower (it is centred at the step's
    /// start, half a step earlier than [`Self::forces`]).
    #[must_use]
    pub fn mean_forces(&self) -> Vec<[f64; 2]> {
        self.forces
            .iter()
            .zip(&self.previous_forces)
            .map(|(a, b)| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])])
            .collect()
    }

    /// Cells along x (the GPU tables' row-major indices).
    #[cfg(feature = "gpu")]
    pub(crate) const fn nx(&self) -> usize {
        self.nx
    }

    /// Cells along y.
    #[cfg(feature = "gpu")]
    pub(crate) const fn ny(&self) -> usize {
        self.ny
    }

    /// The boundary cells and their rules, in the boundary pass's order (the GPU tables).
    #[cfg(feature = "gpu")]
    pub(crate) fn boundary_cells(&self) -> &[BoundaryCell] {
        &self.cells
    }

    /// Row-major indices of the cells inside obstacles (the GPU's solid reset).
    #[cfg(feature = "gpu")]
    pub(crate) fn solid_cells(&self) -> &[u32] {
        &self.solid_cells
    }

    /// Absorbing-layer columns and their relaxation rates (the GPU's sponge list).
    #[cfg(feature = "gpu")]
    pub(crate) fn sponge_columns(&self) -> &[(usize, f64)] {
        &self.sponge_columns
    }

    /// The inflow state (`None` without an inlet).
    #[cfg(feature = "gpu")]
    pub(crate) const fn inlet_state(&self) -> Option<&InletState> {
        self.inlet.as_ref()
    }
    /// Relaxes row `y` of the post-collision populations (`row[i]`: plane `i`'s row) in the
    /// absorbing layers towards the inflow of the step being taken, which
    /// [`Self::refresh_inflow`] must have evaluated: the bulk sweep calls it on each row it
    /// has just written.
    pub(crate) fn relax_sponge_row<T: Real>(&self, y: usize, row: &mut [&mut [T]; Q]) {
        if !self.sponge.is_empty() {
            self.sponge
                .relax_row(y, row, self.inflow_rows[y], &self.solid);
        }
    }

    /// The inflow of every row centre then every row edge at `step` (`2 ny + 1` values; empty
    /// without an inlet), through the tabulated basis as the CPU's boundary pass takes it:
    /// the GPU's per-step inflow upload.
    #[cfg(feature = "gpu")]
    pub(crate) fn inflow_block(&self, step: u64) -> Vec<(f64, f64)> {
        let (Some(inlet), Some(basis)) = (self.inlet.as_ref(), self.inflow_basis.as_ref()) else {
            return Vec::new();
        };
        let mut all = vec![(0.0, 0.0); 2 * self.ny + 1];
        inlet.velocities(basis, step, &mut all);
        all
    }

    /// The convective outlet's memory (incoming populations 3, 6, 7 of the last column, per
    /// row).
    #[must_use]
    pub fn outlet_memory(&self) -> &[[f64; 3]] {
        &self.outlet_memory
    }

    /// Replaces the outlet memory and the last two steps' forces (the GPU path's state,
    /// copied back for [`Self::gather_cell`] and [`Self::mean_forces`]).
    pub fn set_device_state(
        &mut self,
        outlet_memory: &[[f64; 3]],
        forces: &[[f64; 2]],
        previous: &[[f64; 2]],
    ) {
        self.outlet_memory.copy_from_slice(outlet_memory);
        self.forces.copy_from_slice(forces);
        self.previous_forces.copy_from_slice(previous);
    }

    /// Sets the convective outlet's memory from the pre-collision populations `g(y)` of the
    /// last column at the initial time.
    pub fn set_outlet_memory(&mut self, g: impl Fn(usize) -> [f64; Q]) {
        for (y, m) in self.outlet_memory.iter_mut().enumerate() {
            let f = g(y);
            *m = INCOMING_OUTLET.map(|i| f[i]);
        }
    }
}

/// The channel's own checks, before anything is built: each obstacle's size, the absorbing
/// layers, the obstacle count (a link names its obstacle in 16 bits).
fn validate_channel(channel: &Channel, nx: usize) -> Result<(), LbmError> {
    for s in &channel.obstacles {
        s.validate(MIN_OBSTACLE_CELLS)?;
    }
    if let Some(sp) = channel.sponge {
        sp.validate(nx)?;
    }
    if channel.obstacles.len() > usize::from(u16::MAX) {
        return Err(LbmError::InvalidParameter {
            name: "obstacles",
            value: channel.obstacles.len() as f64,
            expected: "at most 65535 obstacles",
        });
    }
    Ok(())
}
