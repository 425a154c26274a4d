//! Every case of the lbm suite (quick subset, as CI runs it) must pass, with the expected case
//! names; and deliberately broken set-ups must fail, so that the checks can fail.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::lbm::collision::MAGIC_EXACT_WALL;
use flowtank_fsi::lbm::{Operator, Placement, Precision};
use flowtank_validation::lbm::Backend;
use flowtank_validation::lbm::analytic::{
    POISEUILLE_OPERATORS, POISEUILLE_TOLERANCE, WomersleySetup, poiseuille_cases,
    womersley_order_cases,
};
use flowtank_validation::{SuiteOptions, lbm, suite};

#[test]
fn lbm_suite_passes_in_quick_mode() {
    let cases = lbm::cases(SuiteOptions {
        quick: true,
        gpu: false,
    });
    for c in &cases {
        println!(
            "{:<18} {:<52} ref {:>13.6e} measured {:>13.6e} {}",
            c.case,
            c.quantity,
            c.reference,
            c.measured,
            if c.pass { "ok" } else { "FAIL" }
        );
    }
    // 8 operators x (error, slip); 2 operators x (2 orders, 1 bound); TRT 2 + 2 orders and
    // the phase bound, BGK 2 + 2 orders; 3 mass runs
    for (name, count) in [
        ("poiseuille", 16),
        ("taylor-green", 6),
        ("womersley", 9),
        ("mass-conservation", 3),
    ] {
        let n = cases.iter().filter(|c| c.case == name).count();
        assert_eq!(n, count, "case `{name}`: {n} quantities");
    }
    assert!(
        cases
            .iter()
            .all(|c| c.suite == "lbm" && !c.source.is_empty())
    );
    let failed: Vec<_> = cases.iter().filter(|c| !c.pass).collect();
    assert!(failed.is_empty(), "failed: {failed:#?}");
    let registered = suite("lbm").unwrap();
    assert_eq!(registered.name, "lbm");
}

#[test]
fn poiseuille_without_the_slip_term_fails() {
    // BGK at tau = 1.5: u_s / u_c = (16 Lambda - 3) / (3 H^2) = 0.0108, far above 1e-9
    let cases = poiseuille_cases(&Backend::cpu(), Operator::Bgk { tau: 1.5 }, false);
    assert_eq!(cases.len(), 2);
    for c in &cases {
        println!(
            "{} | measured {:e} | pass {}",
            c.quantity, c.measured, c.pass
        );
        assert!(!c.pass, "{c:#?}");
    }
    assert!(
        cases[0].measured > 1e6 * POISEUILLE_TOLERANCE,
        "{:#?}",
        cases[0]
    );
    // and with the slip term the same set-up passes
    assert!(
        poiseuille_cases(&Backend::cpu(), Operator::Bgk { tau: 1.5 }, true)
            .iter()
            .all(|c| c.pass)
    );
}

/// The GPU's f32 arithmetic on the CPU (its oracle): the Poiseuille cases pass at every
/// operator with the slip term, and fail without it at every operator that has a slip.
#[test]
fn in_f32_poiseuille_passes_with_the_slip_and_fails_without_it_wherever_there_is_one() {
    let f32_path = Backend {
        exact: Placement::Cpu(Precision::F32),
        single: Placement::Cpu(Precision::F32),
        f32_only: true,
    };
    for op in POISEUILLE_OPERATORS {
        let with = poiseuille_cases(&f32_path, op, true);
        assert!(with.iter().all(|c| c.pass), "{with:#?}");
        let slip = (16.0 * op.magic() - 3.0).abs();
        if slip > 1e-9 {
            let without = poiseuille_cases(&f32_path, op, false);
            assert!(without.iter().all(|c| !c.pass), "{without:#?}");
        }
    }
}

#[test]
fn womersley_against_walls_on_the_nodes_is_first_order() {
    // a reference with the walls through the centres of the first and last rows instead of
    // half a cell outside them: an O(dx) geometry error, observed order ~1
    let setup = WomersleySetup {
        wall_offset: 0.0,
        ..WomersleySetup::new(Operator::Trt {
            tau: 0.8,
            magic: MAGIC_EXACT_WALL,
        })
    };
    let cases = womersley_order_cases(&Backend::cpu(), &setup, &[16, 32, 64], false);
    assert_eq!(cases.len(), 4);
    for c in &cases {
        println!(
            "{} | measured {:.3} | pass {}",
            c.quantity, c.measured, c.pass
        );
        assert!(!c.pass);
        assert!((0.8..1.2).contains(&c.measured), "{c:#?}");
    }
}

#[test]
fn womersley_force_half_step_lag_fails_the_phase_bound() {
    // the force of step n taken at n + 1/2: second order still, but a phase error omega/2
    let setup = WomersleySetup {
        force_time_shift: 0.5,
        ..WomersleySetup::new(Operator::Trt {
            tau: 0.8,
            magic: MAGIC_EXACT_WALL,
        })
    };
    let cases = womersley_order_cases(&Backend::cpu(), &setup, &[16, 32, 64], true);
    for c in &cases {
        println!(
            "{} | measured {:.3e} | pass {}",
            c.quantity, c.measured, c.pass
        );
    }
    let (bound, orders): (Vec<_>, Vec<_>) = cases.iter().partition(|c| c.quantity.contains("<="));
    assert_eq!(bound.len(), 1);
    assert!(!bound[0].pass, "{:#?}", bound[0]);
    assert!(orders.iter().all(|c| (1.9..=2.1).contains(&c.measured)));
}
