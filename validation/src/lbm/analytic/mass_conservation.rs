//! Exact mass conservation of the stream-collide update under constant, oscillating and
//! oblique forces, with walls and periodic.

use std::f64::consts::PI;

use flowtank_fsi::lbm::collision::MAGIC_EXACT_WALL;
use flowtank_fsi::lbm::lattice::equilibrium;
use flowtank_fsi::lbm::{Boundaries, LbmError, Operator};

use super::{Backend, SUITE, failed, label};
use crate::{Case, CaseBuilder};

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

/// The `mass-conservation` quantities: walls under a constant and an oscillating force,
/// periodic under an oblique one.
pub(super) fn cases(backend: &Backend) -> Vec<Case> {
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
