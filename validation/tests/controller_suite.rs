//! Every case of the controller suite (full, not quick) must pass.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_validation::{SuiteOptions, controller};

#[test]
fn controller_suite_passes_in_full() {
    let cases = controller::cases(SuiteOptions {
        quick: false,
        gpu: false,
    });
    assert!(cases.len() >= 25, "only {} cases", cases.len());
    let failed: Vec<_> = cases.iter().filter(|c| !c.pass).collect();
    for c in &cases {
        println!(
            "{:<28} {:<48} ref {:>14.6e} measured {:>14.6e} {}",
            c.case,
            c.quantity,
            c.reference,
            c.measured,
            if c.pass { "ok" } else { "FAIL" }
        );
    }
    assert!(failed.is_empty(), "failed: {failed:#?}");
}
