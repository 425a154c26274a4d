//! Analytic cases of the `lbm` suite: steady Poiseuille flow with the bounce-back slip, the
//! Taylor-Green vortex, Womersley flow and mass conservation. Lattice units throughout: cell
//! size `dx = 1`, time step `dt = 1`, reference density 1, so a force density is also an
//! acceleration and the kinematic viscosity is `nu = (tau - 1/2) / 3`.
//!
//! Geometry of [`Boundaries::ChannelWalls`](flowtank_fsi::lbm::Boundaries::ChannelWalls):
//! cell centres at `y = 0 .. ny - 1`, half-way bounce-back walls at `y = -1/2` and
//! `y = ny - 1/2`, so the channel height is `H = ny`.
//!
//! One file per case family: steady Poiseuille flow with the bounce-back slip
//! (`poiseuille.rs`), the Taylor-Green vortex (`taylor_green.rs`), Womersley flow
//! (`womersley.rs`) and mass conservation (`mass_conservation.rs`); the refinement studies'
//! resolutions and observed orders are shared (`refinement.rs`).

mod mass_conservation;
mod poiseuille;
mod refinement;
mod taylor_green;
mod womersley;

pub use mass_conservation::{MASS_TOLERANCE, MASS_TOLERANCE_F32, mass_drift};
pub use poiseuille::{
    POISEUILLE_CENTRE_VELOCITY_F32, POISEUILLE_FORCE, POISEUILLE_HEIGHT, POISEUILLE_OPERATORS,
    POISEUILLE_TOLERANCE, POISEUILLE_TOLERANCE_F32, bounce_back_slip, poiseuille_cases,
    poiseuille_errors, poiseuille_force,
};
pub use refinement::{ORDER_TOLERANCE, resolutions};
pub use taylor_green::{
    taylor_green_error, taylor_green_error_on, taylor_green_error_scaled, tg_amplitude,
};
pub use womersley::{
    WomersleyErrors, WomersleySetup, womersley_amplitude, womersley_errors, womersley_order_cases,
};

use flowtank_fsi::lbm::collision::MAGIC_EXACT_WALL;
use flowtank_fsi::lbm::{LbmError, Operator};

use super::Backend;

use crate::{Case, SuiteOptions};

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
    out.extend(taylor_green::cases(options, &backend));
    out.extend(womersley::cases(options, &backend));
    out.extend(mass_conservation::cases(&backend));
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

pub(super) fn failed(case: &str, quantity: &str, reference: f64, unit: &str, e: &LbmError) -> Case {
    Case::failed(SUITE, case, quantity, reference, unit, &e.to_string())
}

/// Runs `work` on a one-thread rayon pool (on the caller's pool if none can be built). The
/// channel lattices here are a few hundred cells, less work per step than the fork-join of the
/// row-parallel kernel costs (about 20 us a step on two cores); the results do not depend on
/// the thread count.
pub(super) fn on_one_thread<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
        Ok(pool) => pool.install(work),
        Err(_) => work(),
    }
}
