//! A rigid circular cylinder oscillating laterally in fluid at rest, against the Stokes-Wang
//! in-line force (docs/validation/morison.md).
//!
//! The cylinder (diameter `D`) is a ring of immersed-boundary markers, moved with the
//! prescribed velocity `U(t) = U_m cos(omega t)` (after a smooth start) through a periodic box
//! of fluid at rest, and stepped with [`step_with_body`] (conjugate-residual direct forcing,
//! Peskin's 4-point kernel); the markers are rebuilt at the body's new position every step.
//!
//! Reference: for `KC = U_m T / D << 1` and `beta = D^2 / (nu T) >> 1` the in-line force per
//! unit length on the cylinder moving in still fluid is the Morison form
//!
//! ```text
//! F = -C_a rho (pi D^2 / 4) dU/dt - (1/2) rho C_d D |U| U,
//! C_a = 1 + 4 (pi beta)^(-1/2) + (pi beta)^(-3/2),
//! C_d = (3 pi^3 / (2 KC)) [(pi beta)^(-1/2) + (pi beta)^(-1) - (1/4) (pi beta)^(-3/2)]
//! ```
//!
//! (Wang, J. Fluid Mech. 32, 55-68, 1968, as Sarpkaya, J. Fluid Mech. 165, 61-71, 1986,
//! writes them, with `C_a = C_m - 1`: a body moving through still fluid feels no Froude-Krylov
//! force), the large-`beta` expansion of Stokes' (1851) exact linear solution
//! ([`stokes_exact`]; derivation in docs/validation/morison.md §2).
//!
//! Measurement (docs/validation/morison.md §3):
//!
//! - the hydrodynamic force is the immersed-boundary force plus the inertia of the fluid the
//!   ring encloses, which moves rigidly with it, `F_hydro = F_IB + rho V_inside dU/dt`
//!   (Uhlmann 2005; Feng & Michaelides 2004): without it the fit gives `1 + C_a`;
//! - added mass and drag act on the body's velocity relative to the periodic box's mean flow
//!   (the reaction of the body's force accelerates the whole fluid), `W = U - u_box`;
//! - the coefficients follow from the least-squares fit of `F_hydro` and `W` to
//!   `c_0 + c_1 cos(omega t) + s_1 sin(omega t)` over whole periods after the start (the
//!   Fourier projection of Keulegan & Carpenter 1958), as `coefficients` does.
//!
//! The added mass converges to Wang's at first order in dx from above (the diffuse interface
//! enlarges the cylinder by about 0.4 cells), the drag settles 2.7 % above it (the O(KC^2)
//! nonlinearity and the box's periodic images): the resolution study is
//! docs/validation/morison.md §4.

use super::SUITE;
use crate::convergence::three_grids;
use crate::lbm::Backend;
use crate::{Case, CaseBuilder, SuiteOptions};
use flowtank_fsi::coupling::{CouplingError, ImmersedBody, step_with_body};
use flowtank_fsi::ibm::{DeltaKernel, ForcingScheme, Markers};
use flowtank_fsi::lbm::{Boundaries, LatticeSolver, LbmError, Operator, Placement};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Wang's (1968) added-mass coefficient of a cylinder moving in still fluid at Stokes number
/// `beta = D^2 / (nu T)`.
#[must_use]
pub fn wang_added_mass(beta: f64) -> f64 {
    let e = 1.0 / (PI * beta).sqrt();
    1.0 + 4.0 * e + e * e * e
}

/// Wang's (1968) drag coefficient (the Fourier-averaged Morison one) at Keulegan-Carpenter
/// number `kc` and Stokes number `beta`.
#[must_use]
pub fn wang_drag(kc: f64, beta: f64) -> f64 {
    let e = 1.0 / (PI * beta).sqrt();
    1.5 * PI.powi(3) / kc * (e + e * e - 0.25 * e * e * e)
}

/// Stokes' (1851) exact linear solution, `(C_a, KC C_d)`: `k = 1 + 4 K_1 / (lambda K_0)` at
/// `lambda = sqrt(pi beta / 2) e^(i pi / 4)`, `C_a = Re k`, `KC C_d = -3 pi^3 Im(k) / 8`. The
/// modified Bessel functions come from `K_n(z) = int_0^inf exp(-z cosh t) cosh(n t) dt`
/// (`Re z > 0`) by the trapezoidal rule, spectrally accurate for this doubly exponentially
/// decaying analytic integrand.
#[must_use]
pub fn stokes_exact(beta: f64) -> (f64, f64) {
    let lambda = Complex64::from_polar((0.5 * PI * beta).sqrt(), 0.25 * PI);
    let (h, end) = (1e-3, 12.0);
    let (mut k0, mut k1) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
    let n = (end / h) as usize;
    for j in 0..=n {
        let t = j as f64 * h;
        let w = if j == 0 || j == n { 0.5 * h } else { h };
        let e = (-lambda * t.cosh()).exp();
        k0 += e * w;
        k1 += e * (w * t.cosh());
    }
    let k = 1.0 + 4.0 * k1 / (lambda * k0);
    (k.re, -3.0 * PI.powi(3) * k.im / 8.0)
}

/// A lattice set-up of the oscillating cylinder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// Cells across the cylinder's diameter `D`.
    pub cells_per_diameter: f64,
    /// Side of the periodic box in diameters.
    pub box_diameters: f64,
    /// Keulegan-Carpenter number `U_m T / D`.
    pub keulegan_carpenter: f64,
    /// Stokes number `beta = D^2 / (nu T)`.
    pub stokes_number: f64,
    /// Velocity amplitude in lattice units (approximately: the period is rounded to whole
    /// steps and `U_m = KC D / T` recomputed from it).
    pub max_velocity: f64,
    /// Periods of the smooth start (the amplitude rises as `sin^2`).
    pub ramp_periods: usize,
    /// Periods after the start before the fit.
    pub settle_periods: usize,
    /// Periods of the fit.
    pub fit_periods: usize,
    /// Forcing iterations per step.
    pub iterations: usize,
    /// TRT magic parameter.
    pub magic: f64,
    /// The ring drawn this many cells inside the cylinder's surface (Breugem 2012's
    /// retraction of the markers, [`flowtank_fsi::coupling::rod::Section`]); 0: on it.
    pub retraction_cells: f64,
}

impl Setup {
    /// Steps per period, `round(KC D / U_m)`.
    #[must_use]
    pub fn period_steps(&self) -> usize {
        (self.keulegan_carpenter * self.cells_per_diameter / self.max_velocity).round() as usize
    }

    /// Velocity amplitude `KC D / T` (lattice units).
    #[must_use]
    pub fn velocity_amplitude(&self) -> f64 {
        self.keulegan_carpenter * self.cells_per_diameter / self.period_steps() as f64
    }

    /// Angular frequency (per step).
    #[must_use]
    pub fn omega(&self) -> f64 {
        2.0 * PI / self.period_steps() as f64
    }

    /// Kinematic viscosity `D^2 / (beta T)` (lattice units).
    #[must_use]
    pub fn viscosity(&self) -> f64 {
        self.cells_per_diameter.powi(2) / (self.stokes_number * self.period_steps() as f64)
    }

    /// The collision operator (TRT).
    #[must_use]
    pub fn operator(&self) -> Operator {
        Operator::Trt {
            tau: 3.0 * self.viscosity() + 0.5,
            magic: self.magic,
        }
    }

    /// Box side in cells.
    #[must_use]
    pub fn box_cells(&self) -> usize {
        (self.box_diameters * self.cells_per_diameter).round() as usize
    }

    /// The body's displacement, velocity and acceleration at step `t` (lattice units): the
    /// displacement `X_m r(t) sin(omega t)`, `X_m = U_m / omega`, with the start
    /// `r = s - sin(2 pi s) / (2 pi)`, `s = t / t_r`, over `t_r` = [`Self::ramp_periods`]
    /// periods (then 1; `r`, `r'` and `r''` are continuous), so that `U = U_m cos(omega t)`
    /// afterwards and the start sends no pulse of sound through the box.
    #[must_use]
    pub fn motion(&self, t: f64) -> [f64; 3] {
        let w = self.omega();
        let xm = self.velocity_amplitude() / w;
        let tr = (self.ramp_periods * self.period_steps()) as f64;
        let (r, dr, ddr) = if t < tr {
            let (s, tau) = (t / tr, 2.0 * PI);
            (
                s - (tau * s).sin() / tau,
                (1.0 - (tau * s).cos()) / tr,
                tau * (tau * s).sin() / (tr * tr),
            )
        } else {
            (1.0, 0.0, 0.0)
        };
        let (s, c) = (w * t).sin_cos();
        [
            xm * r * s,
            xm * (dr * s + r * w * c),
            xm * (ddr * s + 2.0 * dr * w * c - r * w * w * s),
        ]
    }

    /// The marker ring centred at `center`: the closed polygon of `n` equal edges whose
    /// midpoints lie on the circle, so that the `n` markers (one at each edge's arc-length
    /// centre) sit exactly on it, about a cell apart.
    fn markers(&self, center: [f64; 2], n: usize) -> Result<Markers, CouplingError> {
        let r = self.ring_radius() / (PI / n as f64).cos();
        let ring: Vec<[f64; 2]> = (0..=n)
            .map(|k| {
                let a = 2.0 * PI * (k as f64 - 0.5) / n as f64;
                [center[0] + r * a.cos(), center[1] + r * a.sin()]
            })
            .collect();
        Ok(Markers::from_polyline_count(&ring, n)?)
    }

    /// The marker ring's radius [cells]: the cylinder's less the retraction.
    #[must_use]
    pub fn ring_radius(&self) -> f64 {
        0.5 * self.cells_per_diameter - self.retraction_cells
    }

    /// Number of markers, about one cell apart.
    #[must_use]
    pub fn marker_count(&self) -> usize {
        (2.0 * PI * self.ring_radius()).round() as usize
    }
}

/// What a run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// Added-mass coefficient from the fit.
    pub added_mass: f64,
    /// Drag coefficient from the fit.
    pub drag: f64,
    /// `(C_a, C_d)` against the body's own velocity instead (without the box's mean flow).
    pub against_body_velocity: (f64, f64),
    /// The same coefficients per fitted period (`(C_a, C_d)`), to judge the transient.
    pub per_period: Vec<(f64, f64)>,
    /// Largest no-slip error at the markers over the fit, relative to `U_m`.
    pub no_slip_error: f64,
    /// Largest transverse force over the fit, relative to the in-line amplitude `s_1`.
    pub transverse: f64,
    /// Mean in-line force over the fit, relative to `s_1`.
    pub mean_force: f64,
    /// Steps taken.
    pub steps: usize,
}

/// `(c_0, c_1, s_1)` of the least-squares fit of `x[k]` (steps `start..start + x.len()`, whole
/// periods) to `c_0 + c_1 cos(omega t) + s_1 sin(omega t)`: on whole periods the Fourier
/// projection.
fn harmonic(omega: f64, start: usize, x: &[f64]) -> (f64, f64, f64) {
    let n = x.len() as f64;
    let (mut c0, mut c1, mut s1) = (0.0, 0.0, 0.0);
    for (k, f) in x.iter().enumerate() {
        let (s, c) = (omega * (start + k) as f64).sin_cos();
        c0 += f / n;
        c1 += 2.0 * f * c / n;
        s1 += 2.0 * f * s / n;
    }
    (c0, c1, s1)
}

/// `(C_a, C_d)` from the hydrodynamic force `force` and the body's velocity relative to the
/// box's mean flow `relative` over the same whole periods: with the complex fundamentals
/// `F = c_1 - i s_1` (of `F = Re(F e^(i omega t))`) and `W` of the relative velocity, the
/// Morison form's fundamental is `F = -[i omega rho A C_a + (8 / (3 pi)) (1/2) rho D C_d U_m] W`
/// (`A = pi D^2 / 4`; the drag term linear in `W`, as Stokes' viscous force is, so that `C_d`
/// is the one at the nominal `KC`): `C_a = -Im(F / W) / (rho A omega)`,
/// `C_d = -3 pi Re(F / W) / (4 rho D U_m)`. With `W = U_m cos(omega t)` these are the
/// Keulegan-Carpenter projections `s_1 / (rho A U_m omega)` and `-3 pi c_1 / (4 rho D U_m^2)`.
fn coefficients(setup: &Setup, start: usize, force: &[f64], relative: &[f64]) -> (f64, f64) {
    let w = setup.omega();
    let (_, fc, fs) = harmonic(w, start, force);
    let (_, wc, ws) = harmonic(w, start, relative);
    let z = Complex64::new(fc, -fs) / Complex64::new(wc, -ws);
    let (d, u) = (setup.cells_per_diameter, setup.velocity_amplitude());
    let area = 0.25 * PI * d * d;
    (-z.im / (area * w), -3.0 * PI * z.re / (4.0 * d * u))
}

/// Runs the oscillating cylinder on `placement`.
///
/// # Errors
/// The lattice's and the immersed boundary's set-up checks; a diverged run.
pub fn run(setup: &Setup, placement: &Placement) -> Result<Measured, CouplingError> {
    let l = setup.box_cells();
    let mut lattice: Box<dyn LatticeSolver> =
        placement.lattice(l, l, setup.operator(), Boundaries::Periodic, [0.0; 2])?;
    let period = setup.period_steps();
    let start = (setup.ramp_periods + setup.settle_periods) * period;
    let steps = start + setup.fit_periods * period;
    let n = setup.marker_count();
    let centre = [0.5 * l as f64, 0.5 * l as f64];
    let inside = 0.25 * PI * setup.cells_per_diameter.powi(2);
    let cells = (l * l) as f64;
    let (mut fx, mut fy, mut rel) = (Vec::new(), Vec::new(), Vec::new());
    let mut no_slip: f64 = 0.0;
    // the fluid's momentum (x) before this step: the sum of the forces on it so far
    let mut momentum = 0.0;
    for step in 0..steps {
        let [x, u, a] = setup.motion(step as f64);
        let body = ImmersedBody {
            markers: setup.markers([centre[0] + x, centre[1]], n)?,
            kernel: DeltaKernel::FourPoint,
            iterations: setup.iterations,
            scheme: ForcingScheme::ConjugateResidual,
        };
        let s = step_with_body(lattice.as_mut(), &body, &vec![[u, 0.0]; n])?;
        let on_fluid = -s.force_on_body[0];
        if step >= start {
            // the hydrodynamic force: the IB force also accelerates the fluid enclosed by the
            // ring, which moves rigidly with the body, F_hydro = F_IB + rho V_inside dU/dt
            // (Uhlmann 2005; Feng & Michaelides 2004; rho = 1)
            fx.push(s.force_on_body[0] + inside * a);
            fy.push(s.force_on_body[1]);
            // the box's mean velocity at this step (Guo's half force; unit mean density)
            rel.push(u - (momentum + 0.5 * on_fluid) / cells);
            no_slip = no_slip.max(s.no_slip_error);
        }
        momentum += on_fluid;
        if step % period == 0 && !lattice.is_finite()? {
            return Err(LbmError::InvalidParameter {
                name: "oscillating-cylinder run",
                value: step as f64,
                expected: "a finite solution (the run diverged at this step)",
            }
            .into());
        }
    }
    let (added_mass, drag) = coefficients(setup, start, &fx, &rel);
    let per_period = (0..setup.fit_periods)
        .map(|p| {
            let r = p * period..(p + 1) * period;
            coefficients(setup, start + p * period, &fx[r.clone()], &rel[r])
        })
        .collect();
    let body_velocity: Vec<f64> = (start..steps).map(|t| setup.motion(t as f64)[1]).collect();
    let against_body_velocity = coefficients(setup, start, &fx, &body_velocity);
    let u = setup.velocity_amplitude();
    let (c0, _, _) = harmonic(setup.omega(), start, &fx);
    let amplitude = added_mass * 0.25 * PI * setup.cells_per_diameter.powi(2) * u * setup.omega();
    Ok(Measured {
        added_mass,
        drag,
        against_body_velocity,
        per_period,
        no_slip_error: no_slip / u,
        transverse: fy.iter().fold(0.0_f64, |m, f| m.max(f.abs())) / amplitude,
        mean_force: c0 / amplitude,
        steps,
    })
}

/// The quick set-up (CI): 30 cells per diameter, KC = 0.5, beta = 20, `U_m` = 0.005
/// (T = 3000 steps, tau = 0.545), a box of 10 D (300 x 300 cells), one period of start, one to
/// settle, two fitted (12 000 steps).
#[must_use]
pub const fn quick() -> Setup {
    Setup {
        cells_per_diameter: 30.0,
        box_diameters: 10.0,
        keulegan_carpenter: 0.5,
        stokes_number: 20.0,
        max_velocity: 0.005,
        ramp_periods: 1,
        settle_periods: 1,
        fit_periods: 2,
        iterations: 3,
        magic: 0.25,
        retraction_cells: 0.0,
    }
}

/// The quick set-up at `cells` per diameter, `U_m` scaled as 1 / D (the same tau and Mach
/// number per cell; 40 cells: `U_m` = 0.00375, T = 5333 steps, the box 400 x 400 cells).
#[must_use]
pub fn at_resolution(cells: f64) -> Setup {
    Setup {
        cells_per_diameter: cells,
        max_velocity: quick().max_velocity * quick().cells_per_diameter / cells,
        ..quick()
    }
}

/// The finer set-up of the full suite: 40 cells per diameter.
#[must_use]
pub fn fine() -> Setup {
    at_resolution(40.0)
}

/// A case: its name, three grids (cells per diameter, finest first), the ring's retraction
/// [cells], and whether the quick suite runs it.
struct GridCase {
    name: &'static str,
    grids: [f64; 3],
    retraction_cells: f64,
    quick: bool,
}

/// The cases: the ring on the surface on the quick suite's grids and on the full suite's, and
/// retracted by Breugem's 0.3 cells, the retraction's check on a flow it was not chosen on
/// (docs/validation/morison.md §7).
const GRID_CASES: [GridCase; 3] = [
    GridCase {
        name: "oscillating-cylinder",
        grids: [40.0, 30.0, 20.0],
        retraction_cells: 0.0,
        quick: true,
    },
    GridCase {
        name: "oscillating-cylinder-retracted",
        grids: [40.0, 30.0, 20.0],
        retraction_cells: flowtank_fsi::coupling::rod::DEFAULT_RETRACTION_CELLS,
        quick: true,
    },
    GridCase {
        name: "oscillating-cylinder-fine",
        grids: [60.0, 40.0, 30.0],
        retraction_cells: 0.0,
        quick: false,
    },
];

/// Wang's expansion against Stokes' exact solution at beta = 20: 3e-4 relative in `C_a`
/// (docs/validation/morison.md §2).
const WANG_ADDED_MASS_UNCERTAINTY: f64 = 3e-4;

/// The observed order of the added mass must lie in the method's range.
const ORDER_RANGE: [f64; 2] = crate::convergence::IB_LBM_ORDER_RANGE;

/// Tolerances `(C_d, no-slip bound / U_m)` on the finest grid of a case, each the measured
/// deviation (+2.5 % and 5.5e-4 at 40 cells, +2.7 % and 4.2e-4 at 60) plus a margin: the drag
/// is knowingly approximate (its +0.8 % O(KC^2) nonlinearity and +0.6 % periodic images are
/// outside Wang's linear, unbounded theory, §4), so it is not given a convergence band.
const FINE_GRID_TOLERANCES: (f64, f64) = (0.05, 1e-3);

const SOURCE: &str = "Wang, J. Fluid Mech. 32, 55-68 (1968), as Sarpkaya, J. Fluid Mech. 165, \
     61-71 (1986) writes it, with C_a = C_m - 1 for the body moving in still fluid: the large-beta \
     expansion of Stokes' (1851) exact linear solution; force fitted against the velocity \
     relative to the periodic box's mean flow, the enclosed fluid's inertia removed; C_a \
     Richardson-extrapolated from three grids, its tolerance the fine grid's GCI (Celik, Ghia, \
     Roache & Freitas, J. Fluids Eng. 130, 078001, 2008) plus Wang's 3e-4";

/// The oscillating-cylinder cases: the added mass extrapolated from three grids (20, 30, 40
/// cells per diameter; the full suite adds 30, 40, 60) against Wang's within the fine grid's
/// GCI, its observed order, and the drag and no-slip error on the finest grid.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    let backend = match Backend::for_cases(options, SUITE, &["oscillating-cylinder"]) {
        Ok(b) => b,
        Err(failed) => return failed,
    };
    let (ca, cd) = (
        wang_added_mass(quick().stokes_number),
        wang_drag(quick().keulegan_carpenter, quick().stokes_number),
    );
    let chosen: Vec<&GridCase> = GRID_CASES
        .iter()
        .filter(|c| c.quick || !options.quick)
        .collect();
    // every set-up once (30 and 40 cells on the surface serve two cases)
    let mut measured: Vec<((f64, f64), Result<Measured, String>)> = Vec::new();
    for case in &chosen {
        for cells in case.grids {
            let key = (cells, case.retraction_cells);
            if !measured.iter().any(|(k, _)| *k == key) {
                let setup = Setup {
                    retraction_cells: case.retraction_cells,
                    ..at_resolution(cells)
                };
                let m = run(&setup, &backend.single).map_err(|e| e.to_string());
                measured.push((key, m));
            }
        }
    }
    let at = |cells: f64, retraction: f64| {
        measured
            .iter()
            .find(|(k, _)| *k == (cells, retraction))
            .map(|(_, m)| m.clone())
            .unwrap_or_else(|| Err("not run".into()))
    };
    let (cd_tol, slip_bound) = FINE_GRID_TOLERANCES;
    let mut out = Vec::new();
    for case in &chosen {
        let (name, grids) = (case.name, case.grids);
        let b = CaseBuilder {
            suite: SUITE,
            case: name,
            source: SOURCE,
        };
        let runs: Result<Vec<Measured>, String> = grids
            .iter()
            .map(|c| at(*c, case.retraction_cells))
            .collect();
        let runs = match runs {
            Ok(r) => r,
            Err(e) => {
                out.push(Case::failed(
                    SUITE,
                    name,
                    "added_mass_coefficient",
                    ca,
                    "1",
                    &e,
                ));
                continue;
            }
        };
        let h = grids.map(|c| 1.0 / c);
        let f = [runs[0].added_mass, runs[1].added_mass, runs[2].added_mass];
        match three_grids(h, f) {
            Some(g) => {
                out.push(b.relative(
                    "added_mass_coefficient (extrapolated)",
                    ca,
                    g.extrapolated,
                    g.gci_fine + WANG_ADDED_MASS_UNCERTAINTY,
                    "1",
                ));
                out.push(b.absolute(
                    "added_mass_observed_order",
                    0.5 * (ORDER_RANGE[0] + ORDER_RANGE[1]),
                    g.observed_order,
                    0.5 * (ORDER_RANGE[1] - ORDER_RANGE[0]),
                    "1",
                ));
            }
            None => out.push(Case::failed(
                SUITE,
                name,
                "added_mass_coefficient (extrapolated)",
                ca,
                "1",
                &format!("the added mass does not converge over {grids:?} cells: {f:?}"),
            )),
        }
        out.push(b.relative("drag_coefficient", cd, runs[0].drag, cd_tol, "1"));
        out.push(b.at_most("no_slip_error", slip_bound, runs[0].no_slip_error, "U_m"));
        if case.retraction_cells > 0.0 {
            // the retraction's claim, on a flow it was not chosen on: drawn inside, the ring's
            // effective surface comes nearer the cylinder's, so the first-order error shrinks
            // on every grid (the trend, §7; the effective radius moves by 0.27 of the 0.3 cells)
            for (cells, retracted) in grids.iter().zip(&runs) {
                if let Ok(surface) = at(*cells, 0.0) {
                    out.push(b.at_most(
                        &format!("added_mass_error_retracted_vs_surface_at_{cells}_cells"),
                        (surface.added_mass - ca).abs(),
                        (retracted.added_mass - ca).abs(),
                        "1",
                    ));
                }
            }
        }
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on what they check
mod tests {
    use super::*;

    #[test]
    fn wang_is_the_expansion_of_stokes_exact_solution() {
        for beta in [20.0, 50.0, 200.0] {
            let (ca, kc_cd) = stokes_exact(beta);
            let e = 1.0 / (PI * beta).sqrt();
            // the next terms are O((pi beta)^-2)
            assert!(
                (ca - wang_added_mass(beta)).abs() < 2.0 * e.powi(4),
                "{beta}: {ca}"
            );
            assert!(
                (kc_cd - wang_drag(1.0, beta)).abs() < 10.0 * e.powi(4),
                "{beta}: {kc_cd} vs {}",
                wang_drag(1.0, beta)
            );
        }
    }

    #[test]
    fn the_motion_is_smooth_and_consistent() {
        let s = quick();
        let h = 1e-3;
        for t in [0.0, 100.0, 1999.0, 2000.0, 3500.0] {
            let [_, u, a] = s.motion(t);
            let [xm, um, _] = s.motion(t - h);
            let [xp, up, _] = s.motion(t + h);
            assert!(((xp - xm) / (2.0 * h) - u).abs() < 1e-6 * s.velocity_amplitude());
            assert!(((up - um) / (2.0 * h) - a).abs() < 1e-5 * s.velocity_amplitude() * s.omega());
        }
        assert_eq!(s.motion(0.0), [0.0; 3]);
    }

    #[test]
    fn the_markers_lie_on_the_circle() {
        let s = quick();
        let n = s.marker_count();
        let m = s.markers([50.0, 60.0], n).unwrap();
        assert_eq!(m.len(), n);
        for p in m.positions() {
            let r = (p[0] - 50.0).hypot(p[1] - 60.0);
            assert!((r - 0.5 * s.cells_per_diameter).abs() < 1e-9, "{r}");
        }
    }
}
