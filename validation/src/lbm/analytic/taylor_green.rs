//! The decaying Taylor-Green vortex (Taylor & Green 1937): observed order of the velocity
//! error under diffusive scaling, and a bound on the error at the finest grid.

use std::f64::consts::PI;

use flowtank_fsi::lbm::{LbmError, Operator};

use super::refinement::{list, order_cases, resolutions};
use super::{Backend, SUITE, failed, label};
use crate::{Case, CaseBuilder, SuiteOptions};
/// The Taylor-Green reference (Taylor & Green 1937): one implementation, in `flowtank-fsi`.
pub use flowtank_fsi::lbm::reference::{
    taylor_green_error, taylor_green_error_on, taylor_green_error_scaled,
};

/// Taylor-Green amplitude at 32 cells (`u0 = a 32 / N`): 0.01 in f64; 0.02 on the GPU's f32,
/// whose velocities are resolved to ~1e-8 absolute (its error at N = 128 and a = 0.01 is
/// 7e-8, so f32 round-off moved the 64 -> 128 order by 0.17 for BGK; at 0.02 the f64 orders are
/// 1.99/2.06 (BGK) and 1.97/2.05 (TRT), the GPU's 1.99/1.97 and 1.97/2.07).
#[must_use]
pub fn tg_amplitude(backend: &Backend) -> f64 {
    if backend.f32_only { 0.02 } else { 0.01 }
}

/// The `taylor-green` quantities of BGK and TRT at tau = 0.8: the observed orders over
/// [`resolutions`] and the error bound at the finest grid.
pub(super) fn cases(options: SuiteOptions, backend: &Backend) -> Vec<Case> {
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
