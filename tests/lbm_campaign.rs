//! End-to-end: `flowtank run` on the lattice-Boltzmann campaign (the fish immersed in the
//! tank's mid-plane): both scenario files parse and pass the up-front checks, a shortened
//! quick variant runs its trials to completion and records the flow field beside the signals,
//! and bad immersed-body settings are refused by key before anything runs.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::path::{Path, PathBuf};
use std::process::Command;

fn scenario(name: &str) -> String {
    std::fs::read_to_string(format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "flowtank-lbm-campaign-test-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(scenario: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--backend",
            "cpu",
            "--json",
        ])
        .output()
        .unwrap()
}

#[test]
fn a_short_lbm_campaign_runs_and_records_the_wake() {
    let dir = folder("short");
    let text = scenario("paper-flow-sweep-lbm-quick.toml")
        .replace(
            "speeds_cm_s = [0.0, 5.10, 13.6, 22.7, 32.6]",
            "speeds_cm_s = [22.7]",
        )
        .replace("closed_loop_s = 12.0", "closed_loop_s = 2.0")
        .replace("rmse_window_s = [4.0, 12.0]", "rmse_window_s = [1.0, 2.0]")
        .replace("min_s = 4.0", "min_s = 1.0")
        .replace("max_s = 4.0", "max_s = 1.0");
    let path = dir.join("short.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let o = run(&path, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["complete"], true);
    assert_eq!(summary["resolved"]["flow_model"], "lbm");
    assert!(
        summary["resolved"]["lbm"]["backend"]
            .as_str()
            .unwrap()
            .starts_with("cpu")
    );
    let trials = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    assert_eq!(trials.matches(",completed,").count(), 2, "{trials}");
    // the wake probe's frames: 10 per second over the 1 s window, both ends included, taken
    // beside the recording's 5 per second (which the count of the stack below checks)
    let header: Vec<&str> = trials.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for row in trials.lines().skip(1) {
        // fields split at commas outside the quoted messages
        let mut v: Vec<String> = vec![String::new()];
        let mut quoted = false;
        for ch in row.chars() {
            match ch {
                '"' => quoted = !quoted,
                ',' if !quoted => v.push(String::new()),
                c => v.last_mut().unwrap().push(c),
            }
        }
        let frames: usize = v[col("wake_frames")].parse().unwrap();
        assert!((10..=11).contains(&frames), "{row}");
        let station: f64 = v[col("wake_station_x_m")].parse().unwrap();
        assert!(station > 0.0 && station < 0.8, "{row}");
    }
    // the wake beside the signals: 5 Hz over 1 s warm-up + 2 s closed loop, 200 x 100 cells
    let rec = out.join("recordings");
    let stem = "trial-000-pid-22.7cm_s-rep0";
    let vorticity = std::fs::read(rec.join(format!("{stem}_vorticity_1_s.npy"))).unwrap();
    let header = String::from_utf8_lossy(&vorticity[..128]).to_string();
    let frames: usize = header
        .split("'shape': (")
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert!((14..=16).contains(&frames), "{frames} frames: {header}");
    assert!(header.contains(", 100, 200)"), "{header}");
    let mcap = std::fs::read(rec.join(format!("{stem}.mcap"))).unwrap();
    let has = |s: &[u8]| mcap.windows(s.len()).any(|w| w == s);
    assert!(has(b"/flow/grid") && has(b"foxglove.Grid") && has(b"/body/scene"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn both_lbm_scenarios_pass_the_up_front_checks_and_bad_settings_name_their_key() {
    let dir = folder("keys");
    // the full scenario: parse and assemble only (a body step above the coupling's limit is
    // refused before any trial runs, so use that to stop it early)
    let full = scenario("paper-flow-sweep-lbm.toml")
        .replace("time_step_s = 0.001", "time_step_s = 2.0e-3");
    let path = dir.join("full.toml");
    std::fs::write(&path, full).unwrap();
    let o = run(&path, &dir.join("full"));
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("body.time_step_s"), "{err}");
    let bad_mount = scenario("paper-flow-sweep-lbm-quick.toml")
        .replace("mount_m = [0.2, 0.2]", "mount_m = [0.2, 0.5]");
    let path = dir.join("mount.toml");
    std::fs::write(&path, bad_mount).unwrap();
    let o = run(&path, &dir.join("mount"));
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("flow.immersed.mount_m[1]"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
