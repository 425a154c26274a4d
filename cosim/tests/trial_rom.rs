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
        command_replay: None,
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

/// The first closed-loop tick and the warm-up tick before it.
#[derive(Default)]
struct Switch {
    last_warmup_command: f64,
    last_warmup_envelope_rad: f64,
    first: Option<(f64, f64, f64)>,
}

impl flowtank_cosim::Observer for Switch {
    fn tick(&mut self, tick: &flowtank_cosim::Tick<'_>) {
        match tick.stage {
            flowtank_cosim::Stage::WarmUp => {
                self.last_warmup_command = tick.controller.command;
                self.last_warmup_envelope_rad = tick.controller.envelope_rad;
            }
            flowtank_cosim::Stage::ClosedLoop => {
                if self.first.is_none() {
                    let s = tick.controller.tracking.signals;
                    self.first = Some((tick.controller.command, s.error_rad, s.error_rate_rad_s));
                }
            }
        }
    }
    fn cancelled(&self) -> bool {
        self.first.is_some()
    }
}

fn switch(closing: flowtank_cosim::LoopClosing) -> Switch {
    use flowtank_controller::block::EnvelopeController;
    use flowtank_controller::build::{LoopSettings, build_tracking};
    use flowtank_controller::pid::EFormGains;
    use flowtank_controller::presets::PresetGains;
    use flowtank_controller::reference::EnvelopeReference;
    use flowtank_controller::saturation::CommandLimits;
    use flowtank_controller::valves::ValveRhythm;
    // the recorded target's law: raw derivative, no anti-windup, no limits
    let settings = LoopSettings {
        derivative_filter_s: 0.0,
        limits: CommandLimits::unlimited().with_anti_windup(false),
        ..LoopSettings::default()
    };
    let gains = PresetGains::Pid(EFormGains::new(1.5, 0.29, 0.15).unwrap());
    let tracking = build_tracking(&gains, EnvelopeReference::paper_flow_study(), settings).unwrap();
    let controller = EnvelopeController::new(tracking, ValveRhythm::paper()).unwrap();
    let mut t = trial(0.0, 1.0);
    t.controller = controller;
    t.warmup = WarmupParams {
        min_s: 2.0,
        max_s: 2.0,
        command: 0.979,
        closing,
        ..WarmupParams::default()
    };
    let mut obs = Switch::default();
    t.run(&mut obs).unwrap();
    obs
}

#[test]
fn a_bumpless_switch_starts_on_the_warm_up_command() {
    let s = switch(flowtank_cosim::LoopClosing::Bumpless);
    let (first, e1, rate) = s.first.unwrap();
    // the preload makes P + I equal the warm-up command at the last warm-up error e0 (the
    // envelope then against q*(0)); the first tick adds only what moved since: the error's
    // change, one integrator step and the derivative (which starts from -dq*/dt)
    let reference = flowtank_controller::reference::EnvelopeReference::paper_flow_study();
    let e0 = s.last_warmup_envelope_rad - reference.value_rad(0.0);
    let expected = s.last_warmup_command - 1.5 * (e1 - e0) - 0.29 * e1 * 1e-3 - 0.15 * rate;
    assert!(
        (first - expected).abs() < 1e-12,
        "{first} vs {expected}: e1 {e1} e0 {e0} rate {rate}"
    );
    assert!((first - s.last_warmup_command).abs() < 0.01, "{first}");
}

#[test]
fn a_loop_closed_from_zero_starts_at_the_laws_output_with_an_empty_integrator() {
    let s = switch(flowtank_cosim::LoopClosing::FromZero);
    let (first, e, rate) = s.first.unwrap();
    // U = -(Kp e + Ki (0 + e dt) + Kd de/dt): the integrator held nothing from the warm-up
    let law = -(1.5 * e + 0.29 * e * 1e-3 + 0.15 * rate);
    assert!((first - law).abs() < 1e-12, "{first} vs {law}");
    // and the command jumps away from the warm-up's, as on the lab's target
    assert!((first - s.last_warmup_command).abs() > 0.1, "{first}");
}

/// Opening the loop on a trial's own logged command must give back that trial: the plant sees
/// the same drive at every tick, so its envelope is identical to the last bit. A replay that
/// shifted the series by a tick, or drove the plant with anything but the series, fails here.
#[test]
fn replaying_a_trials_own_command_reproduces_its_envelope_exactly() {
    let mut closed = trial(0.0, 3.0);
    let reference = closed.run(&mut NoObserver).unwrap();
    let mut opened = trial(0.0, 3.0);
    opened.command_replay = Some(reference.record.command.clone());
    let replayed = opened.run(&mut NoObserver).unwrap();
    assert_eq!(replayed.record.command, reference.record.command);
    assert_eq!(replayed.record.envelope_rad, reference.record.envelope_rad);
    // and a different command gives a different trial (the series is what drives it)
    let mut other = trial(0.0, 3.0);
    other.command_replay = Some(vec![0.2]);
    let held = other.run(&mut NoObserver).unwrap();
    assert!(held.record.command.iter().all(|&u| u == 0.2));
    assert_ne!(held.record.envelope_rad, reference.record.envelope_rad);
}

/// The envelope at every warm-up tick of a trial whose estimator is the lab's target's
/// (newest peak, smoothed, Tf2 = 0.8 s), started `lead_s` before the loop closes if given.
fn peak_filter_warmup(lead_s: Option<f64>) -> Vec<(f64, f64)> {
    use flowtank_controller::block::EnvelopeController;
    use flowtank_controller::envelope::{EnvelopeKind, PeakFilterParams};
    use flowtank_controller::valves::ValveRhythm;
    struct Envelopes(Vec<(f64, f64)>);
    impl flowtank_cosim::Observer for Envelopes {
        fn tick(&mut self, tick: &flowtank_cosim::Tick<'_>) {
            if tick.stage == flowtank_cosim::Stage::WarmUp {
                self.0.push((tick.time_s, tick.controller.envelope_rad));
            }
        }
    }
    let mut t = trial(0.0, 0.01);
    let tracking = t.controller.tracking().clone();
    t.controller = EnvelopeController::with_envelope(
        tracking,
        ValveRhythm::paper(),
        EnvelopeKind::PeakFilter(PeakFilterParams::default()),
    )
    .unwrap();
    t.warmup = WarmupParams {
        min_s: 6.0,
        max_s: 6.0,
        command: 0.979,
        estimator_start_before_closing_s: lead_s,
        ..WarmupParams::default()
    };
    let mut obs = Envelopes(Vec::new());
    t.run(&mut obs).unwrap();
    obs.0
}

/// The lab's estimator, started 1 s before the loop closes, is still filling at the closing:
/// until the restart the trial is the same to the last bit (the estimator does not drive the
/// warm-up), right after it the envelope is 0 (no peak yet), and at the closing it is at most
/// the fraction 1 - (1 - a2)^n of the steady one that a first-order filter (a2 = Ts / (Tf2 +
/// Ts)) reaches in the n = 100 updates of that second.
#[test]
fn an_estimator_started_before_the_closing_is_still_filling_when_the_loop_closes() {
    let steady = peak_filter_warmup(None);
    let restarted = peak_filter_warmup(Some(1.0));
    assert_eq!(steady.len(), restarted.len());
    let restart = steady.iter().position(|&(t, _)| t >= 5.0 - 1e-9).unwrap();
    assert_eq!(steady[..restart], restarted[..restart]);
    assert_eq!(restarted[restart].1, 0.0);
    let (at_closing, full) = (restarted.last().unwrap().1, steady.last().unwrap().1);
    let a2 = 0.01 / (0.8 + 0.01);
    let reached = 1.0 - (1.0_f64 - a2).powi(100);
    assert!(full > 0.2, "the warm-up bends the body: {full} rad");
    assert!(
        at_closing > 0.0 && at_closing <= reached * full * 1.01,
        "{at_closing} rad at the closing, {full} rad steady (at most {:.3} of it)",
        reached
    );
}
