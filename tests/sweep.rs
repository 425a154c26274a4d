//! End-to-end: `flowtank sweep plan | run | status` on short reduced-order trials.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn flowtank(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args(args)
        .output()
        .expect("the flowtank binary runs")
}

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not one JSON document ({e}): {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

/// A fresh folder under the target directory.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("sweep-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The paper's campaign cut to one repetition of `closed_loop_s` seconds after a 1 s warm-up,
/// without recordings, with `sweep` appended.
fn scenario(dir: &Path, closed_loop_s: f64, sweep: &str) -> PathBuf {
    let text = include_str!("../scenarios/paper-flow-sweep.toml")
        .replace("trials_per_condition = 5", "trials_per_condition = 1")
        .replace(
            "closed_loop_s = 30.0",
            &format!("closed_loop_s = {closed_loop_s:.1}"),
        )
        .replace("rmse_window_s = [10.0, 30.0]", "rmse_window_s = [0.5, 2.0]")
        .replace("min_s = 10.0 ", "min_s = 1.0 ")
        .replace("max_s = 10.0", "max_s = 1.0")
        .replace("mcap = true", "mcap = false");
    assert!(text.contains("closed_loop_s = ") && !text.contains("mcap = true"));
    let path = dir.join("sweep.toml");
    std::fs::write(&path, format!("{text}\n[sweep]\n{sweep}")).unwrap();
    path
}

const TWO_BY_TWO: &str =
    "\"reference.amplitude_rad\" = [0.1, 0.15]\n\"flow.speeds_cm_s\" = [[0.0], [22.7]]\n";

fn status(dir: &Path) -> serde_json::Value {
    let out = flowtank(&["sweep", "status", dir.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{out:?}");
    json(&out)
}

#[test]
fn a_sweep_plans_one_unit_per_point_runs_each_with_its_values_and_a_rerun_skips_the_finished() {
    let root = scratch("two-by-two");
    let file = scenario(&root, 2.0, TWO_BY_TWO);
    let dir = root.join("plan");
    let d = dir.to_str().unwrap();
    let out = flowtank(&[
        "sweep",
        "plan",
        file.to_str().unwrap(),
        "--out",
        d,
        "--json",
    ]);
    assert!(out.status.success(), "{out:?}");
    let plan = json(&out);
    assert_eq!(plan["units"], 4);
    // two controllers at the one speed of each unit
    assert_eq!(plan["trials"], 8);
    assert!(plan["estimated_total_s"].as_f64().unwrap() > 0.0);
    assert_eq!(status(&dir)["missing"].as_array().unwrap().len(), 4);

    let out = flowtank(&["sweep", "run", d, "--json"]);
    assert!(out.status.success(), "{out:?}");
    let s = status(&dir);
    assert_eq!(s["finished"], 4, "{s}");
    // the first axis slowest: unit 1 is (0.1 rad, 22.7 cm/s), unit 2 (0.15 rad, 0 cm/s)
    for (unit, amplitude, speed) in [(1, "0.1", 22.7), (2, "0.15", 0.0)] {
        let u = dir.join("units").join(format!("{unit:05}"));
        let text = std::fs::read_to_string(u.join("scenario.toml")).unwrap();
        assert!(
            text.contains(&format!("amplitude_rad = {amplitude}\n")),
            "{text}"
        );
        let csv = std::fs::read_to_string(u.join("trials.csv")).unwrap();
        let rows: Vec<&str> = csv.lines().skip(1).collect();
        assert_eq!(rows.len(), 2, "{csv}");
        for row in rows {
            let written: f64 = row.split(',').nth(1).unwrap().parse().unwrap();
            assert_eq!(written, speed, "{row}");
            assert!(row.contains(",completed,"), "{row}");
        }
    }
    // a rerun runs nothing: every unit's record stays as it was
    let record = |u: usize| {
        std::fs::read(dir.join("units").join(format!("{u:05}")).join("unit.json")).unwrap()
    };
    let before: Vec<Vec<u8>> = (0..4).map(record).collect();
    let out = flowtank(&["sweep", "run", d, "--json"]);
    assert!(out.status.success(), "{out:?}");
    assert_eq!(before, (0..4).map(record).collect::<Vec<_>>());
    // planning the same scenario into the same folder keeps it; another is refused
    let again = flowtank(&[
        "sweep",
        "plan",
        file.to_str().unwrap(),
        "--out",
        d,
        "--json",
    ]);
    assert!(again.status.success(), "{again:?}");
    assert_eq!(status(&dir)["finished"], 4);
    let other = scenario(&root, 2.0, "\"reference.amplitude_rad\" = [0.12]\n");
    let refused = flowtank(&["sweep", "plan", other.to_str().unwrap(), "--out", d]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("another sweep"));
}

#[test]
fn a_unit_gives_the_same_numbers_whatever_the_order_the_threads_and_the_workers() {
    let root = scratch("determinism");
    let file = scenario(&root, 2.0, TWO_BY_TWO);
    let (a, b) = (root.join("a"), root.join("b"));
    for dir in [&a, &b] {
        let out = flowtank(&[
            "sweep",
            "plan",
            file.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{out:?}");
    }
    // a: two workers over all units; b: one unit at a time, last first, one thread each
    let out = flowtank(&["sweep", "run", a.to_str().unwrap(), "--jobs", "2"]);
    assert!(out.status.success(), "{out:?}");
    for unit in (0..4).rev() {
        let out = flowtank(&[
            "sweep",
            "run",
            b.to_str().unwrap(),
            "--unit",
            &unit.to_string(),
            "--threads",
            "1",
        ]);
        assert!(out.status.success(), "{out:?}");
    }
    for unit in 0..4 {
        let read = |dir: &Path| {
            std::fs::read_to_string(
                dir.join("units")
                    .join(format!("{unit:05}"))
                    .join("trials.csv"),
            )
            .unwrap()
        };
        assert_eq!(read(&a), read(&b), "unit {unit}");
    }
    // and the gathered outputs are the same bytes
    for dir in [&a, &b] {
        let out = flowtank(&["sweep", "gather", dir.to_str().unwrap()]);
        assert!(out.status.success(), "{out:?}");
    }
    for file in [
        "trials.csv",
        "summary.json",
        "report.md",
        "figures/rmse_over_reference_amplitude_rad.svg",
    ] {
        let read = |dir: &Path| std::fs::read(dir.join("gathered").join(file)).unwrap();
        assert_eq!(read(&a), read(&b), "{file}");
    }
}

#[test]
fn gather_merges_every_units_trials_after_its_axis_values_and_tabulates_each_axis() {
    let root = scratch("gather");
    let file = scenario(&root, 2.0, TWO_BY_TWO);
    let dir = root.join("plan");
    let d = dir.to_str().unwrap();
    assert!(
        flowtank(&["sweep", "plan", file.to_str().unwrap(), "--out", d])
            .status
            .success()
    );
    // not finished: refused, naming the count
    let early = flowtank(&["sweep", "gather", d]);
    assert!(!early.status.success());
    assert!(String::from_utf8_lossy(&early.stderr).contains("4 of 4 units are not finished"));
    assert!(
        flowtank(&["sweep", "run", d, "--unit", "1"])
            .status
            .success()
    );
    let partial = flowtank(&["sweep", "gather", d, "--partial"]);
    assert!(partial.status.success(), "{partial:?}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("gathered/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["units_absent"], serde_json::json!([0, 2, 3]));
    assert!(flowtank(&["sweep", "run", d]).status.success());
    assert!(flowtank(&["sweep", "gather", d]).status.success());
    let csv = std::fs::read_to_string(dir.join("gathered/trials.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("unit,reference.amplitude_rad,flow.speeds_cm_s,index,"),
        "{header}"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // two controllers in each of the four units, in unit order, each row its unit's own
    assert_eq!(rows.len(), 8);
    for (k, row) in rows.iter().enumerate() {
        let unit = k / 2;
        assert_eq!(row[0], unit.to_string());
        assert_eq!(row[1], ["0.1", "0.1", "0.15", "0.15"][unit]);
        assert_eq!(row[2], ["[0.0]", "[22.7]", "[0.0]", "[22.7]"][unit]);
        let own = std::fs::read_to_string(dir.join(format!("units/{unit:05}/trials.csv"))).unwrap();
        let rest = row[3..].join(",");
        assert!(own.lines().any(|l| l == rest), "{rest}");
    }
    // the per-axis mean of a controller is the mean of its trials at that value
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("gathered/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["complete"], true);
    let rmse = |unit: usize, controller: &str| -> f64 {
        let row = rows
            .iter()
            .find(|r| r[0] == unit.to_string() && r[5] == controller)
            .unwrap();
        row[10].parse().unwrap()
    };
    assert!(header.split(',').nth(10) == Some("rmse_rad"), "{header}");
    let cell = &summary["per_axis"][0]["rows"][1]["metrics"]["rmse_rad"][0];
    assert_eq!(cell["controller"], "PID");
    assert_eq!(cell["trials"], 2);
    let expected = (rmse(2, "PID") + rmse(3, "PID")) / 2.0;
    let mean = cell["mean"].as_f64().unwrap();
    // trials.csv rounds to 6 decimals
    assert!((mean - expected).abs() < 1e-6, "{mean} vs {expected}");
    let report = std::fs::read_to_string(dir.join("gathered/report.md")).unwrap();
    assert!(
        report.contains("## RMSE [rad] over `flow.speeds_cm_s`"),
        "{report}"
    );
    assert!(
        dir.join("gathered/figures/rmse_over_flow_speeds_cm_s.png")
            .exists()
    );
}

#[test]
fn an_unknown_key_or_a_bad_value_is_refused_by_its_line_before_anything_is_planned() {
    let root = scratch("refused");
    for (sweep, says) in [
        (
            "\"reference.amplitude_radd\" = [0.1]\n",
            "unknown field `amplitude_radd`",
        ),
        (
            "\"reference.amplitude_rad\" = [0.1, -5.0]\n",
            "reference.amplitude_rad = -5.0",
        ),
        (
            "\"flow.speeds_cm_s\" = [[0.0], 22.7]\n",
            "expected a sequence",
        ),
        ("\"controllers[7].name\" = [\"x\"]\n", "past the end"),
    ] {
        let file = scenario(&root, 2.0, sweep);
        let dir = root.join("plan");
        let out = flowtank(&[
            "sweep",
            "plan",
            file.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(!out.status.success(), "{sweep}");
        let err = String::from_utf8_lossy(&out.stderr);
        let text = std::fs::read_to_string(&file).unwrap();
        let line = text
            .lines()
            .position(|l| l.starts_with(sweep.split(" =").next().unwrap()))
            .unwrap()
            + 1;
        assert!(err.contains(&format!("sweep.toml:{line}:1:")), "{err}");
        assert!(err.contains(says), "{sweep}: {err}");
        assert!(!dir.exists(), "nothing is planned");
    }
    // `flowtank run` of a sweep refuses a bad value the same way, planning nothing
    let file = scenario(&root, 2.0, "\"reference.amplitude_rad\" = [0.1, -5.0]\n");
    let run_dir = root.join("run");
    let out = flowtank(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        run_dir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("reference.amplitude_rad = -5.0"), "{err}");
    assert!(!run_dir.exists(), "nothing is planned");
}

#[test]
fn a_killed_unit_leaves_no_result_and_the_next_run_completes_it() {
    let root = scratch("killed");
    // one unit long enough to be killed mid-trial
    let file = scenario(&root, 20.0, "\"reference.amplitude_rad\" = [0.1]\n");
    let dir = root.join("plan");
    let d = dir.to_str().unwrap();
    let out = flowtank(&["sweep", "plan", file.to_str().unwrap(), "--out", d]);
    assert!(out.status.success(), "{out:?}");
    let mut child = Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args(["sweep", "run", d, "--unit", "0"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(400));
    child.kill().unwrap();
    let _ = child.wait();
    assert!(
        !dir.join("units/00000").exists(),
        "no result from a killed run"
    );
    assert_eq!(status(&dir)["missing"], serde_json::json!([0]));
    let out = flowtank(&["sweep", "run", d, "--json"]);
    assert!(out.status.success(), "{out:?}");
    assert_eq!(status(&dir)["finished"], 1);
    // what the killed run left is removed
    let left: Vec<String> = std::fs::read_dir(dir.join("units"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["00000"]);
}

#[test]
fn bench_sweep_reports_a_speed_up_and_the_same_numbers_from_one_worker_and_from_all() {
    let out = flowtank(&["bench", "sweep", "--steps", "2", "--json"]);
    assert!(out.status.success(), "{out:?}");
    let v = json(&out);
    assert_eq!(v["identical_results"], true, "{v}");
    assert_eq!(v["units"], 2);
    let speedup = v["value"].as_f64().unwrap();
    assert!(speedup.is_finite() && speedup > 0.0, "{v}");
    let busy = v["cpu_utilisation_all_workers"].as_f64().unwrap();
    // CPU time over wall time times cores cannot exceed 1 (a little for clock granularity)
    assert!(busy > 0.0 && busy <= 1.05, "{v}");
}

#[test]
fn run_of_a_sweep_scenario_plans_runs_and_gathers_it_in_its_folder_and_a_rerun_completes_it() {
    let root = scratch("run");
    let file = scenario(&root, 2.0, TWO_BY_TWO);
    let dir = root.join("out");
    let d = dir.to_str().unwrap();
    let out = flowtank(&["run", file.to_str().unwrap(), "--out", d, "--json"]);
    assert!(out.status.success(), "{out:?}");
    let report = json(&out);
    assert_eq!(report["sweep"]["units"], 4);
    assert_eq!(report["sweep"]["finished"], 4);
    for name in ["plan.json", "trials.csv", "summary.json", "report.md"] {
        assert!(dir.join(name).is_file(), "{name} missing");
    }
    // what it gathered is what `sweep gather` gathers from the same folder
    assert!(
        flowtank(&[
            "sweep",
            "gather",
            d,
            "--out",
            root.join("g").to_str().unwrap()
        ])
        .status
        .success()
    );
    let trials = std::fs::read(dir.join("trials.csv")).unwrap();
    assert_eq!(trials, std::fs::read(root.join("g/trials.csv")).unwrap());
    // a unit lost (a killed run) is run again by the same command, the rest kept
    let kept = std::fs::read(dir.join("units/00002/trials.csv")).unwrap();
    std::fs::remove_dir_all(dir.join("units/00001")).unwrap();
    let again = flowtank(&["run", file.to_str().unwrap(), "--out", d, "--json"]);
    assert!(again.status.success(), "{again:?}");
    assert_eq!(json(&again)["sweep"]["finished"], 4);
    assert_eq!(
        std::fs::read(dir.join("units/00002/trials.csv")).unwrap(),
        kept
    );
    assert_eq!(std::fs::read(dir.join("trials.csv")).unwrap(), trials);
    // --resume on the folder completes it too
    let resumed = flowtank(&["run", "--resume", d, "--json"]);
    assert!(resumed.status.success(), "{resumed:?}");
    // another scenario into the same folder is refused, not mixed in
    let other = scenario(&root, 3.0, TWO_BY_TWO);
    let refused = flowtank(&["run", other.to_str().unwrap(), "--out", d]);
    assert!(!refused.status.success());
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("another sweep"),
        "{refused:?}"
    );
}
