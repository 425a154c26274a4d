//! Analytic reference flows, for the tests and the validation suite (and, later, for running
//! the same cases on the CPU and GPU paths): one implementation of each.
//!
//! The Taylor-Green vortex (Taylor & Green, "Mechanism of the production of small eddies from
//! large ones", Proc. R. Soc. Lond. A 158, 499-521, 1937) on a periodic `n` x `n` lattice:
//! `u = -u0 cos(kx) sin(ky) e^{-2 nu k^2 t}`, `v = u0 sin(kx) cos(ky) e^{-2 nu k^2 t}`,
//! `p = -u0^2/4 (cos 2kx + cos 2ky) e^{-4 nu k^2 t}`, `k = 2 pi / n`.

use super::lattice::{CX, CY, Q, W, equilibrium};
use super::{Boundaries, LbmError, Operator, Placement, Precision};
use core::f64::consts::PI;

/// The doubly periodic shear layer of Minion & Brown (J. Comput. Phys. 138, 734, 1997):
/// thickness parameter 80, transverse perturbation 0.05 `u0`, on an `n` x `n` periodic lattice;
/// under-resolved at small `n`, the classic stability test of high-Re collision operators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearLayer {
    /// Cells per side.
    pub n: usize,
    /// Velocity of the two streams (lattice units).
    pub u0: f64,
}

impl ShearLayer {
    /// `(rho, ux, uy)` at cell (`x`, `y`) at time 0.
    #[must_use]
    pub fn initial(&self, x: usize, y: usize) -> (f64, f64, f64) {
        let l = self.n as f64;
        let (xs, ys) = (x as f64 / l, y as f64 / l);
        let ux = if ys <= 0.5 {
            self.u0 * (80.0 * (ys - 0.25)).tanh()
        } else {
            self.u0 * (80.0 * (0.75 - ys)).tanh()
        };
        let uy = 0.05 * self.u0 * (2.0 * PI * (xs + 0.25)).sin();
        (1.0, ux, uy)
    }
}

/// The Taylor-Green vortex of amplitude `u0` on an `n` x `n` periodic lattice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorGreen {
    /// Cells per side.
    pub n: usize,
    /// Velocity amplitude (lattice units).
    pub u0: f64,
}

impl TaylorGreen {
    fn k(&self) -> f64 {
        2.0 * PI / self.n as f64
    }

    /// `(rho, ux, uy)` at cell (`x`, `y`) at time 0 (`p = rho / 3`).
    #[must_use]
    pub fn initial(&self, x: usize, y: usize) -> (f64, f64, f64) {
        let (k, u0) = (self.k(), self.u0);
        let (x, y) = (x as f64, y as f64);
        let ux = -u0 * (k * x).cos() * (k * y).sin();
        let uy = u0 * (k * x).sin() * (k * y).cos();
        let p = -0.25 * u0 * u0 * ((2.0 * k * x).cos() + (2.0 * k * y).cos());
        (1.0 + 3.0 * p, ux, uy)
    }

    /// Populations at time 0 for relaxation time `tau`: the equilibrium plus the first-order
    /// Chapman-Enskog non-equilibrium part `-tau w_i rho 3 Q_i : grad u`, so that no initial
    /// layer spoils the convergence order (`d ux/dx = -d uy/dy = u0 k sin(kx) sin(ky)`; the
    /// off-diagonal strain vanishes).
    #[must_use]
    pub fn populations(&self, x: usize, y: usize, tau: f64) -> [f64; Q] {
        let (rho, ux, uy) = self.initial(x, y);
        let k = self.k();
        let sxx = self.u0 * k * (k * x as f64).sin() * (k * y as f64).sin();
        let mut f = equilibrium(rho, ux, uy);
        for (i, fi) in f.iter_mut().enumerate() {
            let (ex, ey) = (f64::from(CX[i]), f64::from(CY[i]));
            let q_grad_u = (ex * ex - 1.0 / 3.0) * sxx - (ey * ey - 1.0 / 3.0) * sxx;
            *fi -= tau * W[i] * rho * 3.0 * q_grad_u;
        }
        f
    }

    /// The velocity at cell (`x`, `y`) after `steps` steps with viscosity `nu`.
    #[must_use]
    pub fn velocity(&self, x: usize, y: usize, nu: f64, steps: u64) -> (f64, f64) {
        let k = self.k();
        let decay = (-2.0 * nu * k * k * steps as f64).exp();
        let (_, ux, uy) = self.initial(x, y);
        (ux * decay, uy * decay)
    }
}

/// Relative L2 velocity error of the Taylor-Green vortex, compared at the step nearest
/// `2 nu k^2 t = 1`, in diffusive scaling: tau fixed, `u0 = 0.01 * 32 / n` (lattice Mach 0.017
/// at n = 32), f64 storage.
///
/// # Errors
/// The solver's refusal of the operator.
pub fn taylor_green_error(n: usize, operator: Operator) -> Result<f64, LbmError> {
    taylor_green_error_on(&Placement::Cpu(Precision::F64), n, operator)
}

/// [`taylor_green_error`] on `placement` (the CPU in a precision, or a GPU).
///
/// # Errors
/// The solver's refusal of the operator; device errors.
pub fn taylor_green_error_on(
    placement: &Placement,
    n: usize,
    operator: Operator,
) -> Result<f64, LbmError> {
    taylor_green_error_scaled(placement, n, operator, 0.01)
}

/// [`taylor_green_error_on`] with the amplitude `u0 = u0_at_32 * 32 / n` (diffusive scaling:
/// the Mach number falls as 1/n, its O(Ma^2) error as the discretisation's 1/n^2). f32
/// populations need a larger amplitude than f64 ones: the velocity is carried by deviations
/// `~3 w u` of populations `~w`, so f32 round-off is `~1e-8 / u` relative per step.
///
/// # Errors
/// The solver's refusal of the operator; device errors.
pub fn taylor_green_error_scaled(
    placement: &Placement,
    n: usize,
    operator: Operator,
    u0_at_32: f64,
) -> Result<f64, LbmError> {
    let nu = operator.viscosity();
    let tg = TaylorGreen {
        n,
        u0: u0_at_32 * 32.0 / n as f64,
    };
    let mut lbm = placement.lattice(n, n, operator, Boundaries::Periodic, [0.0, 0.0])?;
    lbm.init_populations(&|x, y| tg.populations(x, y, operator.tau()))?;
    let steps = (n as f64 * n as f64 / (8.0 * PI * PI * nu)).round() as u64;
    lbm.run(steps)?;
    let fields = lbm.macroscopic()?;
    let (mut num, mut den) = (0.0, 0.0);
    for y in 0..n {
        for x in 0..n {
            let (ux, uy) = tg.velocity(x, y, nu, steps);
            let c = y * n + x;
            num += (fields.ux[c] - ux).powi(2) + (fields.uy[c] - uy).powi(2);
            den += ux * ux + uy * uy;
        }
    }
    Ok((num / den).sqrt())
}
