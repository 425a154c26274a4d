//! End-to-end: run the `flowtank` binary and read what it prints.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::io::Write;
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
            "stdout is not one JSON document ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

fn scenario_file(text: &str) -> tempfile_path::TempScenario {
    tempfile_path::TempScenario::new(text)
}

/// A scenario file in the target directory that removes itself.
mod tempfile_path {
    use super::*;
    use std::path::PathBuf;
    use std::sync::atomic::{AtomicUsize, Ordering};

    pub struct TempScenario(pub PathBuf);

    static COUNTER: AtomicUsize = AtomicUsize::new(0);

    impl TempScenario {
        pub fn new(text: &str) -> Self {
            let n = COUNTER.fetch_add(1, Ordering::SeqCst);
            let path = std::env::temp_dir()
                .join(format!("flowtank-cli-test-{}-{n}.toml", std::process::id()));
            let mut f = std::fs::File::create(&path).expect("temp file");
            f.write_all(text.as_bytes()).expect("write");
            Self(path)
        }
        pub fn arg(&self) -> &str {
            self.0.to_str().expect("utf-8 path")
        }
    }

    impl Drop for TempScenario {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }
}

#[test]
fn report_json_has_the_pre_validation_keys_and_the_known_leaky_integrator_figures() {
    let out = flowtank(&[
        "controller",
        "report",
        "--preset",
        "paper-pid-lrles",
        "--json",
    ]);
    assert!(out.status.success());
    let v = json(&out);
    assert_eq!(v["lc_states"], 21);
    assert!(v["q_pi_max_real_root"].as_f64().unwrap() < 0.0);
    assert!(v["discrete_pole_radius"].as_f64().unwrap() < 1.0);
    assert!((v["lc_dc_gain"].as_f64().unwrap() - 108.9).abs() < 1e-6);
    let harmonics = v["harmonics"].as_array().unwrap();
    assert_eq!(harmonics.len(), 6);
    assert_eq!(harmonics[1]["k"], 1);
    assert!((harmonics[1]["gain"].as_f64().unwrap() - 1.076).abs() < 2e-3);
    assert!(harmonics[1]["phase_rad"].is_number());
    assert_eq!(v["learns_fundamental"], false);
    // The report names designs that restore the learning gain, among them p = 1, m = 7.
    let suggestions = v["suggestions"].as_array().unwrap();
    assert!(
        suggestions
            .iter()
            .any(|s| s["memory_cycles"] == 1 && s["pade_order"] == 7)
    );
}

#[test]
fn report_of_the_shipped_scenario_analyses_its_pid_lrles_entry() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/controller-gains.toml"
    );
    let out = flowtank(&["controller", "report", "--scenario", path, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    assert_eq!(v["name"], "PID-LRLES");
    assert_eq!(v["lc_states"], 21);
    let pid = flowtank(&[
        "controller",
        "report",
        "--scenario",
        path,
        "--controller",
        "PID",
        "--json",
    ]);
    let v = json(&pid);
    assert_eq!(v["kind"], "pid");
    assert_eq!(v["f_forms"].as_array().unwrap().len(), 2);
}

/// (scenario text, expected fragments of the error message)
const MALFORMED: &[(&str, &[&str])] = &[
    (
        "[reference]\nperiod_s = 30.0\nperoid = 1\n",
        &[":3:1:", "unknown field `peroid`"],
    ),
    (
        "[[controllers]]\npreset = \"paper-pid\"\nkp_typo = 1.0\n",
        &[":3:1:", "kp_typo"],
    ),
    (
        "[[controllers]]\npreset = \"no-such\"\n",
        &[":2:10:", "controllers[0].preset", "unknown preset"],
    ),
    (
        "[[controllers]]\nkind = \"pid-lrles\"\n[controllers.learning]\ncycle_weights = [0.3, 0.2, 0.4]\n",
        &[
            ":4:17:",
            "controllers[0].learning.cycle_weights",
            "sum to 0.9",
        ],
    ),
    (
        "[[controllers]]\nkind = \"pid-lrles\"\n[controllers.learning]\npade_order = 8\n",
        &[":4:14:", "pade_order", "-108.9"],
    ),
    (
        "[[controllers]]\nkind = \"pid-lrles\"\n[controllers.learning]\nfilter_beta = 1.5\n",
        &[":4:15:", "filter_beta", "(0, 1]"],
    ),
    (
        "[[controllers]]\nkind = \"pid\"\nKi = -0.2\n",
        &[":3:6:", "controllers[0].Ki"],
    ),
    (
        "[[controllers]]\nkind = \"pid-lrles\"\n[controllers.learning]\nfilter_beta = 1.0\n",
        &[":3:1:", "controllers[0].learning", "s = 0"],
    ),
    (
        "[reference]\nperiod_s = 0.0\n[[controllers]]\npreset = \"paper-pid\"\n",
        &[":2:12:", "reference.period_s", "> 0 s"],
    ),
    (
        "[rhythm]\nduty_cycle = 0.4\nco_contraction = 0.5\n[[controllers]]\npreset = \"paper-pid\"\n",
        &[":3:18:", "rhythm.co_contraction"],
    ),
    (
        "[control]\nrate_hz = -5.0\n[[controllers]]\npreset = \"paper-pid\"\n",
        &[":2:11:", "control.rate_hz"],
    ),
    (
        "[control]\ncommand = { min = 1.0, max = 0.5 }\n[[controllers]]\npreset = \"paper-pid\"\n",
        &["control.command.min"],
    ),
    (
        "[[controllers]]\nkind = \"pid\"\nKp = 1.0\nkp = 1.0\n",
        &["controllers[0]", "either in e-form"],
    ),
    (
        "[[controllers]]\nname = \"x\"\n",
        &["controllers[0]", "give a `preset` or a `kind`"],
    ),
    ("reference = 3\n", &[":1:13:", "invalid type"]),
];

#[test]
fn each_malformed_scenario_gets_an_error_naming_the_key_line_and_column() {
    for (text, fragments) in MALFORMED {
        let file = scenario_file(text);
        let out = flowtank(&["controller", "report", "--scenario", file.arg()]);
        assert_eq!(out.status.code(), Some(2), "{text}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        for fragment in *fragments {
            assert!(
                stderr.contains(fragment),
                "for\n{text}\nexpected `{fragment}` in: {stderr}"
            );
        }
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn validate_controller_suite_passes_and_prints_the_case_schema() {
    let out = flowtank(&["validate", "--suite", "controller", "--quick", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let v = json(&out);
    let cases = v["cases"].as_array().unwrap();
    assert!(cases.len() > 20);
    for c in cases {
        for key in [
            "suite",
            "case",
            "quantity",
            "reference",
            "measured",
            "tolerance",
            "unit",
            "pass",
        ] {
            assert!(c.get(key).is_some(), "case lacks `{key}`: {c}");
        }
        assert_eq!(c["pass"], true, "{c}");
    }
    let unknown = flowtank(&["validate", "--suite", "nope"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("suites: controller"));
}

#[test]
fn controller_bench_reports_ns_per_step() {
    let out = flowtank(&["bench", "controller", "--steps", "20000", "--json"]);
    assert!(out.status.success());
    let v = json(&out);
    assert_eq!(v["bench"], "controller");
    assert_eq!(v["metric"], "ns_per_step");
    assert_eq!(v["unit"], "ns");
    assert!(v["value"].as_f64().unwrap() > 0.0);
}

/// The DMD benchmark on a short stack: the synthetic field's two oscillations (rank 4 under
/// 1 % noise) and the peak memory it reports.
#[test]
fn dmd_bench_reports_seconds_and_the_rank_of_its_field() {
    let out = flowtank(&["bench", "dmd", "--steps", "40", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    assert_eq!(v["bench"], "dmd");
    assert_eq!(v["unit"], "s");
    assert_eq!(v["frames"], 40);
    assert_eq!(v["rank"], 4, "{v}");
    assert!(v["value"].as_f64().unwrap() > 0.0);
}

#[test]
fn presets_list_the_paper_gains() {
    let out = flowtank(&["controller", "presets", "--json"]);
    let v = json(&out);
    let names: Vec<_> = v["presets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_owned())
        .collect();
    assert!(
        names.contains(&"paper-pid".to_owned()) && names.contains(&"paper-pid-lrles".to_owned())
    );
}

#[test]
fn lbm_bench_reports_the_headline_and_every_case() {
    let out = flowtank(&["bench", "lbm", "--steps", "1", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    assert_eq!(v["bench"], "lbm");
    assert!(v["mlups"].as_f64().unwrap() > 0.0);
    let fraction = v["roofline_fraction"].as_f64().unwrap();
    assert!(fraction > 0.0 && fraction.is_finite());
    assert_eq!(v["bytes_per_update"], 72); // 9 reads + 9 writes of f32
    assert!(v["cases"].as_array().unwrap().len() >= 4);
}

#[test]
fn validate_study_prints_one_row_per_speed_with_both_models_and_the_theories() {
    let out = flowtank(&[
        "validate",
        "--study",
        "rom-cross-check",
        "--quick",
        "--cells-across",
        "60",
        "--startup-periods",
        "1",
        "--measured-periods",
        "1",
        "--speeds-cm-s",
        "0,22.7",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    assert_eq!(v["study"], "rom-cross-check");
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert!((rows[1]["speed_m_s"].as_f64().unwrap() - 0.227).abs() < 1e-12);
    // 0.6 m across 60 cells
    assert!((rows[0]["dx_m"].as_f64().unwrap() - 0.01).abs() < 1e-12);
    for r in rows {
        for key in [
            "rom_lateral_amplitude_n",
            "lbm_lateral_amplitude_n",
            "strip_theory_n",
        ] {
            let f = r[key].as_f64().unwrap();
            assert!(f.is_finite() && f > 0.0, "{key} = {f}");
        }
    }
}

#[test]
fn validate_refuses_an_unknown_study_and_study_settings_without_a_study() {
    let out = flowtank(&["validate", "--study", "no-such-study"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("rom-cross-check"));
    let out = flowtank(&["validate", "--cells-across", "60"]);
    assert_eq!(out.status.code(), Some(2));
    let out = flowtank(&["validate", "--study", "rom-cross-check", "--suite", "fsi"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn snapshots_larger_than_the_disk_are_refused_by_key_before_anything_runs() {
    // 600 x 300 cells at 1 kHz for an hour: 1.0e13 bytes of .npy stacks
    let file = scenario_file(
        "name = \"too-many-snapshots\"\n[[controllers]]\nname = \"PID\"\npreset = \"paper-pid\"\n\
         [flow]\nmodel = \"lbm\"\nspeeds_cm_s = [0.0]\n[flow.lbm]\nbackend = \"cpu\"\n\
         cells_across = 300\n[body]\ntime_step_s = 0.001\n[protocol]\nclosed_loop_s = 3600.0\n\
         [outputs]\nsnapshot_rate_hz = 1000.0\n",
    );
    let out_dir = std::env::temp_dir().join(format!(
        "flowtank-cli-test-{}-snapshots",
        std::process::id()
    ));
    let out = flowtank(&["run", file.arg(), "--out", out_dir.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("`outputs.snapshot_rate_hz`"), "{stderr}");
    assert!(stderr.contains(":16:20:"), "{stderr}");
    assert!(
        stderr.contains("bytes") && stderr.contains("free"),
        "{stderr}"
    );
    assert!(!out_dir.exists());
}

/// `bench fsi --profile` on the quick tank: every lattice step of a body step goes through
/// the sweep, the immersed boundary's forcing and the boundary pass once, the rod steps once
/// per body step, and the parts never overlap (their shares add up to at most the whole).
#[test]
fn fsi_bench_profile_counts_each_part_once_per_step_and_the_parts_do_not_overlap() {
    let out = flowtank(&[
        "bench",
        "fsi",
        "--quick",
        "--steps",
        "40",
        "--profile",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    assert_eq!(v["bench"], "fsi");
    let per_body = v["lattice_steps_per_body_step"].as_f64().unwrap();
    let p = &v["profile"];
    let parts = p["parts"].as_array().unwrap();
    let part = |name: &str| {
        parts
            .iter()
            .find(|q| q["part"] == name)
            .unwrap_or_else(|| panic!("no part {name} in {p}"))
    };
    let body_steps = p["body_steps"].as_f64().unwrap();
    // 40 ms of 1 ms body steps from the trial's start (one more tick is taken before the
    // observer stops the trial)
    assert!((40.0..=42.0).contains(&body_steps), "{body_steps}");
    assert_eq!(part("rod_step")["calls_per_body_step"].as_f64(), Some(1.0));
    for name in [
        "lattice_stream_collide",
        "lattice_boundary_forces",
        "ib_interpolation",
        "ib_forcing",
        "ib_spreading",
    ] {
        assert_eq!(
            part(name)["calls_per_body_step"].as_f64(),
            Some(per_body),
            "{name}"
        );
    }
    let shares: f64 = parts
        .iter()
        .map(|q| q["share_of_wall"].as_f64().unwrap())
        .sum();
    assert!(shares > 0.0 && shares <= 1.0 + 1e-9, "{shares}");
    assert!(p["untimed_ms_per_body_step"].as_f64().unwrap() >= 0.0);
    // the CPU path moves nothing between host and device
    assert_eq!(p["host_to_device_per_body_step"].as_f64(), Some(0.0));
    assert_eq!(p["device_to_host_per_body_step"].as_f64(), Some(0.0));
    let busy = part("lattice_stream_collide")["cores_busy"]
        .as_f64()
        .unwrap();
    assert!(busy > 0.0 && busy.is_finite(), "{busy}");
}

/// `bench fsi3d`: one coupled trial of the fish in the 3D tank for `--steps` ms, reported in the
/// fields of `bench fsi` with the tank's three dimensions and the bare D3Q19 kernel beside it.
#[test]
fn fsi3d_bench_reports_the_coupled_trial_beside_the_bare_kernel() {
    let out = flowtank(&["bench", "fsi3d", "--steps", "20", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    assert_eq!(v["bench"], "fsi3d");
    assert_eq!(v["flow_model"], "lbm3d");
    // 0.6 x 0.4 x 0.2 m at 0.4 / 67 m cells
    assert_eq!(v["lattice"]["nx"], 101);
    assert_eq!(v["lattice"]["ny"], 67);
    assert_eq!(v["lattice"]["nz"], 34);
    assert_eq!(v["lattice_steps_per_body_step"], 2);
    // 20 ms from the trial's start, and the tick the observer stops after
    let simulated = v["simulated_s"].as_f64().unwrap();
    assert!((0.020..=0.0225).contains(&simulated), "{simulated}");
    for key in ["coupled_mlups", "bare_kernel_mlups", "realtime_factor"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
    }
}
