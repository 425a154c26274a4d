//! Recordings of the real fish: the closed-loop trials the lab logged on its real-time target,
//! read, checked and placed on their own clock.
//!
//! The format (`shared/data/static-water-pid.csv` and the lab's other logs): a header line
//! naming four signals, each as a pair of columns `(sample index, value)` at 1 kHz:
//! the controller output (the pressure regulator's command), the measured bending-angle
//! envelope [rad], the bending-angle reference [rad] and the error = reference - envelope
//! [rad]. Every problem is reported with its line and column.

mod csv;
mod events;

pub use csv::{COLUMNS, RecordingError};
pub use events::Events;

use std::path::Path;

/// One sample of a recorded trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordedSample {
    /// The controller output (the regulator command) [command units].
    pub command: f64,
    /// The envelope the target computed [rad].
    pub envelope_rad: f64,
    /// The reference [rad].
    pub reference_rad: f64,
    /// The logged error, reference - envelope [rad].
    pub error_rad: f64,
}

/// A recorded trial at its sample rate, time 0 at the file's first row.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedTrial {
    /// Where it was read from (for messages).
    pub origin: String,
    pub sample_rate_hz: f64,
    pub samples: Vec<RecordedSample>,
}

impl RecordedTrial {
    /// Reads and checks a recording.
    ///
    /// # Errors
    /// [`RecordingError`] naming the file, line and column of the first problem.
    pub fn from_csv(path: &Path) -> Result<Self, RecordingError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| RecordingError::Read {
            origin: origin.clone(),
            cause: e.to_string(),
        })?;
        csv::parse(origin, &text)
    }

    /// Parses recording text (`origin` names it in messages).
    ///
    /// # Errors
    /// As [`Self::from_csv`].
    pub fn from_text(origin: &str, text: &str) -> Result<Self, RecordingError> {
        csv::parse(origin.to_owned(), text)
    }

    /// Seconds per sample.
    #[must_use]
    pub fn dt_s(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }

    /// Length [s].
    #[must_use]
    pub fn duration_s(&self) -> f64 {
        self.samples.len() as f64 * self.dt_s()
    }

    /// The sample nearest to file time `t_s`, if the recording covers it.
    #[must_use]
    pub fn at(&self, t_s: f64) -> Option<RecordedSample> {
        let k = (t_s * self.sample_rate_hz).round();
        (k >= 0.0)
            .then(|| self.samples.get(k as usize).copied())
            .flatten()
    }

    /// RMS of reference - envelope over file time [t1, t2] [rad].
    #[must_use]
    pub fn rmse_between(&self, t1_s: f64, t2_s: f64) -> f64 {
        let n = self.samples.len();
        let a = ((t1_s * self.sample_rate_hz).max(0.0) as usize).min(n);
        let b = ((t2_s * self.sample_rate_hz).max(0.0) as usize).min(n);
        let s = &self.samples[a..b.max(a)];
        (s.iter()
            .map(|m| (m.reference_rad - m.envelope_rad).powi(2))
            .sum::<f64>()
            / s.len().max(1) as f64)
            .sqrt()
    }

    /// When the reference starts and the loop closes, read from the signals.
    ///
    /// # Errors
    /// [`RecordingError::Events`] when the recording shows neither.
    pub fn events(&self) -> Result<Events, RecordingError> {
        events::find(self)
    }
}
