//! Smagorinsky LES-BGK (Hou, Sterling, Chen & Doolen 1996): BGK with a per-cell eddy
//! viscosity from the non-equilibrium momentum flux, and the relaxation rate that the
//! regularised Smagorinsky operator shares.

use super::Collide;
use super::bgk::relax_pairs;
use super::cell_moments::cell_moments;
use super::guo::GuoForce;
use super::precision::{Consts, sqrt_t};
use crate::lbm::lattice::Q;
use crate::lbm::storage::Real;

/// The Smagorinsky relaxation rate `1/tau_eff = 2 / (tau + sqrt(tau^2 + c |q| / rho))` (Hou et
/// al. 1996) with `c = 18 sqrt(2) C_s^2` and `|q| = sqrt(q_xx^2 + q_yy^2 + 2 q_xy^2)`.
#[inline(always)]
pub(super) fn smagorinsky_omega<T: Real>(k: &Consts<T>, les: &Les<T>, q: [T; 3], inv_rho: T) -> T {
    let q2 = q[0] * q[0] + q[1] * q[1] + k.two * (q[2] * q[2]);
    let s = les.tau_sq + les.eddy * sqrt_t(q2) * inv_rho;
    k.two / (les.tau + sqrt_t(s))
}

/// Smagorinsky parameters in `T`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Les<T> {
    tau: T,
    tau_sq: T,
    /// `18 sqrt(2) C_s^2`.
    eddy: T,
}

impl<T: Real> Les<T> {
    pub(super) fn new(tau: f64, smagorinsky_constant: f64) -> Self {
        Self {
            tau: T::from_f64(tau),
            tau_sq: T::from_f64(tau * tau),
            eddy: T::from_f64(eddy_coefficient(smagorinsky_constant)),
        }
    }
}

/// `18 sqrt(2) C_s^2`: the lattice-unit coefficient of `|Pi_neq| / rho` in the Smagorinsky
/// `tau_eff` (Hou et al. 1996, with `c_s^2 = 1/3` and the filter width one cell).
fn eddy_coefficient(smagorinsky_constant: f64) -> f64 {
    18.0 * core::f64::consts::SQRT_2 * smagorinsky_constant * smagorinsky_constant
}

/// Smagorinsky LES-BGK (see [`Operator::SmagorinskyBgk`](super::Operator::SmagorinskyBgk)),
/// optionally with Guo forcing, computed in `T` by opposite pairs (the BGK relaxation of
/// [`Bgk`](super::Bgk) with a per-cell rate; two square roots and two divisions per cell).
///
/// With Guo forcing the strain-rate estimate uses the force-corrected flux
/// `Pi_neq + (u F + F u) / 2` (the second moment of the source's `(1 - omega/2)` half-step
/// correction, Krueger et al., "The Lattice Boltzmann Method", 2017, sec. 6.3), so a uniform
/// body force on fluid at rest produces no eddy viscosity.
#[derive(Debug, Clone, Copy)]
pub struct SmagorinskyBgk<T, const FORCED: bool> {
    tau: f64,
    eddy_coefficient: f64,
    les: Les<T>,
    g: GuoForce<T>,
    k: Consts<T>,
}

impl<T: Real, const FORCED: bool> SmagorinskyBgk<T, FORCED> {
    /// From the molecular relaxation time, the Smagorinsky constant and the force density.
    #[must_use]
    pub fn new(tau: f64, smagorinsky_constant: f64, force: [f64; 2]) -> Self {
        Self {
            tau,
            eddy_coefficient: eddy_coefficient(smagorinsky_constant),
            les: Les::new(tau, smagorinsky_constant),
            g: GuoForce::new(force),
            k: Consts::new(),
        }
    }

    /// The effective relaxation time of a cell with density `rho` and non-equilibrium
    /// momentum-flux norm `pi_norm = sqrt(Pi:Pi)` (Hou et al. 1996, lattice units; in f64, for
    /// reference: the kernel evaluates the same formula in `T`).
    #[must_use]
    pub fn tau_eff(&self, rho: f64, pi_norm: f64) -> f64 {
        0.5 * (self.tau + (self.tau * self.tau + self.eddy_coefficient * pi_norm / rho).sqrt())
    }
}

impl<T: Real, const FORCED: bool> Collide<T> for SmagorinskyBgk<T, FORCED> {
    #[inline(always)]
    fn collide(&self, f: &mut [T; Q]) {
        let m = cell_moments::<T, FORCED>(&self.k, &self.g, f);
        let omega = smagorinsky_omega(&self.k, &self.les, m.q, m.inv_rho);
        relax_pairs::<T, FORCED>(&self.k, &self.g, f, m.rho, m.ux, m.uy, omega);
    }
}
