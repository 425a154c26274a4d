//! End-to-end: `flowtank calibrate` on the measured static-water trial (a few simulations)
//! improves the fit, writes a scenario that flowtank reads back, and refuses a malformed file.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::path::PathBuf;
use std::process::Command;

fn data_file() -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/static-water-pid.csv");
    p.is_file().then_some(p)
}

#[test]
fn a_short_calibration_does_not_worsen_the_fit_and_writes_a_readable_scenario() {
    let Some(data) = data_file() else {
        eprintln!("skipping: ../shared/data/static-water-pid.csv is not beside this checkout");
        return;
    };
    let out = std::env::temp_dir().join(format!("flowtank-calibrated-{}.toml", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args([
            "calibrate",
            "--data",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--max-evaluations",
            "4",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let (before, after) = (
        v["before"]["cost"].as_f64().unwrap(),
        v["after"]["cost"].as_f64().unwrap(),
    );
    assert!(after <= before, "cost rose from {before} to {after}");
    // The measured trial's RMSE from 10 s after the reference starts: 0.047 rad (data README).
    assert!((v["after"]["measured_rmse_rad"].as_f64().unwrap() - 0.0475).abs() < 1e-3);
    let report = Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args([
            "controller",
            "report",
            "--scenario",
            out.to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        report.status.success(),
        "{}",
        String::from_utf8_lossy(&report.stderr)
    );
    let _ = std::fs::remove_file(&out);
}

#[test]
fn a_malformed_data_file_is_refused_with_its_line() {
    let bad = std::env::temp_dir().join(format!("flowtank-bad-data-{}.csv", std::process::id()));
    std::fs::write(
        &bad,
        "c,c,q,q,r,r,e,e\n0,0.9,0,0.6,0,0.6,0,0\n1,0.9,1,oops,1,0.6,1,0\n",
    )
    .unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args([
            "calibrate",
            "--data",
            bad.to_str().unwrap(),
            "--out",
            "/dev/null",
        ])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains(":3:"), "{stderr}");
    let _ = std::fs::remove_file(&bad);
}
