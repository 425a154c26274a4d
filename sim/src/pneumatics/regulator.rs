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

use serde::{Deserialize, Serialize};

use super::orifice::OrificeParams;
use crate::SimError;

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
        self.output.validate(&name("output"))
    }
}

/// The regulator's state: its lagged output pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regulator {
    params: RegulatorParams,
    set_gauge_pa: f64,
    output_gauge_pa: f64,
}

impl Regulator {
    /// A regulator at rest at the set pressure of `params.initial_command`.
    pub fn new(params: RegulatorParams) -> Result<Self, SimError> {
        params.validate("regulator")?;
        let p = params.set_pressure_gauge_pa(params.initial_command);
        Ok(Self {
            params,
            set_gauge_pa: p,
            output_gauge_pa: p,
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

    /// Advances the output lag by `dt_s` (exact for a constant set-point).
    pub fn advance(&mut self, dt_s: f64) {
        let tau = self.params.time_constant_s;
        if tau <= 0.0 {
            self.output_gauge_pa = self.set_gauge_pa;
        } else {
            let decay = (-dt_s / tau).exp();
            self.output_gauge_pa =
                self.set_gauge_pa + (self.output_gauge_pa - self.set_gauge_pa) * decay;
        }
    }

    /// Current set pressure [Pa gauge].
    pub fn set_pressure_gauge_pa(&self) -> f64 {
        self.set_gauge_pa
    }

    /// Current lagged output pressure [Pa gauge].
    pub fn output_gauge_pa(&self) -> f64 {
        self.output_gauge_pa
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
}
