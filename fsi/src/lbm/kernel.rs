//! The fused stream-collide kernel: two lattices, pull scheme, rows in parallel.
//!
//! For each destination row the nine source rows are resolved once ([`Boundaries::sources`]);
//! the interior cells `1..nx-1` then go through `row_kernel`, a non-inlined function of nine
//! input slices and nine separate `&mut` output slices, all cut to one length (so LLVM knows
//! the outputs do not alias and every index is in bounds, and vectorises the loop), and the two edge cells (periodic wrap in x) through a scalar path.
//! Rows are split into fixed blocks of [`ROW_BLOCK`] rows processed by rayon; the result does
//! not depend on the thread count (every cell is computed the same way).
//!
//! Build flags matter: the workspace builds for baseline x86-64 (SSE2, 16 vector registers),
//! where this kernel vectorises 4-wide but is compute-bound (spills) and reaches about 0.5-0.8
//! of the copy bandwidth with 2 threads (f32); with `-C target-cpu=x86-64-v3` (AVX2 + FMA) or
//! `native` it is bandwidth-bound, 0.8-1.0 (see the issue-5 report). `unsafe_code = "forbid"`
//! rules out run-time feature dispatch (`#[target_feature]` functions need `unsafe` to call), so
//! the choice belongs to the build configuration.

use super::boundaries::{Boundaries, wrap_x};
use super::collision::Collide;
use super::lattice::Q;
use super::storage::{Populations, Real, split_planes};
use rayon::prelude::*;

/// Rows per parallel work item.
pub const ROW_BLOCK: usize = 4;

/// Pre-collision (streamed) populations of cell (`x`, `y`), gathered from `src`.
#[must_use]
pub fn gather<T: Real>(
    src: &[&[T]; Q],
    nx: usize,
    ny: usize,
    boundaries: Boundaries,
    x: usize,
    y: usize,
) -> [T; Q] {
    core::array::from_fn(|i| {
        let s = boundaries.source(i, y, ny);
        src[s.plane][s.row * nx + wrap_x(x, s.dx, nx)]
    })
}

/// One time step: `dst = collide(stream(src))`.
///
/// # Panics
/// If `src` and `dst` differ in size or `nx < 3` (guarded by the constructors).
pub fn stream_collide<T: Real, C: Collide<T>>(
    src: &Populations<T>,
    dst: &mut Populations<T>,
    op: &C,
    boundaries: Boundaries,
) {
    stream_collide_rows(src, dst, op, boundaries, &|_, _: &mut [&mut [T]; Q]| {});
}

/// [`stream_collide`], then `after_row(y, row)` on each destination row as soon as it is
/// written, while it is still in cache (`row[i]`: plane `i`'s row): how the absorbing layers
/// relax their columns inside the sweep rather than in a second pass over the lattice.
///
/// # Panics
/// As [`stream_collide`].
pub fn stream_collide_rows<T: Real, C: Collide<T>, A>(
    src: &Populations<T>,
    dst: &mut Populations<T>,
    op: &C,
    boundaries: Boundaries,
    after_row: &A,
) where
    A: Fn(usize, &mut [&mut [T]; Q]) + Sync,
{
    let (nx, ny) = (src.nx(), src.ny());
    assert!(nx == dst.nx() && ny == dst.ny() && nx >= 3, "lattice size");
    let src_planes = src.planes();
    let mut chunks = dst.planes_mut().map(|p| p.chunks_mut(ROW_BLOCK * nx));
    let blocks: Vec<[&mut [T]; Q]> = (0..ny.div_ceil(ROW_BLOCK))
        .map(|_| core::array::from_fn(|i| chunks[i].next().unwrap_or_default()))
        .collect();
    blocks.into_par_iter().enumerate().for_each(|(b, block)| {
        let rows = block[0].len() / nx;
        let mut rest = block;
        for r in 0..rows {
            let y = b * ROW_BLOCK + r;
            let (mut row, tail) = split_planes(rest, nx);
            rest = tail;
            process_row(op, &src_planes, &mut row, y, nx, ny, boundaries);
            after_row(y, &mut row);
        }
    });
}

fn process_row<T: Real, C: Collide<T>>(
    op: &C,
    src: &[&[T]; Q],
    dst: &mut [&mut [T]; Q],
    y: usize,
    nx: usize,
    ny: usize,
    boundaries: Boundaries,
) {
    let sources = boundaries.sources(y, ny);
    let srow: [&[T]; Q] = core::array::from_fn(|i| {
        let s = sources[i];
        &src[s.plane][s.row * nx..(s.row + 1) * nx]
    });
    // interior: destination x in 1..nx-1 reads source x + dx, i.e. the slice starting at 1 + dx
    let inner: [&[T]; Q] = core::array::from_fn(|i| {
        let start = (1 + sources[i].dx) as usize;
        &srow[i][start..start + nx - 2]
    });
    let [d0, d1, d2, d3, d4, d5, d6, d7, d8] = dst;
    let n = nx - 1;
    row_kernel(
        op,
        [
            inner[0], inner[1], inner[2], inner[3], inner[4], inner[5], inner[6], inner[7],
            inner[8],
        ],
        &mut d0[1..n],
        &mut d1[1..n],
        &mut d2[1..n],
        &mut d3[1..n],
        &mut d4[1..n],
        &mut d5[1..n],
        &mut d6[1..n],
        &mut d7[1..n],
        &mut d8[1..n],
    );
    // the two edge cells, periodic in x
    let d = [d0, d1, d2, d3, d4, d5, d6, d7, d8];
    for x in [0, nx - 1] {
        let mut f: [T; Q] = core::array::from_fn(|i| srow[i][wrap_x(x, sources[i].dx, nx)]);
        op.collide(&mut f);
        for i in 0..Q {
            d[i][x] = f[i];
        }
    }
}

/// The vectorised inner loop: collides `d_i[k] = C(s_i[k])` for every `k`. The nine inputs
/// arrive in an array of shared slices (read-only, so aliasing among them is harmless); the nine
/// outputs as separate `&mut` arguments, which LLVM marks `noalias`.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub(super) fn row_kernel<T: Real, C: Collide<T>>(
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
) {
    let n = d0.len();
    let (d1, d2, d3, d4) = (&mut d1[..n], &mut d2[..n], &mut d3[..n], &mut d4[..n]);
    let (d5, d6, d7, d8) = (&mut d5[..n], &mut d6[..n], &mut d7[..n], &mut d8[..n]);
    let (s0, s1, s2, s3, s4) = (&s[0][..n], &s[1][..n], &s[2][..n], &s[3][..n], &s[4][..n]);
    let (s5, s6, s7, s8) = (&s[5][..n], &s[6][..n], &s[7][..n], &s[8][..n]);
    for k in 0..n {
        let mut f = [
            s0[k], s1[k], s2[k], s3[k], s4[k], s5[k], s6[k], s7[k], s8[k],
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
    }
}
