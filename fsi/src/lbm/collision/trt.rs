//! TRT (two relaxation times), towards the weakly compressible equilibrium or He & Luo's
//! incompressible one.

use super::Collide;
use super::cell_moments::{dots, moments};
use super::precision::Consts;
use crate::lbm::lattice::{OPP, Q};
use crate::lbm::storage::Real;

/// TRT, optionally with Guo forcing.
///
/// With `INCOMPRESSIBLE` the equilibrium is He & Luo's (J. Stat. Phys. 88, 927, 1997):
/// `f_i^eq = w_i [rho + rho_0 (3 c.u + 9/2 (c.u)^2 - 3/2 u^2)]`, `rho_0 = 1`, with
/// `u = sum_i c_i f_i (+ F/2)` not divided by the density
/// ([`Operator::IncompressibleTrt`](super::Operator::IncompressibleTrt)).
#[derive(Debug, Clone, Copy)]
pub struct Trt<T, const FORCED: bool, const INCOMPRESSIBLE: bool = false> {
    omega_plus: T,
    omega_minus: T,
    factor_plus: T,
    factor_minus: T,
    fx: T,
    fy: T,
    half_fx: T,
    half_fy: T,
    k: Consts<T>,
}

impl<T: Real, const FORCED: bool, const INCOMPRESSIBLE: bool> Trt<T, FORCED, INCOMPRESSIBLE> {
    /// From `(omega+, omega-)` and the force density.
    #[must_use]
    pub fn new(omegas: (f64, f64), force: [f64; 2]) -> Self {
        Self {
            omega_plus: T::from_f64(omegas.0),
            omega_minus: T::from_f64(omegas.1),
            factor_plus: T::from_f64(1.0 - 0.5 * omegas.0),
            factor_minus: T::from_f64(1.0 - 0.5 * omegas.1),
            fx: T::from_f64(force[0]),
            fy: T::from_f64(force[1]),
            half_fx: T::from_f64(0.5 * force[0]),
            half_fy: T::from_f64(0.5 * force[1]),
            k: Consts::new(),
        }
    }
}

impl<T: Real, const FORCED: bool, const INCOMPRESSIBLE: bool> Collide<T>
    for Trt<T, FORCED, INCOMPRESSIBLE>
{
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let k = &self.k;
        let half = T::from_f64(0.5);
        let (rho, ux, uy) = if INCOMPRESSIBLE {
            // momentum rho_0 u with rho_0 = 1
            let rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
            let mut jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
            let mut jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
            if FORCED {
                jx += self.half_fx;
                jy += self.half_fy;
            }
            (rho, jx, jy)
        } else {
            moments::<T, FORCED>(f, self.half_fx, self.half_fy)
        };
        let usq = k.one_half * (ux * ux + uy * uy);
        let cu = dots(ux, uy);
        let cf = dots(self.fx, self.fy);
        let uf = ux * self.fx + uy * self.fy;
        let mut out = *f;
        // rest population: even only
        let feq0 = if INCOMPRESSIBLE {
            k.w[0] * (rho - usq)
        } else {
            k.w[0] * rho * (T::ONE - usq)
        };
        out[0] = f[0] - self.omega_plus * (f[0] - feq0);
        if FORCED {
            out[0] += self.factor_plus * k.w[0] * (-(k.three * uf));
        }
        for i in [1usize, 2, 5, 6] {
            let o = OPP[i];
            let fp = half * (f[i] + f[o]);
            let fm = half * (f[i] - f[o]);
            let (eqp, eqm) = if INCOMPRESSIBLE {
                (
                    k.w[i] * (rho + k.four_half * cu[i] * cu[i] - usq),
                    k.w[i] * k.three * cu[i],
                )
            } else {
                (
                    k.w[i] * rho * (T::ONE + k.four_half * cu[i] * cu[i] - usq),
                    k.w[i] * rho * k.three * cu[i],
                )
            };
            let dp = self.omega_plus * (fp - eqp);
            let dm = self.omega_minus * (fm - eqm);
            out[i] = f[i] - dp - dm;
            out[o] = f[o] - dp + dm;
            if FORCED {
                let sp =
                    self.factor_plus * k.w[i] * (k.three * k.three * cu[i] * cf[i] - k.three * uf);
                let sm = self.factor_minus * k.w[i] * k.three * cf[i];
                out[i] += sp + sm;
                out[o] += sp - sm;
            }
        }
        *f = out;
    }
}
