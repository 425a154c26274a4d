//! Exact mass conservation of the D3Q19 stream-collide update with walls of every kind: the
//! collisions and the Guo source conserve mass cell by cell, and the pull map (destination
//! cell, direction) -> (source cell, plane) of periodic, no-slip and free-slip axes is a
//! bijection (fsi/src/lbm3d/boundaries.rs), so the total of the populations can only change by
//! round-off.

use std::f64::consts::PI;

use flowtank_fsi::lbm3d::lattice::equilibrium;
use flowtank_fsi::lbm3d::{AxisBoundary, Lbm3, Lbm3Error, Operator3, Wall, Walls3};

use super::taylor_green::mass_bound;
use super::{SUITE, label, path};
use crate::{Case, CaseBuilder, SuiteOptions};

/// The four kinds of axis: periodic, no-slip on both faces, free-slip on both, no-slip below
/// and free-slip above.
pub const AXIS_KINDS: [AxisBoundary; 4] = [
    AxisBoundary::Periodic,
    AxisBoundary::NO_SLIP,
    AxisBoundary::FREE_SLIP,
    AxisBoundary::Walls {
        low: Wall::NoSlip,
        high: Wall::FreeSlip,
    },
];

/// Every one of the 64 combinations of [`AXIS_KINDS`] on x, y and z.
#[must_use]
pub fn all_walls() -> Vec<Walls3> {
    let mut out = Vec::with_capacity(64);
    for x in AXIS_KINDS {
        for y in AXIS_KINDS {
            for z in AXIS_KINDS {
                out.push(Walls3 { x, y, z });
            }
        }
    }
    out
}

/// Steps of each run.
pub const MASS_STEPS: u64 = 300;

/// Largest relative change of the total mass, sampled every 50 steps over `steps` steps, on a
/// 9 x 7 x 6 box (uneven, so no two axes are alike) started from a wavy non-uniform state
/// (density 1 +- 0.01, velocities up to 0.05, non-zero at the walls) under an oblique force.
///
/// # Errors
/// The lattice's refusal of the operator.
pub fn mass_drift(operator: Operator3, walls: Walls3, steps: u64) -> Result<f64, Lbm3Error> {
    let [nx, ny, nz] = [9, 7, 6];
    let force = [1e-5, -2e-5, 1.5e-5];
    let mut lbm = Lbm3::<f64>::new(nx, ny, nz, operator, walls, force)?;
    let l = [nx, ny, nz].map(|v| v as f64);
    lbm.init_populations(|r| {
        let [x, y, z] = [0, 1, 2].map(|a| r[a] as f64 / l[a]);
        equilibrium(
            1.0 + 0.01 * (2.0 * PI * (x + 2.0 * y - z)).sin(),
            [
                0.05 * (2.0 * PI * 3.0 * y).sin(),
                0.03 * (2.0 * PI * (2.0 * x + z)).cos(),
                0.04 * (2.0 * PI * y).cos() * (2.0 * PI * x).sin(),
            ],
        )
    });
    let m0 = lbm.total_mass();
    let mut worst = 0.0_f64;
    for n in 0..steps {
        lbm.step();
        if (n + 1) % 50 == 0 || n + 1 == steps {
            worst = worst.max((lbm.total_mass() - m0).abs() / m0);
        }
    }
    Ok(if lbm.is_finite() { worst } else { f64::NAN })
}

/// The `mass-conservation-3d` quantities: per operator, the largest drift over the 64 wall
/// combinations.
pub(super) fn cases(options: SuiteOptions) -> Vec<Case> {
    const CASE: &str = "mass-conservation-3d";
    let operators = [
        Operator3::Bgk { tau: 0.9 },
        Operator3::Trt {
            tau: 0.55,
            magic: 0.25,
        },
        Operator3::RegularizedBgk { tau: 0.7 },
    ];
    let bound = mass_bound(MASS_STEPS);
    let mut out = Vec::new();
    for operator in operators {
        let quantity = format!("max |dM|/M0 over 64 wall sets, {}", label(operator));
        let mut worst: (f64, Option<Walls3>) = (0.0, None);
        let mut failure = None;
        for walls in all_walls() {
            match mass_drift(operator, walls, MASS_STEPS) {
                // NaN (a diverged run) must win the maximum
                Ok(d) if d.is_nan() || d > worst.0 => worst = (d, Some(walls)),
                Ok(_) => {}
                Err(e) => {
                    failure = Some(e);
                    break;
                }
            }
        }
        if let Some(e) = failure {
            out.push(Case::failed(
                SUITE,
                CASE,
                &quantity,
                bound,
                "-",
                &e.to_string(),
            ));
            continue;
        }
        let source = format!(
            "{}: exact mass conservation (local collisions and Guo source, bijective pull map of periodic, \
             no-slip, free-slip and mixed axes): relative change of sum f_i in f64 over {MASS_STEPS} steps on \
             9 x 7 x 6 cells from a wavy start under an oblique force, every one of the 64 axis combinations; \
             bound 19 eps steps (round-off); worst set {:?}",
            path(options),
            worst.1
        );
        let b = CaseBuilder {
            suite: SUITE,
            case: CASE,
            source: &source,
        };
        out.push(b.at_most(&quantity, bound, worst.0, "-"));
    }
    out
}
