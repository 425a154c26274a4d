//! Analytic cases of the `lbm` suite: steady Poiseuille flow with the bounce-back slip, the
//! Taylor-Green vortex, Womersley flow and mass conservation. Lattice units throughout: cell
//! size `dx = 1`, time step `dt = 1`, reference density 1, so a force density is also an
//! acceleration and the kinematic viscosity is `nu = (tau - 1/2) / 3`.
//!
//! Geometry of [`Boundaries::ChannelWalls`]: cell centres at `y = 0 .. ny - 1`, half-way
//! bounce-back walls at `y = -1/2` and `y = ny - 1/2`, so the channel height is `H = ny`.

use std::f64::consts::PI;

use flowtank_fsi::lbm::collision::MAGIC_EXACT_WALL;
use flowtank_fsi::lbm::lattice::{CX, CY, W, equilibrium};
use flowtank_fsi::lbm::{Boundaries, LbmError, Operator};

use super::Backend;
use num_complex::Complex64;

use crate::{Case, CaseBuilder, SuiteOptions};
/// The Taylor-Green reference (Taylor & Green 1937): one implementation, in `flowtank-fsi`.
pub use flowtank_fsi::lbm::reference::{
    taylor_green_error, taylor_green_error_on, taylor_green_error_scaled,
};

const SUITE: &str = "lbm";

/// All analytic lbm cases.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    let backend = match Backend::of(options) {
        Ok(b) => b,
        Err(e) => return vec![failed("backend", "GPU device", 1.0, "-", &e)],
    };
    let mut out = Vec::new();
    for operator in POISEUILLE_OPERATORS {
        out.extend(poiseuille_cases(&backend, operator, true));
    }
    out.extend(taylor_green(options, &backend));
    out.extend(womersley(options, &backend));
    out.extend(mass_conservation(&backend));
    out
}

/// Short label of an operator for quantity names (`BGK tau=0.8`, `TRT tau=0.7 Lambda=3/16`).
#[must_use]
pub fn label(operator: Operator) -> String {
    match operator {
        Operator::Bgk { tau } => format!("BGK tau={tau}"),
        Operator::Trt { tau, magic } => {
            let lambda = if magic == MAGIC_EXACT_WALL {
                "3/16".to_owned()
            } else if magic == 0.25 {
                "1/4".to_owned()
            } else if (magic - 1.0 / 12.0).abs() < 1e-15 {
                "1/12".to_owned()
            } else {
                format!("{magic}")
            };
            format!("TRT tau={tau} Lambda={lambda}")
        }
        other => format!("{} tau={}", other.name(), other.tau()),
    }
}

fn failed(case: &str, quantity: &str, reference: f64, unit: &str, e: &LbmError) -> Case {
    Case::failed(SUITE, case, quantity, reference, unit, &e.to_string())
}

/// Runs `work` on a one-thread rayon pool (on the caller's pool if none can be built). The
/// channel lattices here are a few hundred cells, less work per step than the fork-join of the
/// row-parallel kernel costs (about 20 us a step on two cores); the results do not depend on
/// the thread count.
fn on_one_thread<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
        Ok(pool) => pool.install(work),
        Err(_) => work(),
    }
}

// ---------------------------------------------------------------------------------------------
// Steady Poiseuille flow with the bounce-back slip.

/// Cells across the Poiseuille channel.
pub const POISEUILLE_HEIGHT: usize = 20;

/// Guo body-force density driving the Poiseuille flow (lattice units).
pub const POISEUILLE_FORCE: f64 = 1e-6;

/// Tolerance on the Poiseuille errors, relative to the centreline velocity `g H^2 / (8 nu)`.
pub const POISEUILLE_TOLERANCE: f64 = 1e-9;

/// The same on the GPU path (f32 populations, f ~ 0.1 resolved to ~1e-8): the force is raised
/// to give `u_c = 0.02` ([`POISEUILLE_CENTRE_VELOCITY_F32`]), and the tolerance is the f32
/// round-off of the steady state (measured 0.8e-4 to 5e-4 on lavapipe and in the CPU's own
/// f32 path).
pub const POISEUILLE_TOLERANCE_F32: f64 = 2e-3;

/// Centreline velocity of the f32 Poiseuille runs.
pub const POISEUILLE_CENTRE_VELOCITY_F32: f64 = 0.02;

/// The Poiseuille operators: BGK at four tau (Lambda = (tau - 1/2)^2 = 0.01 .. 1), TRT at the
/// exact-wall Lambda = 3/16 and at Lambda = 1/4 and 1/12.
pub const POISEUILLE_OPERATORS: [Operator; 8] = [
    Operator::Bgk { tau: 0.6 },
    Operator::Bgk { tau: 0.8 },
    Operator::Bgk { tau: 1.0 },
    Operator::Bgk { tau: 1.5 },
    Operator::Trt {
        tau: 0.7,
        magic: MAGIC_EXACT_WALL,
    },
    Operator::Trt {
        tau: 1.2,
        magic: MAGIC_EXACT_WALL,
    },
    Operator::Trt {
        tau: 0.8,
        magic: 0.25,
    },
    Operator::Trt {
        tau: 1.5,
        magic: 1.0 / 12.0,
    },
];

/// Wall slip of half-way bounce-back in force-driven Poiseuille flow (lattice units): the
/// steady lattice solution is the exact parabola plus the uniform velocity
/// `u_s = g (16 Lambda - 3) / (24 nu)`, with the TRT magic parameter
/// `Lambda = (tau+ - 1/2)(tau- - 1/2)` (Ginzburg & d'Humières, "Multireflection boundary
/// conditions for lattice Boltzmann models", Phys. Rev. E 68, 066614, 2003; Ginzburg,
/// Verhaeghe & d'Humières, Commun. Comput. Phys. 3, 427-478, 2008). BGK has
/// `Lambda = (tau - 1/2)^2`, which gives `u_s = g (16 tau^2 - 16 tau + 1) / (24 nu)`
/// (He, Zou, Luo & Dembo, J. Stat. Phys. 87, 115-136, 1997). Equivalently the parabola has the
/// effective width `H_eff^2 = H^2 + (16 Lambda - 3) / 3`, and `u_s / u_c = (16 Lambda - 3) /
/// (3 H^2)` with the centreline velocity `u_c = g H^2 / (8 nu)`: at fixed Lambda the slip is
/// second order in the resolution, and it vanishes at Lambda = 3/16. The suite checks this
/// form at eight (tau, Lambda) pairs, Lambda from 0.01 to 1.
#[must_use]
pub fn bounce_back_slip(force: f64, operator: Operator) -> f64 {
    force * (16.0 * operator.magic() - 3.0) / (24.0 * operator.viscosity())
}

/// Steady force-driven flow in the [`POISEUILLE_HEIGHT`]-cell channel: returns
/// `(max |u - u_ref| / u_c, measured slip / u_c, max |rho - 1|)` where
/// `u_ref(y) = g/(2 nu) (y + 1/2)(H - 1/2 - y) + u_s` (`u_s` = [`bounce_back_slip`] when
/// `with_slip`, else 0), the error covers both velocity components at every cell, and the
/// measured slip is the row average of `u_x(y) - g/(2 nu) (y + 1/2)(H - 1/2 - y)`.
///
/// # Errors
/// The solver's refusal of the operator.
pub fn poiseuille_errors(
    backend: &Backend,
    operator: Operator,
    with_slip: bool,
) -> Result<(f64, f64, f64), LbmError> {
    let (nx, ny) = (4, POISEUILLE_HEIGHT);
    let nu = operator.viscosity();
    let g = poiseuille_force(backend, operator);
    // Start at rest; the slowest transient decays as exp(-nu pi^2 t / H^2): run 35 of its
    // e-folding times (exp(-35) ~ 6e-16).
    let steps = (35.0 * (ny * ny) as f64 / (PI * PI * nu)).ceil() as u64;
    let mut lbm = backend
        .exact
        .lattice(nx, ny, operator, Boundaries::ChannelWalls, [g, 0.0])?;
    lbm.run(steps)?;
    let fields = lbm.macroscopic()?;
    let h = ny as f64;
    let u_c = g * h * h / (8.0 * nu);
    let slip = if with_slip {
        bounce_back_slip(g, operator)
    } else {
        0.0
    };
    let (mut worst, mut slip_sum, mut drho) = (0.0_f64, 0.0, 0.0_f64);
    for y in 0..ny {
        let yc = y as f64 + 0.5;
        let parabola = g / (2.0 * nu) * yc * (h - yc);
        for x in 0..nx {
            let c = y * nx + x;
            worst = worst.max((fields.ux[c] - parabola - slip).abs() / u_c);
            worst = worst.max(fields.uy[c].abs() / u_c);
            drho = drho.max((fields.rho[c] - 1.0).abs());
            slip_sum += fields.ux[c] - parabola;
        }
    }
    Ok((worst, slip_sum / ((nx * ny) as f64 * u_c), drho))
}

/// The driving force of the Poiseuille runs: [`POISEUILLE_FORCE`] in f64, the force of
/// `u_c =` [`POISEUILLE_CENTRE_VELOCITY_F32`] in f32.
#[must_use]
pub fn poiseuille_force(backend: &Backend, operator: Operator) -> f64 {
    if backend.f32_only {
        let h = POISEUILLE_HEIGHT as f64;
        POISEUILLE_CENTRE_VELOCITY_F32 * 8.0 * operator.viscosity() / (h * h)
    } else {
        POISEUILLE_FORCE
    }
}

/// The `poiseuille` quantities of one operator: the largest velocity error against the
/// parabola (with the bounce-back slip when `with_slip`; without it the comparison fails
/// wherever Lambda is far from 3/16, which is what the deliberately broken test uses), and the
/// measured slip against [`bounce_back_slip`], both relative to the centreline velocity.
#[must_use]
pub fn poiseuille_cases(backend: &Backend, operator: Operator, with_slip: bool) -> Vec<Case> {
    const CASE: &str = "poiseuille";
    let g = poiseuille_force(backend, operator);
    let tolerance = if backend.f32_only {
        POISEUILLE_TOLERANCE_F32
    } else {
        POISEUILLE_TOLERANCE
    };
    let source = format!(
        "{} path: steady channel flow, {POISEUILLE_HEIGHT} cells, half-way bounce-back walls, Guo force g = {g:e}: \
         exact parabola u = g/(2 nu) (y + 1/2)(H - 1/2 - y) {} (Ginzburg & d'Humieres, PRE 68, 066614, 2003; \
         BGK: He, Zou, Luo & Dembo, J. Stat. Phys. 87, 1997); errors relative to u_c = g H^2/(8 nu)",
        if with_slip {
            "plus the slip u_s = g (16 Lambda - 3)/(24 nu)"
        } else {
            "without the slip term (deliberately incomplete reference)"
        },
        backend.name()
    );
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: &source,
    };
    let name = label(operator);
    let h = POISEUILLE_HEIGHT as f64;
    let slip_ref = if with_slip {
        (16.0 * operator.magic() - 3.0) / (3.0 * h * h)
    } else {
        0.0
    };
    let error_quantity = format!("max |u - u_ref| / u_c, {name}");
    match on_one_thread(|| poiseuille_errors(backend, operator, with_slip)) {
        Ok((worst, slip, _)) => vec![
            b.at_most(&error_quantity, tolerance, worst, "-"),
            b.absolute(
                &format!("slip u_s / u_c, {name}"),
                slip_ref,
                slip,
                tolerance,
                "-",
            ),
        ],
        Err(e) => vec![failed(CASE, &error_quantity, tolerance, "-", &e)],
    }
}

// ---------------------------------------------------------------------------------------------
// Taylor-Green vortex.

/// Resolutions of the refinement studies: 32/64/128 cells (quick and full), 256 added in the
/// full suite. (16 cells is too coarse for the asymptotic range: TRT's Taylor-Green order
/// 16 -> 32 is 1.90, its Womersley order 2.19.)
#[must_use]
pub const fn resolutions(options: SuiteOptions) -> &'static [usize] {
    if options.quick {
        &[32, 64, 128]
    } else {
        &[32, 64, 128, 256]
    }
}

fn list(ns: &[usize]) -> String {
    ns.iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join("/")
}

/// Taylor-Green amplitude at 32 cells (`u0 = a 32 / N`): 0.01 in f64; 0.02 on the GPU's f32,
/// whose velocities are resolved to ~1e-8 absolute (its error at N = 128 and a = 0.01 is
/// 7e-8, so f32 round-off moved the 64 -> 128 order by 0.17 for BGK; at 0.02 the f64 orders are
/// 1.99/2.06 (BGK) and 1.97/2.05 (TRT), the GPU's 1.99/1.97 and 1.97/2.07).
#[must_use]
pub fn tg_amplitude(backend: &Backend) -> f64 {
    if backend.f32_only { 0.02 } else { 0.01 }
}

fn taylor_green(options: SuiteOptions, backend: &Backend) -> Vec<Case> {
    const CASE: &str = "taylor-green";
    let ns = resolutions(options);
    let finest = ns[ns.len() - 1];
    // a second-order scheme with an O(1) error constant: e <~ (k dx)^2 at the finest grid
    let bound = (2.0 * PI / finest as f64).powi(2);
    let source = format!(
        "{} path: Taylor & Green, Proc. R. Soc. Lond. A 158, 1937: decaying vortex, relative L2 velocity error at 2 nu k^2 t = 1, \
         diffusive scaling (tau fixed, u0 = {} x 32/N) over N = {}; observed order log2(e_N / e_2N), expected 2; \
         error bound (2 pi / N)^2 at the finest N",
        backend.name(),
        tg_amplitude(backend),
        list(ns)
    );
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: &source,
    };
    let mut out = Vec::new();
    for operator in [
        Operator::Bgk { tau: 0.8 },
        Operator::Trt {
            tau: 0.8,
            magic: 0.25,
        },
    ] {
        let name = label(operator);
        let errors: Result<Vec<f64>, LbmError> = ns
            .iter()
            .map(|&n| taylor_green_error_scaled(&backend.exact, n, operator, tg_amplitude(backend)))
            .collect();
        match errors {
            Ok(e) => {
                out.extend(order_cases(&b, ns, &e, &name));
                out.push(b.at_most(
                    &format!("L2 error N={finest}, {name}"),
                    bound,
                    e[e.len() - 1],
                    "-",
                ));
            }
            Err(err) => out.push(failed(CASE, &format!("order, {name}"), 2.0, "-", &err)),
        }
    }
    out
}

/// Tolerance on an observed order of convergence: [1.9, 2.1] for second order.
pub const ORDER_TOLERANCE: f64 = 0.1;

/// `observed order N_i -> N_{i+1}` = `ln(e_i / e_{i+1}) / ln(N_{i+1} / N_i)` (`log2` of the
/// error ratio for the doubling sequences) against 2 +- [`ORDER_TOLERANCE`].
fn order_cases(b: &CaseBuilder<'_>, ns: &[usize], errors: &[f64], name: &str) -> Vec<Case> {
    errors
        .windows(2)
        .zip(ns.windows(2))
        .map(|(e, n)| {
            b.absolute(
                &format!("order N={}->{}, {name}", n[0], n[1]),
                2.0,
                (e[0] / e[1]).ln() / (n[1] as f64 / n[0] as f64).ln(),
                ORDER_TOLERANCE,
                "-",
            )
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Womersley flow.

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
/// O(dx^2) under diffusive scaling (see [`bounce_back_slip`]), so it keeps the order, with a
/// larger constant; its max-norm order approaches 2 from below (1.88, 1.93, 1.97, 1.98 from
/// 16 -> 32 to 128 -> 256 cells). It gets no phase bound: its own error (6.7e-5 at 128 cells,
/// the slip's share included) is above `omega / 4`.
fn womersley(options: SuiteOptions, backend: &Backend) -> Vec<Case> {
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

// ---------------------------------------------------------------------------------------------
// Mass conservation.

/// Bound on the relative mass change in f64.
pub const MASS_TOLERANCE: f64 = 1e-12;

/// The same in f32 (the GPU path): at most one f32 rounding of the total, 2^-24, per step, over
/// the 1000 steps of the case.
pub const MASS_TOLERANCE_F32: f64 = 1000.0 * 5.96e-8;

/// Largest relative change of the total mass, sampled every 50 steps over `steps` steps, on a
/// 67 x 45 channel started from a wavy non-uniform state (density 1 +- 0.01, velocities up to
/// 0.05) under the force `force(n)` of step `n`.
///
/// # Errors
/// The solver's refusal of the operator or of the force.
pub fn mass_drift(
    backend: &Backend,
    operator: Operator,
    boundaries: Boundaries,
    steps: u64,
    force: impl Fn(u64) -> [f64; 2],
) -> Result<f64, LbmError> {
    let (nx, ny) = (67, 45);
    let mut lbm = backend
        .exact
        .lattice(nx, ny, operator, boundaries, force(0))?;
    let (lx, ly) = (nx as f64, ny as f64);
    lbm.init_populations(&|x, y| {
        let (x, y) = (x as f64, y as f64);
        equilibrium(
            1.0 + 0.01 * (2.0 * PI * (x / lx + 2.0 * y / ly)).sin(),
            0.05 * (2.0 * PI * 3.0 * y / ly).sin(),
            0.03 * (2.0 * PI * 2.0 * x / lx).cos(),
        )
    })?;
    let m0 = lbm.total_mass()?;
    let mut worst = 0.0_f64;
    for n in 0..steps {
        lbm.set_force(force(n))?;
        lbm.step()?;
        if (n + 1) % 50 == 0 || n + 1 == steps {
            worst = worst.max((lbm.total_mass()? - m0).abs() / m0);
        }
    }
    Ok(if lbm.is_finite()? { worst } else { f64::NAN })
}

fn mass_conservation(backend: &Backend) -> Vec<Case> {
    const CASE: &str = "mass-conservation";
    let steps = 1000;
    let (precision, tolerance) = if backend.f32_only {
        ("f32", MASS_TOLERANCE_F32)
    } else {
        ("f64", MASS_TOLERANCE)
    };
    let source = format!(
        "{} path: exact mass conservation of the stream-collide update (collision and Guo source conserve mass locally, \
         half-way bounce-back returns every population): relative change of sum f_i in {precision} over {steps} steps \
         on 67 x 45 cells from a wavy start, bound {tolerance:e} (round-off)",
        backend.name()
    );
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: &source,
    };
    let omega = 2.0 * PI / 200.0;
    type ForceOfStep = Box<dyn Fn(u64) -> [f64; 2]>;
    let runs: [(Operator, Boundaries, &str, ForceOfStep); 3] = [
        (
            Operator::Bgk { tau: 0.9 },
            Boundaries::ChannelWalls,
            "walls, F const",
            Box::new(|_| [1e-5, 0.0]),
        ),
        (
            Operator::Trt {
                tau: 0.55,
                magic: 0.25,
            },
            Boundaries::ChannelWalls,
            "walls, F cos(wt)",
            Box::new(move |n| [1e-5 * (omega * n as f64).cos(), 0.0]),
        ),
        (
            Operator::Trt {
                tau: 0.7,
                magic: MAGIC_EXACT_WALL,
            },
            Boundaries::Periodic,
            "periodic, F oblique",
            Box::new(|_| [1e-5, -2e-5]),
        ),
    ];
    runs.into_iter()
        .map(|(operator, boundaries, what, force)| {
            let quantity = format!("max |dM|/M0, {}, {what}", label(operator));
            match mass_drift(backend, operator, boundaries, steps, force) {
                Ok(d) => b.at_most(&quantity, tolerance, d, "-"),
                Err(e) => failed(CASE, &quantity, tolerance, "-", &e),
            }
        })
        .collect()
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

    #[test]
    fn bgk_slip_is_the_lambda_form() {
        for tau in [0.6_f64, 0.8, 1.5] {
            let op = Operator::Bgk { tau };
            let nu = (tau - 0.5) / 3.0;
            let he = (16.0 * tau * tau - 16.0 * tau + 1.0) / (24.0 * nu);
            assert!((bounce_back_slip(1.0, op) - he).abs() < 1e-12 * he.abs());
        }
        let exact = Operator::Trt {
            tau: 0.9,
            magic: MAGIC_EXACT_WALL,
        };
        assert!(bounce_back_slip(1.0, exact).abs() < 1e-15);
    }
}
