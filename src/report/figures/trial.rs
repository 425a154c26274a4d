//! The figures' input: the closed-loop series and the tracking-error statistic of one trial.

use serde::Serialize;

/// The closed-loop part of one trial, time from 0 to 30 s (typically sampled at 100-1000 Hz).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialSeries {
    /// Bulk flow speed U of the tank \[m/s\].
    pub flow_speed_m_s: f64,
    /// Controller name, e.g. "PID" or "PID-LRLES".
    pub controller: String,
    /// Trial (repetition) number within the condition.
    pub trial: usize,
    /// Time since the loop was closed \[s\], strictly increasing.
    pub time_s: Vec<f64>,
    /// Measured bending angle \[rad\], one per time sample.
    pub bending_angle_rad: Vec<f64>,
    /// Reconstructed bending envelope q \[rad\], one per time sample.
    pub envelope_rad: Vec<f64>,
    /// Envelope reference q* \[rad\], one per time sample.
    pub reference_rad: Vec<f64>,
}

/// The tracking error of one trial over the steady-state window [10, 30] s.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialStatistic {
    /// Bulk flow speed U of the tank \[m/s\].
    pub flow_speed_m_s: f64,
    /// Controller name, e.g. "PID" or "PID-LRLES".
    pub controller: String,
    /// Trial (repetition) number within the condition.
    pub trial: usize,
    /// RMSE of the envelope tracking error over the window \[rad\].
    pub rmse_rad: f64,
    /// Per-sample envelope tracking error e = q - q* over the window \[rad\].
    pub errors_rad: Vec<f64>,
}

/// "PID at 0.051 m/s, trial 2".
pub(super) fn describe_trial(controller: &str, flow_speed_m_s: f64, trial: usize) -> String {
    format!("{controller} at {flow_speed_m_s} m/s, trial {trial}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_serialize_with_unit_names() {
        let s = TrialStatistic {
            flow_speed_m_s: 0.051,
            controller: "PID".into(),
            trial: 0,
            rmse_rad: 0.02,
            errors_rad: vec![0.01, -0.02],
        };
        let json = serde_json::to_string(&s).unwrap();
        assert!(json.contains("\"flow_speed_m_s\":0.051") && json.contains("\"errors_rad\""));
    }
}
