//! The moments of one cell that the operators build on, computed in `T` from the sums and
//! differences of opposite pairs: density, flux and velocity (with the Guo half-force shift when
//! forced), `c_i . v`, and the non-equilibrium momentum flux of the high-Re operators.

use super::guo::GuoForce;
use super::precision::Consts;
use crate::lbm::lattice::Q;
use crate::lbm::storage::Real;

/// Density, and velocity with the Guo half-force shift when `FORCED`.
#[inline(always)]
pub(super) fn moments<T: Real, const FORCED: bool>(
    f: &[T; Q],
    half_fx: T,
    half_fy: T,
) -> (T, T, T) {
    let rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
    let jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
    let jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
    let inv = T::ONE / rho;
    if FORCED {
        (rho, (jx + half_fx) * inv, (jy + half_fy) * inv)
    } else {
        (rho, jx * inv, jy * inv)
    }
}

/// `c_i . v` for the nine directions.
#[inline(always)]
pub(super) fn dots<T: Real>(vx: T, vy: T) -> [T; Q] {
    let z = T::ZERO;
    [z, vx, vy, -vx, -vy, vx + vy, vy - vx, -vx - vy, vx - vy]
}

/// Sums and differences of the opposite pairs `(1, 3)`, `(2, 4)`, `(5, 7)`, `(6, 8)`: every
/// moment up to second order is a short combination of them.
#[derive(Clone, Copy)]
struct PairSums<T> {
    s13: T,
    s24: T,
    s57: T,
    s68: T,
    /// `f_5 + f_6 + f_7 + f_8`.
    diag: T,
    rho: T,
    jx: T,
    jy: T,
}

#[inline(always)]
fn pair_sums<T: Real>(f: &[T; Q]) -> PairSums<T> {
    let (s13, d13) = (f[1] + f[3], f[1] - f[3]);
    let (s24, d24) = (f[2] + f[4], f[2] - f[4]);
    let (s57, d57) = (f[5] + f[7], f[5] - f[7]);
    let (s68, d68) = (f[6] + f[8], f[6] - f[8]);
    let diag = s57 + s68;
    PairSums {
        s13,
        s24,
        s57,
        s68,
        diag,
        rho: f[0] + ((s13 + s24) + diag),
        // c_5 = (1, 1), c_7 = (-1, -1), c_6 = (-1, 1), c_8 = (1, -1)
        jx: d13 + (d57 - d68),
        jy: d24 + (d57 + d68),
    }
}

/// `(rho, j_x, j_y)` of one cell.
#[inline(always)]
pub(super) fn density_flux<T: Real>(f: &[T; Q]) -> (T, T, T) {
    let p = pair_sums(f);
    (p.rho, p.jx, p.jy)
}

/// What the high-Re operators need of one cell: density, `1/rho`, `rho u` (Guo: `j + F/2`),
/// `u`, and the non-equilibrium momentum flux `Pi_neq = sum c c f - rho (u u + delta/3)`, with
/// Guo forcing shifted by the source's half step `(u F + F u)/2` (returned separately as `s`).
#[derive(Clone, Copy)]
pub(super) struct CellMoments<T> {
    pub(super) rho: T,
    pub(super) inv_rho: T,
    pub(super) rux: T,
    pub(super) ruy: T,
    pub(super) ux: T,
    pub(super) uy: T,
    /// `Pi_neq` (xx, yy, xy), force-corrected when forced.
    pub(super) q: [T; 3],
    /// `(u F + F u)/2` (xx, yy, xy); zero when unforced.
    pub(super) s: [T; 3],
}

#[inline(always)]
pub(super) fn cell_moments<T: Real, const FORCED: bool>(
    k: &Consts<T>,
    g: &GuoForce<T>,
    f: &[T; Q],
) -> CellMoments<T> {
    let p = pair_sums(f);
    let (rho, jx, jy) = (p.rho, p.jx, p.jy);
    let inv_rho = T::ONE / rho;
    let (rux, ruy) = if FORCED {
        (jx + g.half_fx, jy + g.half_fy)
    } else {
        (jx, jy)
    };
    let (ux, uy) = (rux * inv_rho, ruy * inv_rho);
    let pxx = p.s13 + p.diag;
    let pyy = p.s24 + p.diag;
    let pxy = p.s57 - p.s68;
    let third_rho = k.third * rho;
    let mut q = [
        pxx - third_rho - rux * ux,
        pyy - third_rho - ruy * uy,
        pxy - rux * uy,
    ];
    let mut s = [T::ZERO; 3];
    if FORCED {
        s = [ux * g.fx, uy * g.fy, k.half * (ux * g.fy + uy * g.fx)];
        q = [q[0] + s[0], q[1] + s[1], q[2] + s[2]];
    }
    CellMoments {
        rho,
        inv_rho,
        rux,
        ruy,
        ux,
        uy,
        q,
        s,
    }
}
