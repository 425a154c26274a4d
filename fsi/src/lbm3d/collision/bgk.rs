//! BGK (single relaxation time, Bhatnagar, Gross & Krook 1954; Qian, d'Humières & Lallemand
//! 1992) on D3Q19, with optional Guo forcing.

use super::Collide3;
use super::common::{Consts3, GuoForce3, density_velocity, pair_dots};
use crate::lbm::storage::Real;
use crate::lbm3d::lattice::{PAIRS, Q};

/// BGK, optionally with Guo forcing (force density in lattice units).
///
/// Per opposite pair (`i`, `opp(i)`): `f_i,opp <- (1 - omega) f + omega w rho (1 - 3/2 u^2 +
/// 9/2 (c.u)^2 +- 3 c.u)`, and with forcing the Guo source `(1 - omega/2) w [9 (c.u)(c.F) -
/// 3 u.F +- 3 c.F]` (Guo, Zheng & Shi 2002, with the D3Q19 weights): about half the
/// arithmetic of the direction-by-direction form.
#[derive(Debug, Clone, Copy)]
pub struct Bgk3<T, const FORCED: bool> {
    omega: T,
    g: GuoForce3<T>,
    k: Consts3<T>,
}

impl<T: Real, const FORCED: bool> Bgk3<T, FORCED> {
    /// From the relaxation time and the force density.
    #[must_use]
    pub fn new(tau: f64, force: [f64; 3]) -> Self {
        Self {
            omega: T::from_f64(1.0 / tau),
            g: GuoForce3::new(force),
            k: Consts3::new(),
        }
    }
}

impl<T: Real, const FORCED: bool> Collide3<T> for Bgk3<T, FORCED> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let k = &self.k;
        let (rho, u) = density_velocity::<T, FORCED>(f, &self.g);
        let omega = self.omega;
        let base = T::ONE - k.one_half * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        let keep = T::ONE - omega;
        let orho = omega * rho;
        let factor = T::ONE - k.half * omega;
        let m3uf = -(k.three * (u[0] * self.g.f[0] + u[1] * self.g.f[1] + u[2] * self.g.f[2]));
        f[0] = if FORCED {
            keep * f[0] + orho * k.w0 * base + factor * k.w0 * m3uf
        } else {
            keep * f[0] + orho * k.w0 * base
        };
        let cu = pair_dots(u);
        let cf = pair_dots(self.g.f);
        for (p, &(i, o)) in PAIRS.iter().enumerate() {
            let w = k.pair_weight(p);
            let a = orho * w;
            let sym = base + k.four_half * cu[p] * cu[p];
            let anti = k.three * cu[p];
            if FORCED {
                let gw = factor * w;
                let ssym = gw * (k.nine * cu[p] * cf[p] + m3uf);
                let santi = gw * (k.three * cf[p]);
                f[i] = keep * f[i] + a * (sym + anti) + (ssym + santi);
                f[o] = keep * f[o] + a * (sym - anti) + (ssym - santi);
            } else {
                f[i] = keep * f[i] + a * (sym + anti);
                f[o] = keep * f[o] + a * (sym - anti);
            }
        }
    }
}
