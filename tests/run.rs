//! End-to-end: `flowtank run` on a shortened campaign writes every output, is deterministic, and
//! its MCAP recordings read back with the Python `mcap` package.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::path::{Path, PathBuf};
use std::process::Command;

const SHORT: &str = r#"
name = "short-campaign"
[[controllers]]
name = "PID"
preset = "paper-pid"
[[controllers]]
name = "PID-LRLES"
preset = "paper-pid-lrles"
[flow]
speeds_cm_s = [0.0, 22.7]
[flow.rom.turbulence]
intensity = 0.02
length_scale_m = 0.05
[sensor.bend]
noise_std_rad = 0.002
[protocol]
trials_per_condition = 1
closed_loop_s = 6.0
rmse_window_s = [2.0, 6.0]
[protocol.warmup]
command = 0.8
min_s = 1.0
max_s = 3.0
[outputs]
scene_rate_hz = 10.0
signal_rate_hz = 100.0
"#;

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flowtank-run-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(scenario: &Path, out: &Path, threads: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--json",
        ])
        .output()
        .unwrap()
}

#[test]
fn a_short_campaign_writes_its_report_and_repeats_bit_for_bit() {
    let dir = folder("campaign");
    let scenario = dir.join("short.toml");
    std::fs::write(&scenario, SHORT).unwrap();
    let (a, b) = (dir.join("a"), dir.join("b"));
    let first = run(&scenario, &a, "2");
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&first.stdout).unwrap();
    assert_eq!(summary["complete"], true);
    assert_eq!(summary["trials"].as_array().unwrap().len(), 4);
    for t in summary["trials"].as_array().unwrap() {
        let rmse = t["rmse_rad"].as_f64().unwrap();
        assert!(rmse > 0.0 && rmse < 0.5, "{t}");
    }
    assert_eq!(summary["comparisons"][0]["n_pairs"], 2);
    check_swimming_metrics(&summary);
    for file in [
        "summary.json",
        "trials.csv",
        "report.md",
        "tracking.png",
        "tracking.svg",
        "error-statistics.png",
        "error-statistics.svg",
        "strouhal.png",
        "strouhal.svg",
    ] {
        assert!(a.join(file).is_file(), "{file} missing");
    }
    let csv = std::fs::read_to_string(a.join("trials.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for column in [
        "flapping_frequency_hz",
        "tail_excursion_m",
        "strouhal",
        "mean_thrust_n",
        "pitch_torque_mean_n_m",
        "pitch_torque_amplitude_n_m",
        "yaw_torque_mean_n_m",
        "yaw_torque_amplitude_n_m",
        "force_torque_saturated_share",
        "torsion_mean_rad",
        "torsion_amplitude_rad",
        "strouhal_note",
        "wake_harmonic_frequencies_hz",
        "wake_harmonic_amplitudes_1_s",
    ] {
        assert!(
            header.contains(&column),
            "trials.csv lacks {column}: {header:?}"
        );
    }
    let report = std::fs::read_to_string(a.join("report.md")).unwrap();
    assert!(
        report.contains("PID-LRLES") && report.contains("(0.025)"),
        "{report}"
    );
    assert!(
        report.contains("## Strouhal number and thrust")
            && report.contains("| 0 | PID | 1 |")
            && report.contains("U = 0: no free stream")
            && report.contains("[strouhal.png](strouhal.png)"),
        "{report}"
    );
    let recordings: Vec<_> = std::fs::read_dir(a.join("recordings"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(recordings.len(), 4);
    // Determinism: another run, on one thread, gives the same per-trial numbers.
    let second = run(&scenario, &b, "1");
    assert!(second.status.success());
    assert_eq!(
        std::fs::read_to_string(a.join("trials.csv")).unwrap(),
        std::fs::read_to_string(b.join("trials.csv")).unwrap()
    );
    // Bit for bit: every f64 of every trial (serde_json writes the shortest exact form).
    let trials = |dir: &Path| -> serde_json::Value {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        v["trials"].clone()
    };
    assert_eq!(trials(&a), trials(&b));
    python_reads_recording(&recordings[0]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The swimming metrics of the short campaign's trials: at 22.7 cm/s the flapping frequency is
/// the rhythm's within the frequency resolution of the window, A_tail lies between 0 and the
/// body length and St is finite and positive; at U = 0 there is no St, and the note says why.
fn check_swimming_metrics(summary: &serde_json::Value) {
    let resolved = &summary["resolved"];
    let window = resolved["protocol"]["rmse_window_s"].as_array().unwrap();
    let resolution_hz = 1.0 / (window[1].as_f64().unwrap() - window[0].as_f64().unwrap());
    let body = &resolved["body"];
    let body_length_m: f64 = [
        "front_cuff_length_m",
        "active_length_m",
        "tail_cuff_length_m",
        "fin_length_m",
    ]
    .iter()
    .map(|k| body[k].as_f64().unwrap())
    .sum();
    for t in summary["trials"].as_array().unwrap() {
        let controller = t["spec"]["controller"].as_u64().unwrap() as usize;
        let rhythm_hz = resolved["controllers"][controller]["rhythm"]["flap_frequency_hz"]
            .as_f64()
            .unwrap();
        let f = t["flapping_frequency_hz"].as_f64().unwrap();
        assert!((f - rhythm_hz).abs() < resolution_hz, "{f} Hz: {t}");
        let excursion = t["tail_excursion_m"].as_f64().unwrap();
        assert!(excursion > 0.0 && excursion < body_length_m, "{t}");
        for key in [
            "mean_thrust_n",
            "pitch_torque_mean_n_m",
            "pitch_torque_amplitude_n_m",
            "yaw_torque_mean_n_m",
            "yaw_torque_amplitude_n_m",
            "force_torque_saturated_share",
        ] {
            assert!(t[key].as_f64().unwrap().is_finite(), "{key}: {t}");
        }
        // the tail's sideways beat loads the mast about z
        assert!(t["yaw_torque_amplitude_n_m"].as_f64().unwrap() > 0.0, "{t}");
        // the body's torsion is reported beside the mast's torques (gravity sags the body out
        // of its bending plane, so even the planar flow twists it a little: the mirror test
        // of cosim/tests/lbm_tank3d.rs checks the twist's physics)
        for key in ["torsion_mean_rad", "torsion_amplitude_rad"] {
            let v = t[key].as_f64().unwrap();
            assert!(v.is_finite() && v.abs() < 1.0, "{key} = {v}: {t}");
        }
        assert!(t["torsion_amplitude_rad"].as_f64().unwrap() >= 0.0, "{t}");
        let speed_cm_s = t["spec"]["flow_speed_cm_s"].as_f64().unwrap();
        if speed_cm_s > 0.0 {
            let st = t["strouhal"].as_f64().unwrap();
            assert!(st.is_finite() && st > 0.0, "{t}");
            let expected = f * excursion / (speed_cm_s / 100.0);
            assert!(
                (st - expected).abs() <= 1e-12 * expected,
                "{st} vs {expected}: {t}"
            );
            assert!(t["strouhal_note"].is_null(), "{t}");
        } else {
            assert!(t["strouhal"].is_null(), "{t}");
            assert_eq!(t["strouhal_note"], "U = 0: no free stream", "{t}");
        }
    }
    for c in summary["conditions"].as_array().unwrap() {
        assert!(c["flapping_frequency_hz"]["mean"].as_f64().is_some(), "{c}");
        assert!(c["mean_thrust_n"]["std"].as_f64().is_some(), "{c}");
        assert_eq!(
            c["strouhal"].is_null(),
            c["flow_speed_cm_s"].as_f64().unwrap() == 0.0,
            "{c}"
        );
    }
}

/// Reads a recording with the Python `mcap` package. CI installs it and sets
/// FLOWTANK_REQUIRE_PYTHON_MCAP=1, so there a missing package fails the test; elsewhere the
/// check is skipped with a message.
fn python_reads_recording(path: &Path) {
    let script = r#"
import json, sys
from mcap.reader import make_reader
counts = {}
first = {}
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    for schema, channel, message in reader.iter_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        if channel.message_encoding == "json" and channel.topic not in first:
            first[channel.topic] = json.loads(message.data)
print(json.dumps({"counts": counts, "first": first}))
"#;
    let out = Command::new("python3")
        .args(["-c", script, path.to_str().unwrap()])
        .output();
    let required = std::env::var("FLOWTANK_REQUIRE_PYTHON_MCAP").is_ok_and(|v| v == "1");
    let out = match out {
        Ok(o) if o.status.success() => o,
        Ok(o) if !required => {
            eprintln!(
                "skipping the Python mcap check: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            return;
        }
        Err(e) if !required => {
            eprintln!("skipping the Python mcap check: {e}");
            return;
        }
        Ok(o) => panic!("python mcap failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => panic!("python3 not found: {e}"),
    };
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let counts = &v["counts"];
    for topic in [
        "/controller",
        "/sensor/bend",
        "/pneumatics",
        "/sensor/force_torque",
        "/body/scene",
    ] {
        assert!(
            counts[topic].as_u64().unwrap_or(0) > 0,
            "no {topic} messages: {v}"
        );
    }
    // The bend sensor runs at 100 Hz: about 100 samples a second over warm-up + closed loop.
    let bend = counts["/sensor/bend"].as_f64().unwrap();
    let controller = counts["/controller"].as_f64().unwrap();
    assert!(
        (bend / controller - 1.0).abs() < 0.05,
        "bend {bend} vs controller {controller} at 100 Hz each"
    );
    assert!(v["first"]["/controller"]["envelope_rad"].is_number());
}

#[test]
fn an_out_of_range_speed_is_refused_with_its_key() {
    let dir = folder("bad-speed");
    let scenario = dir.join("bad.toml");
    std::fs::write(
        &scenario,
        SHORT.replace("speeds_cm_s = [0.0, 22.7]", "speeds_cm_s = [0.0, -3.0]"),
    )
    .unwrap();
    let out = run(&scenario, &dir.join("out"), "1");
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("flow.speeds_cm_s[1]") && stderr.contains(":10:"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// (replace in SHORT, by, expected fragments of the error): plant, flow and protocol errors of
/// `flowtank run`, each naming its key with line and column.
const BAD_RUNS: &[(&str, &str, &[&str])] = &[
    (
        "[sensor.bend]\nnoise_std_rad = 0.002",
        "[sensor.bend]\nnoise_std_rad = -0.002",
        &["sensor.bend.noise_std_rad", ":15:17:"],
    ),
    (
        "[sensor.bend]\nnoise_std_rad = 0.002",
        "[sensor.bend]\nnoise_std_rad = 0.002\n[body]\nfoil_thickness_m = -1.0",
        &["body.foil_thickness_m", ":17:20:"],
    ),
    (
        "[sensor.bend]\nnoise_std_rad = 0.002",
        "[sensor.bend]\nnoise_std_rad = 0.002\n[body]\nfoil_thicknes_m = 1.0",
        &["unknown field `foil_thicknes_m`", ":17:1:"],
    ),
    (
        "[sensor.bend]\nnoise_std_rad = 0.002",
        "[sensor.bend]\nnoise_std_rad = 0.002\n[pneumatics.regulator.disturbance]\nstd_pa = -5.0",
        &["pneumatics.regulator.disturbance.std_pa", ":17:10:"],
    ),
    (
        "[sensor.bend]\nnoise_std_rad = 0.002",
        "[sensor.bend]\nnoise_std_rad = 0.002\n[pneumatics.regulator.disturbance]\ncorrelation_time_s = 0.0",
        &[
            "pneumatics.regulator.disturbance.correlation_time_s",
            ":17:22:",
        ],
    ),
    (
        "name = \"short-campaign\"",
        "name = \"../../etc/evil\"",
        &["name", ":2:8:", "path separator"],
    ),
    (
        "name = \"short-campaign\"",
        "name = \"/tmp/anywhere\"",
        &["name", ":2:8:", "path separator"],
    ),
    (
        "name = \"short-campaign\"",
        "name = \"..\"",
        &["name", ":2:8:", "not a name"],
    ),
    (
        "closed_loop_s = 6.0",
        "closed_loop_s = 1e300",
        &["protocol.closed_loop_s", ":18:17:", "1e300"],
    ),
    (
        "[flow]\n",
        "[body]\ntime_step_s = 10.0\n[flow]\n",
        &["body.time_step_s", ":10:15:"],
    ),
    (
        "noise_std_rad = 0.002",
        "noise_std_rad = 1e6",
        &["sensor.bend.noise_std_rad", ":15:17:"],
    ),
    (
        "[flow]\n",
        "[reference]\namplitude_rad = 100.0\n[flow]\n",
        &["reference.amplitude_rad", ":10:17:"],
    ),
    (
        "command = 0.8",
        "command = 50.0",
        &["protocol.warmup.command", ":21:11:"],
    ),
    (
        "name = \"PID-LRLES\"\npreset = \"paper-pid-lrles\"",
        "name = \"PID\"\npreset = \"paper-pid-lrles\"",
        &["controllers[1].name", ":7:8:"],
    ),
    (
        "speeds_cm_s = [0.0, 22.7]",
        "speeds_cm_s = [0.0, 0.0]",
        &["flow.speeds_cm_s[1]", "also"],
    ),
    (
        "rmse_window_s = [2.0, 6.0]",
        "rmse_window_s = [2.0, 6.0, 7.0]",
        &["protocol.rmse_window_s", "two values"],
    ),
    (
        "intensity = 0.02",
        "intensity = 2.0",
        &["flow.rom.turbulence.intensity", ":12:13:"],
    ),
    (
        "rmse_window_s = [2.0, 6.0]",
        "rmse_window_s = [6.0, 2.0]",
        &["protocol.rmse_window_s", ":19:17:"],
    ),
    (
        "trials_per_condition = 1",
        "trials_per_condition = 0",
        &["protocol.trials_per_condition", ":17:24:"],
    ),
    (
        "max_s = 3.0",
        "max_s = 0.5",
        &["protocol.warmup.max_s", ":23:9:"],
    ),
    (
        "[flow]\n",
        "[control]\nrate_hz = 1e12\n[flow]\n",
        &["control.rate_hz", "(0, 100000] Hz"],
    ),
    (
        "[flow]\n",
        "[control]\nrate_hz = 1.0\n[flow]\n",
        &["control.rate_hz", "fewer than twice a period"],
    ),
    (
        "[flow]\n",
        "[rhythm]\nflap_frequency_hz = 1e-6\n[flow]\n",
        &["rhythm.flap_frequency_hz", "at most 10000000"],
    ),
    (
        "trials_per_condition = 1",
        "trials_per_condition = 100000000",
        &["protocol.trials_per_condition", "at most 100000"],
    ),
    (
        "scene_rate_hz = 10.0",
        "scene_rate_hz = 0.0",
        &["outputs.scene_rate_hz"],
    ),
    (
        "signal_rate_hz = 100.0",
        "signal_rate_hz = nan",
        &["outputs.signal_rate_hz"],
    ),
    (
        "[flow]\n",
        "[body]\ntime_step_s = 1.5e-3\n[flow]\n",
        &["body.time_step_s", "integer multiples"],
    ),
];

#[test]
fn bad_plant_flow_and_protocol_values_are_refused_with_their_keys() {
    let dir = folder("bad-values");
    for (i, (from, to, fragments)) in BAD_RUNS.iter().enumerate() {
        assert!(SHORT.contains(from), "{from}");
        let scenario = dir.join(format!("bad-{i}.toml"));
        std::fs::write(&scenario, SHORT.replacen(from, to, 1)).unwrap();
        let out = run(&scenario, &dir.join("out"), "1");
        assert_eq!(
            out.status.code(),
            Some(2),
            "{to}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        for f in *fragments {
            assert!(stderr.contains(f), "for `{to}` expected `{f}` in: {stderr}");
        }
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The short campaign with a closed loop long enough (60 s, about a second of wall time per
/// trial) to be killed between two trials.
fn long_campaign() -> String {
    SHORT
        .replace("closed_loop_s = 6.0", "closed_loop_s = 60.0")
        .replace("rmse_window_s = [2.0, 6.0]", "rmse_window_s = [2.0, 60.0]")
}

fn trial_rows(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("trials.csv"))
        .unwrap_or_default()
        .lines()
        .skip(1)
        .map(str::to_owned)
        .collect()
}

fn resume(dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args([
            "run",
            "--resume",
            dir.to_str().unwrap(),
            "--threads",
            "1",
            "--json",
        ])
        .output()
        .unwrap()
}

#[test]
fn a_killed_run_keeps_its_finished_trials_and_a_resume_completes_it_as_if_uninterrupted() {
    let dir = folder("resume");
    let scenario = dir.join("long.toml");
    std::fs::write(&scenario, long_campaign()).unwrap();
    let whole = dir.join("whole");
    assert!(run(&scenario, &whole, "1").status.success());
    let expected = trial_rows(&whole);
    assert_eq!(expected.len(), 4);
    // SIGKILL as soon as the first trial is in the journal
    let killed = dir.join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            killed.to_str().unwrap(),
        ])
        .args(["--threads", "1", "--json"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let first = killed.join("journal").join("trial-000000.json");
    let start = std::time::Instant::now();
    while !first.exists() && start.elapsed().as_secs() < 300 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    let _ = child.wait();
    assert!(first.exists(), "the first trial never reached the journal");
    let kept = trial_rows(&killed);
    assert!(!kept.is_empty(), "trials.csv lost the finished trial");
    for row in &kept {
        assert!(
            expected.contains(row),
            "{row} is not the uninterrupted run's"
        );
    }
    // summary.json follows the journal: the finished trials, the run not complete
    let partial: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(killed.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(partial["complete"], false);
    assert_eq!(partial["running"], true);
    assert_eq!(partial["trials"].as_array().unwrap().len(), kept.len());
    // no recording under its final name that a reader cannot open
    for e in std::fs::read_dir(killed.join("recordings")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "mcap") {
            python_reads_recording(&p);
        }
    }
    let resumed = resume(&killed);
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert_eq!(trial_rows(&killed), expected);
    let trials = |d: &Path| -> serde_json::Value {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(v["complete"], true);
        v["trials"].clone()
    };
    assert_eq!(trials(&killed), trials(&whole));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_resume_refuses_a_journal_that_is_not_its_scenarios() {
    let dir = folder("resume-mismatch");
    let scenario = dir.join("short.toml");
    std::fs::write(&scenario, SHORT).unwrap();
    let out = dir.join("out");
    assert!(run(&scenario, &out, "1").status.success());
    // the scenario in the journal changed after its trials ran: another seed
    let journal_scenario = out.join("journal").join("scenario.toml");
    let text = std::fs::read_to_string(&journal_scenario).unwrap();
    std::fs::write(&journal_scenario, format!("{text}\n[seeds]\nbase = 99\n")).unwrap();
    let r = resume(&out);
    assert_eq!(r.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(stderr.contains("does not match"), "{stderr}");
    // a folder without a journal
    let r = resume(&dir);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--resume"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Mounts a tmpfs of `size` at `dir` (root on Linux); None where this machine does not allow
/// it, unless CI requires the check (FLOWTANK_REQUIRE_TMPFS=1).
fn small_disk(dir: &Path, size: &str) -> Option<()> {
    std::fs::create_dir_all(dir).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
        .arg(dir)
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        assert!(
            std::env::var("FLOWTANK_REQUIRE_TMPFS").as_deref() != Ok("1"),
            "cannot mount a tmpfs at {} (FLOWTANK_REQUIRE_TMPFS=1)",
            dir.display()
        );
        eprintln!("skipped: this machine cannot mount a tmpfs");
        return None;
    }
    Some(())
}

#[test]
fn a_full_disk_marks_the_trials_it_cost_says_why_once_and_a_resume_completes_the_run() {
    let dir = folder("full-disk");
    let scenario = dir.join("short.toml");
    let text = SHORT
        .replace("closed_loop_s = 6.0", "closed_loop_s = 20.0")
        .replace("rmse_window_s = [2.0, 6.0]", "rmse_window_s = [2.0, 20.0]");
    std::fs::write(&scenario, &text).unwrap();
    let whole = dir.join("whole");
    assert!(run(&scenario, &whole, "1").status.success());
    // 2 MB holds the first trial's recording (about 0.8 MB) and not the other three's
    let disk = dir.join("disk");
    if small_disk(&disk, "2m").is_none() {
        return;
    }
    let out = disk.join("out");
    let full = run(&scenario, &out, "1");
    let stderr = String::from_utf8_lossy(&full.stderr).to_string();
    let unmount = || {
        let _ = Command::new("umount").arg(&disk).status();
    };
    let checks = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        assert!(!full.status.success(), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        // one line per lost file, the OS error said once in it
        let lost: Vec<&str> = stderr
            .lines()
            .filter(|l| l.contains("No space left on device"))
            .collect();
        assert!(!lost.is_empty(), "{stderr}");
        for line in &lost {
            assert_eq!(line.matches("No space left on device").count(), 1, "{line}");
        }
        // every finished result kept; the trials whose recording was lost say so; the run is
        // not complete; no recording under its final name that a reader cannot open
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["complete"], false, "{summary}");
        let trials = summary["trials"].as_array().unwrap();
        assert_eq!(trials.len(), 4);
        assert!(trials.iter().any(|t| !t["recording_error"].is_null()));
        for t in trials {
            assert_eq!(t["status"], "completed");
        }
        for e in std::fs::read_dir(out.join("recordings")).unwrap() {
            let p = e.unwrap().path();
            assert!(
                p.extension().is_some_and(|x| x == "mcap"),
                "{}",
                p.display()
            );
            python_reads_recording(&p);
        }
        for e in std::fs::read_dir(&out).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            assert!(
                !name.ends_with(".tmp") && !name.contains(".partial"),
                "{name}"
            );
        }
        // space comes back: the resume reruns what was lost and equals the uninterrupted run
        assert!(
            Command::new("mount")
                .args(["-o", "remount,size=40m"])
                .arg(&disk)
                .status()
                .unwrap()
                .success()
        );
        let resumed = resume(&out);
        assert!(
            resumed.status.success(),
            "{}",
            String::from_utf8_lossy(&resumed.stderr)
        );
        assert_eq!(trial_rows(&out), trial_rows(&whole));
        let done: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(done["complete"], true);
        assert_eq!(
            std::fs::read_dir(out.join("recordings")).unwrap().count(),
            4
        );
    }));
    unmount();
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(e) = checks {
        std::panic::resume_unwind(e);
    }
}

#[test]
fn a_new_run_in_a_used_folder_leaves_none_of_the_earlier_runs_recordings() {
    let dir = folder("reuse");
    let four = dir.join("four.toml");
    std::fs::write(&four, SHORT).unwrap();
    let two = dir.join("two.toml");
    std::fs::write(&two, SHORT.replace("[0.0, 22.7]", "[0.0]")).unwrap();
    let out = dir.join("out");
    assert!(run(&four, &out, "2").status.success());
    let recordings = || std::fs::read_dir(out.join("recordings")).unwrap().count();
    assert_eq!(recordings(), 4);
    // an earlier run's stray partial recording, as a kill leaves it
    std::fs::write(
        out.join("recordings/trial-009-pid-0.0cm_s-rep0.mcap.partial"),
        b"",
    )
    .unwrap();
    assert!(run(&two, &out, "2").status.success());
    assert_eq!(recordings(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}
