//! Cross-checks against Python packages: whether one can run here.

use std::process::Command;

/// Whether `python3` imports numpy and `module`. With `<require_env>=1` (CI installs the
/// package and sets it) a failing import fails the test; elsewhere it skips with a note.
pub fn module_available(module: &str, require_env: &str) -> bool {
    let required = std::env::var(require_env).is_ok_and(|v| v == "1");
    let probe = Command::new("python3")
        .args(["-c", &format!("import numpy, {module}")])
        .output();
    let ok = probe.as_ref().is_ok_and(|o| o.status.success());
    assert!(
        ok || !required,
        "{require_env}=1 but `import {module}` fails: {probe:?}"
    );
    if !ok {
        eprintln!("skipping the {module} cross-check: python3 cannot import numpy and {module}");
    }
    ok
}
