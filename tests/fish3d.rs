//! End-to-end: `flowtank run` with the fish in the 3D tank (`flow.lbm.depth_m` without an
//! obstacle, issue 20): the quick scenario passes the up-front checks, a shortened variant runs
//! its trial to completion on the CPU and records the horizontal plane through the head clamp
//! beside the signals.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::process::Command;

#[test]
fn the_fish_swims_in_the_3d_tank_and_its_plane_is_recorded() {
    let text = std::fs::read_to_string(format!(
        "{}/scenarios/fish-lbm3d-quick.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("speeds_cm_s = [0.0, 32.6]", "speeds_cm_s = [32.6]")
    .replace("closed_loop_s = 3.0", "closed_loop_s = 0.4")
    .replace("rmse_window_s = [1.0, 3.0]", "rmse_window_s = [0.1, 0.4]")
    .replace("min_s = 2.0", "min_s = 0.2")
    .replace("max_s = 2.0", "max_s = 0.2");
    assert!(text.contains("closed_loop_s = 0.4") && text.contains("min_s = 0.2"));
    let dir = std::env::temp_dir().join(format!("flowtank-fish3d-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("fish3d.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["complete"], true);
    assert_eq!(summary["resolved"]["flow_model"], "lbm");
    let trials = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    assert_eq!(trials.matches(",completed,").count(), 1, "{trials}");
    // the plane through the head clamp at 5 Hz over 0.6 s (4 frames), 101 x 67 cells (0.6 m at
    // 0.4 / 67 m)
    let rec = out.join("recordings");
    let stem = "trial-000-pid-lrles-32.6cm_s-rep0";
    let vorticity = std::fs::read(rec.join(format!("{stem}_vorticity_1_s.npy"))).unwrap();
    let header = String::from_utf8_lossy(&vorticity[..128]).to_string();
    assert!(header.contains("(4, 67, 101)"), "{header}");
    let mcap = std::fs::read(rec.join(format!("{stem}.mcap"))).unwrap();
    let has = |s: &[u8]| mcap.windows(s.len()).any(|w| w == s);
    assert!(has(b"/flow/grid") && has(b"foxglove.Grid") && has(b"/body/scene"));
    let _ = std::fs::remove_dir_all(&dir);
}
