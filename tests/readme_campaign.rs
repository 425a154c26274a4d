//! The README's campaign figures ("The campaign": the per-speed mean RMSE table and the pooled
//! Wilcoxon p) come from the embedded paper campaign as written, and what they claim holds:
//! on the plant identified from the recording, Table 2's PID-LRLES above PID at every speed,
//! the paired test significant (the paper's trials found it below: README "The campaign"). Recordings and figures are
//! switched off (they do not change the numbers: `tests/run.rs` repeats a run bit for bit).

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::process::Command;

/// README "The campaign", as printed there: (speed cm/s, PID mean, PID-LRLES mean) [rad].
const README_TABLE: [(f64, f64, f64); 5] = [
    (0.0, 0.0647, 0.0930),
    (5.10, 0.0628, 0.0879),
    (13.6, 0.0619, 0.0822),
    (22.7, 0.0610, 0.0794),
    (32.6, 0.0700, 0.0914),
];
/// README: "pooled paired Wilcoxon p = 6.0e-7 over 25 pairs".
const README_P: f64 = 6.0e-7;

#[test]
fn the_readme_campaign_table_and_its_wilcoxon_p_are_what_the_embedded_campaign_gives() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper-flow-sweep.toml"
    ))
    .unwrap()
    .replace("mcap = true", "mcap = false")
    .replace("figures = true", "figures = false");
    let dir = std::env::temp_dir().join(format!("flowtank-readme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("paper.toml");
    std::fs::write(&scenario, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args(["run", scenario.to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mean = |speed: f64, controller: &str| -> f64 {
        summary["conditions"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| {
                c["controller"] == controller
                    && (c["flow_speed_cm_s"].as_f64().unwrap() - speed).abs() < 1e-9
            })
            .unwrap()["rmse"]["mean"]
            .as_f64()
            .unwrap()
    };
    for (speed, pid, lrles) in README_TABLE {
        let (m_pid, m_lrles) = (mean(speed, "PID"), mean(speed, "PID-LRLES"));
        // the README prints four decimals
        assert!((m_pid - pid).abs() <= 5e-5, "PID at {speed}: {m_pid}");
        assert!(
            (m_lrles - lrles).abs() <= 5e-5,
            "PID-LRLES at {speed}: {m_lrles}"
        );
        assert!(m_lrles > m_pid, "at {speed} cm/s");
    }
    let test = &summary["comparisons"][0];
    assert_eq!(test["n_pairs"], 25);
    let p = test["wilcoxon"]["p_value"].as_f64().unwrap();
    // printed to two significant figures
    assert!((p - README_P).abs() <= 0.05e-7, "p = {p:e}");
    assert!(p < 1e-3, "not significant: p = {p:e}");
    let _ = std::fs::remove_dir_all(&dir);
}
