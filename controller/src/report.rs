//! Gain pre-validation: what a researcher should know about a PID-LRLES design before booking
//! the tank.
//!
//! Besides the realisation's health (states, q_pi roots, discrete pole radius, response error),
//! it compares |LC(j k w0)| with the ideal repetitive-control gain mu b / (1 - beta) that exact
//! delays would give at every harmonic. A [m, m] Padé approximant holds a delay tau only while
//! w tau is small against m; for the paper's p = 3, m = 7, T = 30 s, the 3T delay at w0 has
//! w0 3T = 6 pi and comes out ~3.1 rad off in phase, so P(j w0) ~ -0.01 + 0.08j instead of 1 and
//! |LC(j w0)| ~ 1.08 instead of 108.9: the filter acts as a leaky integrator (corner
//! ~1.5e-4 rad/s) plus about 0.55-1.1 of extra gain on F, not as a learner of the fundamental.

use crate::error::ControllerError;
use crate::lrles::LrlesParams;
use crate::lrles::design::LrlesDesign;
use crate::lrles::response::LcResponse;
use crate::pade::{pade_coefficients, pade_delay};
use num_complex::Complex64;
use serde::Serialize;

/// Below this fraction of the ideal gain at w0 a design is flagged as not learning.
pub const LEARNING_GAIN_FLAG_RATIO: f64 = 0.5;
/// A suggested design must reach this fraction of the ideal gain at each learned harmonic.
pub const LEARNING_GAIN_TARGET_RATIO: f64 = 0.9;

/// |LC| and phase at one harmonic.
#[derive(Debug, Clone, Serialize)]
pub struct Harmonic {
    pub k: usize,
    pub omega_rad_s: f64,
    pub gain: f64,
    pub phase_rad: f64,
    /// mu b / (1 - beta), what exact delays would give.
    pub ideal_gain: f64,
    pub gain_ratio: f64,
}

/// Phase error of the Padé approximant of one delay at w0.
#[derive(Debug, Clone, Serialize)]
pub struct DelayPhaseError {
    /// i in the delay i T.
    pub delay_periods: usize,
    pub phase_error_rad: f64,
}

/// A (p, m) choice that restores the learning gain.
#[derive(Debug, Clone, Serialize)]
pub struct Suggestion {
    pub memory_cycles: usize,
    pub pade_order: usize,
    pub cycle_weights: Vec<f64>,
    pub lc_states: usize,
    /// Harmonics k >= 1 (consecutive from 1) at which |LC| >= 0.9 of the ideal gain.
    pub learned_harmonics: usize,
    pub gain_ratio_k1: f64,
    pub discrete_pole_radius: f64,
}

/// The full pre-validation report of one learning design.
#[derive(Debug, Clone, Serialize)]
pub struct DesignReport {
    pub params: LrlesParams,
    pub dt_s: f64,
    pub lc_states: usize,
    /// Integrator + LC states.
    pub controller_states: usize,
    pub q_pi_max_real_root: f64,
    pub discrete_pole_radius: f64,
    /// |LC(0)| = mu b / (1 - beta) (absent when beta = 1: a pure integrator).
    pub lc_dc_gain: Option<f64>,
    /// LC(inf).
    pub lc_feedthrough: f64,
    pub ideal_harmonic_gain: Option<f64>,
    /// Max relative |H(e^{jw dt}) - LC(jw)| / |LC(jw)| over 1e-4..10 rad/s.
    pub frequency_response_max_rel_error: f64,
    pub harmonics: Vec<Harmonic>,
    pub pade_phase_error_at_w0: Vec<DelayPhaseError>,
    pub learns_fundamental: bool,
    pub diagnosis: String,
    pub suggestions: Vec<Suggestion>,
}

/// Max relative response error of the discretised filter over 1e-4..10 rad/s (log grid plus
/// points around every pole frequency, where the response changes fastest).
pub fn frequency_response_error(design: &LrlesDesign, dt_s: f64) -> Result<f64, ControllerError> {
    let filter = design.realise(dt_s)?;
    let response = design.response();
    let mut grid: Vec<f64> = (0..=2000)
        .map(|k| 1e-4 * 10f64.powf(5.0 * k as f64 / 2000.0))
        .collect();
    for p in &design.poles {
        if p.im > 0.0 {
            for j in -8..=8 {
                let w = p.im + j as f64 * p.re.abs() * 0.5;
                if (1e-4..=10.0).contains(&w) {
                    grid.push(w);
                }
            }
        }
    }
    Ok(grid
        .into_iter()
        .map(|w| {
            let exact = response.at_frequency(w);
            (filter.frequency_response(w) - exact).norm() / exact.norm()
        })
        .fold(0.0, f64::max))
}

fn gain_ratios(params: &LrlesParams, harmonics: usize) -> Vec<f64> {
    let c = pade_coefficients(params.pade_order);
    let r = LcResponse::new(params, &c);
    let w0 = core::f64::consts::TAU / params.period_s;
    let ideal = params.ideal_harmonic_gain();
    (1..=harmonics)
        .map(|k| r.at_frequency(k as f64 * w0).norm() / ideal)
        .collect()
}

fn learned_count(ratios: &[f64]) -> usize {
    ratios
        .iter()
        .take_while(|&&r| r >= LEARNING_GAIN_TARGET_RATIO)
        .count()
}

/// Searches small (p, m) that reach the target gain at w0, cheapest first.
fn suggest(params: &LrlesParams, dt_s: f64) -> Vec<Suggestion> {
    let mut found: Vec<Suggestion> = Vec::new();
    for p in 1..=params.memory_cycles.max(3) {
        let weights = if p == params.memory_cycles {
            params.cycle_weights.clone()
        } else {
            vec![1.0 / p as f64; p]
        };
        for m in 1..=25usize {
            if params.filter_alpha_s == 0.0 && m.is_multiple_of(2) {
                continue;
            }
            let candidate = LrlesParams {
                memory_cycles: p,
                pade_order: m,
                cycle_weights: weights.clone(),
                ..params.clone()
            };
            let ratios = gain_ratios(&candidate, 5);
            let learned = learned_count(&ratios);
            if learned == 0 {
                continue;
            }
            // The smallest m for this p; one more learned harmonic needs a larger m.
            if found
                .iter()
                .any(|s| s.memory_cycles == p && s.learned_harmonics >= learned)
            {
                continue;
            }
            let Ok(design) = LrlesDesign::new(&candidate) else {
                continue;
            };
            let Ok(filter) = design.realise(dt_s) else {
                continue;
            };
            found.push(Suggestion {
                memory_cycles: p,
                pade_order: m,
                cycle_weights: weights.clone(),
                lc_states: candidate.lc_states(),
                learned_harmonics: learned,
                gain_ratio_k1: ratios[0],
                discrete_pole_radius: filter.pole_radius(),
            });
            if found.iter().filter(|s| s.memory_cycles == p).count() >= 2 {
                break;
            }
        }
    }
    found.sort_by_key(|s| (s.lc_states, usize::MAX - s.learned_harmonics));
    found
}

impl DesignReport {
    /// Designs, discretises and analyses `params` at control step `dt_s`.
    pub fn new(params: &LrlesParams, dt_s: f64) -> Result<Self, ControllerError> {
        let design = LrlesDesign::new(params)?;
        let filter = design.realise(dt_s)?;
        let response = design.response();
        let w0 = core::f64::consts::TAU / params.period_s;
        let ideal = (params.filter_beta < 1.0).then(|| params.ideal_harmonic_gain());
        let harmonics: Vec<Harmonic> = (0..=5)
            .map(|k| {
                let w = k as f64 * w0;
                let h = response.at_frequency(w);
                let ideal_gain = ideal.unwrap_or(f64::INFINITY);
                Harmonic {
                    k,
                    omega_rad_s: w,
                    gain: h.norm(),
                    phase_rad: h.arg(),
                    ideal_gain,
                    gain_ratio: h.norm() / ideal_gain,
                }
            })
            .collect();
        let c = &design.pade_coefficients;
        let pade_phase_error_at_w0 = (1..=params.memory_cycles)
            .map(|i| {
                let x = w0 * i as f64 * params.period_s;
                let (r, _) = pade_delay(c, Complex64::new(0.0, x));
                DelayPhaseError {
                    delay_periods: i,
                    phase_error_rad: (r * Complex64::new(0.0, x).exp()).arg(),
                }
            })
            .collect::<Vec<_>>();
        let ratio_k1 = harmonics[1].gain_ratio;
        let learns_fundamental = ideal.is_none() || ratio_k1 >= LEARNING_GAIN_FLAG_RATIO;
        let worst = pade_phase_error_at_w0
            .iter()
            .max_by(|a, b| a.phase_error_rad.abs().total_cmp(&b.phase_error_rad.abs()));
        let diagnosis = if learns_fundamental {
            format!(
                "|LC(j w0)| = {:.3} is {:.0} % of the ideal repetitive gain: the filter learns the fundamental.",
                harmonics[1].gain,
                100.0 * ratio_k1.min(1.0)
            )
        } else {
            let (i, e) = worst.map_or((0, 0.0), |w| (w.delay_periods, w.phase_error_rad));
            format!(
                "|LC(j w0)| = {:.3} against DC {:.1}: the [{m},{m}] Pade approximant of the {i}T delay is {e:+.2} rad off in phase at w0 (w0 {i}T = {x:.1} rad is large against m = {m}), so P(j w0) is far from 1 and the scheme acts as a leaky integrator (corner {corner:.2e} rad/s) with about {d:.2} of extra gain on F rather than learning the fundamental. See the suggestions for (p, m) that restore the learning gain.",
                harmonics[1].gain,
                harmonics[0].gain,
                m = params.pade_order,
                x = w0 * i as f64 * params.period_s,
                corner = design.max_real_root().abs(),
                d = params.feedthrough().abs(),
            )
        };
        Ok(Self {
            params: params.clone(),
            dt_s,
            lc_states: filter.state_count(),
            controller_states: 1 + filter.state_count(),
            q_pi_max_real_root: design.max_real_root(),
            discrete_pole_radius: filter.pole_radius(),
            lc_dc_gain: ideal,
            lc_feedthrough: design.feedthrough,
            ideal_harmonic_gain: ideal,
            frequency_response_max_rel_error: frequency_response_error(&design, dt_s)?,
            harmonics,
            pade_phase_error_at_w0,
            learns_fundamental,
            diagnosis,
            suggestions: if learns_fundamental {
                Vec::new()
            } else {
                suggest(params, dt_s)
            },
        })
    }
}
