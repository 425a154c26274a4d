//! The prediction files carry the calibrated plant and the recording's protocol: the
//! static-water prediction, the lattice's still-water trial and the paper's campaign in the
//! reduced-order flow use exactly the plant that
//! `flowtank calibrate` fitted (scenarios/static-water-calibrated.toml), and the prediction's
//! clock, reference phase and RMSE window are those read from the recording itself, its warm-up
//! the calibrated trial's.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank::measured::RecordedTrial;
use flowtank::scenario::LoadedScenario;
use std::path::{Path, PathBuf};

fn scenario(name: &str) -> LoadedScenario {
    LoadedScenario::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(name),
    )
    .unwrap()
}

fn data_file() -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/static-water-pid.csv");
    p.is_file().then_some(p)
}

#[test]
fn the_prediction_and_the_campaigns_use_the_calibrated_plant_and_signal_chain() {
    let calibrated = scenario("static-water-calibrated.toml").scenario;
    for name in [
        "static-water-prediction.toml",
        "static-water-lbm.toml",
        "paper-flow-sweep.toml",
        "paper-flow-sweep-lbm.toml",
        "paper-flow-sweep-lbm-quick.toml",
    ] {
        let s = scenario(name).scenario;
        assert_eq!(
            s.pneumatics, calibrated.pneumatics,
            "{name}: the pneumatics differ from the calibrated plant"
        );
        assert_eq!(
            s.body, calibrated.body,
            "{name}: the body differs from the calibrated plant"
        );
        assert_eq!(
            s.sensor.bend.offset_rad, calibrated.sensor.bend.offset_rad,
            "{name}: the bend sensor's offset differs from the calibrated fish's"
        );
        // the lab's signal chain: rate, raw derivative, no anti-windup, drive range, estimator
        assert_eq!(
            format!("{:?}", s.control),
            format!("{:?}", calibrated.control),
            "{name}: the signal chain differs from the calibrated trial's"
        );
        if name.starts_with("static-water") {
            // the recorded trial's start: its warm-up drive and estimator start were fitted
            assert_eq!(
                s.protocol.warmup, calibrated.protocol.warmup,
                "{name}: the warm-up differs from the calibrated trial's"
            );
        }
    }
}

#[test]
fn the_prediction_runs_table_2_on_the_recordings_clock() {
    let loaded = scenario("static-water-prediction.toml");
    let controllers = loaded.resolve_controllers().unwrap();
    let names: Vec<&str> = controllers.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["PID", "PID-LRLES"]);
    let s = &loaded.scenario;
    let Some(data) = data_file() else {
        eprintln!(
            "skipping the clock: ../shared/data/static-water-pid.csv is not beside this checkout"
        );
        return;
    };
    let rec = RecordedTrial::from_csv(&data).unwrap();
    let ev = rec.events().unwrap();
    // the trial clock starts where the recording's loop closes: one sample (1 ms) of slack
    let sample = rec.dt_s();
    let phase = std::f64::consts::TAU * ev.loop_closed_s / s.reference.period_s;
    assert!((s.reference.phase_rad - phase).abs() < std::f64::consts::TAU * sample / 30.0);
    assert!((s.protocol.closed_loop_s - (ev.end_s - ev.loop_closed_s)).abs() <= sample);
    let [w0, w1] = s.protocol.rmse_window_s;
    assert!((w0 - (ev.reference_start_s + 10.0 - ev.loop_closed_s)).abs() <= sample);
    assert!((w1 - (ev.end_s - ev.loop_closed_s)).abs() <= sample);
    // the warm-up is the calibrated trial's start (its drive and when its estimator started
    // are fitted: the log before the closing is stale, docs/signal-chain.md §4 and §8)
    let calibrated = scenario("static-water-calibrated.toml").scenario;
    assert_eq!(s.protocol.warmup, calibrated.protocol.warmup);
}
