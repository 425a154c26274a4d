//! End-to-end: `flowtank study bumps` runs the open loop and each controller in the
//! reduced-order flow and in the lattice tank, gives every trial its bump metrics, writes its
//! outputs, is bit-identical across thread counts, and refuses a bad `--flows` by name.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::path::{Path, PathBuf};
use std::process::Command;

fn scenario(name: &str) -> String {
    std::fs::read_to_string(format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "flowtank-study-bumps-test-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn study(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args(["study", "bumps"])
        .args(args)
        .output()
        .unwrap()
}

/// The rows of bumps.csv as (flow, drive, status, band power).
fn rows(out: &Path) -> Vec<(String, String, String, String)> {
    let csv = std::fs::read_to_string(out.join("bumps.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (f, d, s, p) = (
        col("flow"),
        col("drive"),
        col("status"),
        col("bump_band_power_rad2"),
    );
    lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[f].into(), v[d].into(), v[s].into(), v[p].into())
        })
        .collect()
}

#[test]
fn the_study_runs_each_drive_in_both_flows_and_gives_each_trial_its_bump_metrics() {
    let dir = folder("both");
    // one speed, one trial, a 16 s closed loop: its 15.5 s window holds half the 30 s
    // reference period that the harmonic fit needs
    let text = scenario("paper-flow-sweep-lbm-quick.toml")
        .replace(
            "speeds_cm_s = [0.0, 5.10, 13.6, 22.7, 32.6]",
            "speeds_cm_s = [22.7]",
        )
        .replace("closed_loop_s = 12.0", "closed_loop_s = 16.0")
        .replace("rmse_window_s = [4.0, 12.0]", "rmse_window_s = [0.5, 16.0]")
        .replace("min_s = 4.0", "min_s = 1.0")
        .replace("max_s = 4.0", "max_s = 1.0");
    let path = dir.join("short.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let o = study(&[
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["options"]["flows"], serde_json::json!(["rom", "lbm"]));
    assert_eq!(json["options"]["complete"], true);
    let rows = rows(&out);
    // open loop, PID and PID-LRLES in each flow
    assert_eq!(rows.len(), 6, "{rows:?}");
    for flow in ["rom", "lbm"] {
        for drive in ["open loop", "PID", "PID-LRLES"] {
            let r = rows
                .iter()
                .find(|r| r.0 == flow && r.1 == drive)
                .unwrap_or_else(|| panic!("no {drive} in {flow}: {rows:?}"));
            assert_eq!(r.2, "completed", "{r:?}");
            let power: f64 = r.3.parse().unwrap_or_else(|_| panic!("{r:?}"));
            assert!(power.is_finite() && power > 0.0, "{r:?}");
        }
    }
    // every finished trial in the journal, the report and the figure
    let journal = std::fs::read_to_string(out.join("trials.jsonl")).unwrap();
    assert_eq!(journal.lines().count(), 6);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("## Conclusion") && report.contains("of its variance"),
        "{report}"
    );
    assert!(out.join("bumps.png").exists() && out.join("bumps.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_study_is_bit_identical_across_thread_counts_and_refuses_an_unknown_flow() {
    let dir = folder("threads");
    let text = scenario("paper-flow-sweep.toml")
        .replace(
            "speeds_cm_s = [0.0, 5.10, 13.6, 22.7, 32.6]",
            "speeds_cm_s = [0.0, 32.6]",
        )
        .replace("trials_per_condition = 5", "trials_per_condition = 1");
    let path = dir.join("rom.toml");
    std::fs::write(&path, text).unwrap();
    let csv = |threads: &str| {
        let out = dir.join(format!("out-{threads}"));
        let o = study(&[
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--json",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out.join("bumps.csv")).unwrap()
    };
    let one = csv("1");
    assert_eq!(one.lines().count(), 1 + 2 * 3, "{one}");
    assert_eq!(one, csv("2"));
    let o = study(&[
        path.to_str().unwrap(),
        "--flows",
        "rom,vof",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--flows vof"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
