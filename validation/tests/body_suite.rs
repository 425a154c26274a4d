//! Every case of the body suite (quick subset, as CI runs it) must pass.

use flowtank_validation::{SuiteOptions, body};

#[test]
fn body_suite_passes_in_quick_mode() {
    let cases = body::cases(SuiteOptions {
        quick: true,
        gpu: false,
    });
    for c in &cases {
        println!(
            "{:<36} {:<40} ref {:>14.6e} measured {:>14.6e} {}",
            c.case,
            c.quantity,
            c.reference,
            c.measured,
            if c.pass { "ok" } else { "FAIL" }
        );
    }
    let failed: Vec<_> = cases.iter().filter(|c| !c.pass).collect();
    assert!(cases.len() >= 40, "only {} cases", cases.len());
    assert!(failed.is_empty(), "failed: {failed:#?}");
}
