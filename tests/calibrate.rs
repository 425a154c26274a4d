//! End-to-end: `flowtank calibrate` on the measured static-water trial (a few simulations)
//! does not worsen the fit, writes a scenario that flowtank reads back, refuses a malformed file,
//! and never replaces an existing file without `--force`.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::path::PathBuf;
use std::process::Command;

/// `flowtank calibrate --data DATA --out OUT` with `extra` arguments.
fn calibrate(data: &str, out: &str, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args(["calibrate", "--data", data, "--out", out])
        .args(extra)
        .output()
        .unwrap()
}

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
            // the start and the simplex: one more than the parameters, plus one
            &(flowtank::calibration::parameters::COUNT + 2).to_string(),
            "--realisations",
            "1",
            "--no-cross-validation",
            "--no-uncertainty",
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
        v["fit"]["cost"]["cost"].as_f64().unwrap(),
    );
    assert!(after <= before, "cost rose from {before} to {after}");
    // The measured trial's RMSE from 10 s after the reference starts: 0.047 rad (data README).
    let recorded = &v["comparison"]["recorded"]["rmse_rad"];
    assert!(
        (recorded.as_f64().unwrap() - 0.0472).abs() < 1e-3,
        "{recorded}"
    );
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

/// The output-error fit (the loop opened, the plant driven by the recorded command) costs the
/// open-loop term alone, and its report still judges the plant with the loop closed: the
/// closed loop is what it predicts.
#[test]
fn an_opened_loop_calibration_fits_the_open_loop_term_alone_and_reports_the_closed_loop() {
    let Some(data) = data_file() else {
        eprintln!("skipping: ../shared/data/static-water-pid.csv is not beside this checkout");
        return;
    };
    let out = std::env::temp_dir().join(format!("flowtank-opened-{}.toml", std::process::id()));
    let evaluations = (flowtank::calibration::parameters::COUNT + 2).to_string();
    let run = calibrate(
        data.to_str().unwrap(),
        out.to_str().unwrap(),
        &[
            "--objective",
            "opened",
            "--max-evaluations",
            &evaluations,
            "--realisations",
            "1",
            "--no-cross-validation",
            "--no-uncertainty",
            "--json",
            "--force",
        ],
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["objective"], "opened");
    for cost in [&v["before"], &v["fit"]["cost"]] {
        // cost = w_o O exactly, the closed-loop terms not simulated
        let (c, o) = (
            cost["cost"].as_f64().unwrap(),
            cost["open_loop_ms"].as_f64().unwrap(),
        );
        assert!(o > 0.0 && (c - o).abs() <= 1e-12 * o, "{cost}");
        assert_eq!(cost["envelope_ms"].as_f64(), Some(0.0), "{cost}");
        assert!(cost["realisation_rmse_rad"].as_array().unwrap().is_empty());
    }
    let (before, after) = (
        v["before"]["cost"].as_f64().unwrap(),
        v["fit"]["cost"]["cost"].as_f64().unwrap(),
    );
    assert!(after <= before, "cost rose from {before} to {after}");
    // the judged plant runs both loops: a closed-loop envelope term and one realisation's RMSE
    let both = &v["both_loops"];
    assert!(both["envelope_ms"].as_f64().unwrap() > 0.0, "{both}");
    assert_eq!(both["realisation_rmse_rad"].as_array().unwrap().len(), 1);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("--objective opened"), "{text}");
    // the written file holds what the fit's trials ran: its parameters read back as fitted
    let written = flowtank::scenario::LoadedScenario::from_file(&out).unwrap();
    let read_back = flowtank::calibration::parameters::values_of(&written.scenario);
    let fitted: Vec<f64> = v["fit"]["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(read_back.to_vec(), fitted);
    // the opened fit sizes the regulator disturbance its residual calls for, over the fit's
    // window, and the file carries it: the closed loop that was judged ran with it
    let sized = v["disturbance"]["bands"][0]["std_pa"].as_f64().unwrap();
    assert!(sized.is_finite() && sized > 0.0, "{}", v["disturbance"]);
    let d = written.scenario.pneumatics.regulator.disturbance;
    assert_eq!(d.std_pa, sized);
    assert_eq!(
        d.correlation_time_s,
        v["disturbance"]["correlation_time_s"].as_f64().unwrap()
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
    let out = std::env::temp_dir().join(format!("flowtank-unwritten-{}.toml", std::process::id()));
    let run = calibrate(bad.to_str().unwrap(), out.to_str().unwrap(), &["--force"]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains(":3:"), "{stderr}");
    let _ = std::fs::remove_file(&bad);
}

#[test]
fn an_existing_scenario_is_not_replaced_without_force() {
    let out = std::env::temp_dir().join(format!("flowtank-existing-{}.toml", std::process::id()));
    std::fs::write(&out, "# mine\n").unwrap();
    let run = calibrate("no-such-recording.csv", out.to_str().unwrap(), &[]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("--force"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "# mine\n");
    let _ = std::fs::remove_file(&out);
}

/// Where the result cannot go is found before anything else, the data file included: here
/// the data is malformed too, and the error is about the output folder (a file stands where
/// its folder would be).
#[test]
fn an_output_folder_that_cannot_be_made_is_refused_before_the_data_is_read() {
    let dir = std::env::temp_dir().join(format!("flowtank-nofolder-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let blocker = dir.join("blocker");
    std::fs::write(&blocker, "a file, not a folder").unwrap();
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "c,c,q,q,r,r,e,e\n0,0.9,0,oops,0,0.6,0,0\n").unwrap();
    let out = blocker.join("sub").join("calibrated.toml");
    let run = calibrate(bad.to_str().unwrap(), out.to_str().unwrap(), &[]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("output folder"), "{stderr}");
    assert!(!stderr.contains(":2:"), "the data was read first: {stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
