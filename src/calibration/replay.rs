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

/// Runs the campaign's trial of `controller` (the first trial when `None`) and returns its
/// closed-loop signals on the recording's clock.
///
/// # Errors
/// No such controller, a trial that fails, a reference that does not follow the recording,
/// a closed loop that ends before the recording does.
pub fn simulate(
    campaign: &Campaign,
    controller: Option<&str>,
    recording: &RecordedTrial,
    events: &Events,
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
    simulate_spec(campaign, spec, recording, events)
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
    let mut trial = campaign.build_trial(spec).map_err(|e| e.to_string())?;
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
