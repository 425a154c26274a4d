//! BGK (single relaxation time), and the BGK relaxation by opposite pairs that Smagorinsky-BGK
//! shares.

use super::Collide;
use super::cell_moments::density_flux;
use super::guo::GuoForce;
use super::precision::Consts;
use crate::lbm::lattice::Q;
use crate::lbm::storage::Real;

/// BGK relaxation with rate `omega` (and the Guo source with `(1 - omega/2)` when `FORCED`),
/// by opposite pairs: `f_i,opp <- (1 - omega) f + omega w rho (1 - 1.5 u^2 + 4.5 (c.u)^2 +- 3
/// c.u)`, the source split likewise into `w (9 (c.u)(c.F) - 3 u.F) +- 3 w c.F`. About half the
/// arithmetic of the direction-by-direction form, which matters where the kernel is
/// compute-bound (one core, or the Smagorinsky square roots).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn relax_pairs<T: Real, const FORCED: bool>(
    k: &Consts<T>,
    g: &GuoForce<T>,
    f: &mut [T; Q],
    rho: T,
    ux: T,
    uy: T,
    omega: T,
) {
    let (uxx, uyy) = (ux * ux, uy * uy);
    let base = T::ONE - k.one_half * (uxx + uyy);
    let keep = T::ONE - omega;
    let orho = omega * rho;
    let (a0, a1, a2) = (orho * k.w[0], orho * k.w[1], orho * k.w[5]);
    // Guo source: (1 - omega/2) w_i, and -3 u.F
    let factor = T::ONE - k.half * omega;
    let (g0, g1, g2) = (factor * k.w[0], factor * k.w[1], factor * k.w[5]);
    let m3uf = -(k.three * (ux * g.fx + uy * g.fy));
    f[0] = if FORCED {
        keep * f[0] + a0 * base + g0 * m3uf
    } else {
        keep * f[0] + a0 * base
    };
    let pair = |f: &mut [T; Q], i: usize, o: usize, a: T, gw: T, cu: T, cu2: T, cf: T| {
        let sym = base + k.four_half * cu2;
        let anti = k.three * cu;
        if FORCED {
            let ssym = gw * (k.nine * cu * cf + m3uf);
            let santi = gw * (k.three * cf);
            f[i] = keep * f[i] + a * (sym + anti) + (ssym + santi);
            f[o] = keep * f[o] + a * (sym - anti) + (ssym - santi);
        } else {
            f[i] = keep * f[i] + a * (sym + anti);
            f[o] = keep * f[o] + a * (sym - anti);
        }
    };
    pair(f, 1, 3, a1, g1, ux, uxx, g.fx);
    pair(f, 2, 4, a1, g1, uy, uyy, g.fy);
    let (upv, umv) = (ux + uy, uy - ux);
    pair(f, 5, 7, a2, g2, upv, upv * upv, g.fx + g.fy);
    pair(f, 6, 8, a2, g2, umv, umv * umv, g.fy - g.fx);
}

/// BGK, optionally with Guo forcing (`fx`, `fy`: force density, lattice units).
#[derive(Debug, Clone, Copy)]
pub struct Bgk<T, const FORCED: bool> {
    omega: T,
    g: GuoForce<T>,
    k: Consts<T>,
}

impl<T: Real, const FORCED: bool> Bgk<T, FORCED> {
    /// From the relaxation time and the force density.
    #[must_use]
    pub fn new(tau: f64, force: [f64; 2]) -> Self {
        Self {
            omega: T::from_f64(1.0 / tau),
            g: GuoForce::new(force),
            k: Consts::new(),
        }
    }
}

impl<T: Real, const FORCED: bool> Collide<T> for Bgk<T, FORCED> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let (rho, jx, jy) = density_flux(f);
        let inv = T::ONE / rho;
        let (ux, uy) = if FORCED {
            ((jx + self.g.half_fx) * inv, (jy + self.g.half_fy) * inv)
        } else {
            (jx * inv, jy * inv)
        };
        relax_pairs::<T, FORCED>(&self.k, &self.g, f, rho, ux, uy, self.omega);
    }
}
