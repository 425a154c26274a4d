//! A scenario's trial replayed on a recording's clock: the simulated signals at the recorded
//! samples' file times, so that the two can be compared sample by sample.
//!
//! The simulated trial's clock starts when its loop closes; the recording's loop closes at
//! [`Events::loop_closed_s`] of file time, so file time = trial time + that. The scenario's
//! reference must follow the recorded one on that clock (its phase set accordingly): a
//! reference that does not is refused with the phase that would fit.

use crate::analysis::comparison::TrialSignals;
use crate::campaign::{Campaign, TrialSpec};
use crate::measured::{Events, RecordedTrial};
use flowtank_cosim::NoObserver;

/// Largest difference between the simulated and the recorded reference accepted [rad]: the
/// log's 5 decimals and a millisecond of the 30 s sine (2 pi 0.1 / 30 x 1e-3 = 2e-5 rad)
/// are far below it, a wrong phase or amplitude far above.
pub const REFERENCE_TOLERANCE_RAD: f64 = 2e-3;

/// The recorded signals from the loop's closing to the end, on file time.
#[must_use]
pub fn recorded_signals(recording: &RecordedTrial, events: &Events) -> TrialSignals {
    let dt = recording.dt_s();
    let first = (events.loop_closed_s / dt).round() as usize;
    let mut s = TrialSignals::default();
    for (k, m) in recording.samples.iter().enumerate().skip(first) {
        s.time_s.push(k as f64 * dt);
        s.envelope_rad.push(m.envelope_rad);
        s.reference_rad.push(m.reference_rad);
        s.command.push(m.command);
    }
    s
}

/// The recorded command from the loop's closing, one value per control tick of `dt_s` over
/// `closed_loop_s` (each tick takes the sample nearest its file time; past the end, the last).
#[must_use]
pub fn recorded_command_on_ticks(
    recording: &RecordedTrial,
    events: &Events,
    dt_s: f64,
    closed_loop_s: f64,
) -> Vec<f64> {
    let ticks = (closed_loop_s / dt_s).ceil().max(1.0) as usize;
    let mut last = recording.samples.last().map_or(0.0, |m| m.command);
    (0..ticks)
        .map(|k| {
            if let Some(m) = recording.at(k as f64 * dt_s + events.loop_closed_s) {
                last = m.command;
            }
            last
        })
        .collect()
}

/// Runs every trial of `controller` (the first trial's controller when `None`) at the
/// campaign's first flow condition, its loop as `mode` says, in parallel, and returns their
/// closed-loop signals on the recording's clock in the campaign's order.
///
/// # Errors
/// As [`simulate`].
pub fn simulate_realisations(
    campaign: &Campaign,
    controller: Option<&str>,
    recording: &RecordedTrial,
    events: &Events,
    mode: Loop,
) -> Result<Vec<TrialSignals>, String> {
    use rayon::prelude::*;
    let first = campaign
        .trials
        .first()
        .ok_or_else(|| "the scenario has no trial".to_owned())?;
    let name = controller.unwrap_or(&first.controller_name);
    let specs: Vec<&TrialSpec> = campaign
        .trials
        .iter()
        .filter(|t| t.controller_name == name && t.condition == first.condition)
        .collect();
    if specs.is_empty() {
        // the same message as a single trial's
        simulate(campaign, controller, recording, events, mode)?;
    }
    specs
        .par_iter()
        .map(|spec| run_on_clock(campaign, spec, recording, events, mode))
        .collect()
}

/// Runs the campaign's trial of `controller` (the first trial when `None`), its loop as `mode`
/// says, and returns its closed-loop signals on the recording's clock.
///
/// # Errors
/// No such controller, a trial that fails, a reference that does not follow the recording,
/// a closed loop that ends before the recording does.
pub fn simulate(
    campaign: &Campaign,
    controller: Option<&str>,
    recording: &RecordedTrial,
    events: &Events,
    mode: Loop,
) -> Result<TrialSignals, String> {
    let spec = match controller {
        None => campaign.trials.first(),
        Some(name) => campaign.trials.iter().find(|t| t.controller_name == name),
    }
    .ok_or_else(|| match controller {
        None => "the scenario has no trial".to_owned(),
        Some(name) => format!(
            "the scenario has no controller named `{name}` (it has {:?})",
            campaign
                .scenario
                .controllers
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
        ),
    })?;
    run_on_clock(campaign, spec, recording, events, mode)
}

/// Runs one trial of the campaign and returns its closed-loop signals on the recording's
/// clock.
///
/// # Errors
/// As [`simulate`].
pub fn simulate_spec(
    campaign: &Campaign,
    spec: &TrialSpec,
    recording: &RecordedTrial,
    events: &Events,
) -> Result<TrialSignals, String> {
    run_on_clock(campaign, spec, recording, events, Loop::Closed)
}

/// How the simulated trial's loop runs on the recording's clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loop {
    /// The scenario's controller closes the loop.
    Closed,
    /// The loop is opened: the plant is driven by the recorded command (through the
    /// scenario's output stage), so what differs from the recording is the plant's own
    /// response and what disturbs it, not the feedback's answer to them.
    RecordedCommand,
}

/// Runs one trial with its loop as `mode` says and returns its signals on the recording's
/// clock.
///
/// # Errors
/// As [`simulate`].
pub fn run_on_clock(
    campaign: &Campaign,
    spec: &TrialSpec,
    recording: &RecordedTrial,
    events: &Events,
    mode: Loop,
) -> Result<TrialSignals, String> {
    let mut trial = campaign.build_trial(spec).map_err(|e| e.to_string())?;
    if mode == Loop::RecordedCommand {
        trial.command_replay = Some(recorded_command_on_ticks(
            recording,
            events,
            trial.controller.tracking().dt_s(),
            trial.closed_loop_s,
        ));
    }
    let outcome = trial.run(&mut NoObserver).map_err(|e| e.to_string())?;
    let r = &outcome.record;
    let dt = recording.dt_s();
    let mut s = TrialSignals::default();
    let mut worst = (0.0_f64, 0.0_f64);
    for (k, &t) in r.time_s.iter().enumerate() {
        // on the recording's sample grid (the trial steps at the control period, 1 ms)
        let file_t = ((t + events.loop_closed_s) / dt).round() * dt;
        if let Some(m) = recording.at(file_t) {
            let d = (r.reference_rad[k] - m.reference_rad).abs();
            if d > worst.0 {
                worst = (d, file_t);
            }
        }
        s.time_s.push(file_t);
        s.envelope_rad.push(r.envelope_rad[k]);
        s.reference_rad.push(r.reference_rad[k]);
        s.command.push(r.command[k]);
    }
    if worst.0 > REFERENCE_TOLERANCE_RAD {
        return Err(format!(
            "the scenario's reference differs from the recorded one by {:.4} rad at {:.3} s of \
             the recording: set `reference` to the recording's (its phase counted from the loop's \
             closing at {:.3} s)",
            worst.0, worst.1, events.loop_closed_s
        ));
    }
    let end = s.time_s.last().copied().unwrap_or(0.0);
    if end + 2.0 * dt < events.end_s {
        return Err(format!(
            "the simulated closed loop ends at {end:.3} s of the recording, which runs to {:.3} s: \
             lengthen `protocol.closed_loop_s` to at least {:.3} s",
            events.end_s,
            events.end_s - events.loop_closed_s
        ));
    }
    Ok(s)
}
