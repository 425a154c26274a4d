//! The measured trial: `shared/data/static-water-pid.csv` (see its README): 1 kHz rows, four
//! signals as (sample index, value) column pairs: controller output, envelope [rad],
//! reference [rad], error = reference - envelope [rad].

use std::path::Path;

/// One sample of the measured trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredSample {
    pub command: f64,
    pub envelope_rad: f64,
    pub reference_rad: f64,
}

/// The measured trial at 1 kHz, time 0 at the file's first row.
#[derive(Debug, Clone)]
pub struct MeasuredTrial {
    pub sample_rate_hz: f64,
    pub samples: Vec<MeasuredSample>,
}

impl MeasuredTrial {
    /// Parses the CSV; errors name the line.
    pub fn from_csv(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let mut samples = Vec::new();
        for (i, line) in text.lines().enumerate().skip(1) {
            if line.trim().is_empty() {
                continue;
            }
            let cols: Vec<f64> = line
                .split(',')
                .map(|c| c.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| format!("{}:{}: {e}", path.display(), i + 1))?;
            if cols.len() < 8 {
                return Err(format!(
                    "{}:{}: {} columns, 8 expected",
                    path.display(),
                    i + 1,
                    cols.len()
                ));
            }
            samples.push(MeasuredSample {
                command: cols[1],
                envelope_rad: cols[3],
                reference_rad: cols[5],
            });
        }
        if samples.len() < 1000 {
            return Err(format!(
                "{}: only {} samples",
                path.display(),
                samples.len()
            ));
        }
        Ok(Self {
            sample_rate_hz: 1000.0,
            samples,
        })
    }

    /// The sample at file time `t_s` (nearest row).
    pub fn at(&self, t_s: f64) -> Option<MeasuredSample> {
        let k = (t_s * self.sample_rate_hz).round();
        (k >= 0.0)
            .then(|| self.samples.get(k as usize).copied())
            .flatten()
    }

    /// RMSE of reference - envelope over [t1, t2] of file time [rad].
    pub fn rmse_between(&self, t1_s: f64, t2_s: f64) -> f64 {
        let (a, b) = (
            (t1_s * self.sample_rate_hz) as usize,
            (t2_s * self.sample_rate_hz) as usize,
        );
        let s = &self.samples[a.min(self.samples.len())..b.min(self.samples.len())];
        (s.iter()
            .map(|m| (m.reference_rad - m.envelope_rad).powi(2))
            .sum::<f64>()
            / s.len().max(1) as f64)
            .sqrt()
    }
}
