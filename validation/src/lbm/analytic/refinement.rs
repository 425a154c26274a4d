//! The refinement studies' resolutions and observed orders of convergence, shared by the
//! Taylor-Green and Womersley cases.

use crate::{Case, CaseBuilder, SuiteOptions};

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

pub(super) fn list(ns: &[usize]) -> String {
    ns.iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join("/")
}

/// Tolerance on an observed order of convergence: [1.9, 2.1] for second order.
pub const ORDER_TOLERANCE: f64 = 0.1;

/// `observed order N_i -> N_{i+1}` = `ln(e_i / e_{i+1}) / ln(N_{i+1} / N_i)` (`log2` of the
/// error ratio for the doubling sequences) against 2 +- [`ORDER_TOLERANCE`].
pub(super) fn order_cases(
    b: &CaseBuilder<'_>,
    ns: &[usize],
    errors: &[f64],
    name: &str,
) -> Vec<Case> {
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
