//! Analysis of recorded trials: the paper's error metric and statistics.
//!
//! - [`rmse`]: RMSE of the tracking error over a window (eq. 10);
//! - [`descriptive`]: mean, standard deviation and interquartile range of per-trial RMSE, and
//!   the crate's one quantile (type 7, also used by the report's figures);
//! - [`wilcoxon`]: the paired Wilcoxon signed-rank test (scipy.stats.wilcoxon's defaults);
//! - [`forces`]: statistics of a force record (mean drag, lift RMS, shedding frequency);
//! - [`strouhal`]: a trial's flapping frequency, tail excursion, Strouhal number, thrust and
//!   mast torques;
//! - [`decomposition`]: the make-up of a tracking error (mean, the reference's harmonics, the
//!   flapping band, the slow oscillations, the rest);
//! - [`comparison`]: a simulated trial beside a recorded one, with the agreement targets;
//! - [`disturbance`]: the disturbance that would explain what a plant driven by the recorded
//!   command leaves of the recorded envelope.

pub mod bumps;
pub mod comparison;
pub mod continuation;
pub mod decomposition;
pub mod descriptive;
pub mod disturbance;
pub mod dmd;
pub mod forces;
pub mod rmse;
pub mod strouhal;
pub mod wake;
pub mod wilcoxon;

/// Why an analysis could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    #[error("{what}: the two samples have different lengths ({left} and {right})")]
    LengthMismatch {
        what: &'static str,
        left: usize,
        right: usize,
    },
    #[error("{what}: no samples{detail}")]
    Empty { what: &'static str, detail: String },
    #[error("{what}: a sample is not finite ({value})")]
    NotFinite { what: &'static str, value: f64 },
}
