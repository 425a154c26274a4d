//! The per-population rules of the boundary cells, precomputed once per geometry, and their
//! set-up stages: the solid cells ([`rasterise`]), the rule of each population of a fluid cell
//! (through an open x edge, from an obstacle's wall along a cut link, or the bulk's pull), the
//! wall rule's coefficients on a cut link, and the index from cells to boundary cells.

use super::{Channel, WallRule};
use crate::lbm::LbmError;
use crate::lbm::boundaries::{Boundaries, wrap_x};
use crate::lbm::lattice::{CX, CY, OPP, Q};
use crate::lbm::obstacle::Shape;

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

/// The centre of cell (`x`, `y`) in lattice coordinates.
fn centre(x: usize, y: usize) -> [f64; 2] {
    [x as f64 + 0.5, y as f64 + 0.5]
}

/// The cells whose centre an obstacle contains: the row-major solid mask and the solid cells'
/// indices.
///
/// # Errors
/// [`LbmError::InvalidParameter`] where the obstacles leave no fluid cell.
pub(super) fn rasterise(
    obstacles: &[Shape],
    nx: usize,
    ny: usize,
) -> Result<(Vec<bool>, Vec<u32>), LbmError> {
    let mut solid = vec![false; nx * ny];
    let mut solid_cells = Vec::new();
    for y in 0..ny {
        for x in 0..nx {
            if obstacles.iter().any(|s| s.contains(centre(x, y))) {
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
    Ok((solid, solid_cells))
}

/// The boundary cells of the channel (the fluid cells with at least one rule other than the
/// bulk's pull), row-major, and the number of links each obstacle cuts. `open_x`: an
/// inlet/outlet pair closes x (else periodic).
pub(super) fn boundary_cells(
    channel: &Channel,
    solid: &[bool],
    nx: usize,
    ny: usize,
    open_x: bool,
) -> (Vec<BoundaryCell>, Vec<usize>) {
    let geometry = Geometry {
        channel,
        solid,
        nx,
        ny,
        open_x,
    };
    let mut cells = Vec::new();
    let mut cut_links = vec![0; channel.obstacles.len()];
    for y in 0..ny {
        for x in 0..nx {
            if solid[y * nx + x] {
                continue;
            }
            if let Some(rules) = geometry.cell_rules(x, y, &mut cut_links) {
                cells.push(BoundaryCell {
                    x: x as u32,
                    y: y as u32,
                    rules,
                });
            }
        }
    }
    (cells, cut_links)
}

/// The position of each cell in `cells` (`u32::MAX`: not a boundary cell).
pub(super) fn boundary_index(cells: &[BoundaryCell], nx: usize, ny: usize) -> Vec<u32> {
    let mut index = vec![u32::MAX; nx * ny];
    for (k, c) in cells.iter().enumerate() {
        index[c.y as usize * nx + c.x as usize] = k as u32;
    }
    index
}

/// The offsets where each of `ny` rows starts in a row-major list whose entries lie in
/// `rows` (non-decreasing), and its end: `ny + 1` values.
pub(super) fn row_starts(rows: impl Iterator<Item = usize>, ny: usize) -> Vec<u32> {
    let mut start = vec![0_u32; ny + 1];
    for y in rows {
        start[y + 1] += 1;
    }
    for y in 0..ny {
        start[y + 1] += start[y];
    }
    start
}

/// The (cell, population) pairs of `cells` with a cut link or an incoming outlet population,
/// in cell then population order.
pub(super) fn exchanged(cells: &[BoundaryCell]) -> Vec<(u32, u8)> {
    let mut pairs = Vec::new();
    for (k, c) in cells.iter().enumerate() {
        for (i, rule) in c.rules.iter().enumerate() {
            let outlet_in = matches!(rule, Rule::Outlet) && super::INCOMING_OUTLET.contains(&i);
            if matches!(rule, Rule::Link { .. }) || outlet_in {
                pairs.push((k as u32, i as u8));
            }
        }
    }
    pairs
}

/// What the rule set-up reads: the channel, its solid mask, its size, whether x is open.
struct Geometry<'a> {
    channel: &'a Channel,
    solid: &'a [bool],
    nx: usize,
    ny: usize,
    open_x: bool,
}

impl Geometry<'_> {
    /// The nine rules of fluid cell (`x`, `y`), `None` where all are the bulk's pulls; counts the
    /// cut links in `cut_links`.
    fn cell_rules(&self, x: usize, y: usize, cut_links: &mut [usize]) -> Option<[Rule; Q]> {
        let mut special = false;
        let rules: [Rule; Q] = core::array::from_fn(|i| {
            let rule = self.rule(x, y, i, cut_links);
            special |= !matches!(rule, Rule::Pull { .. });
            rule
        });
        special.then_some(rules)
    }

    /// Where population `i` of fluid cell (`x`, `y`) comes from: through the open x edge where
    /// its source lies beyond it, along a cut link where the bulk's source is solid, else the
    /// bulk's pull (the walls in y included).
    fn rule(&self, x: usize, y: usize, i: usize, cut_links: &mut [usize]) -> Rule {
        let nx = self.nx;
        let sx = x as i64 - i64::from(CX[i]);
        if self.open_x && !(0..nx as i64).contains(&sx) {
            return open_edge_rule(i);
        }
        let src = self.channel.walls.source(i, y, self.ny);
        let px = wrap_x(x, src.dx, nx);
        let pcell = src.row * nx + px;
        if src.plane == i && self.solid[pcell] {
            let (k, rule) = self.obstacle_link(x, y, i, (px, src.row));
            cut_links[k] += 1;
            return rule;
        }
        Rule::Pull {
            plane: src.plane as u8,
            cell: pcell as u32,
        }
    }

    /// The link of population `i` from fluid cell (`x`, `y`) to the solid cell `solid_cell` it
    /// pulls from (wrapped): the obstacle whose wall cuts it nearest to the fluid node, and the
    /// wall rule there.
    fn obstacle_link(
        &self,
        x: usize,
        y: usize,
        i: usize,
        solid_cell: (usize, usize),
    ) -> (usize, Rule) {
        // the wall along the link from x_f towards the solid node x_f - c_i, in
        // unwrapped coordinates (a link across the periodic edge is one cell
        // long, not the width of the box)
        let here_c = centre(x, y);
        let solid_c = [here_c[0] - f64::from(CX[i]), here_c[1] - f64::from(CY[i])];
        let (k, q) = self
            .channel
            .obstacles
            .iter()
            .enumerate()
            .filter(|(_, s)| s.contains(solid_c) || s.contains(centre(solid_cell.0, solid_cell.1)))
            .map(|(k, s)| (k, s.wall_fraction(here_c, solid_c)))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let here = (y * self.nx + x) as u32;
        let rule = link_rule(
            self.channel.wall_rule,
            q,
            i,
            here,
            self.far_node(x, y, i),
            k as u16,
        );
        (k, rule)
    }

    /// The second node of the `q < 1/2` branch, `x_f + c_i`, where it is a fluid cell inside
    /// the lattice (across a periodic edge: wrapped).
    fn far_node(&self, x: usize, y: usize, i: usize) -> Option<u32> {
        let (nx, ny) = (self.nx, self.ny);
        let mut fx = x as i64 + i64::from(CX[i]);
        let mut fy = y as i64 + i64::from(CY[i]);
        if !self.open_x {
            fx = fx.rem_euclid(nx as i64);
        }
        if self.channel.walls == Boundaries::Periodic {
            fy = fy.rem_euclid(ny as i64);
        }
        if (0..nx as i64).contains(&fx) && (0..ny as i64).contains(&fy) {
            let c = fy as usize * nx + fx as usize;
            (!self.solid[c]).then_some(c as u32)
        } else {
            None
        }
    }
}

/// A population entering through the open x edge: the inlet's moving-wall bounce-back for
/// `c_x > 0`, the outflow for `c_x < 0`.
const fn open_edge_rule(i: usize) -> Rule {
    if CX[i] > 0 { Rule::Inlet } else { Rule::Outlet }
}

/// The wall rule's coefficients on population `i`'s link from fluid cell `here`, cut at the
/// fraction `q` by `obstacle` ([`WallRule`]: Bouzidi et al. 2001, Ginzburg & d'Humières 2003),
/// with `far` the second fluid node `x_f + c_i`; half-way bounce-back where there is none.
fn link_rule(
    wall_rule: WallRule,
    q: f64,
    i: usize,
    here: u32,
    far: Option<u32>,
    obstacle: u16,
) -> Rule {
    match (wall_rule, q < 0.5, far) {
        (WallRule::Bouzidi, true, Some(c)) => Rule::Link {
            a: 2.0 * q,
            b: 1.0 - 2.0 * q,
            plane: OPP[i] as u8,
            cell: c,
            c: 0.0,
            obstacle,
        },
        (WallRule::Bouzidi, false, _) => Rule::Link {
            a: 0.5 / q,
            b: 0.0,
            plane: i as u8,
            cell: here,
            c: (2.0 * q - 1.0) / (2.0 * q),
            obstacle,
        },
        (WallRule::CentralLinear, _, Some(c)) => {
            let kappa = (1.0 - 2.0 * q) / (1.0 + 2.0 * q);
            Rule::Link {
                a: 1.0,
                b: kappa,
                plane: OPP[i] as u8,
                cell: c,
                c: -kappa,
                obstacle,
            }
        }
        // no second fluid node: half-way bounce-back
        _ => Rule::Link {
            a: 1.0,
            b: 0.0,
            plane: i as u8,
            cell: here,
            c: 0.0,
            obstacle,
        },
    }
}
