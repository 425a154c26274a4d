//! In-place streaming of the D2Q9 lattice on one array: the AA pattern (Bailey, Myre, Walsh,
//! Lilja & Saar, ICPP 2009), the 2D sibling of [`crate::lbm3d::in_place`], whose module
//! documentation derives it. In short: the pull rule `src(r, i) = (s, j)` of
//! [`Boundaries::source`] is reversible (`src(s, opp j) = (r, opp i)`: a wrap, a bounce-back
//! and a mirror retrace their path; tested below), so a step from the *natural* layout (the
//! two-lattice one, after an even number of steps) pulls `f_i = M(src(r, i))` and writes
//! `f*_{opp i}` back to `src(r, i)`, and a step from the *swapped* layout reads `f_i = M(r,
//! opp i)` and writes `f*_i` to `M(r, i)`. Each cell touches only its own nine locations,
//! disjoint from every other cell's, and collides exactly what the two-lattice pull gives it:
//! the results are [`super::kernel::stream_collide`]'s bit for bit, in one lattice (9 x 4 B
//! per cell in f32) whose lines are read before they are written (no write-allocate).
//!
//! This is the bare lattice's kernel (periodic in x, [`Boundaries`] in y; no channel
//! [`Domain`](super::Domain): its inlet, outlet and obstacle rules are not reversible pulls),
//! what `flowtank bench lbm` times next to the two-lattice kernel.
//!
//! The swapped step touches only the cell's own column: row blocks in parallel, each row one
//! vector loop. The natural step reaches rows `y - 1 ..= y + 1`: the rows `1..ny-1` of one
//! residue mod 3 own disjoint windows of three rows and run in parallel, one residue after
//! the other, then rows 0 and `ny - 1` (which wrap when y is periodic) with the whole
//! lattice; a row's interior (`x` in `1..nx-1`) goes through the vector loop when its nine
//! sources lie in nine different planes (every row off a wall), the two x-edge cells and the
//! wall rows through a scratch batch collided by the two-lattice kernel's `row_kernel`.

use super::boundaries::{Boundaries, wrap_x};
use super::collision::Collide;
use super::kernel::row_kernel;
use super::lattice::{OPP, Q};
use super::storage::{Populations, Real};
use rayon::prelude::*;

/// How a lattice streams.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Streaming {
    /// Pull from one lattice, write the other (two copies of the populations).
    #[default]
    TwoLattices,
    /// The AA pattern on one lattice: half the memory, the same results.
    InPlace,
}

impl Streaming {
    /// Population lattices held.
    #[must_use]
    pub const fn lattices(self) -> u128 {
        match self {
            Self::TwoLattices => 2,
            Self::InPlace => 1,
        }
    }

    /// The name used in outputs.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::TwoLattices => "two-lattices",
            Self::InPlace => "in-place",
        }
    }
}

/// Cells per scratch batch of the natural step's x edges and wall rows.
const BATCH: usize = 256;

/// One in-place step of `f` under `boundaries`. `natural` says which layout `f` holds
/// (natural after an even number of steps); after the step it holds the other.
///
/// # Panics
/// If `nx < 3` or `ny < 3` (guarded by [`Lbm::new`](super::Lbm::new)).
pub fn step<T: Real, C: Collide<T>>(
    f: &mut Populations<T>,
    op: &C,
    boundaries: Boundaries,
    natural: bool,
) {
    let (nx, ny) = (f.nx(), f.ny());
    assert!(nx >= 3 && ny >= 3, "lattice size");
    if natural {
        step_natural(f, op, boundaries);
    } else {
        step_swapped(f, op);
    }
}

/// The swapped step: `f_i = M(r, opp i)`, collide, `M(r, i) <- f*_i`, row by row.
fn step_swapped<T: Real, C: Collide<T>>(f: &mut Populations<T>, op: &C) {
    let (nx, ny) = (f.nx(), f.ny());
    let mut chunks = f.planes_mut().map(|p| p.chunks_mut(nx));
    let rows: Vec<[&mut [T]; Q]> = (0..ny)
        .map(|_| core::array::from_fn(|i| chunks[i].next().unwrap_or_default()))
        .collect();
    rows.into_par_iter()
        .with_min_len(super::kernel::ROW_BLOCK)
        .for_each(|planes| {
            let mut planes = planes.map(Some);
            let locs: [&mut [T]; Q] =
                core::array::from_fn(|i| planes[OPP[i]].take().unwrap_or_default());
            in_place(op, locs);
        });
}

/// The natural step (module documentation).
fn step_natural<T: Real, C: Collide<T>>(f: &mut Populations<T>, op: &C, boundaries: Boundaries) {
    let (nx, ny) = (f.nx(), f.ny());
    for residue in 0..3 {
        let ys: Vec<usize> = (1..ny - 1).filter(|y| y % 3 == residue).collect();
        let Some(&first) = ys.first() else {
            continue;
        };
        // consecutive rows of a residue are 3 apart: their windows [y - 1, y + 2) tile
        let mut chunks = f
            .planes_mut()
            .map(|p| p[(first - 1) * nx..].chunks_mut(3 * nx));
        let windows: Vec<(usize, [&mut [T]; Q])> = ys
            .iter()
            .map(|&y| {
                (
                    y,
                    core::array::from_fn(|i| chunks[i].next().unwrap_or_default()),
                )
            })
            .collect();
        windows
            .into_par_iter()
            .with_min_len(super::kernel::ROW_BLOCK)
            .for_each(|(y, mut window)| {
                natural_row(op, &mut window, (y - 1) * nx, y, nx, ny, boundaries);
            });
    }
    let mut all = f.planes_mut();
    for y in [0, ny - 1] {
        natural_row(op, &mut all, 0, y, nx, ny, boundaries);
    }
}

/// Row `y` of the natural step; `window[p]` holds plane `p` from cell index `base`, covering
/// every location of the row's cells.
fn natural_row<T: Real, C: Collide<T>>(
    op: &C,
    window: &mut [&mut [T]; Q],
    base: usize,
    y: usize,
    nx: usize,
    ny: usize,
    boundaries: Boundaries,
) {
    let sources = boundaries.sources(y, ny);
    let mut seen = [false; Q];
    let distinct = sources
        .iter()
        .all(|s| !core::mem::replace(&mut seen[s.plane], true));
    let mut batch = Batch::new();
    if distinct {
        // the locations src((x, y), i) of the interior cells x in 1..nx-1: a constant offset
        // per direction, each in its own plane
        let mut planes = window.each_mut().map(Some);
        let locs: [&mut [T]; Q] = core::array::from_fn(|i| {
            let s = sources[i];
            let start = s.row * nx + (1 + s.dx) as usize - base;
            planes[s.plane]
                .take()
                .map(|p| &mut p[start..start + nx - 2])
                .unwrap_or_default()
        });
        in_place(op, locs);
    } else {
        for x in 1..nx - 1 {
            batch.push(op, window, base, x, y, nx, ny, boundaries);
        }
    }
    for x in [0, nx - 1] {
        batch.push(op, window, base, x, y, nx, ny, boundaries);
    }
    batch.flush(op, window);
}

/// Cells of a natural step taken one by one (module documentation).
struct Batch<T> {
    locs: Vec<[(usize, usize); Q]>,
    pre: Vec<T>,
    post: Vec<T>,
}

impl<T: Real> Batch<T> {
    fn new() -> Self {
        Self {
            locs: Vec::with_capacity(BATCH),
            pre: vec![T::ZERO; Q * BATCH],
            post: vec![T::ZERO; Q * BATCH],
        }
    }

    /// Gathers cell (`x`, `y`) from its locations src((x, y), i); collides the batch when
    /// full.
    #[allow(clippy::too_many_arguments)]
    fn push<C: Collide<T>>(
        &mut self,
        op: &C,
        window: &mut [&mut [T]; Q],
        base: usize,
        x: usize,
        y: usize,
        nx: usize,
        ny: usize,
        boundaries: Boundaries,
    ) {
        let k = self.locs.len();
        let locs: [(usize, usize); Q] = core::array::from_fn(|i| {
            let s = boundaries.source(i, y, ny);
            (s.plane, s.row * nx + wrap_x(x, s.dx, nx) - base)
        });
        for (i, &(plane, cell)) in locs.iter().enumerate() {
            self.pre[i * BATCH + k] = window[plane][cell];
        }
        self.locs.push(locs);
        if self.locs.len() == BATCH {
            self.flush(op, window);
        }
    }

    /// Collides the gathered cells and writes `f*_{opp i}` to each one's location `L_i`.
    fn flush<C: Collide<T>>(&mut self, op: &C, window: &mut [&mut [T]; Q]) {
        let m = self.locs.len();
        if m == 0 {
            return;
        }
        let pre: [&[T]; Q] = {
            let mut it = self.pre.chunks_exact(BATCH);
            core::array::from_fn(|_| it.next().map(|p| &p[..m]).unwrap_or_default())
        };
        let [d0, d1, d2, d3, d4, d5, d6, d7, d8]: [&mut [T]; Q] = {
            let mut it = self.post.chunks_exact_mut(BATCH);
            core::array::from_fn(|_| it.next().map(|p| &mut p[..m]).unwrap_or_default())
        };
        row_kernel(op, pre, d0, d1, d2, d3, d4, d5, d6, d7, d8);
        for (k, locs) in self.locs.iter().enumerate() {
            for (i, &(plane, cell)) in locs.iter().enumerate() {
                window[plane][cell] = self.post[OPP[i] * BATCH + k];
            }
        }
        self.locs.clear();
    }
}

/// `f_i = l_i[k]`, collide, `l_i[k] = f*_{opp i}` for every `k`, the nine locations as
/// separate `&mut` slices (`noalias` for LLVM) so that the loop vectorises.
fn in_place<T: Real, C: Collide<T>>(op: &C, locs: [&mut [T]; Q]) {
    let [l0, l1, l2, l3, l4, l5, l6, l7, l8] = locs;
    in_place_kernel(op, l0, l1, l2, l3, l4, l5, l6, l7, l8);
}

#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn in_place_kernel<T: Real, C: Collide<T>>(
    op: &C,
    l0: &mut [T],
    l1: &mut [T],
    l2: &mut [T],
    l3: &mut [T],
    l4: &mut [T],
    l5: &mut [T],
    l6: &mut [T],
    l7: &mut [T],
    l8: &mut [T],
) {
    let n = l0.len();
    let (l1, l2, l3, l4) = (&mut l1[..n], &mut l2[..n], &mut l3[..n], &mut l4[..n]);
    let (l5, l6, l7, l8) = (&mut l5[..n], &mut l6[..n], &mut l7[..n], &mut l8[..n]);
    for k in 0..n {
        let mut f = [
            l0[k], l1[k], l2[k], l3[k], l4[k], l5[k], l6[k], l7[k], l8[k],
        ];
        op.collide(&mut f);
        // l_i <- f*_{opp i} (OPP: 0, 3, 4, 1, 2, 7, 8, 5, 6)
        l0[k] = f[0];
        l1[k] = f[3];
        l2[k] = f[4];
        l3[k] = f[1];
        l4[k] = f[2];
        l5[k] = f[7];
        l6[k] = f[8];
        l7[k] = f[5];
        l8[k] = f[6];
    }
}

/// The pre-collision populations of cell (`x`, `y`) of a lattice streamed in place
/// (`natural`: the layout after an even number of steps).
#[must_use]
pub fn gather<T: Real>(
    f: &Populations<T>,
    boundaries: Boundaries,
    x: usize,
    y: usize,
    natural: bool,
) -> [T; Q] {
    if natural {
        return super::kernel::gather(&f.planes(), f.nx(), f.ny(), boundaries, x, y);
    }
    core::array::from_fn(|i| f.get(OPP[i], x, y))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::needless_range_loop)] // directions read clearer by index
    use super::*;
    use crate::lbm::collision::{Operator, WithCollider, with_collider};
    use crate::lbm::kernel::stream_collide;

    #[test]
    fn the_pull_map_retraces_itself_under_every_boundary() {
        let (nx, ny) = (5, 4);
        for b in [
            Boundaries::Periodic,
            Boundaries::ChannelWalls,
            Boundaries::FreeSlipWalls,
        ] {
            for y in 0..ny {
                for x in 0..nx {
                    for i in 0..Q {
                        let s = b.source(i, y, ny);
                        let sx = wrap_x(x, s.dx, nx);
                        let back = b.source(OPP[s.plane], s.row, ny);
                        let bx = wrap_x(sx, back.dx, nx);
                        assert_eq!(
                            (back.plane, back.row, bx),
                            (OPP[i], y, x),
                            "{b:?} {x} {y} {i}"
                        );
                    }
                }
            }
        }
    }

    struct Steps<'a> {
        two: &'a mut (Populations<f64>, Populations<f64>),
        one: &'a mut Populations<f64>,
        boundaries: Boundaries,
        steps: usize,
    }
    impl WithCollider<f64> for Steps<'_> {
        type Output = ();
        fn apply<C: Collide<f64>>(self, c: &C) {
            let (nx, ny) = (self.one.nx(), self.one.ny());
            for n in 0..self.steps {
                let (a, b) = (&mut self.two.0, &mut self.two.1);
                stream_collide(a, b, c, self.boundaries);
                core::mem::swap(a, b);
                step(self.one, c, self.boundaries, n % 2 == 0);
                let natural = n % 2 == 1;
                for y in 0..ny {
                    for x in 0..nx {
                        let p = super::super::kernel::gather(
                            &self.two.0.planes(),
                            nx,
                            ny,
                            self.boundaries,
                            x,
                            y,
                        );
                        let q = gather(self.one, self.boundaries, x, y, natural);
                        assert!(p == q, "{:?} step {n} cell ({x}, {y})", self.boundaries);
                    }
                }
            }
        }
    }

    #[test]
    fn in_place_steps_give_the_two_lattice_populations_bit_for_bit() {
        // every boundary, every operator family, a force; odd sizes so that the three residues
        // and the x edges all occur
        let (nx, ny) = (11, 10);
        let ops = [
            Operator::Bgk { tau: 0.6 },
            Operator::Trt {
                tau: 0.8,
                magic: 0.25,
            },
            Operator::RegularizedSmagorinskyBgk {
                tau: 0.51,
                smagorinsky_constant: 0.1,
            },
        ];
        for boundaries in [
            Boundaries::Periodic,
            Boundaries::ChannelWalls,
            Boundaries::FreeSlipWalls,
        ] {
            for op in ops {
                let mut a = Populations::<f64>::new(nx, ny);
                for i in 0..Q {
                    for y in 0..ny {
                        for x in 0..nx {
                            let v = crate::lbm::lattice::W[i]
                                * (1.0 + 0.05 * ((3 * x + 5 * y + 7 * i) as f64).sin());
                            a.set(i, x, y, v);
                        }
                    }
                }
                let mut two = (a.clone(), a.clone());
                let mut one = a;
                with_collider(
                    op,
                    [1e-5, -2e-5],
                    Steps {
                        two: &mut two,
                        one: &mut one,
                        boundaries,
                        steps: 7,
                    },
                );
            }
        }
    }
}
