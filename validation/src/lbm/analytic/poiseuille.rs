//! Steady force-driven Poiseuille flow with the bounce-back slip: the lattice solution is the
//! exact parabola plus the slip of half-way bounce-back, a known function of the TRT magic
//! parameter ([`bounce_back_slip`]).

use std::f64::consts::PI;

use flowtank_fsi::lbm::collision::MAGIC_EXACT_WALL;
use flowtank_fsi::lbm::{Boundaries, LbmError, Operator};

use super::{Backend, SUITE, failed, label, on_one_thread};
use crate::{Case, CaseBuilder};

/// Cells across the Poiseuille channel.
pub const POISEUILLE_HEIGHT: usize = 20;

/// Guo body-force density driving the Poiseuille flow (lattice units).
pub const POISEUILLE_FORCE: f64 = 1e-6;

/// Tolerance on the Poiseuille errors, relative to the centreline velocity `g H^2 / (8 nu)`.
pub const POISEUILLE_TOLERANCE: f64 = 1e-9;

/// The same on the GPU path (f32 populations): half the smallest bounce-back slip among the
/// operators that have one ([`POISEUILLE_OPERATORS`]: 8.3e-4 u_c at BGK tau = 1 and TRT
/// Lambda = 1/4), so that a lattice without the slip term fails at every one of them. The force
/// is raised to give `u_c = 0.1` ([`POISEUILLE_CENTRE_VELOCITY_F32`]) so that the f32 round-off
/// of the steady state sits below it (it falls as 1/u_c; the steady parabola has no
/// compressibility error, `u . grad u = 0`).
pub const POISEUILLE_TOLERANCE_F32: f64 = 0.5 * SMALLEST_SLIP_OVER_CENTRE_VELOCITY;

/// The smallest nonzero `|u_s / u_c| = |16 Lambda - 3| / (3 H^2)` among
/// [`POISEUILLE_OPERATORS`] (Lambda = 1/4: 1 / 1200).
pub const SMALLEST_SLIP_OVER_CENTRE_VELOCITY: f64 =
    1.0 / (3.0 * (POISEUILLE_HEIGHT * POISEUILLE_HEIGHT) as f64);

/// Centreline velocity of the f32 Poiseuille runs (Mach 0.17).
pub const POISEUILLE_CENTRE_VELOCITY_F32: f64 = 0.1;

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

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn the_f32_bound_is_below_every_slip_it_must_detect() {
        let h = POISEUILLE_HEIGHT as f64;
        let slips: Vec<f64> = POISEUILLE_OPERATORS
            .iter()
            .map(|op| ((16.0 * op.magic() - 3.0) / (3.0 * h * h)).abs())
            .filter(|s| *s > 1e-12)
            .collect();
        let smallest = slips.iter().copied().fold(f64::INFINITY, f64::min);
        assert!((smallest - SMALLEST_SLIP_OVER_CENTRE_VELOCITY).abs() < 1e-15);
        assert!(slips.iter().all(|s| *s > POISEUILLE_TOLERANCE_F32));
    }
}
