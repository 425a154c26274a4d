//! The events of a recorded trial, read from its signals: when the reference starts and when
//! the loop closes.
//!
//! - The reference is logged as 0 until it starts (1.632 s into `static-water-pid.csv`).
//! - Before the loop closes the command holds the open-loop value; the first sample that
//!   differs is the first closed-loop command (3.805 s: 0.979 -> 0.355).

use super::RecordedTrial;
use super::csv::RecordingError;

/// When things happen in a recorded trial (file time, 0 at its first row).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Events {
    /// The first sample with a non-zero reference [s].
    pub reference_start_s: f64,
    /// The first closed-loop sample: the command leaves its open-loop value [s].
    pub loop_closed_s: f64,
    /// The open-loop command held before [command units].
    pub open_loop_command: f64,
    /// The end of the recording [s].
    pub end_s: f64,
}

pub(super) fn find(trial: &RecordedTrial) -> Result<Events, RecordingError> {
    let missing = |message: &str| RecordingError::Events {
        origin: trial.origin.clone(),
        message: message.to_owned(),
    };
    let dt = trial.dt_s();
    let s = &trial.samples;
    let reference_start = s
        .iter()
        .position(|m| m.reference_rad != 0.0)
        .ok_or_else(|| missing("the reference is 0 throughout: no reference start"))?;
    let open_loop_command = s[0].command;
    let loop_closed = s
        .iter()
        .position(|m| m.command != open_loop_command)
        .ok_or_else(|| {
            missing("the command never leaves its first value: the loop never closes")
        })?;
    Ok(Events {
        reference_start_s: reference_start as f64 * dt,
        loop_closed_s: loop_closed as f64 * dt,
        open_loop_command,
        end_s: s.len() as f64 * dt,
    })
}
