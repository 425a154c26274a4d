//! TRT (two relaxation times; Ginzburg, Verhaeghe & d'Humières, Commun. Comput. Phys. 3,
//! 427-478, 2008) on D3Q19, with optional Guo forcing.

use super::Collide3;
use super::common::{Consts3, GuoForce3, density_velocity, pair_dots};
use crate::lbm::storage::Real;
use crate::lbm3d::lattice::{PAIRS, Q};

/// TRT, optionally with Guo forcing: the even part of each opposite pair, `(f_i + f_opp)/2`,
/// relaxes to its equilibrium with `omega+` (which sets the viscosity), the odd part
/// `(f_i - f_opp)/2` with `omega-`, chosen through the magic parameter
/// `Lambda = (1/omega+ - 1/2)(1/omega- - 1/2)`. The Guo source splits likewise: its even part
/// takes the factor `1 - omega+/2`, its odd part `3 w c.F` the factor `1 - omega-/2`.
#[derive(Debug, Clone, Copy)]
pub struct Trt3<T, const FORCED: bool> {
    omega_plus: T,
    omega_minus: T,
    factor_plus: T,
    factor_minus: T,
    g: GuoForce3<T>,
    k: Consts3<T>,
}

impl<T: Real, const FORCED: bool> Trt3<T, FORCED> {
    /// From `(omega+, omega-)` and the force density.
    #[must_use]
    pub fn new(omegas: (f64, f64), force: [f64; 3]) -> Self {
        Self {
            omega_plus: T::from_f64(omegas.0),
            omega_minus: T::from_f64(omegas.1),
            factor_plus: T::from_f64(1.0 - 0.5 * omegas.0),
            factor_minus: T::from_f64(1.0 - 0.5 * omegas.1),
            g: GuoForce3::new(force),
            k: Consts3::new(),
        }
    }
}

impl<T: Real, const FORCED: bool> Collide3<T> for Trt3<T, FORCED> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let k = &self.k;
        let (rho, u) = density_velocity::<T, FORCED>(f, &self.g);
        let usq = k.one_half * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        let uf = u[0] * self.g.f[0] + u[1] * self.g.f[1] + u[2] * self.g.f[2];
        // the rest population is even only
        let feq0 = k.w0 * rho * (T::ONE - usq);
        f[0] = f[0] - self.omega_plus * (f[0] - feq0);
        if FORCED {
            f[0] += self.factor_plus * k.w0 * (-(k.three * uf));
        }
        let cu = pair_dots(u);
        let cf = pair_dots(self.g.f);
        for (p, &(i, o)) in PAIRS.iter().enumerate() {
            let w = k.pair_weight(p);
            let fp = k.half * (f[i] + f[o]);
            let fm = k.half * (f[i] - f[o]);
            let eqp = w * rho * (T::ONE + k.four_half * cu[p] * cu[p] - usq);
            let eqm = w * rho * k.three * cu[p];
            let dp = self.omega_plus * (fp - eqp);
            let dm = self.omega_minus * (fm - eqm);
            let (mut fi, mut fo) = (f[i] - dp - dm, f[o] - dp + dm);
            if FORCED {
                let sp = self.factor_plus * w * (k.nine * cu[p] * cf[p] - k.three * uf);
                let sm = self.factor_minus * w * k.three * cf[p];
                fi += sp + sm;
                fo += sp - sm;
            }
            f[i] = fi;
            f[o] = fo;
        }
    }
}
