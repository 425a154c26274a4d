//! An on/off solenoid valve (SMC SYJ7320 class) with a switching delay.
//!
//! The valve is an ISO 6358 orifice that is either open or closed; a command takes effect after
//! a pure delay (opening and closing delays may differ). The SYJ7000 catalogue class gives
//! response times of the order of 10-20 ms (JIS B 8419 test, which includes the pressure rise
//! in a test volume); the electro-mechanical part is a little shorter, so the default delay is
//! 10 ms each way. A calibration parameter.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::orifice::OrificeParams;
use crate::SimError;

/// Tolerance for "an event at this time" [s] (1 ns: far below any step).
const EVENT_TIME_TOLERANCE_S: f64 = 1e-9;

/// Parameters of one solenoid valve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolenoidValveParams {
    /// Flow characteristics when open.
    pub orifice: OrificeParams,
    /// Delay from the open command to the valve being open [s].
    pub opening_delay_s: f64,
    /// Delay from the close command to the valve being closed [s].
    pub closing_delay_s: f64,
}

impl Default for SolenoidValveParams {
    fn default() -> Self {
        Self {
            orifice: OrificeParams::default(),
            opening_delay_s: 0.010,
            closing_delay_s: 0.010,
        }
    }
}

impl SolenoidValveParams {
    /// Checks the orifice and non-negative delays.
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        self.orifice.validate(&format!("{prefix}.orifice"))?;
        for (field, value) in [
            ("opening_delay_s", self.opening_delay_s),
            ("closing_delay_s", self.closing_delay_s),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimError::invalid(
                    &format!("{prefix}.{field}"),
                    value,
                    ">= 0 s",
                ));
            }
        }
        Ok(())
    }
}

/// One valve: its commanded state and its actual (delayed) state.
#[derive(Debug, Clone, PartialEq)]
pub struct SolenoidValve {
    params: SolenoidValveParams,
    commanded_open: bool,
    open: bool,
    /// Pending switches (effective time [s], new state), in time order.
    pending: VecDeque<(f64, bool)>,
}

impl SolenoidValve {
    /// A closed valve.
    pub fn new(params: SolenoidValveParams) -> Self {
        Self {
            params,
            commanded_open: false,
            open: false,
            pending: VecDeque::new(),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &SolenoidValveParams {
        &self.params
    }

    /// Whether the valve is open now.
    pub fn is_open(&self) -> bool {
        self.open
    }

    /// The last commanded state.
    pub fn commanded_open(&self) -> bool {
        self.commanded_open
    }

    /// Commands the valve at `time_s`; a change takes effect after the matching delay. A later
    /// command that would take effect before an earlier pending one cancels that one (the coil
    /// follows the latest command).
    pub fn command(&mut self, time_s: f64, open: bool) {
        if open == self.commanded_open {
            return;
        }
        self.commanded_open = open;
        let delay = if open {
            self.params.opening_delay_s
        } else {
            self.params.closing_delay_s
        };
        let effective = time_s + delay;
        while self
            .pending
            .back()
            .is_some_and(|&(t, _)| t >= effective - EVENT_TIME_TOLERANCE_S)
        {
            self.pending.pop_back();
        }
        self.pending.push_back((effective, open));
        self.advance_to(time_s);
    }

    /// Time of the next pending switch, if any [s].
    pub fn next_switch_time_s(&self) -> Option<f64> {
        self.pending.front().map(|&(t, _)| t)
    }

    /// Applies every switch due at or before `time_s`.
    pub fn advance_to(&mut self, time_s: f64) {
        while let Some(&(t, state)) = self.pending.front() {
            if t > time_s + EVENT_TIME_TOLERANCE_S {
                break;
            }
            self.open = state;
            self.pending.pop_front();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valve_opens_after_its_delay() {
        let mut v = SolenoidValve::new(SolenoidValveParams::default());
        v.command(1.0, true);
        v.advance_to(1.0095);
        assert!(!v.is_open());
        v.advance_to(1.010);
        assert!(v.is_open());
        v.command(1.2, false);
        v.advance_to(1.2099);
        assert!(v.is_open());
        v.advance_to(1.2101);
        assert!(!v.is_open());
    }

    #[test]
    fn zero_delay_switches_at_the_command() {
        let mut v = SolenoidValve::new(SolenoidValveParams {
            opening_delay_s: 0.0,
            closing_delay_s: 0.0,
            ..SolenoidValveParams::default()
        });
        v.command(0.5, true);
        assert!(v.is_open());
    }
}
