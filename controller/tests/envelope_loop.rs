//! The whole controller block in a loop with a flapping plant and a 100 Hz sensor.
//!
//! Plant: the flapping amplitude A follows the regulator command through a first-order lag
//! (tau A' = -A + g u), and the bending angle is A(t) sin(2 pi f_flap t); the sensor samples it
//! at 100 Hz and holds. The controller must reconstruct the envelope (sliding max over one
//! flapping period) and track q* with both laws; the paper's Table 2 gains at 1 kHz.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_controller::block::{EnvelopeController, SensorSample};
use flowtank_controller::build::{LoopSettings, build_tracking};
use flowtank_controller::presets::preset;
use flowtank_controller::reference::EnvelopeReference;
use flowtank_controller::valves::ValveRhythm;
use std::f64::consts::TAU;

fn trial(preset_name: &str) -> (f64, f64, f64) {
    let gains = preset(preset_name).unwrap().gains;
    let reference = EnvelopeReference::paper_flow_study();
    let settings = LoopSettings::default();
    let tracking = build_tracking(&gains, reference, settings).unwrap();
    let rhythm = ValveRhythm::paper();
    let mut block = EnvelopeController::new(tracking, rhythm).unwrap();
    let (tau, gain) = (0.3, 0.9);
    let dt = settings.dt_s;
    let mut amplitude = 0.0;
    let mut sample = SensorSample {
        sample_time_s: 0.0,
        angle_rad: 0.0,
    };
    let (mut sum_sq, mut n) = (0.0, 0usize);
    let (mut command_min, mut command_max) = (f64::INFINITY, f64::NEG_INFINITY);
    // 6 s open-loop warm-up at a fixed command, then 60 s of closed loop.
    for k in 0..66_000usize {
        let t = k as f64 * dt;
        if k % 10 == 0 {
            sample = SensorSample {
                sample_time_s: t,
                angle_rad: amplitude * (TAU * 1.2 * t).sin(),
            };
        }
        let out = if t < 6.0 {
            block.step_open_loop(t, sample, 0.6)
        } else {
            block.step_closed_loop(t, t - 6.0, sample)
        };
        if t >= 6.0 {
            command_min = command_min.min(out.command);
            command_max = command_max.max(out.command);
            let trial_t = t - 6.0;
            if (40.0..60.0).contains(&trial_t) {
                let e = out.tracking.signals.error_rad;
                sum_sq += e * e;
                n += 1;
            }
        }
        amplitude += dt / tau * (gain * out.command - amplitude);
    }
    ((sum_sq / n as f64).sqrt(), command_min, command_max)
}

#[test]
fn both_laws_track_the_envelope_reference_through_the_sensor_chain() {
    for name in ["paper-pid", "paper-pid-lrles"] {
        let (rmse, lo, hi) = trial(name);
        println!("{name}: RMSE over [40, 60] s = {rmse:.4} rad, command {lo:.3}..{hi:.3}");
        // The sliding max lags the amplitude by up to one flapping period (0.83 s) and the
        // reference moves at most 0.15 * 2 pi / 30 = 0.031 rad/s, so a few 1e-2 rad is the
        // scale of the residual; an unstable or wrongly signed loop gives O(1).
        assert!(rmse < 0.05, "{name}: RMSE {rmse}");
        assert!(
            lo >= 0.0 && hi <= 1.1,
            "{name}: command left [0, 1.1]: {lo}..{hi}"
        );
    }
}
