//! The electro-pneumatic pressure regulator (SMC ITV0050 class).
//!
//! Command to set pressure: the controller's command `u` (the regulator command of
//! `flowtank_controller`, normalised so that 1 is the top of the actuator's working range)
//! maps affinely to a gauge set pressure and is clamped to the working range the paper gives,
//! 0.7-2.5 bar:
//!
//! ```text
//! p_set,gauge = clamp(offset + u * full_scale, p_min, p_max)
//! ```
//!
//! The regulator's internal pressure loop is lumped into a first-order lag of its output
//! pressure, `tau dp_out/dt = p_set - p_out`, stepped exactly
//! (`p_out += (p_set - p_out)(1 - exp(-h / tau))`). Its flow capacity is an output conductance:
//! the tank is fed from (or relieved towards) `p_out` through an ISO 6358 orifice, so the tank
//! settles exactly at the set-point when nothing draws air, and droops under load the way a
//! real regulator with finite flow does.
//!
//! An optional random disturbance is added to the output pressure: a stationary Gauss-Markov
//! (Ornstein-Uhlenbeck) process of standard deviation `sigma` and correlation time `tau_d`,
//! stepped exactly for any step `h` (`x <- a x + sigma (1 - a^2)^(1/2) z`, `a = exp(-h/tau_d)`,
//! Gillespie 1996) and started from its stationary distribution. It stands for what makes
//! one stroke differ from the next at the same command (the supply's pressure under the
//! chambers' pulsating load, the water the fish sets moving in the tank): the recording shows
//! such a disturbance once its loop is opened (docs/signal-chain.md §6), and the model's
//! closed loop cannot show the slow oscillation without one. Default: none.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::orifice::OrificeParams;
use crate::SimError;

/// Largest correlation time accepted for the disturbance [s]: far beyond any trial's length,
/// where the process is a constant offset per trial.
pub const MAX_DISTURBANCE_CORRELATION_S: f64 = 1.0e4;

/// The random disturbance of the regulator's output pressure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PressureDisturbanceParams {
    /// Standard deviation [Pa]. Default 0 (no disturbance).
    pub std_pa: f64,
    /// Correlation time [s]. Default 1 s.
    pub correlation_time_s: f64,
    /// Seed of the process (set per trial by a campaign).
    pub seed: u64,
}

impl Default for PressureDisturbanceParams {
    fn default() -> Self {
        Self {
            std_pa: 0.0,
            correlation_time_s: 1.0,
            seed: 0,
        }
    }
}

impl PressureDisturbanceParams {
    /// Checks the spread (finite, >= 0, below the working range's top) and the correlation
    /// time (within (0, 1e4] s).
    pub fn validate(&self, prefix: &str, max_output_gauge_pa: f64) -> Result<(), SimError> {
        if !(self.std_pa.is_finite() && self.std_pa >= 0.0 && self.std_pa <= max_output_gauge_pa) {
            return Err(SimError::invalid(
                &format!("{prefix}.std_pa"),
                self.std_pa,
                ">= 0 Pa and at most max_output_gauge_pa",
            ));
        }
        let tau = self.correlation_time_s;
        if !(tau.is_finite() && tau > 0.0 && tau <= MAX_DISTURBANCE_CORRELATION_S) {
            return Err(SimError::invalid(
                &format!("{prefix}.correlation_time_s"),
                tau,
                "> 0 s and at most 1e4 s",
            ));
        }
        Ok(())
    }
}

/// Parameters of the regulator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RegulatorParams {
    /// Gauge set pressure per unit command [Pa]. Default 2.5e5 (u = 1 -> 2.5 bar, the top of
    /// the working range; the measured trial's steady command ~0.8 then asks for ~2 bar).
    /// The ITV0050's own span is 0.9 MPa: the command's unit is a calibration parameter.
    pub command_full_scale_gauge_pa: f64,
    /// Gauge set pressure at zero command [Pa]. Default 0.
    pub command_offset_gauge_pa: f64,
    /// Lower end of the working range [Pa gauge]. Default 0.7 bar (paper).
    pub min_output_gauge_pa: f64,
    /// Upper end of the working range [Pa gauge]. Default 2.5 bar (paper).
    pub max_output_gauge_pa: f64,
    /// Time constant of the output pressure lag [s]. Default 0.04 s: the ITV0000-series
    /// catalogue class quotes a response time of about 0.1 s (no load); read as a 90 %
    /// settling time of a first-order lag, tau = 0.1 / ln 10 = 0.043 s.
    pub time_constant_s: f64,
    /// Output flow capacity (ISO 6358). Default C = 0.1 dm^3/(s bar) = 1e-9 m^3/(s Pa),
    /// b = 0.3: a 0.1 bar droop at 2.5 bar then passes ~6 L/min (ANR), the order of the
    /// ITV0000 series' maximum flow. A calibration parameter.
    pub output: OrificeParams,
    /// Command held before the first step (sets the initial, steady tank pressure).
    pub initial_command: f64,
    /// Random disturbance of the output pressure (default none).
    pub disturbance: PressureDisturbanceParams,
}

impl Default for RegulatorParams {
    fn default() -> Self {
        Self {
            command_full_scale_gauge_pa: 2.5e5,
            command_offset_gauge_pa: 0.0,
            min_output_gauge_pa: 0.7e5,
            max_output_gauge_pa: 2.5e5,
            time_constant_s: 0.04,
            output: OrificeParams::new(1.0e-9, 0.3),
            initial_command: 0.0,
            disturbance: PressureDisturbanceParams::default(),
        }
    }
}

impl RegulatorParams {
    /// Gauge set pressure [Pa] for command `u` (clamped to the working range).
    pub fn set_pressure_gauge_pa(&self, command: f64) -> f64 {
        (self.command_offset_gauge_pa + command * self.command_full_scale_gauge_pa)
            .clamp(self.min_output_gauge_pa, self.max_output_gauge_pa)
    }

    /// Checks the map, the range, the lag and the output orifice.
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        let name = |field: &str| format!("{prefix}.{field}");
        let finite = [
            (
                "command_full_scale_gauge_pa",
                self.command_full_scale_gauge_pa,
            ),
            ("command_offset_gauge_pa", self.command_offset_gauge_pa),
            ("initial_command", self.initial_command),
        ];
        for (field, value) in finite {
            if !value.is_finite() {
                return Err(SimError::invalid(&name(field), value, "finite"));
            }
        }
        if !(self.min_output_gauge_pa.is_finite() && self.min_output_gauge_pa >= 0.0) {
            return Err(SimError::invalid(
                &name("min_output_gauge_pa"),
                self.min_output_gauge_pa,
                ">= 0 Pa",
            ));
        }
        if !(self.max_output_gauge_pa.is_finite()
            && self.max_output_gauge_pa >= self.min_output_gauge_pa)
        {
            return Err(SimError::invalid(
                &name("max_output_gauge_pa"),
                self.max_output_gauge_pa,
                ">= min_output_gauge_pa",
            ));
        }
        if !(self.time_constant_s.is_finite() && self.time_constant_s >= 0.0) {
            return Err(SimError::invalid(
                &name("time_constant_s"),
                self.time_constant_s,
                ">= 0 s",
            ));
        }
        self.disturbance
            .validate(&name("disturbance"), self.max_output_gauge_pa)?;
        self.output.validate(&name("output"))
    }
}

/// The regulator's state: its lagged output pressure and the disturbance's value.
#[derive(Debug, Clone)]
pub struct Regulator {
    params: RegulatorParams,
    set_gauge_pa: f64,
    output_gauge_pa: f64,
    disturbance_pa: f64,
    rng: ChaCha8Rng,
}

impl Regulator {
    /// A regulator at rest at the set pressure of `params.initial_command`.
    pub fn new(params: RegulatorParams) -> Result<Self, SimError> {
        params.validate("regulator")?;
        let p = params.set_pressure_gauge_pa(params.initial_command);
        let mut rng = ChaCha8Rng::seed_from_u64(params.disturbance.seed);
        let disturbance_pa = if params.disturbance.std_pa > 0.0 {
            let z: f64 = StandardNormal.sample(&mut rng);
            params.disturbance.std_pa * z
        } else {
            0.0
        };
        Ok(Self {
            params,
            set_gauge_pa: p,
            output_gauge_pa: p,
            disturbance_pa,
            rng,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &RegulatorParams {
        &self.params
    }

    /// Takes a new command; a non-finite one is rejected (`regulator.command`).
    pub fn set_command(&mut self, command: f64) -> Result<(), SimError> {
        if !command.is_finite() {
            return Err(SimError::invalid("regulator.command", command, "finite"));
        }
        self.set_gauge_pa = self.params.set_pressure_gauge_pa(command);
        Ok(())
    }

    /// Advances the output lag by `dt_s` (exact for a constant set-point) and the
    /// disturbance (exact for any step).
    pub fn advance(&mut self, dt_s: f64) {
        let tau = self.params.time_constant_s;
        if tau <= 0.0 {
            self.output_gauge_pa = self.set_gauge_pa;
        } else {
            let decay = (-dt_s / tau).exp();
            self.output_gauge_pa =
                self.set_gauge_pa + (self.output_gauge_pa - self.set_gauge_pa) * decay;
        }
        let d = self.params.disturbance;
        if d.std_pa > 0.0 {
            let a = (-dt_s / d.correlation_time_s).exp();
            let z: f64 = StandardNormal.sample(&mut self.rng);
            self.disturbance_pa = a * self.disturbance_pa + d.std_pa * (1.0 - a * a).sqrt() * z;
        }
    }

    /// Current set pressure [Pa gauge].
    pub fn set_pressure_gauge_pa(&self) -> f64 {
        self.set_gauge_pa
    }

    /// Current output pressure: the lagged output plus the disturbance, never below the
    /// atmosphere the regulator vents to [Pa gauge].
    pub fn output_gauge_pa(&self) -> f64 {
        (self.output_gauge_pa + self.disturbance_pa).max(0.0)
    }

    /// Current value of the disturbance [Pa].
    pub fn disturbance_pa(&self) -> f64 {
        self.disturbance_pa
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_maps_into_the_working_range() {
        let p = RegulatorParams::default();
        assert_eq!(p.set_pressure_gauge_pa(0.0), 0.7e5);
        assert_eq!(p.set_pressure_gauge_pa(0.8), 2.0e5);
        assert_eq!(p.set_pressure_gauge_pa(1.1), 2.5e5);
        assert_eq!(p.set_pressure_gauge_pa(-3.0), 0.7e5);
    }

    #[test]
    fn output_reaches_63_percent_of_a_step_after_one_time_constant() {
        let mut r = Regulator::new(RegulatorParams::default()).expect("default is valid");
        r.set_command(1.0).expect("finite");
        let (p0, p1) = (0.7e5, 2.5e5);
        let dt = 1e-4;
        for _ in 0..400 {
            r.advance(dt);
        }
        let frac = (r.output_gauge_pa() - p0) / (p1 - p0);
        assert!((frac - (1.0 - (-1.0f64).exp())).abs() < 1e-9, "{frac}");
    }

    #[test]
    fn non_finite_command_is_rejected() {
        let mut r = Regulator::new(RegulatorParams::default()).expect("default is valid");
        let e = r.set_command(f64::NAN).expect_err("NaN must be rejected");
        assert!(e.to_string().contains("regulator.command"));
    }

    #[test]
    fn the_disturbance_has_its_stated_spread_and_correlation_time() {
        // An OU process sampled every h: variance sigma^2, lag-k autocorrelation exp(-k h / tau).
        let params = RegulatorParams {
            disturbance: PressureDisturbanceParams {
                std_pa: 2000.0,
                correlation_time_s: 0.5,
                seed: 7,
            },
            ..RegulatorParams::default()
        };
        let mut r = Regulator::new(params).expect("valid");
        let h = 0.01;
        let n = 400_000;
        let x: Vec<f64> = (0..n)
            .map(|_| {
                r.advance(h);
                r.disturbance_pa()
            })
            .collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        let lag = 50; // 0.5 s = tau
        let cov = (0..n - lag)
            .map(|i| (x[i] - mean) * (x[i + lag] - mean))
            .sum::<f64>()
            / (n - lag) as f64;
        // n h / (2 tau) = 4000 independent samples: the variance's relative standard error
        // is (2 / 4000)^(1/2) = 2.2 %, the autocorrelation's about 1.6 %; four of each
        assert!(
            (var.sqrt() / 2000.0 - 1.0).abs() < 0.045,
            "std {}",
            var.sqrt()
        );
        let rho = cov / var;
        assert!((rho - (-1.0f64).exp()).abs() < 0.065, "rho {rho}");
        assert!(mean.abs() < 4.0 * 2000.0 * (2.0 * 0.5 / (n as f64 * h)).sqrt());
    }

    #[test]
    fn the_disturbance_repeats_from_its_seed_and_is_absent_by_default() {
        let params = RegulatorParams {
            disturbance: PressureDisturbanceParams {
                std_pa: 1000.0,
                ..PressureDisturbanceParams::default()
            },
            ..RegulatorParams::default()
        };
        let run = |p: RegulatorParams| {
            let mut r = Regulator::new(p).expect("valid");
            (0..100)
                .map(|_| {
                    r.advance(1e-3);
                    r.output_gauge_pa()
                })
                .collect::<Vec<f64>>()
        };
        assert_eq!(run(params), run(params));
        let mut other = params;
        other.disturbance.seed = 1;
        assert_ne!(run(params), run(other));
        assert!(run(RegulatorParams::default()).iter().all(|&p| p == 0.7e5));
    }

    #[test]
    fn a_non_physical_disturbance_is_refused_by_key() {
        for (std_pa, tau, key) in [
            (-1.0, 1.0, "std_pa"),
            (f64::NAN, 1.0, "std_pa"),
            (1e9, 1.0, "std_pa"),
            (100.0, 0.0, "correlation_time_s"),
            (100.0, 1e300, "correlation_time_s"),
        ] {
            let mut p = RegulatorParams::default();
            p.disturbance.std_pa = std_pa;
            p.disturbance.correlation_time_s = tau;
            let e = p.validate("pneumatics.regulator").expect_err("refused");
            assert!(
                e.to_string()
                    .contains(&format!("pneumatics.regulator.disturbance.{key}")),
                "{e}"
            );
        }
    }
}
