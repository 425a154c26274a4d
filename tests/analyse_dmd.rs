//! `flowtank analyse dmd` on a stack laid out as a trial's (`<trial>_<field>.npy` beside
//! `<trial>_t.npy`): the known modes come back, the modes are written, bad input is refused
//! naming the file and the cause.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

mod common {
    pub mod python;
}
use flowtank::record::{read_npy, write_npy};
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::process::Command;

const NX: usize = 40;
const NY: usize = 24;
const FRAMES: usize = 120;
const DT_S: f64 = 0.02;

fn folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flowtank-dmd-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A wave travelling along x at 1.3 Hz and one along y at 3.1 Hz decaying at 0.2 1/s,
/// written as a trial's vorticity stack with its frame times.
fn write_trial(d: &Path, poison: Option<(usize, usize)>) -> PathBuf {
    let mut data = Vec::with_capacity(FRAMES * NX * NY);
    for f in 0..FRAMES {
        let t = f as f64 * DT_S;
        for j in 0..NY {
            let y = j as f64 / NY as f64;
            for i in 0..NX {
                let x = i as f64 / NX as f64;
                let v = (TAU * (2.0 * x - 1.3 * t)).cos() * (std::f64::consts::PI * y).sin()
                    + 0.5
                        * (std::f64::consts::PI * x).sin()
                        * (TAU * (y - 3.1 * t)).cos()
                        * (-0.2 * t).exp();
                data.push(v as f32);
            }
        }
    }
    if let Some((f, p)) = poison {
        data[f * NX * NY + p] = f32::NAN;
    }
    let stack = d.join("trial-0001_vorticity_1_s.npy");
    write_npy(&stack, &[FRAMES, NY, NX], &data).unwrap();
    let t: Vec<f32> = (0..FRAMES).map(|f| (f as f64 * DT_S) as f32).collect();
    write_npy(&d.join("trial-0001_t.npy"), &[FRAMES], &t).unwrap();
    stack
}

fn analyse(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .arg("analyse")
        .arg("dmd")
        .args(args)
        .output()
        .unwrap()
}

/// A run that must succeed, its JSON document.
fn analyse_json(args: &[&str]) -> serde_json::Value {
    let run = analyse(&[args, &["--json"]].concat());
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    serde_json::from_slice(&run.stdout).unwrap()
}

/// Noise-free data of two oscillations (rank 4) are decomposed exactly: the frequencies and
/// the decay to 1e-4 (the stack is float32: its rounding, 6e-8 of the values, bounds what
/// the eigenvalues keep), the time step read from the times beside the stack. The window
/// holds 3.12 periods of the slower wave: with `--subtract-mean` its mean, not a mode, would
/// bias both (measured 3.5e-4 Hz and 9e-4 1/s), which is why the mean is kept by default.
#[test]
fn a_trials_stack_gives_its_known_modes_and_writes_them() {
    let d = folder("known");
    let stack = write_trial(&d, None);
    let out = d.join("out");
    let v = analyse_json(&[
        d.join("trial-0001").to_str().unwrap(),
        "--field",
        "vorticity_1_s",
        "--modes",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        (v["dt_s"].as_f64().unwrap() - DT_S).abs() < 1e-7,
        "{}",
        v["dt_s"]
    );
    assert_eq!(v["dmd"]["rank"]["rank"], 4, "{}", v["dmd"]["rank"]);
    let modes = v["dmd"]["modes"].as_array().unwrap();
    let mut found: Vec<(f64, f64)> = modes
        .iter()
        .map(|m| {
            (
                m["frequency_hz"].as_f64().unwrap(),
                m["growth_rate_1_s"].as_f64().unwrap(),
            )
        })
        .filter(|(f, _)| *f > 0.0)
        .collect();
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(
        (found[0].0 - 1.3).abs() < 1e-4 && found[0].1.abs() < 1e-4,
        "{found:?}"
    );
    assert!(
        (found[1].0 - 3.1).abs() < 1e-4 && (found[1].1 + 0.2).abs() < 1e-4,
        "{found:?}"
    );
    let re = read_npy(&out.join("modes_re.npy")).unwrap();
    assert_eq!(re.shape, vec![4, NY, NX]);
    assert!(out.join("dmd.json").is_file());
    for figure in ["dmd.png", "dmd.svg"] {
        assert!(
            std::fs::metadata(out.join(figure)).unwrap().len() > 1000,
            "{figure}"
        );
    }
    assert_eq!(v["file"], stack.to_str().unwrap());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_nan_in_the_stack_is_refused_naming_the_file_the_frame_and_the_point() {
    let d = folder("nan");
    let stack = write_trial(&d, Some((7, 33)));
    let run = analyse(&[
        stack.to_str().unwrap(),
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("trial-0001_vorticity_1_s.npy"), "{err}");
    assert!(err.contains("frame 7") && err.contains("33"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_crop_without_the_grids_placement_and_a_bad_frame_range_are_refused() {
    let d = folder("args");
    let stack = write_trial(&d, None);
    let s = stack.to_str().unwrap();
    let run = analyse(&[s, "--crop", "0,1,0,1"]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("--dx-m") || err.contains("dx-m"), "{err}");
    let run = analyse(&[
        s,
        "--frames",
        "10..500",
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("0..120"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// The field `write_trial` writes, at frame `f`, as the rows of a snapshot frame.
fn waves(f: usize) -> Vec<f32> {
    let t = f as f64 * DT_S;
    let mut v = Vec::with_capacity(NX * NY);
    for j in 0..NY {
        let y = j as f64 / NY as f64;
        for i in 0..NX {
            let x = i as f64 / NX as f64;
            v.push(
                ((TAU * (2.0 * x - 1.3 * t)).cos() * (std::f64::consts::PI * y).sin()
                    + 0.5
                        * (std::f64::consts::PI * x).sin()
                        * (TAU * (y - 3.1 * t)).cos()
                        * (-0.2 * t).exp()) as f32,
            );
        }
    }
    v
}

/// The positive frequencies of a run's modes, sorted.
fn frequencies(v: &serde_json::Value) -> Vec<f64> {
    let mut f: Vec<f64> = v["dmd"]["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .filter(|f| *f > 0.0)
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

/// A recording's `/flow/grid` is the same stack as the `.npy` beside it: the same modes, its
/// times from the grids' timestamps; a crop in metres takes the grid's placement from the
/// recording (the `.mcap` itself, or the one beside the `.npy`), so neither needs --dx-m.
#[test]
fn a_recording_gives_the_modes_of_the_stack_beside_it_and_its_placement_for_a_crop() {
    use flowtank::record::{SnapshotGrid, SnapshotWriter};
    let d = folder("recording");
    let grid = SnapshotGrid {
        nx: NX,
        ny: NY,
        dx_m: 0.01,
        origin_m: [-0.1, 0.05],
    };
    // another field beside, so that the reader must pick its field out of each cell
    let mut w =
        SnapshotWriter::create(&d, "trial-0002", grid, &["ux_m_s", "vorticity_1_s"]).unwrap();
    for f in 0..FRAMES {
        let other = vec![f as f32; NX * NY];
        w.write(f as f64 * DT_S, &[&other, &waves(f)]).unwrap();
    }
    let files = w.finish().unwrap();
    let mcap = files.mcap.to_str().unwrap();
    let npy = d.join("trial-0002_vorticity_1_s.npy");
    let npy = npy.to_str().unwrap();
    let out = |name: &str| d.join(name).to_str().unwrap().to_owned();
    let whole_mcap = analyse_json(&[mcap, "--field", "vorticity_1_s", "--out", &out("a")]);
    let whole_npy = analyse_json(&[npy, "--out", &out("b")]);
    assert!((whole_mcap["dt_s"].as_f64().unwrap() - DT_S).abs() < 1e-9);
    let (fa, fb) = (frequencies(&whole_mcap), frequencies(&whole_npy));
    assert_eq!(fa.len(), 2, "{fa:?}");
    assert!(
        (fa[0] - 1.3).abs() < 1e-4 && (fa[1] - 3.1).abs() < 1e-4,
        "{fa:?}"
    );
    for (a, b) in fa.iter().zip(&fb) {
        assert!((a - b).abs() < 1e-9, "{fa:?} vs {fb:?}");
    }
    // cells of 1 cm from (-0.1, 0.05): centres x = -0.095 + 0.01 i, y = 0.055 + 0.01 j
    let crop = "0.0,0.1,0.1,0.2";
    let a = analyse_json(&[
        mcap,
        "--field",
        "vorticity_1_s",
        "--crop",
        crop,
        "--out",
        &out("c"),
    ]);
    let b = analyse_json(&[npy, "--crop", crop, "--out", &out("e")]);
    assert_eq!(a["crop_start_cells"], serde_json::json!([10, 5]));
    assert_eq!(a["frame_shape"], serde_json::json!([10, 10]));
    assert_eq!(a["crop_start_cells"], b["crop_start_cells"]);
    assert_eq!(a["frame_shape"], b["frame_shape"]);
    let (fa, fb) = (frequencies(&a), frequencies(&b));
    assert!(!fa.is_empty());
    for (x, y) in fa.iter().zip(&fb) {
        assert!((x - y).abs() < 1e-9, "{fa:?} vs {fb:?}");
    }
    // the field must be named, and be one of the grid's
    for (args, expect) in [
        (
            vec![mcap],
            "give --field: the grid holds ux_m_s, vorticity_1_s",
        ),
        (
            vec![mcap, "--field", "pressure_pa"],
            "no field `pressure_pa`: the grid holds ux_m_s, vorticity_1_s",
        ),
        (
            vec![mcap, "--field", "vorticity_1_s", "--dx-m", "0.01"],
            "a recording's grids carry their own",
        ),
    ] {
        let run = analyse(&[args, vec!["--out", &out("bad")]].concat());
        assert!(!run.status.success());
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(expect), "{err}");
    }
    // a recording cut short (a killed writer) is refused, naming the file, not half read
    let bytes = std::fs::read(&files.mcap).unwrap();
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let run = analyse(&[
        cut.to_str().unwrap(),
        "--field",
        "vorticity_1_s",
        "--out",
        &out("cut"),
    ]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("cut.mcap") && err.contains("damaged"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// `--optimized` and `--bagging` report optimized DMD's modes and each eigenvalue's spread over
/// the subsets (the library's own tests check their accuracy and PyDMD's agreement); with
/// time delays they are refused.
#[test]
fn optimized_and_bagged_dmd_are_reported_beside_the_exact_one() {
    let d = folder("optimized");
    let stack = write_trial(&d, None);
    let s = stack.to_str().unwrap();
    let out = d.join("out");
    let v = analyse_json(&[
        s,
        "--rank",
        "4",
        "--bagging",
        "12",
        "--out",
        out.to_str().unwrap(),
    ]);
    let mut f: Vec<f64> = v["optimized"]["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .filter(|f| *f > 0.0)
        .collect();
    f.sort_by(f64::total_cmp);
    assert_eq!(f.len(), 2, "{}", v["optimized"]);
    assert!(
        (f[0] - 1.3).abs() < 1e-6 && (f[1] - 3.1).abs() < 1e-6,
        "{f:?}"
    );
    let bagged = v["bagging"]["eigenvalues"].as_array().unwrap();
    assert_eq!(bagged.len(), 4);
    assert_eq!(v["bagging"]["trials"], 12);
    for e in bagged {
        // noise-free data: every subset gives the same eigenvalues
        assert!(e["frequency_hz_std"].as_f64().unwrap() < 1e-6, "{e}");
    }
    let run = analyse(&[
        s,
        "--optimized",
        "--delays",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("drop --delays"));
    let _ = std::fs::remove_dir_all(&d);
}

/// Whether the pydmd cross-check runs (CI installs it and sets FLOWTANK_REQUIRE_PYTHON_PYDMD=1).
fn pydmd_available() -> bool {
    common::python::module_available("pydmd", "FLOWTANK_REQUIRE_PYTHON_PYDMD")
}

/// Another code on the same data: PyDMD's exact DMD (its `DMD`, SVD of the snapshot matrix,
/// `svd_rank` 4) on the same stack with 1 % noise added gives the same eigenvalues as the
/// method of snapshots here. Both compute the rank-4 projection of the same data; the Gram
/// matrix squares the condition number (sigma_1 / sigma_4 = 2.5 here), so the two agree to
/// rounding (measured 1e-14), and 1e-6 Hz and 1e-6 1/s is far above it and far below any
/// algorithmic difference (a wrong shift or projection moves them by the noise's effect on
/// the eigenvalues, measured 3e-5 Hz and 3e-4 1/s from the truth).
#[test]
fn the_eigenvalues_agree_with_pydmds_on_noisy_data() {
    if !pydmd_available() {
        return;
    }
    let d = folder("pydmd");
    let clean = write_trial(&d, None);
    let a = read_npy(&clean).unwrap();
    // seeded noise of 1 % of the signal's RMS (about 0.6 here): a fixed LCG, uniform in
    // [-0.5, 0.5) times sqrt(12) 0.006
    let mut state: u64 = 2026;
    let noisy: Vec<f32> = (0..a.values.len())
        .map(|k| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            (a.values.get(k).unwrap() + u * 12f64.sqrt() * 0.006) as f32
        })
        .collect();
    let stack = d.join("noisy_vorticity_1_s.npy");
    write_npy(&stack, &a.shape, &noisy).unwrap();
    let v = analyse_json(&[
        stack.to_str().unwrap(),
        "--dt",
        &DT_S.to_string(),
        "--rank",
        "4",
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    let ours: Vec<(f64, f64)> = v["dmd"]["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["frequency_hz"].as_f64().unwrap(),
                m["growth_rate_1_s"].as_f64().unwrap(),
            )
        })
        .collect();
    let script = format!(
        "import json, numpy as np\n\
         from pydmd import DMD\n\
         a = np.load({:?}).astype(np.float64)\n\
         X = a.reshape(a.shape[0], -1).T\n\
         d = DMD(svd_rank=4, exact=True)\n\
         d.fit(X)\n\
         w = np.log(d.eigs.astype(complex)) / {DT_S}\n\
         print(json.dumps([[float(z.imag / (2 * np.pi)), float(z.real)] for z in w]))\n",
        stack.to_str().unwrap()
    );
    let py = Command::new("python3")
        .args(["-c", &script])
        .output()
        .unwrap();
    assert!(
        py.status.success(),
        "{}",
        String::from_utf8_lossy(&py.stderr)
    );
    let theirs: Vec<(f64, f64)> = serde_json::from_slice::<Vec<[f64; 2]>>(&py.stdout)
        .unwrap()
        .into_iter()
        .map(|[f, g]| (f, g))
        .collect();
    assert_eq!(ours.len(), 4, "{ours:?}");
    assert_eq!(theirs.len(), 4, "{theirs:?}");
    for (f, g) in &theirs {
        let nearest = ours
            .iter()
            .min_by(|a, b| (a.0 - f).abs().total_cmp(&(b.0 - f).abs()))
            .unwrap();
        assert!(
            (nearest.0 - f).abs() < 1e-6 && (nearest.1 - g).abs() < 1e-6,
            "PyDMD ({f}, {g}) against ours {ours:?}"
        );
    }
    // and both near the truth (the noise's effect on the eigenvalues, about 1e-4)
    assert!(ours.iter().any(|(f, _)| (f - 1.3).abs() < 2e-3), "{ours:?}");
    assert!(ours.iter().any(|(f, _)| (f - 3.1).abs() < 2e-3), "{ours:?}");
    let _ = std::fs::remove_dir_all(&d);
}
