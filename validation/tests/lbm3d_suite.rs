//! Every case of the lbm3d suite (quick subset, as CI runs it) must pass, with the expected
//! case names; and a deliberately wrong reference must fail, so that the checks can fail.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_validation::lbm3d::duct::{DUCT_OPERATOR, duct_cases};
use flowtank_validation::{SuiteOptions, lbm3d, suite};

const QUICK: SuiteOptions = SuiteOptions {
    quick: true,
    gpu: false,
};

#[test]
fn lbm3d_suite_passes_in_quick_mode() {
    let cases = lbm3d::cases(QUICK);
    for c in &cases {
        println!(
            "{:<22} {:<52} ref {:>13.6e} measured {:>13.6e} {}",
            c.case,
            c.quantity,
            c.reference,
            c.measured,
            if c.pass { "ok" } else { "FAIL" }
        );
    }
    // duct: 3 quantities x 2 orders, the L2 bound, 2 GCI bounds; Taylor-Green: 3 operators x (2 orders,
    // GCI, mass); mass: 3 operators
    for (name, count) in [
        ("square-duct", 9),
        ("taylor-green-3d", 12),
        ("mass-conservation-3d", 3),
    ] {
        let n = cases.iter().filter(|c| c.case == name).count();
        assert_eq!(n, count, "case `{name}`: {n} quantities");
    }
    assert!(
        cases
            .iter()
            .all(|c| c.suite == "lbm3d" && !c.source.is_empty())
    );
    let failed: Vec<_> = cases.iter().filter(|c| !c.pass).collect();
    assert!(failed.is_empty(), "failed: {failed:#?}");
    assert_eq!(suite("lbm3d").unwrap().name, "lbm3d");
}

#[test]
fn a_duct_reference_with_walls_half_a_cell_off_fails() {
    // walls on the outer cell centres instead of half a cell beyond: the error is then first
    // order (the width is off by one cell, 5 % at n = 41), so every order and bound must fail
    let cases = duct_cases(QUICK, DUCT_OPERATOR, 0.5);
    for c in &cases {
        println!(
            "{} | measured {:e} | pass {}",
            c.quantity, c.measured, c.pass
        );
    }
    assert_eq!(cases.len(), 9);
    let passed: Vec<_> = cases.iter().filter(|c| c.pass).collect();
    assert!(passed.is_empty(), "passed: {passed:#?}");
}
