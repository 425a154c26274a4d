//! Pulsatile Womersley flow between plane walls (Womersley 1955): observed orders of the L2
//! and max errors under diffusive scaling, and a phase bound that a time-level slip of the
//! force would break.

use std::f64::consts::PI;

use flowtank_fsi::lbm::collision::MAGIC_EXACT_WALL;
use flowtank_fsi::lbm::lattice::{CX, CY, W, equilibrium};
use flowtank_fsi::lbm::{Boundaries, LbmError, Operator};
use num_complex::Complex64;

use super::refinement::{list, order_cases, resolutions};
use super::{Backend, SUITE, failed, label, on_one_thread};
use crate::{Case, CaseBuilder, SuiteOptions};

/// Complex amplitude `U(eta)` of pulsatile channel flow driven by the uniform force density
/// `F0 cos(omega t)` between no-slip walls at `eta = +-h/2` (Womersley, "Method for the
/// calculation of velocity, rate of flow and viscous drag in arteries when the pressure gradient
/// is known", J. Physiol. 127, 553-563, 1955, here for plane walls): `u(eta, t) = Re{U e^{i
/// omega t}}` with `U = F0 / (i omega) [1 - cosh(k eta) / cosh(k h/2)]`, `k = sqrt(i omega /
/// nu)`. It solves `i omega U = F0 + nu U''` with `U(+-h/2) = 0`, and tends to the Poiseuille
/// parabola `F0 (h^2/4 - eta^2) / (2 nu)` as the Womersley number `alpha = (h/2)
/// sqrt(omega/nu)` goes to 0.
#[must_use]
pub fn womersley_amplitude(eta: f64, h: f64, nu: f64, omega: f64, f0: f64) -> Complex64 {
    let i_omega = Complex64::new(0.0, omega);
    let k = (i_omega / nu).sqrt();
    (f0 / i_omega) * (1.0 - (k * eta).cosh() / (k * (0.5 * h)).cosh())
}

/// Set-up of one Womersley refinement study (lattice units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WomersleySetup {
    /// Collision operator (tau is kept fixed across resolutions: diffusive scaling).
    pub operator: Operator,
    /// Womersley number `alpha = (H/2) sqrt(omega / nu)`, fixed across resolutions.
    pub alpha: f64,
    /// Centreline velocity amplitude at 32 cells across; it scales as `32 / N`.
    pub velocity_at_32: f64,
    /// Periods run before the measured one. The slowest transient decays as
    /// `exp(-nu pi^2 t / H^2)`, i.e. by `exp(-pi^3 / (2 alpha^2))` (e^-1.7 at alpha = 3) per period.
    pub warm_up_periods: u32,
    /// Phase samples in the measured period.
    pub samples: usize,
    /// Distance of the reference walls outside the centres of the first and last rows (1/2 for
    /// half-way bounce-back; anything else is a deliberately wrong reference).
    pub wall_offset: f64,
    /// Time shift of the force phase, in steps: the force of step `n` is
    /// `F0 cos(omega (n + shift))` (0: consistent with the Guo scheme; 1/2 is an O(dt) phase
    /// error, O(dx^2) under diffusive scaling).
    pub force_time_shift: f64,
}

impl WomersleySetup {
    /// The suite's set-up: Womersley number 3, lattice velocity 0.02 at 32 cells, 6 warm-up
    /// periods (transients decay by ~e^-10 from the start, itself the analytic profile; 5 and 8
    /// periods give L2 errors that agree to 1e-3 relative), 32 phase samples, half-way walls,
    /// no force shift.
    #[must_use]
    pub const fn new(operator: Operator) -> Self {
        Self {
            operator,
            alpha: 3.0,
            velocity_at_32: 0.02,
            warm_up_periods: 6,
            samples: 32,
            wall_offset: 0.5,
            force_time_shift: 0.0,
        }
    }
}

/// Errors of one Womersley run, over the rows and the phase samples of the measured period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WomersleyErrors {
    /// Relative L2 error of `u_x`.
    pub l2: f64,
    /// Largest `|u_x - u_ref|` (and `|u_y|`) relative to the largest `|u_ref|`.
    pub max: f64,
}

/// Runs Womersley flow on `ny` cells across (4 along x, periodic) with `tau` fixed,
/// `omega = 4 alpha^2 nu / H^2` (`H = ny`) and `F0` giving the centreline amplitude
/// `velocity_at_32 * 32 / ny`, and compares with [`womersley_amplitude`].
///
/// Time levels: the force of each step is set before it at the step's own time level, as the
/// Guo scheme (Guo, Zheng & Shi, PRE 65, 046308, 2002) requires for second order in time: the
/// populations of time `n` collide with `F(n)`, and `u(n) = (j + F(n)/2) / rho` is read with
/// `F(n)` set ([`Lbm::macroscopic`] uses the current force). A half-step shift of the force
/// phase ([`WomersleySetup::force_time_shift`]) is an O(dt) error, which under diffusive scaling
/// is O(dx^2): it changes the error constant, not the order. The start is the analytic profile
/// at t = 0 (equilibrium plus the Chapman-Enskog shear part `-3 tau w_i rho c_ix c_iy du/dy`).
///
/// # Errors
/// The solver's refusal of the operator or of the force.
pub fn womersley_errors(
    backend: &Backend,
    setup: &WomersleySetup,
    ny: usize,
) -> Result<WomersleyErrors, LbmError> {
    let nx = 4;
    let operator = setup.operator;
    let nu = operator.viscosity();
    let tau = operator.tau();
    let h = ny as f64;
    let omega = 4.0 * setup.alpha * setup.alpha * nu / (h * h);
    let period = 2.0 * PI / omega;
    let u_amp = setup.velocity_at_32 * 32.0 / h;
    let f0 = u_amp / womersley_amplitude(0.0, h, nu, omega, 1.0).norm();
    // the simulated channel: walls half a cell outside rows 0 and ny - 1
    let sim_eta = |y: usize| y as f64 + 0.5 - 0.5 * h;
    // U(eta) and dU/deta = -F0 k sinh(k eta) / (i omega cosh(k h/2)) for the start
    let i_omega = Complex64::new(0.0, omega);
    let k = (i_omega / nu).sqrt();
    let start_state: Vec<(f64, f64)> = (0..ny)
        .map(|y| {
            let eta = sim_eta(y);
            let u = womersley_amplitude(eta, h, nu, omega, f0);
            let du = -(f0 * k) * (k * eta).sinh() / (i_omega * (k * (0.5 * h)).cosh());
            (u.re, du.re)
        })
        .collect();
    // the reference channel (the same unless `wall_offset` is deliberately wrong)
    let h_ref = h - 1.0 + 2.0 * setup.wall_offset;
    let reference: Vec<Complex64> = (0..ny)
        .map(|y| {
            let eta = y as f64 + setup.wall_offset - 0.5 * h_ref;
            womersley_amplitude(eta, h_ref, nu, omega, f0)
        })
        .collect();
    let force = |n: u64| {
        [
            f0 * (omega * (n as f64 + setup.force_time_shift)).cos(),
            0.0,
        ]
    };
    let mut lbm = backend
        .exact
        .lattice(nx, ny, operator, Boundaries::ChannelWalls, force(0))?;
    lbm.init_populations(&|_, y| {
        let (u, du) = start_state[y];
        let mut f = equilibrium(1.0, u, 0.0);
        for (i, fi) in f.iter_mut().enumerate() {
            *fi -= 3.0 * tau * W[i] * f64::from(CX[i] * CY[i]) * du;
        }
        f
    })?;
    let start = (f64::from(setup.warm_up_periods) * period).round() as u64;
    let samples: Vec<u64> = (0..setup.samples)
        .map(|j| start + (j as f64 * period / setup.samples as f64).round() as u64)
        .collect();
    let (mut num, mut den, mut worst, mut peak) = (0.0, 0.0, 0.0_f64, 0.0_f64);
    let mut n = 0;
    for &sample in &samples {
        while n < sample {
            lbm.set_force(force(n))?;
            lbm.step()?;
            n += 1;
        }
        lbm.set_force(force(n))?;
        let fields = lbm.macroscopic()?;
        let (c, s) = ((omega * n as f64).cos(), (omega * n as f64).sin());
        for (y, a) in reference.iter().enumerate() {
            let exact = a.re * c - a.im * s;
            peak = peak.max(exact.abs());
            for x in 0..nx {
                let cell = y * nx + x;
                let e = fields.ux[cell] - exact;
                num += e * e;
                den += exact * exact;
                worst = worst.max(e.abs()).max(fields.uy[cell].abs());
            }
        }
    }
    Ok(WomersleyErrors {
        l2: (num / den).sqrt(),
        max: worst / peak,
    })
}

/// The `womersley` quantities of one refinement study over `ns` (each twice the previous): the
/// observed orders of the relative L2 and of the max error; with `phase_bound` also the
/// relative L2 error at the finest `N` against `omega / 4`. Under diffusive scaling a time-level
/// slip of the force (say `F(n + 1/2)` where the Guo scheme needs `F(n)`) keeps the order 2 but
/// shifts the phase by `omega / 2`, a relative error of `omega / 2`; the order cannot see it,
/// the bound does, where the scheme's own error is well below it (TRT with Lambda = 3/16:
/// 7e-6 against the bound 6e-5 at 128 cells; a half-step lag gives 1.1e-4).
#[must_use]
pub fn womersley_order_cases(
    backend: &Backend,
    setup: &WomersleySetup,
    ns: &[usize],
    phase_bound: bool,
) -> Vec<Case> {
    const CASE: &str = "womersley";
    let source = format!(
        "{} path: Womersley, J. Physiol. 127, 553-563, 1955 (plane channel): u = Re{{F0/(i omega) [1 - cosh(k eta)/cosh(k H/2)] e^{{i omega t}}}}, \
         k = sqrt(i omega/nu), Womersley number alpha = {}, half-way bounce-back walls, Guo force F0 cos(omega t); \
         diffusive scaling (tau fixed, omega = 4 alpha^2 nu / N^2, u ~ 1/N) over N = {}; errors over y and {} phases of the \
         period after {} periods; observed order ln(e_i / e_i+1) / ln(N_i+1 / N_i), expected 2; L2 bound omega/4 (a half-step force lag gives omega/2)",
        backend.name(),
        setup.alpha,
        list(ns),
        setup.samples,
        setup.warm_up_periods
    );
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: &source,
    };
    let name = label(setup.operator);
    let errors: Result<Vec<WomersleyErrors>, LbmError> = on_one_thread(|| {
        ns.iter()
            .map(|&n| womersley_errors(backend, setup, n))
            .collect::<Result<Vec<_>, _>>()
    });
    match errors {
        Ok(e) => {
            let l2: Vec<f64> = e.iter().map(|r| r.l2).collect();
            let max: Vec<f64> = e.iter().map(|r| r.max).collect();
            let mut out = order_cases(&b, ns, &l2, &format!("L2, {name}"));
            out.extend(order_cases(&b, ns, &max, &format!("max, {name}")));
            if phase_bound {
                let finest = ns[ns.len() - 1];
                let h = finest as f64;
                let omega = 4.0 * setup.alpha * setup.alpha * setup.operator.viscosity() / (h * h);
                out.push(b.at_most(
                    &format!("L2 error N={finest} (<= omega/4), {name}"),
                    0.25 * omega,
                    l2[l2.len() - 1],
                    "-",
                ));
            }
            out
        }
        Err(err) => vec![failed(CASE, &format!("order, {name}"), 2.0, "-", &err)],
    }
}

/// TRT at the exact-wall Lambda = 3/16 and BGK, both at tau = 0.8. BGK's bounce-back slip is
/// O(dx^2) under diffusive scaling (see [`bounce_back_slip`](super::bounce_back_slip)), so it
/// keeps the order, with a larger constant; its max-norm order approaches 2 from below (1.88,
/// 1.93, 1.97, 1.98 from 16 -> 32 to 128 -> 256 cells). It gets no phase bound: its own error (6.7e-5 at 128 cells,
/// the slip's share included) is above `omega / 4`.
pub(super) fn cases(options: SuiteOptions, backend: &Backend) -> Vec<Case> {
    // f32 (the GPU): the oscillating flow's round-off floor is ~1.5e-5 of the amplitude
    // (measured at N = 96: 2.1e-5 against f64's 1.3e-5), above the TRT error at N = 128 (7e-6):
    // 32/48/64 cells there (GPU L2 orders 1.99/2.07 TRT, 2.00/2.00 BGK on lavapipe)
    let ns: &[usize] = if backend.f32_only {
        &[32, 48, 64]
    } else {
        resolutions(options)
    };
    let trt = Operator::Trt {
        tau: 0.8,
        magic: MAGIC_EXACT_WALL,
    };
    let mut out = womersley_order_cases(backend, &WomersleySetup::new(trt), ns, true);
    let bgk = Operator::Bgk { tau: 0.8 };
    out.extend(womersley_order_cases(
        backend,
        &WomersleySetup::new(bgk),
        ns,
        false,
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn womersley_solves_the_momentum_equation() {
        // i omega U = F0 + nu U'' and U(+-h/2) = 0, by central differences
        let (h, nu, omega, f0) = (2.0, 0.3, 2.0, 1.5);
        for eta in [-0.7, 0.0, 0.4, 0.9] {
            let d = 1e-4;
            let u = womersley_amplitude(eta, h, nu, omega, f0);
            let upp = (womersley_amplitude(eta + d, h, nu, omega, f0) - 2.0 * u
                + womersley_amplitude(eta - d, h, nu, omega, f0))
                / (d * d);
            let residual = Complex64::new(0.0, omega) * u - f0 - nu * upp;
            assert!(residual.norm() < 1e-5, "eta {eta}: {residual}");
        }
        for eta in [-1.0, 1.0] {
            assert!(womersley_amplitude(eta, h, nu, omega, f0).norm() < 1e-14);
        }
    }

    #[test]
    fn womersley_tends_to_poiseuille_at_low_frequency() {
        let (h, nu, f0) = (2.0, 0.5, 1.0);
        let omega = 1e-6;
        for eta in [0.0, 0.5] {
            let u = womersley_amplitude(eta, h, nu, omega, f0);
            let parabola = f0 * (0.25 * h * h - eta * eta) / (2.0 * nu);
            assert!(
                (u.re - parabola).abs() < 1e-6 * parabola,
                "{u} vs {parabola}"
            );
        }
    }
}
