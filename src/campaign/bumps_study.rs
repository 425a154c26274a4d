//! The bump study (`flowtank study bumps`, issue 17): are the envelope's bumps and the error
//! distributions' side lobes a control artefact or a body-fluid mode? The same body is run in
//! open loop (the warm-up's fixed command held through the closed-loop stage), under each of
//! the scenario's controllers, in each flow model asked for, at each of its speeds; every
//! trial gets the campaign's bump metrics, every condition its lobes, and each metric's
//! variance is split between the drive, the speed and the flow model
//! ([`crate::analysis::bumps::attribution`]).
//!
//! Stages: [`BumpStudy::plan`] (one checked campaign per flow model, the jobs), the caller
//! runs each job ([`BumpStudy::run_job`]; trials are independent), [`summarise`] (the
//! conditions, the shares and the conclusion's sentences, numbers only).

use serde::Serialize;

use super::{Campaign, TrialResult, TrialSpec};
use crate::analysis::bumps::attribution::{Follows, Observation, Shares, variance_shares};
use crate::analysis::bumps::{ConditionLobes, condition_metrics};
use crate::analysis::descriptive::{Summary, summarize};
use crate::scenario::{FlowModelKind, LoadedScenario, ScenarioError};
use flowtank_cosim::Observer;
use flowtank_fsi::lbm::BackendChoice;

/// The drive's label of the open-loop trials.
pub const OPEN_LOOP: &str = "open loop";

/// A flow model's label.
#[must_use]
pub fn flow_label(kind: FlowModelKind) -> &'static str {
    match kind {
        FlowModelKind::Rom => "rom",
        FlowModelKind::Lbm => "lbm",
        FlowModelKind::None => "none",
    }
}

/// One trial of the study.
#[derive(Debug, Clone)]
pub struct StudyJob {
    /// Index into [`BumpStudy::flows`].
    pub flow: usize,
    /// Its campaign's trial (seeds, speed, controller).
    pub spec: TrialSpec,
    /// True: the warm-up's command held, the controller not in the loop.
    pub open_loop: bool,
}

impl StudyJob {
    /// "open loop" or the controller's name.
    #[must_use]
    pub fn drive(&self) -> &str {
        if self.open_loop {
            OPEN_LOOP
        } else {
            &self.spec.controller_name
        }
    }
}

/// The planned study: a campaign per flow model and the trials.
pub struct BumpStudy {
    /// (label, campaign) per flow model, in the order asked.
    pub flows: Vec<(&'static str, Campaign)>,
    /// Per flow, speed and repetition: the open loop (with the first controller's seeds and
    /// start phase), then each controller.
    pub jobs: Vec<StudyJob>,
}

/// One finished job.
#[derive(Debug, Clone)]
pub struct StudyTrial {
    pub flow: &'static str,
    pub drive: String,
    pub result: TrialResult,
}

impl BumpStudy {
    /// Checks the scenario once per flow model (`flow.model` replaced; the lattice on
    /// `backend`, default the scenario's) and plans the trials.
    ///
    /// # Errors
    /// The scenario does not check for one of the flow models.
    pub fn plan(
        loaded: &LoadedScenario,
        flows: &[FlowModelKind],
        backend: Option<BackendChoice>,
    ) -> Result<Self, ScenarioError> {
        let mut planned = Vec::new();
        let mut jobs = Vec::new();
        for (f, &kind) in flows.iter().enumerate() {
            let mut variant = loaded.clone();
            variant.scenario.flow.model = kind;
            let campaign = Campaign::with_backend(variant, backend)?;
            for spec in &campaign.trials {
                if spec.controller == 0 {
                    jobs.push(StudyJob {
                        flow: f,
                        spec: spec.clone(),
                        open_loop: true,
                    });
                }
                jobs.push(StudyJob {
                    flow: f,
                    spec: spec.clone(),
                    open_loop: false,
                });
            }
            planned.push((flow_label(kind), campaign));
        }
        Ok(Self {
            flows: planned,
            jobs,
        })
    }

    /// Runs one job and analyses it as a campaign trial.
    pub fn run_job(&self, job: &StudyJob, observer: &mut dyn Observer) -> StudyTrial {
        let (flow, campaign) = &self.flows[job.flow];
        let command = campaign.scenario.scenario().protocol.warmup.command;
        let outcome = campaign.build_trial(&job.spec).and_then(|mut trial| {
            if job.open_loop {
                // one value, held to the end (Trial::command_replay)
                trial.command_replay = Some(vec![command]);
            }
            trial.run(observer)
        });
        StudyTrial {
            flow,
            drive: job.drive().to_owned(),
            result: TrialResult::from_outcome(
                job.spec.clone(),
                outcome,
                &campaign.trial_analysis(&job.spec),
            ),
        }
    }
}

/// One (flow, drive, speed) condition.
#[derive(Debug, Clone, Serialize)]
pub struct StudyCondition {
    pub flow: String,
    pub drive: String,
    pub flow_speed_cm_s: f64,
    pub trials: usize,
    pub band_power_rad2: Option<Summary>,
    pub band_dominant_hz: Option<Summary>,
    pub modes: Option<Summary>,
    /// Trials with at least one mode detected in the band.
    pub trials_with_modes: usize,
    pub lobes: Option<ConditionLobes>,
    pub lobes_note: Option<String>,
}

/// A metric's attribution.
#[derive(Debug, Clone, Serialize)]
pub struct Attribution {
    pub metric: &'static str,
    /// Per trial, or per condition (the lobes).
    pub over: &'static str,
    pub shares: Option<Shares>,
    pub follows: Follows,
}

/// The study's analysis.
#[derive(Debug, Clone, Serialize)]
pub struct StudySummary {
    pub conditions: Vec<StudyCondition>,
    pub attributions: Vec<Attribution>,
    /// The conclusion, one sentence per finding, numbers only.
    pub conclusion: Vec<String>,
}

/// Conditions, attributions and the conclusion of the finished trials.
#[must_use]
pub fn summarise(trials: &[StudyTrial]) -> StudySummary {
    let mut keys: Vec<(&str, &str, f64)> = Vec::new();
    for t in trials {
        let k = (t.flow, t.drive.as_str(), t.result.spec.flow_speed_cm_s);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let conditions: Vec<StudyCondition> = keys
        .iter()
        .map(|&(flow, drive, speed)| {
            let cell: Vec<&TrialResult> = trials
                .iter()
                .filter(|t| {
                    t.flow == flow && t.drive == drive && t.result.spec.flow_speed_cm_s == speed
                })
                .map(|t| &t.result)
                .filter(|r| r.status == "completed")
                .collect();
            let of = |pick: fn(&TrialResult) -> Option<f64>| {
                summarize(&cell.iter().filter_map(|r| pick(r)).collect::<Vec<f64>>()).ok()
            };
            let errors: Vec<&[f64]> = cell
                .iter()
                .map(|r| r.window_errors_rad.as_slice())
                .collect();
            let lobes = condition_metrics(&errors);
            StudyCondition {
                flow: flow.to_owned(),
                drive: drive.to_owned(),
                flow_speed_cm_s: speed,
                trials: cell.len(),
                band_power_rad2: of(|r| r.bumps.bump_band_power_rad2),
                band_dominant_hz: of(|r| r.bumps.bump_band_dominant_hz),
                modes: of(|r| r.bumps.bump_modes.map(|m| m as f64)),
                trials_with_modes: cell
                    .iter()
                    .filter(|r| r.bumps.bump_modes.is_some_and(|m| m > 0))
                    .count(),
                lobes_note: lobes.as_ref().err().map(ToString::to_string),
                lobes: lobes.ok(),
            }
        })
        .collect();
    let per_trial = |pick: fn(&TrialResult) -> Option<f64>| -> Vec<Observation> {
        trials
            .iter()
            .filter(|t| t.result.status == "completed")
            .filter_map(|t| {
                pick(&t.result).map(|value| Observation {
                    flow: t.flow.to_owned(),
                    drive: t.drive.clone(),
                    speed_cm_s: t.result.spec.flow_speed_cm_s,
                    value,
                })
            })
            .collect()
    };
    let attribute = |metric, over, obs: Vec<Observation>| {
        let shares = variance_shares(&obs);
        Attribution {
            metric,
            over,
            follows: shares.map_or(Follows::Undetermined, |s| s.follows()),
            shares,
        }
    };
    let attributions = vec![
        // powers span decades: their logarithm, so that no one condition's scale dominates
        attribute(
            "log10 band power",
            "trials",
            per_trial(|r| {
                r.bumps
                    .bump_band_power_rad2
                    .filter(|p| *p > 0.0)
                    .map(f64::log10)
            }),
        ),
        attribute(
            "band dominant frequency",
            "trials",
            per_trial(|r| r.bumps.bump_band_dominant_hz),
        ),
        attribute(
            "modes detected",
            "trials",
            per_trial(|r| r.bumps.bump_modes.map(|m| m as f64)),
        ),
        attribute(
            "lobe count",
            "conditions",
            conditions
                .iter()
                .filter_map(|c| {
                    c.lobes.as_ref().map(|l| Observation {
                        flow: c.flow.clone(),
                        drive: c.drive.clone(),
                        speed_cm_s: c.flow_speed_cm_s,
                        value: l.lobe_count as f64,
                    })
                })
                .collect(),
        ),
    ];
    let conclusion = conclude(trials, &attributions);
    StudySummary {
        conditions,
        attributions,
        conclusion,
    }
}

fn conclude(trials: &[StudyTrial], attributions: &[Attribution]) -> Vec<String> {
    let mut out = Vec::new();
    for a in attributions {
        let sentence = match (&a.shares, a.follows) {
            (Some(s), follows) => format!(
                "{} (over {} {}): drive {:.0} %, speed {:.0} %, flow model {:.0} %, the rest {:.0} % of its variance: {}.",
                a.metric,
                s.observations,
                a.over,
                100.0 * s.drive,
                100.0 * s.speed,
                100.0 * s.flow,
                100.0 * s.rest,
                match follows {
                    Follows::Controller => "it follows the controller (a control artefact)",
                    Follows::FlowAndBody => "it follows the flow and the body (a body-fluid mode)",
                    Follows::Neither => "neither the drive nor the flow explains a majority",
                    Follows::Undetermined => "undetermined",
                }
            ),
            (None, _) => format!(
                "{}: undetermined (fewer than two values or no variance).",
                a.metric
            ),
        };
        out.push(sentence);
    }
    let mut drives: Vec<&str> = Vec::new();
    for t in trials {
        if !drives.contains(&t.drive.as_str()) {
            drives.push(&t.drive);
        }
    }
    let parts: Vec<String> = drives
        .iter()
        .map(|d| {
            let done: Vec<&StudyTrial> = trials
                .iter()
                .filter(|t| t.drive == *d && t.result.status == "completed")
                .collect();
            let with = done
                .iter()
                .filter(|t| t.result.bumps.bump_modes.is_some_and(|m| m > 0))
                .count();
            let powers: Vec<f64> = done
                .iter()
                .filter_map(|t| t.result.bumps.bump_band_power_rad2)
                .collect();
            let median = summarize(&powers).map_or(f64::NAN, |s| s.median);
            format!(
                "{d}: {with} of {} trials with a mode in the band, median band power {:.3e} rad²",
                done.len(),
                median
            )
        })
        .collect();
    if !parts.is_empty() {
        out.push(format!("{}.", parts.join("; ")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::bumps::BumpMetrics;
    use crate::analysis::strouhal::SwimMetrics;
    use crate::campaign::results::FigureSeries;

    fn trial(flow: &'static str, drive: &str, speed: f64, rep: usize, power: f64) -> StudyTrial {
        StudyTrial {
            flow,
            drive: drive.to_owned(),
            result: TrialResult {
                spec: TrialSpec {
                    index: rep,
                    condition: 0,
                    flow_speed_cm_s: speed,
                    controller: 0,
                    controller_name: "PID".into(),
                    repetition: rep,
                    start_phase_s: 0.0,
                    sensor_seed: 1,
                    force_torque_seed: 2,
                    pressure_disturbance_seed: 3,
                    turbulence_seed: 4,
                },
                status: "completed",
                failure: None,
                warmup_s: 10.0,
                warmup_steady: true,
                rmse_rad: Some(0.02),
                swim: SwimMetrics::default(),
                wake: crate::analysis::wake::WakeMetrics::default(),
                bumps: BumpMetrics {
                    bump_band_power_rad2: Some(power),
                    bump_band_dominant_hz: Some(0.2 + 0.01 * speed),
                    bump_modes: Some(usize::from(power > 1e-4)),
                    ..BumpMetrics::default()
                },
                recording_error: None,
                window_errors_rad: Vec::new(),
                series: FigureSeries::default(),
            },
        }
    }

    #[test]
    fn power_set_by_the_drive_is_attributed_to_the_controller_and_the_frequency_to_the_flow() {
        let mut trials = Vec::new();
        for (d, drive) in [OPEN_LOOP, "PID", "PID-LRLES"].iter().enumerate() {
            for speed in [0.0, 13.6, 32.6] {
                for rep in 0..3 {
                    // a decade per drive, a few per cent of scatter
                    let power = 1e-6 * 10f64.powi(d as i32) * (1.0 + 0.02 * rep as f64);
                    trials.push(trial("rom", drive, speed, rep, power));
                }
            }
        }
        let s = summarise(&trials);
        assert_eq!(s.conditions.len(), 9);
        let by = |m: &str| {
            s.attributions
                .iter()
                .find(|a| a.metric == m)
                .unwrap()
                .follows
        };
        assert_eq!(by("log10 band power"), Follows::Controller);
        assert_eq!(by("band dominant frequency"), Follows::FlowAndBody);
        // no errors recorded: no lobes, said per condition
        assert!(
            s.conditions
                .iter()
                .all(|c| c.lobes.is_none() && c.lobes_note.is_some())
        );
        assert_eq!(by("lobe count"), Follows::Undetermined);
        assert!(
            s.conclusion
                .iter()
                .any(|c| c.contains("open loop: 0 of 9 trials")),
            "{:?}",
            s.conclusion
        );
    }
}
