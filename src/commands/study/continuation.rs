//! `flowtank study continuation [SCENARIO]`: the U continuation. Builds the scenario's trial
//! blocks once (its first planned trial of the chosen controller, at the first speed), steps
//! them through the up sweep and then the down sweep with only the flow's speed changed
//! ([`flowtank_cosim::Continuation`]), analyses each speed's dwell
//! ([`flowtank::analysis::continuation`]) and writes continuation.csv, continuation.json and
//! the figure into `--out`.
//!
//! Order: the options are checked (each error names its option), then the scenario (its key
//! `flow.model`), then the output folder's writability, all before the first step is taken.

use super::super::plumbing::{bar_style, cancel_on_ctrl_c, output_dir, writable_dir};
use super::continuation_outputs::{Report, SweepOptions, print_summary, write_outputs};
use crate::cli::{ContinuationArgs, DriveArg};
use anyhow::{Context, bail};
use flowtank::analysis::continuation::{Direction, StepSignals, hysteresis, summarise_step};
use flowtank::campaign::Campaign;
use flowtank::scenario::plant::MAX_TANK_SPEED_CM_S;
use flowtank::scenario::{FlowModelKind, LoadedScenario, speed_m_s};
use flowtank_cosim::{
    Continuation, ContinuationPlan, Drive, MAX_SPEED_STEPS, Observer, SpeedRecord, Tick,
};
use indicatif::{ProgressBar, ProgressDrawTarget};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Runs the continuation; exit 130 when interrupted (the finished speeds written), 1 when the
/// solver failed at a speed (likewise).
pub fn run(args: &ContinuationArgs) -> anyhow::Result<ExitCode> {
    let options = SweepOptions::from_args(args)?;
    let speeds = sweep_speeds(&options)?;
    let loaded = match &args.scenario {
        Some(path) => LoadedScenario::from_file(path)?,
        None => LoadedScenario::paper_campaign()?,
    };
    check_flow_model(&loaded, &speeds)?;
    let campaign = Campaign::new(loaded)?;
    let scenario = campaign.scenario.scenario();
    let name = scenario.name.clone().unwrap_or_else(|| "scenario".into());
    let controllers = &campaign.scenario.controllers;
    let controller = match &args.controller {
        None => 0,
        Some(wanted) => controllers
            .iter()
            .position(|c| &c.name == wanted)
            .with_context(|| {
                let names: Vec<&str> = controllers.iter().map(|c| c.name.as_str()).collect();
                format!(
                    "--controller {wanted}: the scenario has no such controller (it has {})",
                    names.join(", ")
                )
            })?,
    };
    let mut spec = campaign
        .trials
        .iter()
        .find(|t| t.controller == controller)
        .cloned()
        .context("the scenario plans no trial (`protocol.trials_per_condition` = 0?)")?;
    spec.flow_speed_cm_s = speeds[0].1;
    let trial = campaign.build_trial(&spec)?;
    let period_s = trial.controller.rhythm().period_s();
    if options.dwell_s < 2.0 * period_s {
        bail!(
            "--dwell-s {}: shorter than two flapping periods (2 x {period_s:.3} s): the cycle \
             quantities need whole cycles",
            options.dwell_s
        );
    }
    let drive = match args.drive {
        DriveArg::OpenLoop => {
            let command = args.command.unwrap_or(trial.warmup.command);
            if !command.is_finite() {
                bail!("--command {command}: the open-loop command must be finite");
            }
            Drive::OpenLoop { command }
        }
        DriveArg::ClosedLoop => {
            if args.command.is_some() {
                bail!(
                    "--command sets the open loop's command: it has no use with --drive closed-loop"
                );
            }
            Drive::ClosedLoop
        }
    };
    let out_dir = output_dir(args.out.as_deref(), &format!("{name}-continuation"));
    writable_dir(&out_dir)?;
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("cannot create the output folder {}", out_dir.display()))?;
    let plan = ContinuationPlan {
        speeds_m_s: speeds.iter().map(|&(_, v)| speed_m_s(v)).collect(),
        settle_s: options.settle_s,
        dwell_s: options.dwell_s,
        drive,
    };
    let warmup_cap_s = match drive {
        Drive::ClosedLoop => trial.warmup.max_s,
        Drive::OpenLoop { .. } => 0.0,
    };
    let mut continuation = Continuation {
        controller: trial.controller,
        plant: trial.plant,
        flow: trial.flow,
        warmup: trial.warmup,
    };
    let cancel = cancel_on_ctrl_c();
    let total_s = warmup_cap_s + speeds.len() as f64 * (options.settle_s + options.dwell_s);
    let bar = ProgressBar::new((total_s * 10.0) as u64);
    if args.json {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(bar_style(
        "{prefix:>8} [{bar:40}] {msg} {elapsed_precise} (ETA {eta})",
    ));
    bar.set_prefix("U sweep");
    let mut observer = Progress {
        bar: bar.clone(),
        cancel: &cancel,
        ticks: 0,
        speeds: &speeds,
        step_s: options.settle_s + options.dwell_s,
        warmup_cap_s,
        shown: usize::MAX,
    };
    let started = Instant::now();
    let outcome = continuation
        .run(&plan, &mut observer)
        .context("the continuation could not start")?;
    let wall_s = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let closed = drive == Drive::ClosedLoop;
    let steps = outcome
        .steps
        .iter()
        .map(|r| summarise_step(r.step, &signals(r, speeds[r.step].0, closed)))
        .collect::<Result<Vec<_>, _>>()?;
    let hysteresis = hysteresis(&steps);
    let cancelled = cancel.load(Ordering::Relaxed) && !outcome.completed;
    let report = Report {
        scenario: name,
        origin: campaign.scenario.loaded.origin.clone(),
        controller: controllers[controller].name.clone(),
        drive: match drive {
            Drive::OpenLoop { .. } => "open-loop",
            Drive::ClosedLoop => "closed-loop",
        },
        command: match drive {
            Drive::OpenLoop { command } => Some(command),
            Drive::ClosedLoop => None,
        },
        options,
        planned_steps: speeds.len(),
        completed: outcome.completed,
        cancelled,
        failure: outcome.failure.as_ref().map(ToString::to_string),
        warmup_s: outcome.warmup_s,
        warmup_steady: outcome.warmup_steady,
        wall_s,
        steps,
        hysteresis,
        figures: Vec::new(),
    };
    let report = write_outputs(report, &out_dir)?;
    if args.json {
        super::super::print_json(&report)?;
    } else {
        print_summary(&report, &out_dir);
    }
    if let Some(e) = &report.failure {
        eprintln!("warning: {e} (the speeds finished before are written)");
    }
    Ok(if cancelled {
        ExitCode::from(130)
    } else if report.failure.is_some() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// One recorded dwell as the analysis reads it: the body's own bending angle (no sensor
/// offset or noise), the reference in closed loop only.
fn signals(r: &SpeedRecord, direction: Direction, closed_loop: bool) -> StepSignals<'_> {
    StepSignals {
        direction,
        flow_speed_m_s: r.flow_speed_m_s,
        time_s: &r.time_s,
        bending_angle_rad: &r.true_bending_angle_rad,
        envelope_rad: &r.envelope_rad,
        reference_rad: closed_loop.then_some(r.reference_rad.as_slice()),
        tail_lateral_m: &r.tail_lateral_m,
    }
}

/// The speeds of both sweeps [cm/s]: `from`, `from + step`, ... up to `to` (to a billionth of
/// a step), then the same back down, the top speed visited twice (the down sweep starts where
/// the up sweep ends).
///
/// # Errors
/// A bad range or step, or more than [`MAX_SPEED_STEPS`] steps in all; the error names the
/// option.
pub fn sweep_speeds(o: &SweepOptions) -> anyhow::Result<Vec<(Direction, f64)>> {
    for (option, v) in [
        ("--from-cm-s", o.from_cm_s),
        ("--to-cm-s", o.to_cm_s),
        ("--step-cm-s", o.step_cm_s),
    ] {
        if !v.is_finite() {
            bail!("{option} {v}: must be a finite number");
        }
    }
    if o.from_cm_s < 0.0 {
        bail!(
            "--from-cm-s {}: a flow speed must be >= 0 cm/s",
            o.from_cm_s
        );
    }
    if o.to_cm_s > MAX_TANK_SPEED_CM_S {
        bail!(
            "--to-cm-s {}: above the tank's top speed, {MAX_TANK_SPEED_CM_S} cm/s",
            o.to_cm_s
        );
    }
    if o.from_cm_s > o.to_cm_s {
        bail!(
            "--from-cm-s {} is above --to-cm-s {}: the up sweep goes from the one to the other",
            o.from_cm_s,
            o.to_cm_s
        );
    }
    if o.step_cm_s <= 0.0 {
        bail!(
            "--step-cm-s {}: the speed step must be > 0 cm/s",
            o.step_cm_s
        );
    }
    let intervals = ((o.to_cm_s - o.from_cm_s) / o.step_cm_s + 1e-9).floor();
    let too_many = || {
        anyhow::anyhow!(
            "--step-cm-s {}: {}..{} cm/s would take more than the {MAX_SPEED_STEPS} speed steps \
             a continuation may have (both sweeps)",
            o.step_cm_s,
            o.from_cm_s,
            o.to_cm_s
        )
    };
    if !(intervals.is_finite() && intervals < MAX_SPEED_STEPS as f64) {
        return Err(too_many());
    }
    let per_sweep = (intervals as usize).checked_add(1).ok_or_else(too_many)?;
    if per_sweep.checked_mul(2).is_none_or(|n| n > MAX_SPEED_STEPS) {
        return Err(too_many());
    }
    let up: Vec<f64> = (0..per_sweep)
        .map(|i| o.from_cm_s + i as f64 * o.step_cm_s)
        .collect();
    Ok(up
        .iter()
        .map(|&v| (Direction::Up, v))
        .chain(up.iter().rev().map(|&v| (Direction::Down, v)))
        .collect())
}

/// Only flow models that can change their speed mid-run: the reduced-order flow, and no flow
/// at U = 0.
fn check_flow_model(loaded: &LoadedScenario, speeds: &[(Direction, f64)]) -> anyhow::Result<()> {
    match loaded.scenario.flow.model {
        FlowModelKind::Rom => Ok(()),
        FlowModelKind::None if speeds.iter().all(|&(_, v)| v == 0.0) => Ok(()),
        FlowModelKind::None => Err(loaded
            .error_at(
                "flow.model",
                "\"none\" has no fluid to speed up: the continuation needs flow.model = \"rom\" \
                 (or --to-cm-s 0)",
            )
            .into()),
        FlowModelKind::Lbm => Err(loaded
            .error_at(
                "flow.model",
                "\"lbm\": the lattice tank cannot change its speed during a run (its inlet and \
                 sponge are set up for one speed); the continuation needs flow.model = \"rom\"",
            )
            .into()),
    }
}

/// The progress bar (simulated seconds x 10, the speed under way) and Ctrl-C.
struct Progress<'a> {
    bar: ProgressBar,
    cancel: &'a AtomicBool,
    ticks: u64,
    speeds: &'a [(Direction, f64)],
    /// Settle plus dwell [s].
    step_s: f64,
    /// The closed loop's warm-up cap (its actual length is known at its end) [s].
    warmup_cap_s: f64,
    shown: usize,
}

impl Observer for Progress<'_> {
    fn tick(&mut self, tick: &Tick<'_>) {
        self.ticks += 1;
        if !self.ticks.is_multiple_of(200) {
            return;
        }
        let warming = self.warmup_cap_s > 0.0 && tick.trial_time_s < 0.0;
        let (position_s, step) = if warming {
            (tick.time_s, usize::MAX - 1)
        } else {
            let since = if self.warmup_cap_s > 0.0 {
                tick.trial_time_s
            } else {
                tick.time_s
            };
            let step = ((since / self.step_s) as usize).min(self.speeds.len() - 1);
            (self.warmup_cap_s + since, step)
        };
        self.bar.set_position((position_s * 10.0) as u64);
        if step != self.shown {
            self.shown = step;
            let message = match self.speeds.get(step) {
                Some((d, v)) => format!(
                    "speed {}/{}: {v} cm/s ({})",
                    step + 1,
                    self.speeds.len(),
                    d.name()
                ),
                None => "closed loop: the warm-up".to_owned(),
            };
            self.bar.set_message(message);
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}
