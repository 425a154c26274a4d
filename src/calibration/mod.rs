//! Calibration of the plant against the measured static-water PID trial
//! (`shared/data/static-water-pid.csv`): a least-squares fit of the simulated envelope and
//! command to the measured ones over the closed-loop part, by Nelder-Mead on log-parameters.
//!
//! Parameters fitted: the chambers' moment gain k_m (`pneumatics.actuation.moment_gain_n_m_per_pa`)
//! and the body's Kelvin-Voigt damping time (`body.damping_time_s`). Cost:
//! mean((q_sim - q_meas)^2) + w mean((u_sim - u_meas)^2) over the comparison window, both on
//! the data's 1 kHz clock; w = 0.25 weighs the command (command units ~0.8) against the
//! envelope (rad ~0.6).

pub mod nelder_mead;
pub mod replay;

use crate::campaign::Campaign;
use crate::measured::RecordedTrial;
use crate::scenario::LoadedScenario;
use flowtank_cosim::NoObserver;
use serde::Serialize;

/// The weight of the command residual in the cost.
pub const COMMAND_WEIGHT: f64 = 0.25;

/// Names of the fitted parameters, as scenario keys.
pub const PARAMETERS: [&str; 2] = [
    "pneumatics.actuation.moment_gain_n_m_per_pa",
    "body.damping_time_s",
];

/// What a simulation of the measured trial gives.
#[derive(Debug, Clone, Serialize)]
pub struct FitQuality {
    /// Cost of the fit (see the module documentation).
    pub cost: f64,
    /// RMSE of the simulated envelope against the reference over the window (eq. 10) [rad].
    pub simulated_rmse_rad: f64,
    /// The same for the measured trial [rad].
    pub measured_rmse_rad: f64,
    /// RMS difference of simulated and measured envelope [rad].
    pub envelope_rms_difference_rad: f64,
    /// Pearson correlation of simulated and measured envelope over the window.
    pub envelope_correlation: f64,
    /// RMS difference of simulated and measured command [command units].
    pub command_rms_difference: f64,
}

/// The experiment: a base scenario and the data, with the clock offset between them.
pub struct Calibration {
    pub base: LoadedScenario,
    pub data: RecordedTrial,
    /// File time at which the loop closes (trial time 0) [s].
    pub closed_loop_start_file_s: f64,
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

impl Calibration {
    /// Current values of the fitted parameters in the base scenario.
    pub fn initial(&self) -> [f64; 2] {
        let s = &self.base.scenario;
        [
            s.pneumatics.actuation.moment_gain_n_m_per_pa,
            s.body.damping_time_s,
        ]
    }

    /// The base scenario with `values` of [`PARAMETERS`].
    pub fn scenario_with(&self, values: [f64; 2]) -> LoadedScenario {
        let mut s = self.base.clone();
        s.scenario.pneumatics.actuation.moment_gain_n_m_per_pa = values[0];
        s.scenario.body.damping_time_s = values[1];
        s
    }

    /// Simulates the trial with `values` and compares it with the data.
    pub fn evaluate(&self, values: [f64; 2]) -> Result<FitQuality, String> {
        let campaign = Campaign::new(self.scenario_with(values)).map_err(|e| e.to_string())?;
        let spec = campaign
            .trials
            .first()
            .ok_or("the base scenario has no trial")?;
        let trial = campaign.build_trial(spec).map_err(|e| e.to_string())?;
        let mut trial = trial;
        let outcome = trial.run(&mut NoObserver).map_err(|e| e.to_string())?;
        let window = campaign.scenario.scenario().protocol.rmse_window_s;
        let r = &outcome.record;
        let (mut sim_q, mut meas_q, mut sim_u, mut meas_u, mut err) =
            (vec![], vec![], vec![], vec![], vec![]);
        for (k, &t) in r.time_s.iter().enumerate() {
            if t < window[0] || t > window[1] {
                continue;
            }
            let file_t = t + self.closed_loop_start_file_s;
            let Some(m) = self.data.at(file_t) else {
                continue;
            };
            sim_q.push(r.envelope_rad[k]);
            meas_q.push(m.envelope_rad);
            sim_u.push(r.command[k]);
            meas_u.push(m.command);
            err.push(r.error_rad[k]);
        }
        if sim_q.len() < 1000 {
            return Err(format!(
                "only {} samples overlap the measured trial",
                sim_q.len()
            ));
        }
        let n = sim_q.len() as f64;
        let msq =
            |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n;
        let dq = msq(&sim_q, &meas_q);
        let du = msq(&sim_u, &meas_u);
        Ok(FitQuality {
            cost: dq + COMMAND_WEIGHT * du,
            simulated_rmse_rad: (err.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
            measured_rmse_rad: self.data.rmse_between(
                window[0] + self.closed_loop_start_file_s,
                window[1] + self.closed_loop_start_file_s,
            ),
            envelope_rms_difference_rad: dq.sqrt(),
            envelope_correlation: pearson(&sim_q, &meas_q),
            command_rms_difference: du.sqrt(),
        })
    }
}
