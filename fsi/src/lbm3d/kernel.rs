//! The fused D3Q19 stream-collide kernel: two lattices, pull scheme, z-slabs in parallel.
//!
//! The destination lattice is cut into fixed blocks of [`SLAB_BLOCK`] z-layers, processed by
//! rayon; every cell is computed the same way whichever thread takes its block, so the result
//! is bit-identical for any thread count.
//!
//! Within a z-layer, every cell off the layer's rim (`x` in `1..nx-1`, `y` in `1..ny-1`) pulls
//! direction `i` from one source plane at one constant linear offset (`-c_x - c_y nx`, plus
//! whatever the z rule of the layer gives: wrap, bounce-back or mirror). So the whole run of
//! cells from (1, 1) to (nx - 2, ny - 2) goes through `row_kernel` in one call: a non-inlined
//! function of nineteen input slices and nineteen separate `&mut` output slices, all cut to one
//! length (so LLVM knows the outputs do not alias and every index is in bounds, and vectorises
//! the loop, as in the 2D kernel). That run also covers the x edges of the rows it crosses,
//! with wrong (but in-bounds) sources; those cells, and the rows `y = 0` and `y = ny - 1`, are
//! then computed with the rules of [`Walls3`]: per row, the nineteen source rows resolved once
//! ([`Walls3::row_sources`]); the interiors of the first and last rows through `row_kernel`;
//! the two edge cells of every row pulled one by one (a wall crossing in x resolved with the
//! full rule, [`Walls3::source`]) into a small scratch lattice of `2 ny` cells, collided there
//! in one more `row_kernel` call and copied back.
//!
//! One long run per layer instead of one call per row, and vectorised edge cells, matter: with
//! 8-wide AVX2 vectors a 64-cell row leaves 6 interior cells to the scalar remainder loop, and
//! the set-up of 38 streams and the two scalar edge collisions cost about as much as the row's
//! vector work (64³ f32 BGK on one core: 17-26 MLUPS per row, 40-48 per layer, docs/lbm3d.md).
//! The per-cell arithmetic is the same on every path, so the result does not depend on which
//! path a cell takes.

use super::boundaries::{RowSource, Walls3};
use super::collision::Collide3;
use super::lattice::{Q, W};
use super::obstacle::{ObstacleTables, link_population};
use super::open::{OpenStep, correct_ends};
use super::storage::Populations3;
use crate::lbm::storage::{Real, split_planes};
use rayon::prelude::*;

/// z-layers per parallel work item.
pub const SLAB_BLOCK: usize = 1;

/// Pre-collision (streamed) populations of cell `r`, gathered from `src` (the read-out and the
/// initialisation use the same rule as the sweep).
#[must_use]
pub fn gather<T: Real>(src: &Populations3<T>, walls: Walls3, r: [usize; 3]) -> [T; Q] {
    let dims = src.dims();
    core::array::from_fn(|i| {
        let s = walls.source(i, r, dims);
        src.get(s.plane, src.index(s.cell[0], s.cell[1], s.cell[2]))
    })
}

/// [`gather`] with open x ends (step `open.1` being taken), as the sweep pulls them.
#[must_use]
pub fn gather_open<T: Real>(
    src: &Populations3<T>,
    walls: Walls3,
    open: Option<OpenStep<'_>>,
    r: [usize; 3],
) -> [T; Q] {
    let g = gather(src, walls, r);
    match open {
        Some(open) if r[0] == 0 || r[0] + 1 == src.nx() => {
            let mut v = g.map(T::to_f64);
            correct_ends(open, &src.planes(), &mut v, r, src.dims());
            v.map(T::from_f64)
        }
        _ => g,
    }
}

/// One time step: `dst = collide(stream(src))`.
///
/// # Panics
/// If `src` and `dst` differ in size, `nx < 3` or `ny < 3` (guarded by the constructors).
pub fn stream_collide<T: Real, C: Collide3<T>>(
    src: &Populations3<T>,
    dst: &mut Populations3<T>,
    op: &C,
    walls: Walls3,
) {
    stream_collide_open(src, dst, op, walls, Extras::default());
}

/// What a channel adds to the bulk sweep: open x ends ([`OpenX`], with the step being taken)
/// and obstacles ([`ObstacleTables`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct Extras<'a> {
    /// The open ends at the step being taken.
    pub open: Option<OpenStep<'a>>,
    /// The obstacles.
    pub obstacles: Option<&'a ObstacleTables>,
}

/// [`stream_collide`] with `extras`: the open ends' populations corrected on the x-edge cells
/// (which the sweep gathers one by one anyway); each layer's boundary cells of the obstacles
/// then recomputed through their links and its solid cells reset to rest. Returns the force
/// on each obstacle over the step (momentum exchange, summed per layer and then in layer
/// order).
///
/// # Panics
/// As [`stream_collide`].
pub fn stream_collide_open<T: Real, C: Collide3<T>>(
    src: &Populations3<T>,
    dst: &mut Populations3<T>,
    op: &C,
    walls: Walls3,
    extras: Extras<'_>,
) -> Vec<[f64; 3]> {
    let dims = src.dims();
    let [nx, ny, nz] = dims;
    assert!(dims == dst.dims() && nx >= 3 && ny >= 3, "lattice size");
    let src_planes = src.planes();
    let layer = nx * ny;
    let mut chunks = dst.planes_mut().map(|p| p.chunks_mut(SLAB_BLOCK * layer));
    let blocks: Vec<[&mut [T]; Q]> = (0..nz.div_ceil(SLAB_BLOCK))
        .map(|_| core::array::from_fn(|i| chunks[i].next().unwrap_or_default()))
        .collect();
    let shapes = extras.obstacles.map_or(0, ObstacleTables::len);
    let per_block: Vec<Vec<[f64; 3]>> = blocks
        .into_par_iter()
        .enumerate()
        .map(|(b, block)| {
            let layers = block[0].len() / layer;
            let mut rest = block;
            let mut force = vec![[0.0; 3]; shapes];
            for l in 0..layers {
                let (mut head, tail) = split_planes(rest, layer);
                rest = tail;
                let z = b * SLAB_BLOCK + l;
                process_layer(
                    op,
                    &src_planes,
                    head.each_mut().map(|p| &mut **p),
                    z,
                    dims,
                    walls,
                    extras.open,
                );
                if let Some(t) = extras.obstacles {
                    obstacle_layer(op, src, &mut head, z, walls, extras.open, t, &mut force);
                }
            }
            force
        })
        .collect();
    let mut total = vec![[0.0; 3]; shapes];
    for f in per_block {
        for (t, v) in total.iter_mut().zip(f) {
            for a in 0..3 {
                t[a] += v[a];
            }
        }
    }
    total
}

/// The streamed populations of cell `r` with every rule of `extras`: the walls' pull, the open
/// ends' corrections, the obstacles' links (what the sweep collides, and the read-out).
#[must_use]
pub fn gather_extras<T: Real>(
    src: &Populations3<T>,
    walls: Walls3,
    extras: Extras<'_>,
    r: [usize; 3],
) -> [T; Q] {
    let g = gather_open(src, walls, extras.open, r);
    let Some(t) = extras.obstacles else { return g };
    let c = src.index(r[0], r[1], r[2]);
    match t.boundary.binary_search_by_key(&(c as u32), |e| e.0) {
        Ok(k) => {
            let (_, first, end) = t.boundary[k];
            let mut g = g;
            for link in &t.links[first as usize..end as usize] {
                let (f, _) = link_population(link, c, |p, cell| src.get(p, cell).to_f64());
                g[usize::from(link.i)] = T::from_f64(f);
            }
            g
        }
        Err(_) => g,
    }
}

/// Layer `z`'s obstacle cells, after the bulk sweep wrote the layer (`dst`): the boundary
/// cells gathered with their links and collided, their momentum exchange added to `force`;
/// the solid cells reset to rest.
#[allow(clippy::too_many_arguments)]
fn obstacle_layer<T: Real, C: Collide3<T>>(
    op: &C,
    src: &Populations3<T>,
    dst: &mut [&mut [T]; Q],
    z: usize,
    walls: Walls3,
    open: Option<OpenStep<'_>>,
    t: &ObstacleTables,
    force: &mut [[f64; 3]],
) {
    let [nx, ny, _] = src.dims();
    let base = z * nx * ny;
    let cells = &t.boundary[t.boundary_layer_start[z]..t.boundary_layer_start[z + 1]];
    for &(cell, first, end) in cells {
        let c = cell as usize;
        let r = [c % nx, (c / nx) % ny, z];
        let mut g = gather_open(src, walls, open, r);
        for link in &t.links[first as usize..end as usize] {
            let (f, m) = link_population(link, c, |p, k| src.get(p, k).to_f64());
            g[usize::from(link.i)] = T::from_f64(f);
            let total = &mut force[usize::from(link.obstacle)];
            for a in 0..3 {
                total[a] += m[a];
            }
        }
        op.collide(&mut g);
        for (plane, v) in dst.iter_mut().zip(g) {
            plane[c - base] = v;
        }
    }
    let solid = &t.solid_cells[t.solid_layer_start[z]..t.solid_layer_start[z + 1]];
    for &s in solid {
        for (plane, w) in dst.iter_mut().zip(W) {
            plane[s as usize - base] = T::from_f64(w);
        }
    }
}

/// Collides `dst[i][start..start + len] = C(src_i[from_i..from_i + len])`, the nineteen
/// `(plane, from)` given, through the vectorised `row_kernel`.
fn run_kernel<T: Real, C: Collide3<T>>(
    op: &C,
    src: &[&[T]; Q],
    from: [(usize, usize); Q],
    dst: &mut [&mut [T]; Q],
    start: usize,
    len: usize,
) {
    let inputs: [&[T]; Q] = core::array::from_fn(|i| {
        let (plane, f) = from[i];
        &src[plane][f..f + len]
    });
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
    ] = dst.each_mut().map(|d| &mut d[start..start + len]);
    row_kernel(
        op, inputs, d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11, d12, d13, d14, d15, d16, d17,
        d18,
    );
}

/// One z-layer: the run of off-rim cells in one kernel call, then the rim (see the module
/// documentation).
fn process_layer<T: Real, C: Collide3<T>>(
    op: &C,
    src: &[&[T]; Q],
    mut dst: [&mut [T]; Q],
    z: usize,
    dims: [usize; 3],
    walls: Walls3,
    open: Option<OpenStep<'_>>,
) {
    let [nx, ny, _] = dims;
    // the run (1, 1) ..= (nx - 2, ny - 2); its sources from those of its first cell, which is
    // off the rim (x = y = 1), so only the z rule can apply to it
    let (start, len) = (nx + 1, (ny - 2) * nx - 2);
    let from: [(usize, usize); Q] = core::array::from_fn(|i| {
        let s = walls.source(i, [1, 1, z], dims);
        (s.plane, (s.cell[2] * ny + s.cell[1]) * nx + s.cell[0])
    });
    run_kernel(op, src, from, &mut dst, start, len);
    // the rim, row by row: the first and last rows' interiors through the kernel; every row's
    // two edge cells gathered into a small scratch lattice, collided there in one kernel call
    // and scattered back
    let m = 2 * ny;
    let mut pre = vec![T::ZERO; Q * m];
    let mut post = vec![T::ZERO; Q * m];
    for y in 0..ny {
        let sources = walls.row_sources(y, z, dims);
        if y == 0 || y == ny - 1 {
            // destination x in 1..nx-1 reads source x + dx, i.e. from 1 + dx in the source row
            let from: [(usize, usize); Q] = core::array::from_fn(|i| {
                let s = sources[i];
                (s.plane, s.row * nx + (1 + s.dx) as usize)
            });
            run_kernel(op, src, from, &mut dst, y * nx + 1, nx - 2);
        }
        for (e, x) in [0, nx - 1].into_iter().enumerate() {
            for (i, s) in sources.iter().enumerate() {
                pre[i * m + 2 * y + e] = edge_source(src, *s, i, [x, y, z], dims, walls);
            }
            if let Some(open) = open {
                let k = 2 * y + e;
                let mut g: [f64; Q] = core::array::from_fn(|i| pre[i * m + k].to_f64());
                correct_ends(open, src, &mut g, [x, y, z], dims);
                for (i, v) in g.into_iter().enumerate() {
                    pre[i * m + k] = T::from_f64(v);
                }
            }
        }
    }
    let pre_planes: [&[T]; Q] = {
        let mut it = pre.chunks_exact(m);
        core::array::from_fn(|_| it.next().unwrap_or_default())
    };
    let mut post_planes: [&mut [T]; Q] = {
        let mut it = post.chunks_exact_mut(m);
        core::array::from_fn(|_| it.next().unwrap_or_default())
    };
    run_kernel(
        op,
        &pre_planes,
        core::array::from_fn(|i| (i, 0)),
        &mut post_planes,
        0,
        m,
    );
    for y in 0..ny {
        for (e, x) in [0, nx - 1].into_iter().enumerate() {
            for i in 0..Q {
                dst[i][y * nx + x] = post_planes[i][2 * y + e];
            }
        }
    }
}

/// Wraps `x + dx` into `0..nx` for `|dx| <= 1` (a compare instead of the integer division of
/// `rem_euclid`: it runs 38 times per row).
#[inline]
fn wrap(x: usize, dx: i32, nx: usize) -> usize {
    let s = x as isize + dx as isize;
    if s < 0 {
        (s + nx as isize) as usize
    } else if s as usize >= nx {
        s as usize - nx
    } else {
        s as usize
    }
}

/// The pulled population `i` of edge cell `r` (`x` = 0 or `nx - 1`) of row (`y`, `z`): the
/// row source, unless the pull crosses a wall in x.
#[inline(always)]
fn edge_source<T: Real>(
    src: &[&[T]; Q],
    s: RowSource,
    i: usize,
    r: [usize; 3],
    dims: [usize; 3],
    walls: Walls3,
) -> T {
    let nx = dims[0];
    let x = r[0];
    let inside = if s.dx < 0 {
        x > 0
    } else {
        s.dx == 0 || x + 1 < nx
    };
    if inside || walls.x.is_periodic() {
        return src[s.plane][s.row * nx + wrap(x, s.dx, nx)];
    }
    let full = walls.source(i, r, dims);
    src[full.plane][(full.cell[2] * dims[1] + full.cell[1]) * nx + full.cell[0]]
}

/// The vectorised inner loop: collides `d_i[k] = C(s_i[k])` for every `k`. The nineteen inputs
/// arrive in an array of shared slices (read-only, so aliasing among them is harmless); the
/// nineteen outputs as separate `&mut` arguments, which LLVM marks `noalias`.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub(super) fn row_kernel<T: Real, C: Collide3<T>>(
    op: &C,
    s: [&[T]; Q],
    d0: &mut [T],
    d1: &mut [T],
    d2: &mut [T],
    d3: &mut [T],
    d4: &mut [T],
    d5: &mut [T],
    d6: &mut [T],
    d7: &mut [T],
    d8: &mut [T],
    d9: &mut [T],
    d10: &mut [T],
    d11: &mut [T],
    d12: &mut [T],
    d13: &mut [T],
    d14: &mut [T],
    d15: &mut [T],
    d16: &mut [T],
    d17: &mut [T],
    d18: &mut [T],
) {
    let n = d0.len();
    let (d1, d2, d3, d4) = (&mut d1[..n], &mut d2[..n], &mut d3[..n], &mut d4[..n]);
    let (d5, d6, d7, d8) = (&mut d5[..n], &mut d6[..n], &mut d7[..n], &mut d8[..n]);
    let (d9, d10, d11, d12) = (&mut d9[..n], &mut d10[..n], &mut d11[..n], &mut d12[..n]);
    let (d13, d14, d15, d16) = (&mut d13[..n], &mut d14[..n], &mut d15[..n], &mut d16[..n]);
    let (d17, d18) = (&mut d17[..n], &mut d18[..n]);
    let (s0, s1, s2, s3, s4) = (&s[0][..n], &s[1][..n], &s[2][..n], &s[3][..n], &s[4][..n]);
    let (s5, s6, s7, s8, s9) = (&s[5][..n], &s[6][..n], &s[7][..n], &s[8][..n], &s[9][..n]);
    let (s10, s11, s12, s13) = (&s[10][..n], &s[11][..n], &s[12][..n], &s[13][..n]);
    let (s14, s15, s16, s17, s18) = (
        &s[14][..n],
        &s[15][..n],
        &s[16][..n],
        &s[17][..n],
        &s[18][..n],
    );
    for k in 0..n {
        let mut f = [
            s0[k], s1[k], s2[k], s3[k], s4[k], s5[k], s6[k], s7[k], s8[k], s9[k], s10[k], s11[k],
            s12[k], s13[k], s14[k], s15[k], s16[k], s17[k], s18[k],
        ];
        op.collide(&mut f);
        d0[k] = f[0];
        d1[k] = f[1];
        d2[k] = f[2];
        d3[k] = f[3];
        d4[k] = f[4];
        d5[k] = f[5];
        d6[k] = f[6];
        d7[k] = f[7];
        d8[k] = f[8];
        d9[k] = f[9];
        d10[k] = f[10];
        d11[k] = f[11];
        d12[k] = f[12];
        d13[k] = f[13];
        d14[k] = f[14];
        d15[k] = f[15];
        d16[k] = f[16];
        d17[k] = f[17];
        d18[k] = f[18];
    }
}
