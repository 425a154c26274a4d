//! End-to-end: the Strouhal programme (issue 20). The fin's planform from scenario keys (a
//! preset of the family or its six lengths), refused by key where it cannot act or does not
//! fit; the quick programme (`scenarios/strouhal-programme-quick.toml`) run by `flowtank run`
//! on the CPU: its units planned, run and gathered into the programme's table, orderings and
//! maps, each point's means those of its trials.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const QUICK: &str = include_str!("../scenarios/strouhal-programme-quick.toml");
const ROM: &str = include_str!("../scenarios/paper-flow-sweep.toml");

fn folder(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("programme-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(text: &str, dir: &Path) -> Output {
    let scenario = dir.join("scenario.toml");
    std::fs::write(&scenario, text).unwrap();
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap()
}

/// The quick programme without its sweep: one fin.
fn one_fin() -> String {
    QUICK[..QUICK.find("[sweep]").unwrap()].to_owned()
}

fn refused(text: &str, name: &str) -> String {
    let dir = folder(name);
    let out = run(text, &dir);
    assert!(!out.status.success(), "{name} ran");
    assert!(!dir.join("out/summary.json").exists());
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_fin_planform_is_refused_where_it_cannot_act_or_does_not_fit_by_key_and_place() {
    // the reduced-order flow sees the fin as its height: a planform there is refused
    let rom = format!("{ROM}\n[body.fin_planform]\naspect_ratio = 2.0\nasymmetry = 0.0\n");
    let e = refused(&rom, "rom");
    assert!(
        e.contains("`body.fin_planform`") && e.contains("3D tank"),
        "{e}"
    );
    let line = rom
        .lines()
        .position(|l| l == "[body.fin_planform]")
        .unwrap()
        + 1;
    assert!(e.contains(&format!(":{line}:")), "line {line}: {e}");
    // AR 1 at the fish's fin area needs a 0.119 m root chord: longer than the 0.10 m fin
    let long = one_fin().replace("aspect_ratio = 2.0 ", "aspect_ratio = 1.0 ");
    let e = refused(&long, "long");
    assert!(
        e.contains("`body.fin_planform`") && e.contains("body.fin_length_m"),
        "{e}"
    );
    // a preset with a length beside it, and an asymmetry out of range, named
    let mixed = one_fin().replace("asymmetry = 0.0 ", "asymmetry = 0.0\nsweep_deg = 10.0 ");
    let e = refused(&mixed, "mixed");
    assert!(e.contains("sweep_deg") && e.contains("preset"), "{e}");
    let lopsided = one_fin().replace("asymmetry = 0.0 ", "asymmetry = 1.5 ");
    let e = refused(&lopsided, "lopsided");
    assert!(e.contains("body.fin_planform.asymmetry"), "{e}");
}

#[test]
fn the_3d_tanks_immersed_keys_reach_the_tank_and_are_refused_elsewhere_by_key() {
    let immersed = |text: &str, key: &str| {
        let at = text.find("[flow.immersed]").unwrap();
        let end = at + text[at..].find('\n').unwrap() + 1;
        format!("{}{key}\n{}", &text[..end], &text[end..])
    };
    // each key reaches the 3D tank: a clamp 5 cm above the floor puts the 82 mm lower lobe
    // under it, the stabilisation's share and the inset are range-checked by the tank
    for (key, name) in [
        ("mount_height_m = 0.05", "flow.immersed.mount_height_m"),
        ("rotary_correction = 1.5", "flow.immersed.rotary_correction"),
        ("edge_inset_cells = -1.0", "flow.immersed.edge_inset_cells"),
        ("mast_diameter_m = -0.02", "flow.immersed.mast_diameter_m"),
    ] {
        let text = immersed(
            &one_fin().replace("asymmetry = 0.0 ", "asymmetry = -0.5 "),
            key,
        );
        let e = refused(&text, "immersed3d");
        assert!(e.contains(&format!("`{name}`")), "{key}: {e}");
    }
    // where the clamp is high enough the same key passes every check of a run (a sweep's
    // plan builds each point's tank without running it)
    let dir = folder("fits");
    let file = dir.join("heights.toml");
    std::fs::write(
        &file,
        format!(
            "{}[sweep]\n\"flow.immersed.mount_height_m\" = [0.09, 0.11]\n",
            one_fin()
        ),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args(["sweep", "plan", file.to_str().unwrap(), "--out"])
        .arg(dir.join("plan"))
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let plan: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(plan["units"], 2);
    // in the 2D tank they are refused by key and line
    let lbm2d = include_str!("../scenarios/paper-flow-sweep-lbm-quick.toml");
    let text = immersed(lbm2d, "rotary_correction = 0.3");
    let e = refused(&text, "immersed2d");
    let line = text
        .lines()
        .position(|l| l == "rotary_correction = 0.3")
        .unwrap()
        + 1;
    assert!(
        e.contains("`flow.immersed.rotary_correction`") && e.contains(&format!(":{line}:")),
        "{e}"
    );
}

/// A CSV as rows of named fields.
fn table(text: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            header
                .iter()
                .zip(l.split(','))
                .map(|(h, v)| ((*h).to_owned(), v.to_owned()))
                .collect()
        })
        .collect()
}

#[test]
fn the_quick_programme_maps_st_pitch_torque_and_torsion_over_the_fins_from_its_trials() {
    let dir = folder("quick");
    let out = run(QUICK, &dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["sweep"]["finished"], 4, "{report}");
    let out = dir.join("out");
    let points = table(&std::fs::read_to_string(out.join("programme.csv")).unwrap());
    let trials = table(&std::fs::read_to_string(out.join("trials.csv")).unwrap());
    // one point per fin (2 x 2) at the one speed and controller, in the axes' order
    let fins: Vec<(&str, &str)> = points
        .iter()
        .map(|p| (p["aspect_ratio"].as_str(), p["asymmetry"].as_str()))
        .collect();
    assert_eq!(
        fins,
        [("1.5", "0"), ("1.5", "-0.5"), ("2", "0"), ("2", "-0.5")],
        "{points:?}"
    );
    for p in &points {
        assert_eq!(p["flow_speed_cm_s"], "32.6");
        assert_eq!(p["controller"], "PID-LRLES");
        assert_eq!(p["trials"], "1", "{p:?}");
        // the point's mean is its one trial's value (trials.csv keeps 6 decimals of St)
        let ar: f64 = p["aspect_ratio"].parse().unwrap();
        let eps: f64 = p["asymmetry"].parse().unwrap();
        let trial = trials
            .iter()
            .find(|t| {
                t["body.fin_planform.aspect_ratio"].parse::<f64>().unwrap() == ar
                    && t["body.fin_planform.asymmetry"].parse::<f64>().unwrap() == eps
            })
            .unwrap();
        assert_eq!(trial["status"], "completed", "{trial:?}");
        for (point_key, trial_key, resolution) in [
            ("strouhal_mean", "strouhal", 1e-6),
            ("pitch_torque_mean_n_m_mean", "pitch_torque_mean_n_m", 1e-6),
            ("torsion_mean_rad_mean", "torsion_mean_rad", 1e-6),
            ("torsion_amplitude_rad_mean", "torsion_amplitude_rad", 1e-6),
        ] {
            let a: f64 = p[point_key].parse().unwrap();
            let b: f64 = trial[trial_key].parse().unwrap();
            assert!(a.is_finite(), "{point_key}: {p:?}");
            assert!(
                (a - b).abs() <= resolution * b.abs().max(1e-3),
                "{point_key} {a} vs {b}"
            );
        }
    }
    // the flapping fish's wake carries a DMD mode at its flapping frequency
    for p in &points {
        let a: f64 = p["wake_amplitude_f1_1_s_mean"].parse().unwrap_or(f64::NAN);
        assert!(a > 0.0, "no wake mode at f_flap: {p:?}");
    }
    let md = std::fs::read_to_string(out.join("programme.md")).unwrap();
    assert!(md.contains("### 32.6 cm/s, PID-LRLES"), "{md}");
    for ar in ["AR 1.5:", "AR 2:"] {
        assert!(md.contains(ar), "{md}");
    }
    let report_md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report_md.contains("The Strouhal programme over (AR, eps)"));
    for stem in [
        "programme_st_32_6_PID_LRLES",
        "programme_pitch_torque_32_6_PID_LRLES",
    ] {
        for ext in ["png", "svg"] {
            let f = out.join("figures").join(format!("{stem}.{ext}"));
            assert!(f.is_file(), "{} missing", f.display());
        }
    }
}
