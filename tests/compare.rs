//! End-to-end: `flowtank compare` on synthetic recordings of known make-up, and on broken
//! ones.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const HEADER: &str = " - Controller, - Controller, - measured bending Angle, - measured bending Angle, - Bending angle reference, - Bending angle reference, - error, - error";

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "flowtank-compare-test-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// 64 s at 1 kHz laid out as the lab logs it: the reference 0.6 + 0.1 sin(2 pi t / 30) from
/// 1.632 s, the open-loop command 0.979 (and a stale envelope) until the loop closes at
/// 3.805 s, then an envelope `offset` below the reference with a slow oscillation of
/// `bump_rad` at `bump_hz`.
fn recording(dir: &Path, offset: f64, bump_hz: f64, bump_rad: f64) -> PathBuf {
    let mut text = format!("{HEADER}\n");
    for k in 0..64_000 {
        let t = k as f64 * 1e-3;
        let r: f64 = if k < 1632 {
            0.0
        } else {
            0.6 + 0.1 * (TAU * t / 30.0).sin()
        };
        let (u, q) = if k < 3805 {
            (0.979, 0.67598)
        } else {
            (
                0.8 + 0.05 * (TAU * 0.3 * t).sin(),
                r - offset - bump_rad * (TAU * bump_hz * t).sin(),
            )
        };
        let (r, q) = ((r * 1e5).round() / 1e5, (q * 1e5).round() / 1e5);
        text.push_str(&format!(
            "{k},{u:.5},{k},{q:.5},{k},{r:.5},{k},{:.5}\n",
            r - q
        ));
    }
    let path = dir.join("rec.csv");
    std::fs::write(&path, text).unwrap();
    path
}

fn compare(data: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args(["compare", "--data", data.to_str().unwrap()])
        .args(extra)
        .args(["--out", out.to_str().unwrap(), "--json"])
        .output()
        .unwrap()
}

#[test]
fn the_recorded_side_reads_back_the_make_up_it_was_built_with() {
    let dir = folder("known");
    let data = recording(&dir, 0.02, 0.25, 0.01);
    let out = compare(&data, &dir.join("out"), &[]);
    // the calibrated model is not this synthetic fish: some targets are missed (exit 1)
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ev = &v["events"];
    assert!((ev["reference_start_s"].as_f64().unwrap() - 1.632).abs() < 1e-9);
    assert!((ev["loop_closed_s"].as_f64().unwrap() - 3.805).abs() < 1e-9);
    let c = &v["comparison"];
    // the window: 10 s after the reference starts, to the end
    assert!((c["window_s"][0].as_f64().unwrap() - 11.632).abs() < 1e-9);
    let rec = &c["recorded"]["error"];
    // error = reference - envelope = offset + the bump: its mean is the offset to the log's
    // rounding and the bump's share over a non-whole number of its periods (< 1e-3)
    assert!((rec["mean"].as_f64().unwrap() - 0.02).abs() < 1e-3, "{rec}");
    for h in rec["harmonics"].as_array().unwrap() {
        assert!(h["amplitude"].as_f64().unwrap() < 2e-3, "{h}");
    }
    let peak = &rec["low_band_peak"];
    assert!(
        (peak["frequency_hz"].as_f64().unwrap() - 0.25).abs() < 0.01,
        "{peak}"
    );
    assert!(
        (peak["amplitude"].as_f64().unwrap() - 0.01).abs() < 0.001,
        "{peak}"
    );
    // the bump is all of the low band: RMS 0.01 / sqrt 2
    let low = rec["low_band_rms"].as_f64().unwrap();
    assert!((low - 0.01 / 2f64.sqrt()).abs() < 5e-4, "{low}");
    for f in ["comparison.json", "comparison.png", "comparison.svg"] {
        assert!(dir.join("out").join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_broken_recording_is_refused_with_its_line_and_column() {
    let dir = folder("broken");
    let data = recording(&dir, 0.02, 0.25, 0.01);
    let text = std::fs::read_to_string(&data).unwrap();
    let broken = text.replacen("\n2000,", "\n2001,", 1);
    std::fs::write(&data, broken).unwrap();
    let out = compare(&data, &dir.join("out"), &[]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("rec.csv:2002:1"), "{err}");
    assert!(
        !dir.join("out").exists(),
        "nothing is written for a refused recording"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_scenario_whose_reference_is_not_the_recordings_is_refused_with_the_fix() {
    let dir = folder("reference");
    let data = recording(&dir, 0.02, 0.25, 0.01);
    let scenario = dir.join("other.toml");
    let calibrated = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/static-water-calibrated.toml"),
    )
    .unwrap();
    std::fs::write(
        &scenario,
        calibrated.replace("amplitude_rad = 0.1", "amplitude_rad = 0.15"),
    )
    .unwrap();
    let out = compare(&data, &dir.join("out"), &[scenario.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("reference"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// With the loop opened the residual is sized as a disturbance: four bands, each spread the
/// reference's scaled by residual over response, the residual taken against the plant without
/// the scenario's own disturbance (so it does not depend on that disturbance's draw).
#[test]
fn the_opened_residual_is_sized_as_a_disturbance_in_four_bands() {
    let dir = folder("sizing");
    let data = recording(&dir, 0.02, 0.25, 0.01);
    let out = compare(
        &data,
        &dir.join("out"),
        &["--open-loop", "--size-disturbance", "--realisations", "1"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &v["disturbance_sizing"];
    assert_eq!(s["reference_std_pa"].as_f64(), Some(1000.0));
    let bands = s["bands"].as_array().unwrap();
    assert_eq!(bands.len(), 4);
    for b in bands {
        let (r, d, std) = (
            b["residual_rms_rad"].as_f64().unwrap(),
            b["response_rms_rad"].as_f64().unwrap(),
            b["std_pa"].as_f64().unwrap(),
        );
        assert!(d > 0.0 && r > 0.0, "{b}");
        assert!((std - 1000.0 * r / d).abs() <= 1e-9 * std, "{b}");
    }
    // the synthetic fish's 0.25 Hz bump (0.01 rad) lies in the first two bands
    assert!(
        bands[1]["residual_rms_rad"].as_f64().unwrap() > 0.005,
        "{}",
        bands[1]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sizing_a_disturbance_needs_the_loop_opened() {
    let dir = folder("sizing-closed");
    let data = recording(&dir, 0.02, 0.25, 0.01);
    let out = compare(&data, &dir.join("out"), &["--size-disturbance"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--open-loop"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
