//! Simple envelope plants with a T-periodic disturbance, for closed-loop checks at 1 kHz.
//!
//! They stand in for the fish when a property of the control law itself is checked (the sign
//! of the learning term, learning from cycle to cycle, anti-windup): first-order envelope lag
//! tau q' = -(1 + kappa) q + g (u + d(t)) (docs/controller.md §3), and a
//! second-order lag q'' + 2 zeta wn q' + wn^2 q = wn^2 g (u + d(t)).

use core::f64::consts::TAU;
use flowtank_controller::tracking::TrackingController;

/// d(t) = bias + sum_k a_k sin(k w0 t + phi_k).
#[derive(Debug, Clone)]
pub struct PeriodicDisturbance {
    pub bias: f64,
    pub period_s: f64,
    /// (harmonic k, amplitude, phase [rad]).
    pub harmonics: Vec<(f64, f64, f64)>,
}

impl PeriodicDisturbance {
    /// The disturbance of docs/controller.md §3: 0.2 + 0.3 sin(w0 t + 0.5) + 0.15 sin(2 w0 t + 1).
    pub fn sign_study(period_s: f64) -> Self {
        Self {
            bias: 0.2,
            period_s,
            harmonics: vec![(1.0, 0.3, 0.5), (2.0, 0.15, 1.0)],
        }
    }

    /// Value at `time_s`.
    pub fn value(&self, time_s: f64) -> f64 {
        let w0 = TAU / self.period_s;
        self.bias
            + self
                .harmonics
                .iter()
                .map(|&(k, a, phi)| a * (k * w0 * time_s + phi).sin())
                .sum::<f64>()
    }
}

/// A plant whose output is the bending envelope.
pub trait EnvelopePlant {
    /// Current envelope [rad].
    fn envelope_rad(&self) -> f64;
    /// Advances by `dt_s` under command `u` and disturbance `d` held over the step.
    fn advance(&mut self, u: f64, d: f64, dt_s: f64);
}

/// tau q' = -(1 + kappa) q + g (u + d), advanced exactly for inputs held over the step.
#[derive(Debug, Clone)]
pub struct FirstOrderPlant {
    pub time_constant_s: f64,
    pub gain: f64,
    pub stiffening: f64,
    pub envelope_rad: f64,
}

impl FirstOrderPlant {
    /// tau = 0.5 s, g = 1, no stiffening, q(0) = 0.
    pub fn sign_study() -> Self {
        Self {
            time_constant_s: 0.5,
            gain: 1.0,
            stiffening: 0.0,
            envelope_rad: 0.0,
        }
    }
}

impl EnvelopePlant for FirstOrderPlant {
    fn envelope_rad(&self) -> f64 {
        self.envelope_rad
    }

    fn advance(&mut self, u: f64, d: f64, dt_s: f64) {
        let a = (1.0 + self.stiffening) / self.time_constant_s;
        let steady = self.gain * (u + d) / (1.0 + self.stiffening);
        let decay = (-a * dt_s).exp();
        self.envelope_rad = steady + (self.envelope_rad - steady) * decay;
    }
}

/// q'' + 2 zeta wn q' + wn^2 q = wn^2 g (u + d), advanced by RK4 (wn dt << 1).
#[derive(Debug, Clone)]
pub struct SecondOrderPlant {
    pub natural_frequency_rad_s: f64,
    pub damping_ratio: f64,
    pub gain: f64,
    pub envelope_rad: f64,
    pub rate_rad_s: f64,
}

impl SecondOrderPlant {
    /// wn = 2 rad/s, zeta = 0.7 (docs/controller.md §3).
    pub fn sign_study() -> Self {
        Self {
            natural_frequency_rad_s: 2.0,
            damping_ratio: 0.7,
            gain: 1.0,
            envelope_rad: 0.0,
            rate_rad_s: 0.0,
        }
    }
}

impl EnvelopePlant for SecondOrderPlant {
    fn envelope_rad(&self) -> f64 {
        self.envelope_rad
    }

    fn advance(&mut self, u: f64, d: f64, dt_s: f64) {
        let wn = self.natural_frequency_rad_s;
        let forcing = wn * wn * self.gain * (u + d);
        let f = |q: f64, v: f64| (v, forcing - 2.0 * self.damping_ratio * wn * v - wn * wn * q);
        let (q, v) = (self.envelope_rad, self.rate_rad_s);
        let k1 = f(q, v);
        let k2 = f(q + 0.5 * dt_s * k1.0, v + 0.5 * dt_s * k1.1);
        let k3 = f(q + 0.5 * dt_s * k2.0, v + 0.5 * dt_s * k2.1);
        let k4 = f(q + dt_s * k3.0, v + dt_s * k3.1);
        self.envelope_rad = q + dt_s / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        self.rate_rad_s = v + dt_s / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
}

/// Outcome of a closed-loop run.
#[derive(Debug, Clone)]
pub struct LoopResult {
    /// RMSE of e = q - q* over each reference period.
    pub rmse_per_period_rad: Vec<f64>,
    /// First time |q| exceeded the divergence bound or became non-finite.
    pub divergence_time_s: Option<f64>,
    /// Fraction of ticks at which the command was clamped.
    pub saturated_fraction: f64,
}

impl LoopResult {
    /// RMSE over the last complete period.
    pub fn last_rmse_rad(&self) -> f64 {
        self.rmse_per_period_rad
            .last()
            .copied()
            .unwrap_or(f64::INFINITY)
    }
}

/// |q| beyond this counts as divergence [rad].
pub const DIVERGENCE_BOUND_RAD: f64 = 100.0;

/// Runs the controller on the plant for `periods` reference periods at its own step: the
/// controller reads q_k, the plant is advanced over [t_k, t_k + dt] with u_k held and d taken at
/// mid-step (a zero-order hold, as a DAC would do).
pub fn run_loop(
    controller: &mut TrackingController,
    plant: &mut dyn EnvelopePlant,
    disturbance: &PeriodicDisturbance,
    periods: usize,
) -> LoopResult {
    let dt = controller.dt_s();
    let period = controller.reference().period_s;
    let steps_per_period = (period / dt).round() as usize;
    let mut rmse = Vec::with_capacity(periods);
    let mut sum_sq = 0.0;
    let mut saturated = 0usize;
    let mut divergence = None;
    'outer: for n in 0..periods {
        for j in 0..steps_per_period {
            let k = n * steps_per_period + j;
            let t = k as f64 * dt;
            let q = plant.envelope_rad();
            if !q.is_finite() || q.abs() > DIVERGENCE_BOUND_RAD {
                divergence = Some(t);
                break 'outer;
            }
            let out = controller.step(t, q);
            if out.command != out.unsaturated_command {
                saturated += 1;
            }
            sum_sq += out.signals.error_rad * out.signals.error_rad;
            plant.advance(out.command, disturbance.value(t + 0.5 * dt), dt);
        }
        rmse.push((sum_sq / steps_per_period as f64).sqrt());
        sum_sq = 0.0;
    }
    let ticks = rmse.len().max(1) * steps_per_period;
    LoopResult {
        rmse_per_period_rad: rmse,
        divergence_time_s: divergence,
        saturated_fraction: saturated as f64 / ticks as f64,
    }
}
