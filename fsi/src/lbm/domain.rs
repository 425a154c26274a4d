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

use super::LbmError;
use super::boundaries::{Boundaries, wrap_x};
use super::collision::{Collide, Operator, WithCollider, with_collider};
use super::inlet::{Inlet, InletState};
use super::lattice::{CX, CY, OPP, Q, W};
use super::obstacle::Shape;
use super::storage::{Populations, Real};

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

/// Where one population of a boundary cell comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Rule {
    /// From `plane` at `cell` (row-major index), as in the bulk.
    Pull { plane: u8, cell: u32 },
    /// `a f*_opp(i)(x_f) + b f*_plane(cell)`: Bouzidi's interpolated bounce-back on a link cut
    /// by obstacle `obstacle`.
    Link {
        a: f64,
        b: f64,
        plane: u8,
        cell: u32,
        /// Coefficient of `f*_i(x_f)` (the population leaving the wall).
        c: f64,
        obstacle: u16,
    },
    /// Moving-wall bounce-back with the inflow velocity of this row.
    Inlet,
    /// Outflow.
    Outlet,
}

/// A fluid cell with at least one non-bulk rule.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BoundaryCell {
    pub(crate) x: u32,
    pub(crate) y: u32,
    pub(crate) rules: [Rule; Q],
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
    /// Momentum is `rho_0 u` (incompressible equilibrium) rather than `rho u`.
    incompressible: bool,
    /// The inflow velocity of every row at step `inflow_step` (the turbulent modes cost 64
    /// sines per row: evaluated once per step for the inlet cells and the absorbing layers).
    inflow_rows: Vec<(f64, f64)>,
    /// The inflow velocity at the row edges `y = 0, 1, ..., ny` at step `inflow_step`, where
    /// the diagonal links cross the inlet plane.
    inflow_edges: Vec<(f64, f64)>,
    inflow_step: Option<u64>,
    /// Absorbing-layer columns and their relaxation rates.
    sponge_columns: Vec<(usize, f64)>,
}

/// The directions that enter through the inlet (`c_x = +1`) and the outlet (`c_x = -1`).
const INCOMING_OUTLET: [usize; 3] = [3, 6, 7];

impl Domain {
    /// Precomputes the rules of an `nx` x `ny` channel.
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`] / [`LbmError::Resolution`] for bad obstacles or inlet,
    /// periodic walls with an inlet that is not allowed, or an obstacle that leaves no fluid.
    pub fn new(channel: Channel, nx: usize, ny: usize) -> Result<Self, LbmError> {
        for s in &channel.obstacles {
            s.validate(MIN_OBSTACLE_CELLS)?;
        }
        if let Some(sp) = channel.sponge {
            if !(sp.strength > 0.0 && sp.strength <= 1.0) {
                return Err(LbmError::InvalidParameter {
                    name: "sponge.strength",
                    value: sp.strength,
                    expected: "in (0, 1]",
                });
            }
            if sp.inlet_cells + sp.outlet_cells >= nx / 2 {
                return Err(LbmError::InvalidParameter {
                    name: "sponge width (cells)",
                    value: (sp.inlet_cells + sp.outlet_cells) as f64,
                    expected: "less than half the channel's length",
                });
            }
        }
        if channel.obstacles.len() > usize::from(u16::MAX) {
            return Err(LbmError::InvalidParameter {
                name: "obstacles",
                value: channel.obstacles.len() as f64,
                expected: "at most 65535 obstacles",
            });
        }
        let inlet = channel
            .inlet
            .map(|i| InletState::new(i, ny as f64))
            .transpose()?;
        let centre = |x: usize, y: usize| [x as f64 + 0.5, y as f64 + 0.5];
        let mut solid = vec![false; nx * ny];
        let mut solid_cells = Vec::new();
        for y in 0..ny {
            for x in 0..nx {
                if channel.obstacles.iter().any(|s| s.contains(centre(x, y))) {
                    solid[y * nx + x] = true;
                    solid_cells.push((y * nx + x) as u32);
                }
            }
        }
        if solid_cells.len() == nx * ny {
            return Err(LbmError::InvalidParameter {
                name: "obstacles",
                value: solid_cells.len() as f64,
                expected: "to leave fluid cells in the channel",
            });
        }
        let open_x = inlet.is_some();
        let walls = channel.walls;
        let mut cells = Vec::new();
        let mut cut_links = vec![0; channel.obstacles.len()];
        for y in 0..ny {
            for x in 0..nx {
                if solid[y * nx + x] {
                    continue;
                }
                let mut special = false;
                let rules: [Rule; Q] = core::array::from_fn(|i| {
                    let sx = x as i64 - i64::from(CX[i]);
                    if open_x && !(0..nx as i64).contains(&sx) {
                        special = true;
                        return if CX[i] > 0 { Rule::Inlet } else { Rule::Outlet };
                    }
                    let src = walls.source(i, y, ny);
                    let px = wrap_x(x, src.dx, nx);
                    let pcell = src.row * nx + px;
                    if src.plane == i && solid[pcell] {
                        special = true;
                        // the wall along the link from x_f towards the solid node x_f - c_i, in
                        // unwrapped coordinates (a link across the periodic edge is one cell
                        // long, not the width of the box)
                        let here_c = centre(x, y);
                        let solid_c = [here_c[0] - f64::from(CX[i]), here_c[1] - f64::from(CY[i])];
                        let (k, q) = channel
                            .obstacles
                            .iter()
                            .enumerate()
                            .filter(|(_, s)| s.contains(solid_c) || s.contains(centre(px, src.row)))
                            .map(|(k, s)| (k, s.wall_fraction(here_c, solid_c)))
                            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
                        cut_links[k] += 1;
                        let here = (y * nx + x) as u32;
                        // the second node of the q < 1/2 branch: x_f + c_i, fluid and inside
                        // (across a periodic edge: wrapped)
                        let mut fx = x as i64 + i64::from(CX[i]);
                        let mut fy = y as i64 + i64::from(CY[i]);
                        if !open_x {
                            fx = fx.rem_euclid(nx as i64);
                        }
                        if walls == Boundaries::Periodic {
                            fy = fy.rem_euclid(ny as i64);
                        }
                        let far = if (0..nx as i64).contains(&fx) && (0..ny as i64).contains(&fy) {
                            let c = fy as usize * nx + fx as usize;
                            (!solid[c]).then_some(c as u32)
                        } else {
                            None
                        };
                        let ob = k as u16;
                        return match (channel.wall_rule, q < 0.5, far) {
                            (WallRule::Bouzidi, true, Some(c)) => Rule::Link {
                                a: 2.0 * q,
                                b: 1.0 - 2.0 * q,
                                plane: OPP[i] as u8,
                                cell: c,
                                c: 0.0,
                                obstacle: ob,
                            },
                            (WallRule::Bouzidi, false, _) => Rule::Link {
                                a: 0.5 / q,
                                b: 0.0,
                                plane: i as u8,
                                cell: here,
                                c: (2.0 * q - 1.0) / (2.0 * q),
                                obstacle: ob,
                            },
                            (WallRule::CentralLinear, _, Some(c)) => {
                                let kappa = (1.0 - 2.0 * q) / (1.0 + 2.0 * q);
                                Rule::Link {
                                    a: 1.0,
                                    b: kappa,
                                    plane: OPP[i] as u8,
                                    cell: c,
                                    c: -kappa,
                                    obstacle: ob,
                                }
                            }
                            // no second fluid node: half-way bounce-back
                            _ => Rule::Link {
                                a: 1.0,
                                b: 0.0,
                                plane: i as u8,
                                cell: here,
                                c: 0.0,
                                obstacle: ob,
                            },
                        };
                    }
                    Rule::Pull {
                        plane: src.plane as u8,
                        cell: pcell as u32,
                    }
                });
                if special {
                    cells.push(BoundaryCell {
                        x: x as u32,
                        y: y as u32,
                        rules,
                    });
                }
            }
        }
        let n_obstacles = channel.obstacles.len();
        let mut index = vec![u32::MAX; nx * ny];
        for (k, c) in cells.iter().enumerate() {
            index[c.y as usize * nx + c.x as usize] = k as u32;
        }
        let sponge_columns = channel
            .sponge
            .map(|sp| {
                (0..sp.inlet_cells)
                    .map(|x| (x, 1.0 - (x as f64 + 0.5) / sp.inlet_cells as f64))
                    .chain((nx - sp.outlet_cells..nx).map(|x| {
                        let depth = (x as f64 + 0.5 - (nx - sp.outlet_cells) as f64)
                            / sp.outlet_cells as f64;
                        (x, depth)
                    }))
                    .map(|(x, depth)| (x, sp.strength * depth * depth))
                    .collect()
            })
            .unwrap_or_default();
        Ok(Self {
            incompressible: false,
            inflow_rows: vec![(0.0, 0.0); ny],
            inflow_edges: vec![(0.0, 0.0); ny + 1],
            inflow_step: None,
            sponge_columns,
            index,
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

    /// Evaluates the inflow of every row and row edge at `step` once.
    fn refresh_inflow(&mut self, step: u64) {
        if self.inlet.is_none() || self.inflow_step == Some(step) {
            return;
        }
        self.inflow_step = None;
        let rows: Vec<(f64, f64)> = (0..self.ny).map(|y| self.inflow(y, step)).collect();
        let edges: Vec<(f64, f64)> = (0..=self.ny)
            .map(|e| self.inflow_at_edge(e, step))
            .collect();
        self.inflow_rows = rows;
        self.inflow_edges = edges;
        self.inflow_step = Some(step);
    }

    /// The streamed (pre-collision) populations of a boundary cell at the next time level.
    fn gather<T: Real>(&self, src: &[&[T]; Q], c: &BoundaryCell, step: u64) -> [f64; Q] {
        let nx = self.nx;
        let (x, y) = (c.x as usize, c.y as usize);
        let here = y * nx + x;
        let star = |plane: usize, cell: usize| src[plane][cell].to_f64();
        let mut f = [0.0; Q];
        for i in 0..Q {
            f[i] = match c.rules[i] {
                Rule::Pull { plane, cell } => star(plane as usize, cell as usize),
                Rule::Link {
                    a,
                    b,
                    plane,
                    cell,
                    c,
                    ..
                } => {
                    a * star(OPP[i], here)
                        + b * star(plane as usize, cell as usize)
                        + c * star(i, here)
                }
                Rule::Inlet => {
                    let rho: f64 = if self.incompressible {
                        1.0
                    } else {
                        (0..Q).map(|k| star(k, here)).sum()
                    };
                    let (ux, uy) = self.inflow_on_link(i, y, step);
                    let cu = f64::from(CX[i]) * ux + f64::from(CY[i]) * uy;
                    star(OPP[i], here) + 6.0 * W[i] * rho * cu
                }
                Rule::Outlet => match self.channel.outlet {
                    Outlet::Pressure => {
                        let (ux, uy) = extrapolated_velocity(src, nx, x, y, self.incompressible);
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
            };
        }
        f
    }

    /// The boundary pass of one step: recomputes the boundary cells of `dst` from `src` (the
    /// post-collision populations the bulk sweep read), accumulates the obstacle forces and
    /// resets the solid cells to rest. `step` is the index of the step being taken;
    /// `local_force` (sorted by cell, as [`super::Lbm::set_local_forces`] keeps it) adds to
    /// `force` at the boundary cells it names.
    pub fn apply<T: Real>(
        &mut self,
        src: &Populations<T>,
        dst: &mut Populations<T>,
        operator: Operator,
        force: [f64; 2],
        local_force: &[(usize, [f64; 2])],
        step: u64,
    ) {
        struct Pass<'a, T> {
            domain: &'a mut Domain,
            src: &'a Populations<T>,
            dst: &'a mut Populations<T>,
            operator: Operator,
            force: [f64; 2],
            local_force: &'a [(usize, [f64; 2])],
            step: u64,
        }
        // a boundary cell with a local force (an immersed body's kernel reaching an
        // obstacle) collides under its total force: the one collision, built for that force
        struct Forced<'a, T> {
            f: &'a mut [T; Q],
        }
        impl<T: Real> WithCollider<T> for Forced<'_, T> {
            type Output = ();
            fn apply<C: Collide<T>>(self, op: &C) {
                op.collide(self.f);
            }
        }
        impl<T: Real> WithCollider<T> for Pass<'_, T> {
            type Output = ();
            fn apply<C: Collide<T>>(self, op: &C) {
                let d = self.domain;
                let planes = self.src.planes();
                d.refresh_inflow(self.step);
                d.previous_forces.clone_from(&d.forces);
                for f in &mut d.forces {
                    *f = [0.0; 2];
                }
                let mut forces = core::mem::take(&mut d.forces);
                let mut memory = d.outlet_memory.clone();
                for c in &d.cells {
                    let f = d.gather(&planes, c, self.step);
                    let here = c.y as usize * d.nx + c.x as usize;
                    for i in 0..Q {
                        match c.rules[i] {
                            Rule::Link { obstacle, .. } => {
                                let out = planes[OPP[i]][here].to_f64();
                                let m = out + f[i];
                                // the fluid gains c_i (f_i + f*_opp): the obstacle the opposite
                                forces[obstacle as usize][0] -= f64::from(CX[i]) * m;
                                forces[obstacle as usize][1] -= f64::from(CY[i]) * m;
                            }
                            Rule::Outlet => {
                                if let Some(k) = INCOMING_OUTLET.iter().position(|&d| d == i) {
                                    memory[c.y as usize][k] = f[i];
                                }
                            }
                            _ => {}
                        }
                    }
                    let mut g: [T; Q] = core::array::from_fn(|i| T::from_f64(f[i]));
                    match self.local_force.binary_search_by_key(&here, |e| e.0) {
                        Ok(k) => {
                            let lf = self.local_force[k].1;
                            let total = [self.force[0] + lf[0], self.force[1] + lf[1]];
                            with_collider(self.operator, total, Forced { f: &mut g });
                        }
                        Err(_) => op.collide(&mut g),
                    }
                    for (i, v) in g.iter().enumerate() {
                        self.dst.set(i, c.x as usize, c.y as usize, *v);
                    }
                }
                d.forces = forces;
                d.outlet_memory = memory;
                if d.inlet.is_some() && !d.sponge_columns.is_empty() {
                    sponge(self.dst, &d.sponge_columns, &d.inflow_rows, &d.solid);
                }
                let nx = d.nx;
                for &s in &d.solid_cells {
                    let (x, y) = (s as usize % nx, s as usize / nx);
                    for (i, w) in W.iter().enumerate() {
                        self.dst.set(i, x, y, T::from_f64(*w));
                    }
                }
            }
        }
        with_collider(
            operator,
            force,
            Pass {
                domain: self,
                src,
                dst,
                operator,
                force,
                local_force,
                step,
            },
        );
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

/// Relaxes the populations of the sponge columns towards the inflow equilibrium of their
/// row (rows in parallel).
fn sponge<T: Real>(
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
        let feq = super::lattice::equilibrium(1.0, ux, uy);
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
