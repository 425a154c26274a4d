//! A whole trial: PID-LRLES on the fish in the reduced-order flow.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

mod common;

use flowtank_cosim::{NoObserver, Trial, WarmupParams};
use flowtank_fsi::Water;
use flowtank_fsi::rom::{ReducedOrderFlow, RomParams};
use flowtank_sim::plant::{FishPlant, FishPlantParams};
use std::time::Instant;

fn trial(speed_m_s: f64, closed_loop_s: f64) -> Trial {
    let controller = common::paper_controller("paper-pid-lrles");
    let mut params = FishPlantParams::default();
    params.body.hydrodynamic_added_mass = true;
    let plant = FishPlant::new(&params).unwrap();
    let rom = RomParams {
        added_mass_in_body: true,
        ..RomParams::default()
    };
    let flow = ReducedOrderFlow::new(rom, Water::default(), speed_m_s, 1).unwrap();
    Trial {
        controller,
        plant,
        flow: Box::new(flow),
        warmup: WarmupParams {
            max_s: 6.0,
            ..WarmupParams::default()
        },
        closed_loop_s,
    }
}

#[test]
fn a_trial_in_the_reduced_order_flow_runs_and_tracks() {
    let mut t = trial(0.136, 10.0);
    let start = Instant::now();
    let out = t.run(&mut NoObserver).unwrap();
    let wall = start.elapsed().as_secs_f64();
    let n = out.record.error_rad.len();
    let rms = (out.record.error_rad.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt();
    let peak = out
        .record
        .bending_angle_rad
        .iter()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    println!(
        "warm-up {:.2} s (steady: {}), closed loop {} samples, RMS error {rms:.4} rad, peak angle {peak:.3} rad, wall {wall:.2} s",
        out.warmup_s, out.warmup_steady, n
    );
    assert!(out.completed);
    assert_eq!(n, 10_000);
    assert!(rms.is_finite());
}

#[test]
fn a_diverging_body_ends_the_trial_with_the_time_and_the_cause() {
    // A chamber moment four thousand times the calibrated one folds the body within a second.
    let mut t = trial(0.0, 5.0);
    let mut params = FishPlantParams::default();
    params.body.hydrodynamic_added_mass = true;
    params.pneumatics.actuation.moment_gain_n_m_per_pa = 1e-3;
    t.plant = FishPlant::new(&params).unwrap();
    let err = t.run(&mut NoObserver).unwrap_err();
    let text = err.to_string();
    match err {
        flowtank_cosim::TrialError::Diverged {
            time_s,
            stage,
            cause,
        } => {
            assert!(
                time_s.is_finite() && time_s > 0.0 && time_s < 10.0,
                "{text}"
            );
            assert_eq!(stage, "open-loop warm-up");
            assert!(!cause.is_empty());
        }
        other => panic!("expected a divergence, got {other}"),
    }
    assert!(text.contains("diverged at t ="), "{text}");
}
