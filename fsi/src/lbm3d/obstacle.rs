//! Fixed obstacles in the 3D lattice ([`Shape3`]: spheres, cylinders along z, cuboids) with
//! interpolated bounce-back on their cut links and the force the fluid exerts on each by
//! momentum exchange: the 2D tank's obstacles (`crate::lbm::domain`, the same wall rules,
//! [`WallRule`]) in 3D.
//!
//! A cell whose centre lies inside a shape is solid. A fluid cell `r` whose pull source
//! `r - c_i` is solid has a cut link: the wall crosses the segment from `r` towards `r - c_i`
//! at the fraction `q` (0 < q <= 1), and the population entering `r` along `c_i` is rebuilt
//! from the populations that left: Bouzidi, Firdaouss & Lallemand (Phys. Fluids 13, 3452,
//! 2001) or Ginzburg & d'Humières' central linear rule (PRE 68, 066614, 2003), half-way
//! bounce-back where the second fluid node `r + c_i` is missing, all written
//! `f_i = a f*_opp(i)(r) + b f*_opp(i)(r + c_i) + c f*_i(r)`. Solid cells are reset to rest
//! after each step.
//!
//! The force on an obstacle is the momentum its links reverse (Ladd 1994; Mei et al. 2002):
//! per link `-c_i (f*_opp(i)(r) + f_i(r))`, summed per shape over the step, per z-layer and then
//! in layer order (the same bits for any thread count).

use super::Lbm3Error;
use super::lattice::{C, OPP, Q};
use crate::lbm::domain::WallRule;

/// A fixed obstacle, in cell coordinates (cell centres at integers).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Shape3 {
    /// A sphere.
    Sphere {
        /// Centre `[x, y, z]`.
        centre: [f64; 3],
        /// Radius (cells).
        radius: f64,
    },
    /// A circular cylinder with its axis along z, through the whole lattice (Schäfer & Turek's
    /// 3D-1Z and 3D-2Z cylinder, the tank's mast).
    CylinderZ {
        /// Axis position `[x, y]`.
        centre: [f64; 2],
        /// Radius (cells).
        radius: f64,
    },
    /// A circular cylinder with its axis along z from `bottom` up through the top of the
    /// lattice: the mast that holds the fish, from above the surface down to the head clamp.
    MastZ {
        /// Axis position `[x, y]`.
        centre: [f64; 2],
        /// Radius (cells).
        radius: f64,
        /// The lower end's height (cells, z).
        bottom: f64,
    },
    /// An axis-aligned box.
    Cuboid {
        /// The low corner.
        min: [f64; 3],
        /// The high corner.
        max: [f64; 3],
    },
}

impl Shape3 {
    /// Whether point `p` lies inside.
    #[must_use]
    pub fn contains(&self, p: [f64; 3]) -> bool {
        match *self {
            Self::Sphere { centre, radius } => {
                let d: f64 = (0..3).map(|a| (p[a] - centre[a]).powi(2)).sum();
                d < radius * radius
            }
            Self::CylinderZ { centre, radius } => {
                (p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2) < radius * radius
            }
            Self::MastZ {
                centre,
                radius,
                bottom,
            } => {
                p[2] > bottom
                    && (p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2) < radius * radius
            }
            Self::Cuboid { min, max } => (0..3).all(|a| p[a] > min[a] && p[a] < max[a]),
        }
    }

    /// The fraction `t` in (0, 1] of the segment from `from` (outside) to `from + d` (inside)
    /// where it enters the shape: the root of the quadric, or the slab entry of the box.
    fn entry(&self, from: [f64; 3], d: [f64; 3]) -> f64 {
        let root = |a: f64, b: f64, c: f64| {
            // smallest root of a t^2 + b t + c (c > 0 outside, the far end inside)
            let disc = (b * b - 4.0 * a * c).max(0.0);
            (-b - disc.sqrt()) / (2.0 * a)
        };
        let t = match *self {
            Self::Sphere { centre, radius } => {
                let o: [f64; 3] = core::array::from_fn(|k| from[k] - centre[k]);
                let a: f64 = d.iter().map(|v| v * v).sum();
                let b: f64 = 2.0 * (0..3).map(|k| o[k] * d[k]).sum::<f64>();
                let c: f64 = o.iter().map(|v| v * v).sum::<f64>() - radius * radius;
                root(a, b, c)
            }
            Self::CylinderZ { centre, radius } => {
                let o = [from[0] - centre[0], from[1] - centre[1]];
                let a = d[0] * d[0] + d[1] * d[1];
                let b = 2.0 * (o[0] * d[0] + o[1] * d[1]);
                let c = o[0] * o[0] + o[1] * o[1] - radius * radius;
                root(a, b, c)
            }
            Self::MastZ {
                centre,
                radius,
                bottom,
            } => {
                // the intersection of the infinite cylinder and the half-space above `bottom`,
                // both convex: the later of the two entries (0 where `from` is already in one)
                let o = [from[0] - centre[0], from[1] - centre[1]];
                let a = d[0] * d[0] + d[1] * d[1];
                let b = 2.0 * (o[0] * d[0] + o[1] * d[1]);
                let c = o[0] * o[0] + o[1] * o[1] - radius * radius;
                let side = if c > 0.0 && a > 0.0 {
                    root(a, b, c)
                } else {
                    0.0
                };
                let cap = if from[2] > bottom || d[2] == 0.0 {
                    0.0
                } else {
                    (bottom - from[2]) / d[2]
                };
                side.max(cap)
            }
            Self::Cuboid { min, max } => {
                // the latest entry over the three slabs
                (0..3)
                    .filter(|&k| d[k] != 0.0)
                    .map(|k| {
                        let (t0, t1) = ((min[k] - from[k]) / d[k], (max[k] - from[k]) / d[k]);
                        t0.min(t1)
                    })
                    .fold(0.0, f64::max)
            }
        };
        t.clamp(1e-6, 1.0)
    }

    fn validate(&self, index: usize) -> Result<(), Lbm3Error> {
        let ok = match *self {
            Self::Sphere { centre, radius } => {
                centre.iter().all(|v| v.is_finite()) && radius.is_finite() && radius > 0.0
            }
            Self::CylinderZ { centre, radius } => {
                centre.iter().all(|v| v.is_finite()) && radius.is_finite() && radius > 0.0
            }
            Self::MastZ {
                centre,
                radius,
                bottom,
            } => {
                centre.iter().all(|v| v.is_finite())
                    && radius.is_finite()
                    && radius > 0.0
                    && bottom.is_finite()
            }
            Self::Cuboid { min, max } => (0..3).all(|k| min[k].is_finite() && max[k] > min[k]),
        };
        if ok {
            Ok(())
        } else {
            Err(Lbm3Error::InvalidParameter {
                name: "obstacle",
                value: index as f64,
                expected: "a finite shape with a positive radius or extent",
            })
        }
    }
}

/// One cut link of a boundary cell: population `i` is `a f*_opp(i)(here) + b f*_opp(i)(far) +
/// c f*_i(here)`, its momentum exchange counted for obstacle `obstacle`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Link3 {
    pub(super) i: u8,
    pub(super) obstacle: u16,
    pub(super) a: f64,
    pub(super) b: f64,
    pub(super) c: f64,
    pub(super) far: u32,
}

/// The obstacles laid out for the sweep: solid cells and boundary cells (with their links),
/// each sorted by cell and indexed by z-layer.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObstacleTables {
    pub(super) shapes: Vec<Shape3>,
    pub(super) wall_rule: WallRule,
    pub(super) solid: Vec<bool>,
    pub(super) solid_cells: Vec<u32>,
    pub(super) solid_layer_start: Vec<usize>,
    /// Boundary cells: (cell, first link, end of its links).
    pub(super) boundary: Vec<(u32, u32, u32)>,
    pub(super) boundary_layer_start: Vec<usize>,
    pub(super) links: Vec<Link3>,
}

impl ObstacleTables {
    /// The tables of `shapes` under `wall_rule` in a lattice of `dims` cells whose walls
    /// `source` the pull map (`is_inside(r - c_i)` along non-periodic axes).
    ///
    /// # Errors
    /// [`Lbm3Error::InvalidParameter`] naming `obstacle` (its index) for a degenerate shape,
    /// one that leaves no fluid cell, or more than 65 536 shapes; (`cells`) for a lattice
    /// beyond 2^32 cells.
    #[allow(clippy::needless_range_loop)] // a direction indexes the velocities and the links
    pub fn new(
        shapes: &[Shape3],
        wall_rule: WallRule,
        dims: [usize; 3],
        periodic: [bool; 3],
    ) -> Result<Self, Lbm3Error> {
        for (k, s) in shapes.iter().enumerate() {
            s.validate(k)?;
        }
        let [nx, ny, nz] = dims;
        let cells = nx
            .checked_mul(ny)
            .and_then(|v| v.checked_mul(nz))
            .filter(|&v| u32::try_from(v).is_ok())
            .ok_or(Lbm3Error::InvalidParameter {
                name: "cells",
                value: (nx as f64) * (ny as f64) * (nz as f64),
                expected: "at most 2^32 cells with obstacles",
            })?;
        if shapes.len() > usize::from(u16::MAX) + 1 {
            return Err(Lbm3Error::InvalidParameter {
                name: "obstacle",
                value: shapes.len() as f64,
                expected: "at most 65536 obstacles",
            });
        }
        let index = |r: [usize; 3]| (r[2] * ny + r[1]) * nx + r[0];
        let owner = |p: [f64; 3]| shapes.iter().position(|s| s.contains(p));
        let mut solid = vec![false; cells];
        for (c, s) in solid.iter_mut().enumerate() {
            let r = [c % nx, (c / nx) % ny, c / (nx * ny)];
            *s = owner(r.map(|v| v as f64)).is_some();
        }
        if solid.iter().all(|&s| s) {
            return Err(Lbm3Error::InvalidParameter {
                name: "obstacle",
                value: 0.0,
                expected: "obstacles that leave fluid cells",
            });
        }
        // the neighbour r + s c along each axis, wrapped where periodic, None beyond a wall
        let step = |r: [usize; 3], i: usize, s: i32| -> Option<[usize; 3]> {
            let mut out = [0; 3];
            for a in 0..3 {
                let p = r[a] as i64 + i64::from(s * C[i][a]);
                let n = dims[a] as i64;
                out[a] = if (0..n).contains(&p) {
                    p as usize
                } else if periodic[a] {
                    p.rem_euclid(n) as usize
                } else {
                    return None;
                };
            }
            Some(out)
        };
        let mut t = Self {
            shapes: shapes.to_vec(),
            wall_rule,
            solid_layer_start: vec![0; nz + 1],
            boundary_layer_start: vec![0; nz + 1],
            ..Self::default()
        };
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let r = [x, y, z];
                    let c = index(r);
                    if solid[c] {
                        t.solid_cells.push(c as u32);
                        continue;
                    }
                    let first = t.links.len() as u32;
                    for i in 1..Q {
                        let Some(p) = step(r, i, -1) else { continue };
                        if !solid[index(p)] {
                            continue;
                        }
                        // the wall between r and its solid source, along -c_i (unwrapped)
                        let from = r.map(|v| v as f64);
                        let d: [f64; 3] = core::array::from_fn(|a| -f64::from(C[i][a]));
                        let to: [f64; 3] = core::array::from_fn(|a| from[a] + d[a]);
                        let k = owner(p.map(|v| v as f64)).unwrap_or(0);
                        // the owner in unwrapped coordinates, when the link wraps
                        let k = if shapes[k].contains(to) {
                            k
                        } else {
                            owner(to).unwrap_or(k)
                        };
                        let q = shapes[k].entry(from, d);
                        let far = step(r, i, 1).map(index).filter(|&f| !solid[f]);
                        let (a, b, cc, far) = link_coefficients(wall_rule, q, far);
                        t.links.push(Link3 {
                            i: i as u8,
                            obstacle: k as u16,
                            a,
                            b,
                            c: cc,
                            far: far.unwrap_or(c) as u32,
                        });
                    }
                    let end = t.links.len() as u32;
                    if end > first {
                        t.boundary.push((c as u32, first, end));
                    }
                }
            }
            t.solid_layer_start[z + 1] = t.solid_cells.len();
            t.boundary_layer_start[z + 1] = t.boundary.len();
        }
        t.solid = solid;
        Ok(t)
    }

    /// Number of obstacles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there is none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Whether cell index `c` is solid.
    #[must_use]
    pub fn is_solid(&self, c: usize) -> bool {
        self.solid[c]
    }

    /// Fluid cells.
    #[must_use]
    pub fn fluid_cells(&self) -> usize {
        self.solid.len() - self.solid_cells.len()
    }

    /// Cut links.
    #[must_use]
    pub fn link_count(&self) -> usize {
        self.links.len()
    }
}

/// `(a, b, c, far)` of [`Link3`] for a link cut at `q` with second fluid node `far`.
fn link_coefficients(
    wall_rule: WallRule,
    q: f64,
    far: Option<usize>,
) -> (f64, f64, f64, Option<usize>) {
    match (wall_rule, q < 0.5, far) {
        (WallRule::Bouzidi, true, Some(f)) => (2.0 * q, 1.0 - 2.0 * q, 0.0, Some(f)),
        (WallRule::Bouzidi, false, _) => (0.5 / q, 0.0, (2.0 * q - 1.0) / (2.0 * q), None),
        (WallRule::CentralLinear, _, Some(f)) => {
            let kappa = (1.0 - 2.0 * q) / (1.0 + 2.0 * q);
            (1.0, kappa, -kappa, Some(f))
        }
        // no second fluid node: half-way bounce-back
        _ => (1.0, 0.0, 0.0, None),
    }
}

/// The rebuilt population of `link` and its momentum exchange, from the post-collision
/// populations `star(plane, cell)` of the step before.
#[inline]
pub(super) fn link_population(
    link: &Link3,
    here: usize,
    star: impl Fn(usize, usize) -> f64,
) -> (f64, [f64; 3]) {
    let i = usize::from(link.i);
    let out = star(OPP[i], here);
    let mut f = link.a * out;
    if link.b != 0.0 {
        f += link.b * star(OPP[i], link.far as usize);
    }
    if link.c != 0.0 {
        f += link.c * star(i, here);
    }
    let m = out + f;
    (f, core::array::from_fn(|a| -f64::from(C[i][a]) * m))
}

#[cfg(test)]
mod tests {
    use super::Shape3;

    const MAST: Shape3 = Shape3::MastZ {
        centre: [10.0, 10.0],
        radius: 3.0,
        bottom: 5.25,
    };

    #[test]
    fn a_mast_is_a_cylinder_above_its_bottom_and_links_enter_it_at_its_side_or_its_end() {
        assert!(MAST.contains([10.0, 10.0, 6.0]));
        assert!(!MAST.contains([10.0, 10.0, 5.0]));
        assert!(!MAST.contains([13.5, 10.0, 8.0]));
        // up through the end: the plane's distance
        let t = MAST.entry([10.0, 10.0, 5.0], [0.0, 0.0, 1.0]);
        assert!((t - 0.25).abs() < 1e-15, "{t}");
        // across the side above the end: the cylinder's root, as for the unbounded cylinder
        let side = MAST.entry([13.5, 10.0, 8.0], [-1.0, 0.0, 0.0]);
        let cylinder = Shape3::CylinderZ {
            centre: [10.0, 10.0],
            radius: 3.0,
        }
        .entry([13.5, 10.0, 8.0], [-1.0, 0.0, 0.0]);
        assert!(
            (side - 0.5).abs() < 1e-15 && side == cylinder,
            "{side} {cylinder}"
        );
        // diagonally from below and outside: the later of the two crossings
        let t = MAST.entry([13.5, 10.0, 5.0], [-1.0, 0.0, 1.0]);
        assert!((t - 0.5).abs() < 1e-15, "{t}");
        let t = MAST.entry([12.5, 10.0, 4.5], [-1.0, 0.0, 1.0]);
        assert!((t - 0.75).abs() < 1e-15, "{t}");
    }
}
