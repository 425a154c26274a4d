//! The `lbm3d` suite: the D3Q19 lattice-Boltzmann core of `flowtank-fsi` (`fsi/src/lbm3d/`,
//! CPU, f64) against analytic solutions and exact conservation: steady Poiseuille flow in a
//! square duct (the cosh series of White, `duct.rs`), the decaying three-dimensional
//! Taylor-Green vortex of the Stokes limit (`taylor_green.rs`), and mass conservation under
//! every combination of periodic, no-slip and free-slip axes (`mass_conservation.rs`). Every
//! reference is computed here from its formula, never from an earlier run of the code.
//! Lattice units throughout (cell size, time step and reference density 1).
//!
//! The convergence tolerances follow one rule (docs/lbm3d.md): an observed order of at least
//! [`MIN_ORDER`] for the second-order scheme, and the finest grid's error at most the grid
//! convergence index (GCI, Roache 1997; Celik et al. 2008) computed from the three grids' own
//! values, without the reference: the check is that the discretisation uncertainty the study
//! would quote does cover the true error.
//!
//! With `--backend gpu` the physics cases still run on the CPU in f64 (WGSL has no f64), and
//! their sources say so; `gpu-equals-cpu-3d` (`gpu_agreement.rs`) then checks the device
//! lattice against the CPU on the same set-ups, to f32 rounding.

pub mod duct;
pub mod gpu_agreement;
pub mod mass_conservation;
pub mod schafer_turek;
pub mod taylor_green;

use crate::convergence::three_grids;
use crate::{Case, CaseBuilder, SuiteOptions};
use flowtank_fsi::lbm3d::Operator3;
use flowtank_fsi::lbm3d::collision::MAGIC_EXACT_WALL;

const SUITE: &str = "lbm3d";

/// Lowest accepted observed order of a second-order quantity: within 0.2 of 2, the band the
/// 3D core's own convergence tests use (fsi/tests/lbm3d.rs).
pub const MIN_ORDER: f64 = 1.8;

/// All lbm3d cases.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    [
        duct::cases(options),
        taylor_green::cases(options),
        mass_conservation::cases(options),
        schafer_turek::cases(options),
        gpu_agreement::cases(options),
    ]
    .into_iter()
    .flatten()
    .collect()
}

/// `"cpu path"`, and with `--backend gpu` where the device is checked instead.
fn path(options: SuiteOptions) -> &'static str {
    if options.gpu {
        "cpu path in f64 (the device lattice is checked against it in gpu-equals-cpu-3d)"
    } else {
        "cpu path"
    }
}

/// Short label of an operator for quantity names (`BGK tau=0.8`, `TRT tau=1.2 Lambda=3/16`).
#[must_use]
pub fn label(operator: Operator3) -> String {
    match operator {
        Operator3::Bgk { tau } => format!("BGK tau={tau}"),
        Operator3::Trt { tau, magic } if magic == MAGIC_EXACT_WALL => {
            format!("TRT tau={tau} Lambda=3/16")
        }
        Operator3::Trt { tau, magic } => format!("TRT tau={tau} Lambda={magic}"),
        Operator3::RegularizedBgk { tau } => format!("RR-BGK tau={tau}"),
        Operator3::RegularizedSmagorinskyBgk {
            tau,
            smagorinsky_constant,
        } => format!("RR-Smagorinsky-BGK tau={tau} C_s={smagorinsky_constant}"),
    }
}

/// `a/b/c` of the resolutions.
fn list(ns: &[usize]) -> String {
    ns.iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join("/")
}

/// Observed order between consecutive resolutions, `ln(e_i / e_{i+1}) / ln(n_{i+1} / n_i)`,
/// each at least [`MIN_ORDER`].
fn order_cases(b: &CaseBuilder<'_>, ns: &[usize], errors: &[f64], name: &str) -> Vec<Case> {
    errors
        .windows(2)
        .zip(ns.windows(2))
        .map(|(e, n)| {
            b.at_least(
                &format!("order n={}->{}, {name}", n[0], n[1]),
                MIN_ORDER,
                (e[0] / e[1]).ln() / (n[1] as f64 / n[0] as f64).ln(),
                "-",
            )
        })
        .collect()
}

/// The finest grid's relative error against the reference, at most the fine-grid GCI of the
/// three values `values` (coarse to fine, on grids of `ns` cells, spacing `1/n`). Where the
/// three grids give no order (they do not converge monotonically), the bound is 0 and the case
/// fails.
fn gci_case(b: &CaseBuilder<'_>, ns: &[usize], values: &[f64], reference: f64, name: &str) -> Case {
    let k = values.len();
    let finest = ns[k - 1];
    let quantity = format!("rel. error n={finest} <= GCI, {name}");
    let error = (values[k - 1] - reference).abs() / reference.abs();
    // finest first, as `three_grids` takes them
    let h = [ns[k - 1], ns[k - 2], ns[k - 3]].map(|n| 1.0 / n as f64);
    let f = [values[k - 1], values[k - 2], values[k - 3]];
    let bound = three_grids(h, f).map_or(0.0, |g| g.gci_fine);
    b.at_most(&quantity, bound, error, "-")
}
