//! The recursive-regularised BGK (Malaspinas 2015; Coreixas et al. 2017), plain or with the
//! Smagorinsky eddy viscosity.

use super::Collide;
use super::cell_moments::{CellMoments, cell_moments};
use super::guo::GuoForce;
use super::precision::Consts;
use super::smagorinsky::{Les, smagorinsky_omega};
use crate::lbm::lattice::Q;
use crate::lbm::storage::Real;

/// The recursive-regularised collision of one cell with relaxation rate `omega` (see
/// [`Operator::RegularizedBgk`](super::Operator::RegularizedBgk) for the formulas), written as
/// the post-collision Hermite coefficients
///
/// - `J = j + F` (Guo; `j` unforced),
/// - `A = rho u u + (1 - omega) a2 + (u F + F u)/2` (`a2` force-corrected `Pi_neq`),
/// - `B_xxy = rho u_x^2 u_y + (1 - omega)(2 u_x a2_xy + u_y a2_xx)`,
///   `B_xyy = rho u_x u_y^2 + (1 - omega)(2 u_y a2_xy + u_x a2_yy)`,
///
/// expanded per opposite pair: `f_i = w_i [rho + 3 c.J + 9/2 H2:A + 27/2 (H3_xxy B_xxy +
/// H3_xyy B_xyy)]`, e.g. `f_1,3 = w_1 [rho + 3 A_xx - 3/2 A_yy +- (3 J_x - 9/2 B_xyy)]`,
/// `f_5,7 = w_5 [rho + 3 (A_xx + A_yy) + 9 A_xy +- (3 (J_x + J_y) + 9 (B_xxy + B_xyy))]`, with
/// the weights folded into the coefficients (two operations per population; the moments come
/// from the pair sums). About 100 floating-point operations per cell, one of them a division.
#[inline(always)]
fn regularized_collide<T: Real, const FORCED: bool>(
    k: &Consts<T>,
    g: &GuoForce<T>,
    f: &mut [T; Q],
    m: &CellMoments<T>,
    omega: T,
) {
    let keep = T::ONE - omega;
    let (ux, uy) = (m.ux, m.uy);
    let [qxx, qyy, qxy] = m.q;
    // rho u u
    let (rxx, ryy, rxy) = (m.rux * ux, m.ruy * uy, m.rux * uy);
    let (mut axx, mut ayy, mut axy) = (rxx + keep * qxx, ryy + keep * qyy, rxy + keep * qxy);
    if FORCED {
        axx += m.s[0];
        ayy += m.s[1];
        axy += m.s[2];
    }
    let two_qxy = k.two * qxy;
    let bxxy = rxx * uy + keep * (two_qxy * ux + uy * qxx);
    let bxyy = ryy * ux + keep * (two_qxy * uy + ux * qyy);
    // j + F = rho u + F/2
    let (jx, jy) = if FORCED {
        (m.rux + g.half_fx, m.ruy + g.half_fy)
    } else {
        (m.rux, m.ruy)
    };
    // the weights folded in: w_1 (3, 3/2, 9/2) = (1/3, 1/6, 1/2), w_5 (3, 9) = (1/12, 1/4)
    let rho = m.rho;
    let a = k.third * axx;
    let b = k.third * ayy;
    let t = a + b;
    f[0] = k.w[0] * rho - k.two * t;
    let r1 = k.w[1] * rho;
    let (jx3, jy3) = (k.third * jx, k.third * jy);
    let (hxxy, hxyy) = (k.half * bxxy, k.half * bxyy);
    let sym = r1 + a - k.half * b;
    let anti = jx3 - hxyy;
    f[1] = sym + anti;
    f[3] = sym - anti;
    let sym = r1 + b - k.half * a;
    let anti = jy3 - hxxy;
    f[2] = sym + anti;
    f[4] = sym - anti;
    let d = k.w[5] * rho + k.quarter * t;
    let e = k.quarter * axy;
    let sym = d + e;
    let anti = k.quarter * (jx3 + jy3) + k.half * (hxxy + hxyy);
    f[5] = sym + anti;
    f[7] = sym - anti;
    let sym = d - e;
    let anti = k.quarter * (jy3 - jx3) + k.half * (hxxy - hxyy);
    f[6] = sym + anti;
    f[8] = sym - anti;
}

/// Recursive-regularised BGK (see [`Operator::RegularizedBgk`](super::Operator::RegularizedBgk)),
/// optionally with Guo forcing, computed in `T` from the Hermite coefficients (one division per
/// cell, no square root).
#[derive(Debug, Clone, Copy)]
pub struct RegularizedBgk<T, const FORCED: bool> {
    omega: T,
    g: GuoForce<T>,
    k: Consts<T>,
}

impl<T: Real, const FORCED: bool> RegularizedBgk<T, FORCED> {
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

impl<T: Real, const FORCED: bool> Collide<T> for RegularizedBgk<T, FORCED> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let m = cell_moments::<T, FORCED>(&self.k, &self.g, f);
        regularized_collide::<T, FORCED>(&self.k, &self.g, f, &m, self.omega);
    }
}

/// Recursive-regularised BGK with the Smagorinsky eddy viscosity (see
/// [`Operator::RegularizedSmagorinskyBgk`](super::Operator::RegularizedSmagorinskyBgk)),
/// optionally with Guo forcing, in `T`.
#[derive(Debug, Clone, Copy)]
pub struct RegularizedSmagorinskyBgk<T, const FORCED: bool> {
    les: Les<T>,
    g: GuoForce<T>,
    k: Consts<T>,
}

impl<T: Real, const FORCED: bool> RegularizedSmagorinskyBgk<T, FORCED> {
    /// From the molecular relaxation time, the Smagorinsky constant and the force density.
    #[must_use]
    pub fn new(tau: f64, smagorinsky_constant: f64, force: [f64; 2]) -> Self {
        Self {
            les: Les::new(tau, smagorinsky_constant),
            g: GuoForce::new(force),
            k: Consts::new(),
        }
    }
}

impl<T: Real, const FORCED: bool> Collide<T> for RegularizedSmagorinskyBgk<T, FORCED> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let m = cell_moments::<T, FORCED>(&self.k, &self.g, f);
        let omega = smagorinsky_omega(&self.k, &self.les, m.q, m.inv_rho);
        regularized_collide::<T, FORCED>(&self.k, &self.g, f, &m, omega);
    }
}
