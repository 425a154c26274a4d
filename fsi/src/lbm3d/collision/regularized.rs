//! The recursive-regularised BGK on D3Q19 (Malaspinas, arXiv:1505.06900, 2015; Coreixas,
//! Wissocq, Puigt, Boussuge & Sagaut, PRE 96, 033306, 2017), with optional Guo forcing.
//!
//! The post-collision populations are rebuilt from their Hermite coefficients up to third
//! order: `f_i = f_i^eq + (1 - omega) f_i^neq,reg` with the third-order equilibrium and the
//! non-equilibrium part projected on the second-order moment `a2 = Pi_neq` and on the
//! third-order one obtained from it by the recursion `a3_abg = u_a a2_bg + u_b a2_ag +
//! u_g a2_ab` (Malaspinas 2015). As in the 2D operator (`crate::lbm::collision::regularized`)
//! everything is written as post-collision coefficients
//!
//! - `J = rho u + F/2` (Guo: `j + F`),
//! - `A = rho u u + (1 - omega) a2 + (u F + F u)/2` (`a2` force-corrected),
//! - `B_abb = rho u_a u_b^2 + (1 - omega)(2 u_b a2_ab + u_a a2_bb)` for the six `a != b`,
//!
//! and `f_i = w_i [rho + 3 c.J + 9/2 H2:A + T_i(B)]`.
//!
//! The third order on D3Q19. D3Q19 has no `(1, 1, 1)` velocities, so `H3_xyz` and the
//! `H3_aaa` vanish on it, and the six remaining `H3_abb = c_a c_b^2 - c_a/3` are not orthogonal
//! under the lattice weights (`sum_i w_i H3_xxy H3_yzz = -1/27`, where the continuous weight
//! gives 0). The orthogonal combinations are `H3_xxy +- H3_yzz`, `H3_xzz +- H3_xyy`,
//! `H3_yyz +- H3_xxz`, of lattice norms `2/27` (sums) and `6/27` (differences) against the
//! continuous `4/27`; projecting on them with the lattice norms (derived here and checked by
//! the unit tests; the D3Q19 literature on recursive regularisation treats the same
//! non-orthogonality), so that the rebuilt populations carry exactly the
//! intended third-order moments `sum_i f_i H3_abb = B_abb`, gives the compact form
//!
//! - axis `e_a`: `T = -9 c_a (B_abb + B_acc)` (`b`, `c` the other two axes),
//! - face diagonal in plane `ab`: `T = 9 c_a c_b (c_a B_aab + c_b B_abb)`
//!
//! (the moments are checked in the tests of `collision/mod.rs`). Everything above second order
//! in the pre-collision populations is discarded every step, which is what stabilises the
//! scheme at small `tau - 1/2`. Mass, momentum and the second-order moments relax exactly as
//! with BGK. With Guo forcing the operator regularises the shifted non-equilibrium
//! `f - f^eq + S/2` and adds `S/2`, so that the momentum gains exactly `F` per step (the 2D
//! operator's documentation gives the reasoning).

use super::Collide3;
use super::common::{Consts3, GuoForce3, pair_sums};
use crate::lbm::storage::{Precision, Real};
use crate::lbm3d::lattice::Q;

/// Recursive-regularised BGK on D3Q19, optionally with Guo forcing, computed in `T` (one
/// division per cell, no square root).
#[derive(Debug, Clone, Copy)]
pub struct RegularizedBgk3<T, const FORCED: bool, const LES: bool = false> {
    omega: T,
    les: Les3<T>,
    g: GuoForce3<T>,
    k: Consts3<T>,
}

/// The Smagorinsky parameters in `T`: `tau`, `tau^2` and `18 sqrt(2) C_s^2`, the lattice-unit
/// coefficient of `|Q| / rho` in `tau_eff` (Hou et al. 1996 with `c_s^2 = 1/3` and the filter
/// width one cell, as in 2D).
#[derive(Debug, Clone, Copy)]
pub(super) struct Les3<T> {
    tau: T,
    tau_sq: T,
    eddy: T,
}

impl<T: Real> Les3<T> {
    fn new(tau: f64, smagorinsky_constant: f64) -> Self {
        Self {
            tau: T::from_f64(tau),
            tau_sq: T::from_f64(tau * tau),
            eddy: T::from_f64(
                18.0 * core::f64::consts::SQRT_2 * smagorinsky_constant * smagorinsky_constant,
            ),
        }
    }

    /// `1/tau_eff = 2 / (tau + sqrt(tau^2 + eddy |q| / rho))`, `|q|^2 = q:q` over the six
    /// independent components (off-diagonals twice).
    #[inline(always)]
    fn omega(&self, q: &[T; 6], inv_rho: T, two: T) -> T {
        let q2 = q[0] * q[0]
            + q[1] * q[1]
            + q[2] * q[2]
            + two * (q[3] * q[3] + q[4] * q[4] + q[5] * q[5]);
        let s = self.tau_sq + self.eddy * sqrt_t(q2) * inv_rho;
        two / (self.tau + sqrt_t(s))
    }
}

/// The square root in the storage precision (as the 2D operators take it).
#[inline(always)]
fn sqrt_t<T: Real>(x: T) -> T {
    match T::PRECISION {
        #[allow(clippy::cast_possible_truncation)]
        Precision::F32 | Precision::F16 => T::from_f64(f64::from((x.to_f64() as f32).sqrt())),
        Precision::F64 => T::from_f64(x.to_f64().sqrt()),
    }
}

impl<T: Real, const FORCED: bool> RegularizedBgk3<T, FORCED, false> {
    /// From the relaxation time and the force density.
    #[must_use]
    pub fn new(tau: f64, force: [f64; 3]) -> Self {
        Self {
            omega: T::from_f64(1.0 / tau),
            les: Les3::new(tau, 0.0),
            g: GuoForce3::new(force),
            k: Consts3::new(),
        }
    }
}

impl<T: Real, const FORCED: bool> RegularizedBgk3<T, FORCED, true> {
    /// With the Smagorinsky eddy viscosity of constant `smagorinsky_constant`.
    #[must_use]
    pub fn with_smagorinsky(tau: f64, smagorinsky_constant: f64, force: [f64; 3]) -> Self {
        Self {
            omega: T::from_f64(1.0 / tau),
            les: Les3::new(tau, smagorinsky_constant),
            g: GuoForce3::new(force),
            k: Consts3::new(),
        }
    }
}

impl<T: Real, const FORCED: bool, const LES: bool> Collide3<T> for RegularizedBgk3<T, FORCED, LES> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let k = &self.k;
        let g = &self.g;
        let p = pair_sums(f);
        let rho = p.rho;
        let inv_rho = T::ONE / rho;
        // rho u = j + F/2
        let ru: [T; 3] = if FORCED {
            core::array::from_fn(|a| p.j[a] + g.half[a])
        } else {
            p.j
        };
        let [ux, uy, uz] = ru.map(|v| v * inv_rho);
        let [pxx, pyy, pzz, pxy, pxz, pyz] = p.second_moment();
        let third_rho = k.third * rho;
        // rho u u, (xx, yy, zz, xy, xz, yz)
        let (rxx, ryy, rzz) = (ru[0] * ux, ru[1] * uy, ru[2] * uz);
        let (rxy, rxz, ryz) = (ru[0] * uy, ru[0] * uz, ru[1] * uz);
        // Pi_neq = Pi - rho (u u + I/3), shifted by (u F + F u)/2 when forced
        let mut q = [
            pxx - third_rho - rxx,
            pyy - third_rho - ryy,
            pzz - third_rho - rzz,
            pxy - rxy,
            pxz - rxz,
            pyz - ryz,
        ];
        let mut s = [T::ZERO; 6];
        if FORCED {
            let [fx, fy, fz] = g.f;
            s = [
                ux * fx,
                uy * fy,
                uz * fz,
                k.half * (ux * fy + uy * fx),
                k.half * (ux * fz + uz * fx),
                k.half * (uy * fz + uz * fy),
            ];
            q = core::array::from_fn(|c| q[c] + s[c]);
        }
        // the Smagorinsky rate from the force-corrected non-equilibrium moment it regularises
        let omega = if LES {
            self.les.omega(&q, inv_rho, k.two)
        } else {
            self.omega
        };
        let keep = T::ONE - omega;
        let [qxx, qyy, qzz, qxy, qxz, qyz] = q;
        let axx = rxx + keep * qxx + s[0];
        let ayy = ryy + keep * qyy + s[1];
        let azz = rzz + keep * qzz + s[2];
        let axy = rxy + keep * qxy + s[3];
        let axz = rxz + keep * qxz + s[4];
        let ayz = ryz + keep * qyz + s[5];
        // third order: rho u_a u_b^2 + (1 - omega)(2 u_b a2_ab + u_a a2_bb)
        let two = k.two;
        let bxyy = rxy * uy + keep * (two * uy * qxy + ux * qyy);
        let bxzz = rxz * uz + keep * (two * uz * qxz + ux * qzz);
        let bxxy = rxx * uy + keep * (two * ux * qxy + uy * qxx);
        let byzz = ryz * uz + keep * (two * uz * qyz + uy * qzz);
        let bxxz = rxx * uz + keep * (two * ux * qxz + uz * qxx);
        let byyz = ryy * uz + keep * (two * uy * qyz + uz * qyy);
        let j: [T; 3] = if FORCED {
            core::array::from_fn(|a| ru[a] + g.half[a])
        } else {
            ru
        };
        // the weights folded in: axis w = 1/18: 9/2 w = 1/4, 3 w = 1/6, 9 w = 1/2;
        // diagonal w = 1/36: 9/2 w = 1/8, 3 w = 1/12, 9 w = 1/4
        let t3 = k.third * (axx + ayy + azz);
        f[0] = k.w0 * rho - k.one_half * t3;
        let r_axis = k.w_axis * rho;
        let r_diag = k.w_diagonal * rho;
        let mut pair = |i: usize, o: usize, sym: T, anti: T| {
            f[i] = sym + anti;
            f[o] = sym - anti;
        };
        pair(
            1,
            2,
            r_axis + k.quarter * (axx - t3),
            k.sixth * j[0] - k.half * (bxyy + bxzz),
        );
        pair(
            3,
            4,
            r_axis + k.quarter * (ayy - t3),
            k.sixth * j[1] - k.half * (bxxy + byzz),
        );
        pair(
            5,
            6,
            r_axis + k.quarter * (azz - t3),
            k.sixth * j[2] - k.half * (bxxz + byyz),
        );
        let dxy = r_diag + k.eighth * (axx + ayy - t3);
        let exy = k.quarter * axy;
        pair(
            7,
            8,
            dxy + exy,
            k.twelfth * (j[0] + j[1]) + k.quarter * (bxxy + bxyy),
        );
        pair(
            9,
            10,
            dxy - exy,
            k.twelfth * (j[0] - j[1]) + k.quarter * (bxyy - bxxy),
        );
        let dxz = r_diag + k.eighth * (axx + azz - t3);
        let exz = k.quarter * axz;
        pair(
            11,
            12,
            dxz + exz,
            k.twelfth * (j[0] + j[2]) + k.quarter * (bxxz + bxzz),
        );
        pair(
            13,
            14,
            dxz - exz,
            k.twelfth * (j[0] - j[2]) + k.quarter * (bxzz - bxxz),
        );
        let dyz = r_diag + k.eighth * (ayy + azz - t3);
        let eyz = k.quarter * ayz;
        pair(
            15,
            16,
            dyz + eyz,
            k.twelfth * (j[1] + j[2]) + k.quarter * (byyz + byzz),
        );
        pair(
            17,
            18,
            dyz - eyz,
            k.twelfth * (j[1] - j[2]) + k.quarter * (byzz - byyz),
        );
    }
}
