//! What a campaign produces: per-trial RMSE (eq. 10) and errors, the per-trial swimming
//! metrics (flapping frequency, tail excursion, Strouhal number, thrust, mast torques) and
//! bump metrics (the envelope's residual and its modes), per-condition statistics and error
//! lobes, the paired Wilcoxon test, and the paper's values beside the simulated ones.

use super::TrialSpec;
use crate::analysis::bumps::{
    BumpMetrics, ConditionLobes, TrialWindow, condition_metrics, trial_metrics,
};
use crate::analysis::descriptive::{Summary, summarize};
use crate::analysis::rmse::rmse_over_window;
use crate::analysis::strouhal::{SwimMetrics, SwimSignals, swim_metrics};
use crate::analysis::wake::WakeMetrics;
use crate::analysis::wilcoxon::{WilcoxonResult, wilcoxon_signed_rank};
use flowtank_cosim::{ClosedLoopRecord, TrialError, TrialOutcome};
use serde::Serialize;

/// Rate at which closed-loop series are kept for the figures [Hz].
pub const FIGURE_RATE_HZ: f64 = 100.0;

/// The closed-loop signals kept for the figures (decimated).
#[derive(Debug, Clone, Serialize, Default)]
pub struct FigureSeries {
    pub time_s: Vec<f64>,
    pub bending_angle_rad: Vec<f64>,
    pub envelope_rad: Vec<f64>,
    pub reference_rad: Vec<f64>,
}

/// One finished (or failed) trial.
#[derive(Debug, Clone, Serialize)]
pub struct TrialResult {
    pub spec: TrialSpec,
    /// "completed", "cancelled" or "failed".
    pub status: &'static str,
    /// Why it failed (solver divergence with time and cause).
    pub failure: Option<String>,
    pub warmup_s: f64,
    pub warmup_steady: bool,
    /// RMSE over the protocol's window (eq. 10) [rad].
    pub rmse_rad: Option<f64>,
    /// Flapping frequency, tail excursion, St, thrust and mast torques over the same window
    /// (completed trials; all `None` otherwise).
    #[serde(flatten)]
    pub swim: SwimMetrics,
    /// The envelope's residual after the reference's harmonics, its band powers and modes
    /// over the same window (completed trials).
    #[serde(flatten)]
    pub bumps: BumpMetrics,
    /// The wake's DMD frequencies and width (lattice trials; set by `Campaign::run_trial`).
    #[serde(flatten)]
    pub wake: WakeMetrics,
    /// Why the trial's recording could not be written (a full disk): the simulated result
    /// stands, the recording is lost, and the run is not complete (`run --resume` reruns it).
    pub recording_error: Option<String>,
    /// Per-sample errors in the window [rad] (for the distributions), not serialised.
    #[serde(skip)]
    pub window_errors_rad: Vec<f64>,
    #[serde(skip)]
    pub series: FigureSeries,
}

/// What the analysis of a trial takes from its scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialAnalysis {
    /// The RMSE's window (eq. 10), which every per-trial metric shares [s].
    pub window_s: [f64; 2],
    /// f_ref = 1 / `reference.period_s` [Hz].
    pub reference_frequency_hz: f64,
    /// The valve rhythm's flapping frequency [Hz].
    pub flapping_frequency_hz: f64,
}

impl TrialResult {
    /// Analyses a trial's outcome.
    pub fn from_outcome(
        spec: TrialSpec,
        outcome: Result<TrialOutcome, TrialError>,
        analysis: &TrialAnalysis,
    ) -> Self {
        let window_s = analysis.window_s;
        match outcome {
            Ok(o) => {
                let status = if o.completed {
                    "completed"
                } else {
                    "cancelled"
                };
                let rmse = if o.completed {
                    rmse_over_window(
                        &o.record.time_s,
                        &o.record.error_rad,
                        window_s[0],
                        window_s[1],
                    )
                    .ok()
                } else {
                    None
                };
                let swim = if o.completed {
                    swim_metrics(
                        &SwimSignals {
                            time_s: &o.record.time_s,
                            tail_lateral_m: &o.record.tail_lateral_m,
                            mast_force_n: &o.record.mast_force_mount_n,
                            mast_torque_n_m: &o.record.mast_torque_mount_n_m,
                            force_torque_saturated: &o.record.force_torque_saturated,
                            body_twist_rad: &o.record.body_twist_rad,
                        },
                        window_s,
                        spec.flow_speed_m_s(),
                    )
                    .unwrap_or_else(|e| SwimMetrics::missing(e.to_string()))
                } else {
                    SwimMetrics::default()
                };
                let inside: Vec<usize> = (0..o.record.time_s.len())
                    .filter(|&i| {
                        let t = o.record.time_s[i];
                        t >= window_s[0] && t <= window_s[1]
                    })
                    .collect();
                let pick = |v: &[f64]| inside.iter().map(|&i| v[i]).collect::<Vec<f64>>();
                let window_errors_rad = pick(&o.record.error_rad);
                let bumps = if o.completed {
                    trial_metrics(
                        &TrialWindow {
                            time_s: &pick(&o.record.time_s),
                            envelope_rad: &pick(&o.record.envelope_rad),
                            reference_rad: &pick(&o.record.reference_rad),
                        },
                        analysis.reference_frequency_hz,
                        analysis.flapping_frequency_hz,
                    )
                } else {
                    BumpMetrics::default()
                };
                Self {
                    spec,
                    status,
                    failure: None,
                    warmup_s: o.warmup_s,
                    warmup_steady: o.warmup_steady,
                    rmse_rad: rmse,
                    swim,
                    bumps,
                    wake: WakeMetrics::default(),
                    recording_error: None,
                    window_errors_rad,
                    series: decimate(&o.record),
                }
            }
            Err(e) => Self {
                spec,
                status: "failed",
                failure: Some(e.to_string()),
                warmup_s: f64::NAN,
                warmup_steady: false,
                rmse_rad: None,
                swim: SwimMetrics::default(),
                bumps: BumpMetrics::default(),
                wake: WakeMetrics::default(),
                recording_error: None,
                window_errors_rad: Vec::new(),
                series: FigureSeries::default(),
            },
        }
    }
}

fn decimate(r: &ClosedLoopRecord) -> FigureSeries {
    let dt = if r.time_s.len() > 1 {
        r.time_s[1] - r.time_s[0]
    } else {
        1.0
    };
    let stride = ((1.0 / FIGURE_RATE_HZ) / dt).round().max(1.0) as usize;
    let pick = |v: &[f64]| v.iter().step_by(stride).copied().collect::<Vec<_>>();
    FigureSeries {
        time_s: pick(&r.time_s),
        bending_angle_rad: pick(&r.bending_angle_rad),
        envelope_rad: pick(&r.envelope_rad),
        reference_rad: pick(&r.reference_rad),
    }
}

/// The paper's Table 3 (mean RMSE per condition, rad): (speed cm/s, PID, PID-LRLES).
pub const PAPER_TABLE3: [(f64, f64, f64); 5] = [
    (0.0, 0.025, 0.015),
    (5.10, 0.022, 0.012),
    (13.6, 0.025, 0.013),
    (22.7, 0.029, 0.014),
    (32.6, 0.034, 0.018),
];

/// The paper's pooled paired Wilcoxon p-value (n_pairs = 25).
pub const PAPER_WILCOXON_P: f64 = 1.8e-4;

/// The paper's mean RMSE for a controller at a speed, if the paper has it.
pub fn paper_rmse(speed_cm_s: f64, controller_name: &str) -> Option<f64> {
    let row = PAPER_TABLE3
        .iter()
        .find(|r| (r.0 - speed_cm_s).abs() < 1e-6)?;
    match controller_name.to_ascii_uppercase().as_str() {
        "PID" | "PAPER-PID" => Some(row.1),
        "PID-LRLES" | "PAPER-PID-LRLES" => Some(row.2),
        _ => None,
    }
}

/// Statistics of one (speed, controller) cell.
#[derive(Debug, Clone, Serialize)]
pub struct ConditionSummary {
    pub flow_speed_cm_s: f64,
    pub controller: String,
    pub trials: usize,
    pub rmse: Option<Summary>,
    pub paper_mean_rmse_rad: Option<f64>,
    /// The swimming metrics of the condition's trials that have them (None: none has).
    pub flapping_frequency_hz: Option<Summary>,
    pub tail_excursion_m: Option<Summary>,
    /// None at U = 0 (no free stream).
    pub strouhal: Option<Summary>,
    pub mean_thrust_n: Option<Summary>,
    /// The bump metrics of its trials: slow-band power [rad^2], its dominant frequency [Hz],
    /// the number of modes detected per trial.
    pub bump_band_power_rad2: Option<Summary>,
    pub bump_band_dominant_hz: Option<Summary>,
    pub bump_modes: Option<Summary>,
    /// KDE lobes and Hartigan's dip of the trials' window errors, each trial thinned to one
    /// sample per correlation length and pooled (None: too few samples, `lobes_note`).
    pub lobes: Option<ConditionLobes>,
    pub lobes_note: Option<String>,
    /// The wake's dominant DMD frequency [Hz], width [m] and Strouhal number (lattice trials).
    pub wake_dominant_hz: Option<Summary>,
    pub wake_width_m: Option<Summary>,
    pub wake_strouhal: Option<Summary>,
}

/// A paired comparison of two controllers over all speeds.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub baseline: String,
    pub candidate: String,
    pub n_pairs: usize,
    pub wilcoxon: Option<WilcoxonResult>,
    pub wilcoxon_error: Option<String>,
    pub paper_p_value: Option<f64>,
}

/// Per-condition summaries in (speed, controller) order.
pub fn condition_summaries(
    results: &[TrialResult],
    speeds: &[f64],
    controllers: &[String],
) -> Vec<ConditionSummary> {
    let mut out = Vec::new();
    for (c, &speed) in speeds.iter().enumerate() {
        for (k, name) in controllers.iter().enumerate() {
            let cell: Vec<&TrialResult> = results
                .iter()
                .filter(|r| r.spec.condition == c && r.spec.controller == k)
                .collect();
            let of = |pick: fn(&TrialResult) -> Option<f64>| {
                summarize(&cell.iter().filter_map(|r| pick(r)).collect::<Vec<f64>>()).ok()
            };
            let rmse: Vec<f64> = cell.iter().filter_map(|r| r.rmse_rad).collect();
            let errors: Vec<&[f64]> = cell
                .iter()
                .filter(|r| r.status == "completed")
                .map(|r| r.window_errors_rad.as_slice())
                .collect();
            let lobes = condition_metrics(&errors);
            out.push(ConditionSummary {
                flow_speed_cm_s: speed,
                controller: name.clone(),
                trials: rmse.len(),
                rmse: summarize(&rmse).ok(),
                paper_mean_rmse_rad: paper_rmse(speed, name),
                flapping_frequency_hz: of(|r| r.swim.flapping_frequency_hz),
                tail_excursion_m: of(|r| r.swim.tail_excursion_m),
                strouhal: of(|r| r.swim.strouhal),
                mean_thrust_n: of(|r| r.swim.mean_thrust_n),
                bump_band_power_rad2: of(|r| r.bumps.bump_band_power_rad2),
                bump_band_dominant_hz: of(|r| r.bumps.bump_band_dominant_hz),
                bump_modes: of(|r| r.bumps.bump_modes.map(|m| m as f64)),
                lobes_note: lobes.as_ref().err().map(ToString::to_string),
                lobes: lobes.ok(),
                wake_dominant_hz: of(|r| r.wake.wake_dominant_hz),
                wake_width_m: of(|r| r.wake.wake_width_m),
                wake_strouhal: of(|r| r.wake.wake_strouhal),
            });
        }
    }
    out
}

/// Paired Wilcoxon tests of each controller against the first, pooled over speeds: pairs are
/// (speed, repetition) with both trials completed.
pub fn comparisons(results: &[TrialResult], controllers: &[String]) -> Vec<Comparison> {
    let mut out = Vec::new();
    for candidate in 1..controllers.len() {
        let (mut base, mut cand) = (Vec::new(), Vec::new());
        for r in results.iter().filter(|r| r.spec.controller == 0) {
            let Some(b) = r.rmse_rad else { continue };
            let partner = results.iter().find(|o| {
                o.spec.controller == candidate
                    && o.spec.condition == r.spec.condition
                    && o.spec.repetition == r.spec.repetition
            });
            if let Some(c) = partner.and_then(|o| o.rmse_rad) {
                base.push(b);
                cand.push(c);
            }
        }
        let test = if base.is_empty() {
            Err("no pair of completed trials".to_owned())
        } else {
            wilcoxon_signed_rank(&base, &cand).map_err(|e| e.to_string())
        };
        let paper = controllers.len() == 2
            && controllers[0].eq_ignore_ascii_case("PID")
            && controllers[1].eq_ignore_ascii_case("PID-LRLES");
        out.push(Comparison {
            baseline: controllers[0].clone(),
            candidate: controllers[candidate].clone(),
            n_pairs: base.len(),
            wilcoxon_error: test.as_ref().err().cloned(),
            wilcoxon: test.ok(),
            paper_p_value: paper.then_some(PAPER_WILCOXON_P),
        });
    }
    out
}
