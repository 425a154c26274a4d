//! Boundary conditions of the 3D bulk sweep, per axis: periodic, or a pair of walls (one on
//! each face, half a cell outside the first and last layer of cells), each either no-slip
//! (half-way bounce-back) or free-slip (specular reflection).
//!
//! In the pull scheme a population `f_i(r)` comes from `f*_i(r - c_i)`. When `r - c_i` lies
//! outside the box along an axis:
//!
//! - periodic: that coordinate wraps;
//! - no-slip wall (half-way bounce-back: Ladd, J. Fluid Mech. 271, 1994; Krüger et al. 2017,
//!   ch. 5): `f_i(r) = f*_{opp(i)}(r)`, the population that left `r` towards the wall in the
//!   previous step;
//! - free-slip wall (specular reflection, Krüger et al. 2017, ch. 5): `f_i(r) = f*_{m(i)}(r')`,
//!   where `m` reverses the wall-normal component of `c_i` and `r'` is `r - c_i`
//!   with its wall-normal coordinate kept at `r`'s: the population that left `r'` towards the
//!   wall, mirrored.
//!
//! Where `r - c_i` crosses two walls at once (a diagonal direction at an edge of the box) the
//! rules combine: any no-slip wall among them bounces the population back; otherwise it is
//! mirrored in every crossed axis. Either way the map from (destination cell, direction) to
//! (source cell, plane) is a bijection over the whole lattice, so the sweep conserves mass
//! exactly (checked by the tests below on every combination of walls).
//!
//! [`Walls3::source`] is the one implementation of these rules; [`Walls3::row_sources`] derives
//! from it the sources of the interior cells of a row (`x` in `1..nx-1`), where the kernel's
//! vectorised loop runs.

use super::lattice::{C, MIRROR, OPP, Q};

/// One wall of a pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Wall {
    /// Half-way bounce-back: zero velocity at the wall, second-order accurate.
    NoSlip,
    /// Specular reflection: no wall shear stress, no normal flux (a symmetry plane).
    FreeSlip,
}

/// The boundary of the box along one axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AxisBoundary {
    /// Periodic: the last layer of cells neighbours the first.
    #[default]
    Periodic,
    /// A wall below the first layer (`low`) and one above the last (`high`).
    Walls {
        /// The wall at coordinate `-1/2`.
        low: Wall,
        /// The wall at coordinate `n - 1/2`.
        high: Wall,
    },
}

impl AxisBoundary {
    /// No-slip walls on both faces.
    pub const NO_SLIP: Self = Self::Walls {
        low: Wall::NoSlip,
        high: Wall::NoSlip,
    };

    /// Free-slip walls on both faces.
    pub const FREE_SLIP: Self = Self::Walls {
        low: Wall::FreeSlip,
        high: Wall::FreeSlip,
    };

    /// Whether the axis is periodic.
    #[must_use]
    pub const fn is_periodic(self) -> bool {
        matches!(self, Self::Periodic)
    }
}

/// The boundaries of the box, per axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct Walls3 {
    /// Along x (faces normal to x).
    pub x: AxisBoundary,
    /// Along y.
    pub y: AxisBoundary,
    /// Along z.
    pub z: AxisBoundary,
}

/// Where the kernel pulls population `i` of a cell from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Source3 {
    /// Source plane (`i`, `OPP[i]` for a bounced population, a mirror for a reflected one).
    pub plane: usize,
    /// Source cell `[x, y, z]`.
    pub cell: [usize; 3],
}

/// Where the kernel pulls population `i` of an interior cell (`x` in `1..nx-1`) of a row from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowSource {
    /// Source plane.
    pub plane: usize,
    /// Source row, `z * ny + y` of the source cell.
    pub row: usize,
    /// x offset of the source cell: `-c_ix`, or 0 for a bounced population.
    pub dx: i32,
}

/// What one axis does to a pull from coordinate `pos` along velocity component `c`.
enum AxisStep {
    /// The source coordinate (wrapped when periodic).
    Inside(usize),
    /// The pull crosses a wall.
    Crossed(Wall),
}

/// `pos - c` along one axis (`|c| <= 1`, `pos < n`).
#[inline]
fn axis_step(boundary: AxisBoundary, pos: usize, c: i32, n: usize) -> AxisStep {
    let from = pos as isize - c as isize;
    if from >= 0 && (from as usize) < n {
        return AxisStep::Inside(from as usize);
    }
    match boundary {
        // one cell past either end: the other end
        AxisBoundary::Periodic => AxisStep::Inside(if from < 0 { n - 1 } else { 0 }),
        AxisBoundary::Walls { low, high } => AxisStep::Crossed(if from < 0 { low } else { high }),
    }
}

impl Walls3 {
    /// Periodic along every axis.
    pub const PERIODIC: Self = Self {
        x: AxisBoundary::Periodic,
        y: AxisBoundary::Periodic,
        z: AxisBoundary::Periodic,
    };

    /// The three axes in order.
    #[must_use]
    pub const fn axes(self) -> [AxisBoundary; 3] {
        [self.x, self.y, self.z]
    }

    /// The pull source of direction `i` for cell `r` of a lattice of `dims` cells.
    #[must_use]
    #[inline]
    pub fn source(self, i: usize, r: [usize; 3], dims: [usize; 3]) -> Source3 {
        let axes = self.axes();
        let steps: [AxisStep; 3] =
            core::array::from_fn(|a| axis_step(axes[a], r[a], C[i][a], dims[a]));
        if steps
            .iter()
            .any(|s| matches!(s, AxisStep::Crossed(Wall::NoSlip)))
        {
            return Source3 {
                plane: OPP[i],
                cell: r,
            };
        }
        let mut plane = i;
        let mut cell = r;
        for (a, s) in steps.iter().enumerate() {
            match *s {
                AxisStep::Inside(p) => cell[a] = p,
                // free slip: mirrored, the wall-normal coordinate stays the destination's
                AxisStep::Crossed(_) => plane = MIRROR[a][plane],
            }
        }
        Source3 { plane, cell }
    }

    /// The nineteen sources of the interior cells (`x` in `1..nx-1`, `nx >= 3`) of row
    /// (`y`, `z`): the same as [`Self::source`] for each of those cells, with the source x
    /// written as an offset.
    #[must_use]
    pub fn row_sources(self, y: usize, z: usize, dims: [usize; 3]) -> [RowSource; Q] {
        let [_, ny, nz] = dims;
        core::array::from_fn(|i| {
            let [cx, cy, cz] = C[i];
            let (sy, sz) = (y as isize - cy as isize, z as isize - cz as isize);
            if sy >= 0 && (sy as usize) < ny && sz >= 0 && (sz as usize) < nz {
                // the common case, off every wall and wrap: the plain pull
                return RowSource {
                    plane: i,
                    row: sz as usize * ny + sy as usize,
                    dx: -cx,
                };
            }
            // x = 1 is interior for nx >= 3: x - c_x stays inside, so only y and z can cross
            let s = self.source(i, [1, y, z], dims);
            RowSource {
                plane: s.plane,
                row: s.cell[2] * ny + s.cell[1],
                dx: s.cell[0] as i32 - 1,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::needless_range_loop)] // tensor components read clearer by index
    use super::*;

    fn all_walls() -> Vec<Walls3> {
        let kinds = [
            AxisBoundary::Periodic,
            AxisBoundary::NO_SLIP,
            AxisBoundary::FREE_SLIP,
            AxisBoundary::Walls {
                low: Wall::NoSlip,
                high: Wall::FreeSlip,
            },
        ];
        let mut out = Vec::new();
        for x in kinds {
            for y in kinds {
                for z in kinds {
                    out.push(Walls3 { x, y, z });
                }
            }
        }
        out
    }

    #[test]
    fn every_population_is_pulled_exactly_once() {
        // the sweep conserves mass exactly iff (cell, i) -> source is a bijection
        let dims = [4, 3, 5];
        let n = dims[0] * dims[1] * dims[2];
        for walls in all_walls() {
            let mut hits = vec![0u8; n * Q];
            for z in 0..dims[2] {
                for y in 0..dims[1] {
                    for x in 0..dims[0] {
                        for i in 0..Q {
                            let s = walls.source(i, [x, y, z], dims);
                            let c = (s.cell[2] * dims[1] + s.cell[1]) * dims[0] + s.cell[0];
                            hits[s.plane * n + c] += 1;
                        }
                    }
                }
            }
            assert!(hits.iter().all(|h| *h == 1), "{walls:?}");
        }
    }

    #[test]
    fn row_sources_agree_with_cell_sources_inside() {
        let dims = [5, 3, 4];
        for walls in all_walls() {
            for z in 0..dims[2] {
                for y in 0..dims[1] {
                    let row = walls.row_sources(y, z, dims);
                    for x in 1..dims[0] - 1 {
                        for i in 0..Q {
                            let s = walls.source(i, [x, y, z], dims);
                            let r = row[i];
                            assert_eq!(s.plane, r.plane);
                            assert_eq!(s.cell[2] * dims[1] + s.cell[1], r.row);
                            assert_eq!(s.cell[0] as i64, x as i64 + i64::from(r.dx));
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn no_slip_bounces_back_and_free_slip_mirrors() {
        let dims = [4, 4, 4];
        let walls = Walls3 {
            x: AxisBoundary::Periodic,
            y: AxisBoundary::NO_SLIP,
            z: AxisBoundary::FREE_SLIP,
        };
        // direction 3 = +y into row 0 comes from behind the low y wall: bounced from -y
        assert_eq!(
            walls.source(3, [2, 0, 1], dims),
            Source3 {
                plane: 4,
                cell: [2, 0, 1]
            }
        );
        // direction 11 = (1, 0, 1) into layer z = 0 crosses the low z wall: mirrored from
        // (1, 0, -1) = 13, one cell upstream in x, same z
        assert_eq!(
            walls.source(11, [2, 1, 0], dims),
            Source3 {
                plane: 13,
                cell: [1, 1, 0]
            }
        );
        // (0, 1, 1) = 15 at the edge y = 0, z = 0 crosses both: the no-slip wall wins
        assert_eq!(
            walls.source(15, [2, 0, 0], dims),
            Source3 {
                plane: 16,
                cell: [2, 0, 0]
            }
        );
    }
}
