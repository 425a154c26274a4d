//! In-place streaming on one lattice: the AA pattern (Bailey, Myre, Walsh, Lilja & Saar, "Accelerating
//! lattice Boltzmann fluid flow simulations using graphics processors", ICPP 2009; the
//! esoteric-pull family of Geier & Schönherr, Computation 5, 19, 2017, does the same with a
//! different order), [`Streaming::InPlace`] next to the two-lattice pull of [`super::kernel`].
//!
//! Write `src(r, i)` for the pull source of direction `i` at cell `r` ([`Walls3::source`], walls
//! included), a bijection over (cell, direction). The rules are reversible: if
//! `src(r, i) = (s, j)` then `src(s, opp j) = (r, opp i)` (a wrap, a bounce-back and a
//! mirror all retrace their path; tested exhaustively below). With that, one array `M` holds
//! the state, in one of two layouts that alternate:
//!
//! - *natural* (after an even number of steps): `M(s, j)` is the post-collision `f*_j(s)`,
//!   exactly the two-lattice layout. A step pulls `f_i(r) = M(src(r, i))`, collides, and
//!   writes `f*'_{opp i}(r)` back into the same location `src(r, i)`;
//! - *swapped* (after an odd number): by reversibility the population pulled into `(r, i)`
//!   then lies at `M(r, opp i)`; a step reads it there, collides, and writes `f*'_i(r)` to
//!   `M(r, i)`: the natural layout again.
//!
//! Both steps are one kernel: read `f_i` from location `L_i`, collide, write `f*_{opp i}` to
//! `L_i`; natural: `L_i = src(r, i)`; swapped: `L_i = (r, opp i)`, so that the write is
//! `M(r, opp i) <- f*_{opp i}`. A cell
//! reads and writes only its own nineteen locations, and the locations of different cells are
//! disjoint (the pull map is a bijection), so the cells of a step can run in any order and in
//! parallel on the one array, and every cell sees exactly the populations the two-lattice
//! pull gives it: the results are bit for bit those of [`super::kernel::stream_collide`].
//! Memory: one lattice (19 x 4 B per cell in f32 instead of 38 x 4), and each update reads
//! and writes the same cache lines, so no write-allocate traffic either.
//!
//! The swapped step touches only the cell's own column of planes: whole z-layers go through
//! the vectorised loop, in parallel. The natural step reaches into the neighbouring layers:
//! layers three apart own disjoint windows, so it runs in three parallel passes (no `unsafe`,
//! which the workspace forbids); each row's interior (`x` in `1..nx-1`) goes through the same
//! vectorised loop when its nineteen sources lie in nineteen different planes (every row off
//! the y and z walls); the x edges and the rows next to a wall are gathered one by one through
//! [`Walls3::source`] into a small scratch lattice, collided there and scattered back, as the
//! two-lattice kernel does its rim.

use super::boundaries::Walls3;
use super::collision::Collide3;
use super::kernel::row_kernel;
use super::lattice::{OPP, Q};
use super::storage::Populations3;
use crate::lbm::storage::Real;
use rayon::prelude::*;

pub use crate::lbm::in_place::Streaming;

/// Cells per scratch batch of the natural step's rim (x edges and wall rows).
const BATCH: usize = 128;

/// One in-place step. `natural` says which layout `f` holds (natural after an even number of
/// steps); after the step it holds the other.
pub(super) fn step<T: Real, C: Collide3<T>>(
    f: &mut Populations3<T>,
    op: &C,
    walls: Walls3,
    natural: bool,
) {
    let [nx, ny, nz] = f.dims();
    assert!(nx >= 3 && ny >= 3 && nz >= 3, "lattice size");
    if natural {
        step_natural(f, op, walls);
    } else {
        step_swapped(f, op);
    }
}

/// The swapped step: every cell reads `f_i = M(r, opp i)` and writes `M(r, i) <- f*_i`: its own
/// column only, so whole z-layers go through the vector loop.
fn step_swapped<T: Real, C: Collide3<T>>(f: &mut Populations3<T>, op: &C) {
    let [nx, ny, nz] = f.dims();
    let layer = nx * ny;
    let mut chunks = f.planes_mut().map(|p| p.chunks_mut(layer));
    let layers: Vec<[&mut [T]; Q]> = (0..nz)
        .map(|_| core::array::from_fn(|i| chunks[i].next().unwrap_or_default()))
        .collect();
    layers.into_par_iter().for_each(|planes| {
        // L_i = (r, opp i): the location of f_i is plane opp(i) of the cell itself
        let mut planes = planes.map(Some);
        let locs: [&mut [T]; Q] =
            core::array::from_fn(|i| planes[OPP[i]].take().unwrap_or_default());
        in_place(op, locs);
    });
}

/// The natural step: pulls through the walls' rules, writes back where it pulled from. A
/// cell of layer `z` owns locations in layers `z - 1 ..= z + 1` only (wraps aside), so the
/// layers `z` in `1..nz-1` of one residue mod 3 own disjoint windows of three layers, split
/// safely and run in parallel, one residue after the other; the first and last layers (whose
/// locations wrap around a periodic z) then run with the whole lattice.
fn step_natural<T: Real, C: Collide3<T>>(f: &mut Populations3<T>, op: &C, walls: Walls3) {
    let dims = f.dims();
    let [nx, ny, nz] = dims;
    let layer = nx * ny;
    for residue in 0..3 {
        let zs: Vec<usize> = (1..nz - 1).filter(|z| z % 3 == residue).collect();
        let Some(&first) = zs.first() else {
            continue;
        };
        // consecutive layers of a residue are 3 apart: their windows [z - 1, z + 2) tile
        let mut chunks = f
            .planes_mut()
            .map(|p| p[(first - 1) * layer..].chunks_mut(3 * layer));
        let windows: Vec<(usize, [&mut [T]; Q])> = zs
            .iter()
            .map(|&z| {
                (
                    z,
                    core::array::from_fn(|i| chunks[i].next().unwrap_or_default()),
                )
            })
            .collect();
        windows.into_par_iter().for_each(|(z, mut window)| {
            natural_layer(op, &mut window, (z - 1) * layer, z, dims, walls);
        });
    }
    let mut all = f.planes_mut();
    for z in [0, nz - 1] {
        natural_layer(op, &mut all, 0, z, dims, walls);
    }
}

/// One z-layer of the natural step (module documentation). `window[p]` holds plane `p` from
/// cell index `base`, covering every location of the layer's cells.
fn natural_layer<T: Real, C: Collide3<T>>(
    op: &C,
    window: &mut [&mut [T]; Q],
    base: usize,
    z: usize,
    dims: [usize; 3],
    walls: Walls3,
) {
    let [nx, ny, _] = dims;
    let mut rim = Rim::new();
    for y in 0..ny {
        let sources = walls.row_sources(y, z, dims);
        let mut seen = [false; Q];
        let distinct = sources
            .iter()
            .all(|s| !core::mem::replace(&mut seen[s.plane], true));
        if distinct {
            // the nineteen locations src((x, y, z), i) of the row's interior cells (x in
            // 1..nx-1): a constant offset per direction along the row, each in its own plane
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
                rim.push(op, window, base, [x, y, z], dims, walls);
            }
        }
        rim.push(op, window, base, [0, y, z], dims, walls);
        rim.push(op, window, base, [nx - 1, y, z], dims, walls);
    }
    rim.flush(op, window);
}

/// Cells of a natural step taken one by one: their locations, gathered populations and
/// collided populations, collided a batch at a time through the vector kernel.
struct Rim<T> {
    locs: Vec<[(usize, usize); Q]>,
    pre: Vec<T>,
    post: Vec<T>,
}

impl<T: Real> Rim<T> {
    fn new() -> Self {
        Self {
            locs: Vec::with_capacity(BATCH),
            pre: vec![T::ZERO; Q * BATCH],
            post: vec![T::ZERO; Q * BATCH],
        }
    }

    /// Gathers cell `r` (its locations src(r, i), as indices into `window` from `base`);
    /// collides the batch when full.
    fn push<C: Collide3<T>>(
        &mut self,
        op: &C,
        window: &mut [&mut [T]; Q],
        base: usize,
        r: [usize; 3],
        dims: [usize; 3],
        walls: Walls3,
    ) {
        let [nx, ny, _] = dims;
        let k = self.locs.len();
        let locs: [(usize, usize); Q] = core::array::from_fn(|i| {
            let s = walls.source(i, r, dims);
            (
                s.plane,
                (s.cell[2] * ny + s.cell[1]) * nx + s.cell[0] - base,
            )
        });
        for (i, &(plane, cell)) in locs.iter().enumerate() {
            self.pre[i * BATCH + k] = window[plane][cell];
        }
        self.locs.push(locs);
        if self.locs.len() == BATCH {
            self.flush(op, window);
        }
    }

    /// Collides the gathered cells and writes `f*_{opp i}` to each cell's location `L_i`.
    fn flush<C: Collide3<T>>(&mut self, op: &C, window: &mut [&mut [T]; Q]) {
        let m = self.locs.len();
        if m == 0 {
            return;
        }
        let pre: [&[T]; Q] = {
            let mut it = self.pre.chunks_exact(BATCH);
            core::array::from_fn(|_| it.next().map(|p| &p[..m]).unwrap_or_default())
        };
        let [
            d0,
            d1,
            d2,
            d3,
            d4,
            d5,
            d6,
            d7,
            d8,
            d9,
            d10,
            d11,
            d12,
            d13,
            d14,
            d15,
            d16,
            d17,
            d18,
        ]: [&mut [T]; Q] = {
            let mut it = self.post.chunks_exact_mut(BATCH);
            core::array::from_fn(|_| it.next().map(|p| &mut p[..m]).unwrap_or_default())
        };
        row_kernel(
            op, pre, d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11, d12, d13, d14, d15, d16,
            d17, d18,
        );
        for (k, locs) in self.locs.iter().enumerate() {
            for (i, &(plane, cell)) in locs.iter().enumerate() {
                window[plane][cell] = self.post[OPP[i] * BATCH + k];
            }
        }
        self.locs.clear();
    }
}

/// The in-place loop: for every `k`, `f_i = l_i[k]`, collide, `l_i[k] = f*_{opp i}`. The
/// nineteen locations arrive as separate `&mut` slices (marked `noalias` by LLVM, as in
/// [`row_kernel`]), cut to one length, so the loop vectorises.
fn in_place<T: Real, C: Collide3<T>>(op: &C, locs: [&mut [T]; Q]) {
    let [
        l0,
        l1,
        l2,
        l3,
        l4,
        l5,
        l6,
        l7,
        l8,
        l9,
        l10,
        l11,
        l12,
        l13,
        l14,
        l15,
        l16,
        l17,
        l18,
    ] = locs;
    in_place_kernel(
        op, l0, l1, l2, l3, l4, l5, l6, l7, l8, l9, l10, l11, l12, l13, l14, l15, l16, l17, l18,
    );
}

#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn in_place_kernel<T: Real, C: Collide3<T>>(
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
    l9: &mut [T],
    l10: &mut [T],
    l11: &mut [T],
    l12: &mut [T],
    l13: &mut [T],
    l14: &mut [T],
    l15: &mut [T],
    l16: &mut [T],
    l17: &mut [T],
    l18: &mut [T],
) {
    let n = l0.len();
    let (l1, l2, l3, l4) = (&mut l1[..n], &mut l2[..n], &mut l3[..n], &mut l4[..n]);
    let (l5, l6, l7, l8) = (&mut l5[..n], &mut l6[..n], &mut l7[..n], &mut l8[..n]);
    let (l9, l10, l11, l12) = (&mut l9[..n], &mut l10[..n], &mut l11[..n], &mut l12[..n]);
    let (l13, l14, l15, l16) = (&mut l13[..n], &mut l14[..n], &mut l15[..n], &mut l16[..n]);
    let (l17, l18) = (&mut l17[..n], &mut l18[..n]);
    for k in 0..n {
        let mut f = [
            l0[k], l1[k], l2[k], l3[k], l4[k], l5[k], l6[k], l7[k], l8[k], l9[k], l10[k], l11[k],
            l12[k], l13[k], l14[k], l15[k], l16[k], l17[k], l18[k],
        ];
        op.collide(&mut f);
        // l_i <- f*_{opp i} (OPP: 0, 2, 1, 4, 3, ...)
        l0[k] = f[0];
        l1[k] = f[2];
        l2[k] = f[1];
        l3[k] = f[4];
        l4[k] = f[3];
        l5[k] = f[6];
        l6[k] = f[5];
        l7[k] = f[8];
        l8[k] = f[7];
        l9[k] = f[10];
        l10[k] = f[9];
        l11[k] = f[12];
        l12[k] = f[11];
        l13[k] = f[14];
        l14[k] = f[13];
        l15[k] = f[16];
        l16[k] = f[15];
        l17[k] = f[18];
        l18[k] = f[17];
    }
}

/// The pre-collision populations of cell `r` of a lattice in place (`natural`: the layout
/// after an even number of steps): pulled through the walls in the natural layout, the cell's
/// own `M(r, opp i)` in the swapped one.
#[must_use]
pub fn gather<T: Real>(f: &Populations3<T>, walls: Walls3, r: [usize; 3], natural: bool) -> [T; Q] {
    if natural {
        return super::kernel::gather(f, walls, r);
    }
    let c = f.index(r[0], r[1], r[2]);
    core::array::from_fn(|i| f.get(OPP[i], c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lbm3d::boundaries::{AxisBoundary, Wall};
    use crate::lbm3d::lattice::C;

    #[test]
    fn the_pull_map_retraces_itself_under_every_wall() {
        // src(r, i) = (s, j) implies src(s, opp j) = (r, opp i): what makes the AA pattern
        // exact; every cell and direction of a small box, every axis kind on every axis
        let kinds = [
            AxisBoundary::Periodic,
            AxisBoundary::NO_SLIP,
            AxisBoundary::FREE_SLIP,
            AxisBoundary::Walls {
                low: Wall::NoSlip,
                high: Wall::FreeSlip,
            },
        ];
        let dims = [4, 3, 5];
        let mut checked = 0;
        for x in kinds {
            for y in kinds {
                for z in kinds {
                    let walls = Walls3 { x, y, z };
                    for c in 0..dims[0] * dims[1] * dims[2] {
                        let r = [c % 4, (c / 4) % 3, c / 12];
                        for i in 0..Q {
                            let s = walls.source(i, r, dims);
                            let back = walls.source(OPP[s.plane], s.cell, dims);
                            assert_eq!(
                                (back.plane, back.cell),
                                (OPP[i], r),
                                "{walls:?} r {r:?} c {:?}",
                                C[i]
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 64 * 60 * Q);
    }
}
