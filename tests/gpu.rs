//! End-to-end: the `--backend` choice of `flowtank run`, `validate` and `bench` on a channel
//! scenario. With an adapter (lavapipe in CI, where `.ci/run` sets `FLOWTANK_REQUIRE_GPU=1` so
//! that a missing one fails): the GPU run gives the CPU run's forces and names its adapter.
//! Without one (simulated by pointing the Vulkan loader at no driver): `gpu` is a clear error
//! that names the missing driver, `auto` falls back to the CPU and says why.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flowtank-gpu-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The plate scenario, coarse (75 cells across) and short (0.3 s).
fn scenario(dir: &Path, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/tank-plate-lbm.toml"
    ))
    .unwrap()
    .replace("cells_across = 300", "cells_across = 75")
    .replace("thickness_m = 0.02", "thickness_m = 0.032")
    .replace("duration_s = 5.0", &format!("duration_s = 0.3\n{extra}"))
    .replace("snapshot_rate_hz = 20.0", "snapshot_rate_hz = 10.0");
    let path = dir.join("plate.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn flowtank(args: &[&str], no_driver: bool) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_flowtank"));
    c.args(args);
    if no_driver {
        // the Vulkan loader then finds no driver: wgpu sees no adapter
        c.env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
            .env("VK_DRIVER_FILES", "/nonexistent/icd.json");
    }
    c.output().unwrap()
}

/// Whether wgpu finds an adapter here (else the GPU runs are skipped, except in CI).
fn have_adapter() -> bool {
    let ok = flowtank_fsi::lbm::gpu::GpuContext::new().is_ok();
    if !ok {
        assert!(
            std::env::var("FLOWTANK_REQUIRE_GPU").as_deref() != Ok("1"),
            "FLOWTANK_REQUIRE_GPU=1 but wgpu finds no adapter"
        );
        eprintln!("skipping: no GPU adapter");
    }
    ok
}

fn summary(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_gpu_run_gives_the_cpu_forces_and_names_its_adapter() {
    if !have_adapter() {
        return;
    }
    let dir = folder("same");
    let s = scenario(&dir, "");
    let mut c_d = Vec::new();
    for backend in ["cpu", "gpu"] {
        let out = dir.join(backend);
        let v = summary(&flowtank(
            &[
                "run",
                s.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--backend",
                backend,
                "--json",
            ],
            false,
        ));
        assert!(v["backend"].as_str().unwrap().starts_with(backend), "{v}");
        if backend == "gpu" {
            let a = &v["adapter"];
            for key in ["name", "backend", "device_type", "driver"] {
                assert!(a[key].as_str().is_some_and(|s| !s.is_empty()), "{a}");
            }
        } else {
            assert!(v["adapter"].is_null());
        }
        let speed = &v["speeds"][0];
        assert_eq!(speed["status"], "completed", "{speed}");
        c_d.push(speed["statistics"]["c_d_mean"].as_f64().unwrap());
        // the snapshots were downloaded from the device
        assert!(out.join("recordings/channel-32.6cm_s.mcap").is_file());
    }
    // a turbulent LES run, 0.3 s: the two f32 paths drift apart by round-off only
    let rel = (c_d[0] - c_d[1]).abs() / c_d[0];
    assert!(rel < 1e-3, "c_D cpu {} gpu {}", c_d[0], c_d[1]);
}

#[test]
fn without_a_driver_gpu_is_an_error_naming_it_and_auto_falls_back() {
    let dir = folder("nodriver");
    let s = scenario(&dir, "");
    let out = dir.join("out");
    let o = flowtank(
        &[
            "run",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--backend",
            "gpu",
        ],
        true,
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no GPU adapter"), "{err}");
    assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    assert!(err.contains("--backend cpu"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let o = flowtank(
        &[
            "run",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--backend",
            "auto",
        ],
        true,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("backend: cpu (no GPU adapter was found)"),
        "{err}"
    );
    // and the validation suite refuses the same way
    let o = flowtank(
        &["validate", "--suite", "lbm", "--quick", "--backend", "gpu"],
        true,
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no GPU adapter"));
}

#[test]
fn a_gpu_run_refuses_f64_storage_by_key() {
    if !have_adapter() {
        return;
    }
    let dir = folder("f64");
    let s = std::fs::read_to_string(scenario(&dir, ""))
        .unwrap()
        .replace("precision = \"f32\"", "precision = \"f64\"");
    let path = dir.join("f64.toml");
    std::fs::write(&path, s).unwrap();
    let o = flowtank(
        &[
            "run",
            path.to_str().unwrap(),
            "--backend",
            "gpu",
            "--out",
            dir.join("o").to_str().unwrap(),
        ],
        false,
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("flow.lbm.precision"), "{err}");
    assert!(err.contains("WGSL has no f64"), "{err}");
}

#[test]
fn the_scenario_backend_key_is_read_and_f16_runs_on_the_gpu() {
    if !have_adapter() {
        return;
    }
    let dir = folder("f16");
    let s = std::fs::read_to_string(scenario(&dir, "backend = \"gpu\""))
        .unwrap()
        .replace("precision = \"f32\"", "precision = \"f16\"");
    let path = dir.join("f16.toml");
    std::fs::write(&path, s).unwrap();
    let v = summary(&flowtank(
        &[
            "run",
            path.to_str().unwrap(),
            "--out",
            dir.join("o").to_str().unwrap(),
            "--json",
        ],
        false,
    ));
    assert!(v["backend"].as_str().unwrap().starts_with("gpu"), "{v}");
    assert_eq!(v["speeds"][0]["status"], "completed");
    let c_d = v["speeds"][0]["statistics"]["c_d_mean"].as_f64().unwrap();
    assert!(c_d > 0.5 && c_d < 3.0, "{c_d}");
}

#[test]
fn the_gpu_benchmark_reports_its_roofline() {
    if !have_adapter() {
        return;
    }
    let v = summary(&flowtank(
        &[
            "bench",
            "lbm",
            "--backend",
            "gpu",
            "--quick",
            "--steps",
            "2",
            "--json",
        ],
        false,
    ));
    assert_eq!(v["backend"], "gpu");
    for key in ["mlups", "roofline_fraction", "effective_gb_s", "copy_gb_s"] {
        assert!(v[key].as_f64().is_some_and(|x| x > 0.0), "{key}: {v}");
    }
    assert_eq!(v["bytes_per_update"], 72);
    let cases = v["cases"].as_array().unwrap();
    assert!(
        cases
            .iter()
            .any(|c| c["storage"] == "f16" && c["bytes_per_update"] == 40)
    );
    let fraction = v["effective_gb_s"].as_f64().unwrap() / v["copy_gb_s"].as_f64().unwrap();
    assert!((fraction - v["roofline_fraction"].as_f64().unwrap()).abs() < 1e-9);
}

#[test]
fn a_coupled_trial_runs_on_the_gpu_path() {
    if !have_adapter() {
        return;
    }
    let dir = folder("coupled");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper-flow-sweep-lbm-quick.toml"
    ))
    .unwrap()
    .replace(
        "speeds_cm_s = [0.0, 5.10, 13.6, 22.7, 32.6]",
        "speeds_cm_s = [13.6]",
    )
    .replace("closed_loop_s = 12.0", "closed_loop_s = 0.2")
    .replace("rmse_window_s = [4.0, 12.0]", "rmse_window_s = [0.0, 0.2]")
    .replace("min_s = 4.0", "min_s = 0.2")
    .replace("max_s = 4.0", "max_s = 0.2")
    .replace(
        "[[controllers]]\nname = \"PID\"\npreset = \"paper-pid\"\n",
        "",
    );
    let path = dir.join("coupled.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let o = flowtank(
        &[
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--backend",
            "gpu",
            "--json",
        ],
        false,
    );
    let s = summary(&o);
    assert_eq!(s["complete"], true);
    let backend = s["resolved"]["lbm"]["backend"].as_str().unwrap();
    assert!(backend.starts_with("gpu"), "{backend}");
    let trials = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    assert_eq!(trials.matches(",completed,").count(), 1, "{trials}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The coupled step on the GPU path reads back from the device once per lattice step (the
/// fluid's moments under the markers, which the immersed boundary's forcing needs before that
/// step) and never the whole lattice.
#[test]
fn the_coupled_gpu_step_reads_back_once_per_lattice_step_and_only_the_markers_cells() {
    if !have_adapter() {
        return;
    }
    let v = summary(&flowtank(
        &[
            "bench",
            "fsi",
            "--quick",
            "--backend",
            "gpu",
            "--steps",
            "20",
            "--profile",
            "--json",
        ],
        false,
    ));
    assert!(v["backend"].as_str().unwrap().starts_with("gpu"), "{v}");
    let per_body = v["lattice_steps_per_body_step"].as_f64().unwrap();
    let p = &v["profile"];
    assert_eq!(
        p["device_to_host_per_body_step"].as_f64(),
        Some(per_body),
        "{p}"
    );
    // a whole f32 lattice would be nx * ny * 9 * 4 bytes; each read-back is a few hundred
    // cells' three moments
    let lattice = &v["lattice"];
    let whole = lattice["nx"].as_f64().unwrap() * lattice["ny"].as_f64().unwrap() * 36.0;
    let per_read = p["device_to_host_bytes_per_body_step"].as_f64().unwrap() / per_body;
    assert!(
        per_read > 0.0 && per_read < 0.05 * whole,
        "{per_read} B of {whole}"
    );
    assert!(p["host_to_device_per_body_step"].as_f64().unwrap() > 0.0);
}

#[test]
fn the_3d_suite_on_the_gpu_checks_the_device_lattice_against_the_cpu_on_its_quick_set_ups() {
    if !have_adapter() {
        return;
    }
    let o = flowtank(
        &[
            "validate",
            "--suite",
            "lbm3d",
            "--quick",
            "--backend",
            "gpu",
            "--json",
        ],
        false,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let device: Vec<&serde_json::Value> = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["case"] == "gpu-equals-cpu-3d")
        .collect();
    // the duct, three Taylor-Green operators, four operators under mixed walls
    assert_eq!(device.len(), 8, "{v}");
    for c in device {
        assert_eq!(c["pass"], true, "{c}");
        assert!(c["measured"].as_f64().unwrap() <= 3.0, "{c}");
    }
}
