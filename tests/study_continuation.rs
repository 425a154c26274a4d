//! End-to-end: `flowtank study continuation` on short sweeps of the embedded paper scenario
//! (reduced-order flow with turbulence, sensor noise and the regulator's disturbance): both
//! sweeps in the CSV, the figure, the options' errors, and the two sweeps agreeing at U = 0.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "flowtank-continuation-test-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn continuation(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args(["study", "continuation"])
        .args(args)
        .args(["--out", out.to_str().unwrap(), "--json"])
        .output()
        .unwrap()
}

fn report(output: &Output) -> serde_json::Value {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap()
}

#[test]
fn a_short_continuation_writes_both_sweeps_and_the_figure() {
    let out = folder("short");
    let args = [
        "--from-cm-s",
        "0",
        "--to-cm-s",
        "4",
        "--step-cm-s",
        "2",
        "--settle-s",
        "2",
        "--dwell-s",
        "4",
    ];
    let json = report(&continuation(&args, &out));
    assert_eq!(json["completed"], true);
    assert_eq!(json["drive"], "open-loop");
    let csv = std::fs::read_to_string(out.join("continuation.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for column in [
        "direction",
        "speed_cm_s",
        "mean_deflection_rad",
        "mean_deflection_se_rad",
        "mean_envelope_rad",
        "tail_amplitude_m",
        "flapping_frequency_hz",
        "bump_frequency_hz",
        "bump_band_power_rad2",
        "bump_band_power_se_rad2",
    ] {
        assert!(header.contains(&column), "no {column} in {header:?}");
    }
    let rows: Vec<(String, f64)> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), header.len(), "{l}");
            (f[1].to_owned(), f[2].parse().unwrap())
        })
        .collect();
    let expected = [
        ("up", 0.0),
        ("up", 2.0),
        ("up", 4.0),
        ("down", 4.0),
        ("down", 2.0),
        ("down", 0.0),
    ];
    assert_eq!(rows.len(), expected.len(), "{csv}");
    for ((d, v), (ed, ev)) in rows.iter().zip(expected) {
        assert!(
            d == ed && (v - ev).abs() < 1e-9,
            "{d} {v} against {ed} {ev}"
        );
    }
    // every step flaps: an amplitude and a frequency near the rhythm's 1.2 Hz
    for s in json["steps"].as_array().unwrap() {
        let f = s["flapping_frequency_hz"]["value"].as_f64().unwrap();
        assert!((f - 1.2).abs() < 0.05, "{s}");
        assert!(s["tail_amplitude_m"]["value"].as_f64().unwrap() > 0.0);
        // a 4 s dwell: the Welch segment is the dwell, 0.25 Hz bins
        assert!((s["bump"]["resolution_hz"].as_f64().unwrap() - 0.25).abs() < 1e-3);
    }
    assert_eq!(json["hysteresis"]["rows"].as_array().unwrap().len(), 3);
    for file in ["continuation.json", "continuation.png", "continuation.svg"] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn at_zero_flow_the_two_sweeps_agree_within_their_standard_errors() {
    // One speed, U = 0, visited twice: the down step continues the up step's state, so with a
    // single attractor any difference is noise, and the threshold (Welch's t on the block
    // means, Bonferroni over the speeds) must hold it. A 12 s dwell holds 14 whole cycles,
    // five blocks; 5 s of settle is five regulator time constants.
    let out = folder("zero");
    let args = [
        "--from-cm-s",
        "0",
        "--to-cm-s",
        "0",
        "--settle-s",
        "5",
        "--dwell-s",
        "12",
    ];
    let json = report(&continuation(&args, &out));
    let rows = json["hysteresis"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 1);
    let row = &rows[0];
    for quantity in [
        "mean_deflection_rad",
        "mean_envelope_rad",
        "tail_amplitude_m",
        "flapping_frequency_hz",
    ] {
        let d = &row[quantity];
        assert!(d.is_object(), "{quantity}: no comparison in {row}");
        let (diff, threshold) = (
            d["up_minus_down"].as_f64().unwrap(),
            d["threshold"].as_f64().unwrap(),
        );
        assert!(
            diff.abs() <= threshold,
            "{quantity}: up - down {diff} beyond {threshold}"
        );
    }
    for s in json["steps"].as_array().unwrap() {
        assert_eq!(s["mean_deflection_rad"]["blocks"], 5, "{s}");
    }
    assert_eq!(row["branch_change"], false, "{row}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_options_and_a_lattice_scenario_are_refused_naming_the_option() {
    let out = folder("bad");
    let lbm = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/static-water-lbm.toml");
    let cases: [(Vec<&str>, &str); 8] = [
        (vec!["--step-cm-s", "0"], "--step-cm-s"),
        (vec!["--step-cm-s", "-1"], "--step-cm-s"),
        (vec!["--step-cm-s", "1e-6"], "--step-cm-s"),
        (vec!["--from-cm-s", "5", "--to-cm-s", "1"], "--from-cm-s"),
        (vec!["--to-cm-s", "inf"], "--to-cm-s"),
        (vec!["--settle-s", "NaN"], "--settle-s"),
        (vec!["--dwell-s", "1"], "--dwell-s"),
        (vec![lbm.to_str().unwrap()], "flow.model"),
    ];
    for (args, option) in cases {
        let output = continuation(&args, &out);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(option), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} left an output folder");
    }
}
