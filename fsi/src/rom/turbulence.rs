//! Seeded inflow turbulence: an Ornstein-Uhlenbeck velocity (exponential autocorrelation with
//! integral time T_L = L / U) of standard deviation I U in each of the streamwise and lateral
//! components, convected past the body with the mean flow (Taylor's frozen-turbulence
//! hypothesis: u'(x, t) = g(t - x / U)).
//!
//! The process is generated on its own fixed grid (T_L / 16) from the seed alone, so the same
//! seed gives the same inflow whatever step the caller uses; values between grid points are
//! interpolated linearly.

use crate::flow::FlowError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// `[flow.rom.turbulence]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TurbulenceParams {
    /// Turbulence intensity I = u'_rms / U (a recirculating tank's test section: ~0.01-0.05).
    pub intensity: f64,
    /// Integral length scale L [m].
    pub length_scale_m: f64,
}

/// Streamwise positions up to this far downstream of x = 0 see the delayed inflow [m].
const MAX_DOWNSTREAM_M: f64 = 1.0;

/// The turbulent inflow of one trial.
#[derive(Debug, Clone)]
pub struct InflowTurbulence {
    params: TurbulenceParams,
    mean_m_s: f64,
    sigma_m_s: f64,
    grid_s: f64,
    seed: u64,
    rng: ChaCha8Rng,
    /// (time, u'_x, u'_y) on the grid, oldest first.
    history: VecDeque<(f64, f64, f64)>,
}

impl InflowTurbulence {
    /// Turbulence for mean speed `mean_m_s`, drawn from `seed`.
    pub fn new(params: TurbulenceParams, mean_m_s: f64, seed: u64) -> Result<Self, FlowError> {
        if !(params.intensity.is_finite() && (0.0..=0.5).contains(&params.intensity)) {
            return Err(FlowError::InvalidParameter {
                name: "flow.rom.turbulence.intensity",
                value: params.intensity,
                expected: "in [0, 0.5]",
            });
        }
        if !(params.length_scale_m.is_finite() && params.length_scale_m > 0.0) {
            return Err(FlowError::InvalidParameter {
                name: "flow.rom.turbulence.length_scale_m",
                value: params.length_scale_m,
                expected: "> 0 m",
            });
        }
        let integral_time = if mean_m_s > 0.0 {
            params.length_scale_m / mean_m_s
        } else {
            1.0
        };
        let mut t = Self {
            params,
            mean_m_s,
            sigma_m_s: params.intensity * mean_m_s,
            grid_s: integral_time / 16.0,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            history: VecDeque::new(),
        };
        t.reset();
        Ok(t)
    }

    /// Restarts the process from its seed.
    pub fn reset(&mut self) {
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.history.clear();
        // Pre-roll so that downstream points see a developed inflow from t = 0.
        let lag = if self.mean_m_s > 0.0 {
            MAX_DOWNSTREAM_M / self.mean_m_s
        } else {
            0.0
        };
        let start = -lag - self.grid_s;
        let ux: f64 = StandardNormal.sample(&mut self.rng);
        let uy: f64 = StandardNormal.sample(&mut self.rng);
        self.history
            .push_back((start, self.sigma_m_s * ux, self.sigma_m_s * uy));
        self.advance_to(0.0);
    }

    /// Extends the process up to `time_s` and drops what no point within 1 m downstream needs.
    pub fn advance_to(&mut self, time_s: f64) {
        let decay = (-self.grid_s * self.mean_m_s / self.params.length_scale_m).exp();
        let kick = self.sigma_m_s * (1.0 - decay * decay).sqrt();
        while let Some(&(t, ux, uy)) = self.history.back() {
            if t >= time_s {
                break;
            }
            let nx: f64 = StandardNormal.sample(&mut self.rng);
            let ny: f64 = StandardNormal.sample(&mut self.rng);
            self.history.push_back((
                t + self.grid_s,
                decay * ux + kick * nx,
                decay * uy + kick * ny,
            ));
        }
        let lag = if self.mean_m_s > 0.0 {
            MAX_DOWNSTREAM_M / self.mean_m_s
        } else {
            0.0
        };
        while self.history.len() > 2 && self.history[1].0 < time_s - lag - self.grid_s {
            self.history.pop_front();
        }
    }

    /// (u'_x, u'_y) [m/s] at streamwise position `x_m` and time `time_s`.
    pub fn fluctuation_at(&self, time_s: f64, x_m: f64) -> (f64, f64) {
        if self.sigma_m_s == 0.0 || self.history.is_empty() {
            return (0.0, 0.0);
        }
        let tau = time_s - x_m.max(0.0) / self.mean_m_s;
        let (t0, ..) = self.history[0];
        let k = (((tau - t0) / self.grid_s).floor().max(0.0) as usize).min(self.history.len() - 1);
        let (ta, xa, ya) = self.history[k];
        let Some(&(tb, xb, yb)) = self.history.get(k + 1) else {
            return (xa, ya);
        };
        let w = ((tau - ta) / (tb - ta)).clamp(0.0, 1.0);
        (xa + w * (xb - xa), ya + w * (yb - ya))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intensity_and_integral_time_match_the_parameters() {
        let (u, intensity, length) = (0.326, 0.03, 0.05);
        let mut t = InflowTurbulence::new(
            TurbulenceParams {
                intensity,
                length_scale_m: length,
            },
            u,
            42,
        )
        .unwrap();
        let dt = 0.002;
        let samples: Vec<f64> = (0..400_000)
            .map(|k| {
                let time = k as f64 * dt;
                t.advance_to(time);
                t.fluctuation_at(time, 0.0).0
            })
            .collect();
        let n = samples.len() as f64;
        let mean = samples.iter().sum::<f64>() / n;
        let var = samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / n;
        // Linear interpolation between grid points lowers the variance by ~(1/3)(grid/T_L) ~ 2 %.
        assert!(
            (var.sqrt() / (intensity * u) - 1.0).abs() < 0.06,
            "rms {}",
            var.sqrt()
        );
        // Autocorrelation at one integral time ~ e^-1.
        let lag = ((length / u) / dt).round() as usize;
        let cov = samples
            .windows(lag + 1)
            .map(|w| (w[0] - mean) * (w[lag] - mean))
            .sum::<f64>()
            / (n - lag as f64);
        assert!(
            (cov / var - (-1f64).exp()).abs() < 0.08,
            "rho(T_L) = {}",
            cov / var
        );
    }

    #[test]
    fn same_seed_same_inflow_and_frozen_convection() {
        let p = TurbulenceParams {
            intensity: 0.05,
            length_scale_m: 0.05,
        };
        let mut a = InflowTurbulence::new(p, 0.2, 7).unwrap();
        let mut b = InflowTurbulence::new(p, 0.2, 7).unwrap();
        a.advance_to(3.0);
        for k in 0..300 {
            b.advance_to(k as f64 * 0.01);
        }
        assert_eq!(a.fluctuation_at(3.0, 0.1), b.fluctuation_at(3.0, 0.1));
        // What reaches x = 0.1 m at t + 0.5 s is what was at x = 0 at t.
        assert!((a.fluctuation_at(2.5, 0.0).0 - a.fluctuation_at(3.0, 0.1).0).abs() < 1e-12);
    }
}
