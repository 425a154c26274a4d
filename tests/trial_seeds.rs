//! A trial's recorded seeds are the seeds it used: the spec that `summary.json` carries rebuilds
//! the same trial, and each noise stream follows its own recorded seed.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank::campaign::{Campaign, TrialSpec};
use flowtank::scenario::LoadedScenario;
use flowtank_cosim::{Observer, Stage, Tick};

/// One short PID trial in the reduced-order flow with noisy bend and F/T sensors.
const NOISY: &str = r#"
name = "noisy-sensors"
[[controllers]]
name = "PID"
preset = "paper-pid"
[flow]
speeds_cm_s = [22.7]
[flow.rom.turbulence]
intensity = 0.02
length_scale_m = 0.05
[sensor.bend]
noise_std_rad = 0.002
[sensor.force_torque]
force_noise_std_n = 0.01
torque_noise_std_n_m = 1e-4
[protocol]
trials_per_condition = 1
closed_loop_s = 3.0
rmse_window_s = [1.0, 3.0]
[protocol.warmup]
command = 0.8
min_s = 1.0
max_s = 2.0
"#;

fn campaign() -> Campaign {
    let loaded = LoadedScenario::from_text("noisy.toml".into(), NOISY.into()).unwrap();
    Campaign::new(loaded).unwrap()
}

/// The F/T readings of the open-loop warm-up's first 0.5 s (the command is fixed there, so
/// the body's motion does not depend on the bend sensor's noise).
#[derive(Default)]
struct WarmupWrench {
    forces_n: Vec<[f64; 3]>,
    done: bool,
}

impl Observer for WarmupWrench {
    fn tick(&mut self, tick: &Tick<'_>) {
        assert_eq!(tick.stage, Stage::WarmUp, "0.5 s is within the warm-up");
        self.forces_n.push(tick.plant.wrench.force_n);
        self.done = tick.time_s >= 0.5;
    }
    fn cancelled(&self) -> bool {
        self.done
    }
}

fn warmup_wrench(campaign: &Campaign, spec: &TrialSpec) -> Vec<[f64; 3]> {
    let mut obs = WarmupWrench::default();
    let result = campaign.run_trial(spec, &mut obs);
    assert_eq!(result.status, "cancelled", "{:?}", result.failure);
    obs.forces_n
}

#[test]
fn a_trial_rebuilt_from_its_recorded_spec_reproduces_its_numbers() {
    let c = campaign();
    let first = c.run_trial(&c.trials[0], &mut flowtank_cosim::NoObserver);
    assert_eq!(first.status, "completed", "{:?}", first.failure);
    // the spec as summary.json records it, read back
    let json = serde_json::to_value(&first).unwrap();
    let recorded: TrialSpec = serde_json::from_value(json["spec"].clone()).unwrap();
    assert_eq!(recorded, c.trials[0]);
    let again = c.run_trial(&recorded, &mut flowtank_cosim::NoObserver);
    assert_eq!(first.rmse_rad, again.rmse_rad);
    assert_eq!(first.window_errors_rad, again.window_errors_rad);
    assert_eq!(first.warmup_s, again.warmup_s);
}

#[test]
fn the_force_torque_noise_follows_its_recorded_seed_alone() {
    let c = campaign();
    let spec = c.trials[0].clone();
    let base = warmup_wrench(&c, &spec);
    assert!(base.len() > 400);
    // another bend-sensor seed, the same F/T seed: the same F/T readings
    let other_bend = TrialSpec {
        sensor_seed: spec.sensor_seed ^ 1,
        ..spec.clone()
    };
    assert_eq!(warmup_wrench(&c, &other_bend), base);
    // another F/T seed: other readings
    let other_ft = TrialSpec {
        force_torque_seed: spec.force_torque_seed ^ 1,
        ..spec.clone()
    };
    let moved = warmup_wrench(&c, &other_ft);
    assert_eq!(moved.len(), base.len());
    assert_ne!(moved, base);
}
