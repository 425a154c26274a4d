//! The antagonistic valve rhythm that sustains the flapping under the envelope loop.
//!
//! Each chamber has a supply valve (to the regulated line) and an exhaust valve (to atmosphere);
//! a chamber is "on" when its supply valve is open and its exhaust closed, and "off" otherwise.
//! With flapping period P = 1 / f_flap, time measured from the rhythm's start phase:
//! - the left chamber is on during [0, d P) of every period (d = duty cycle);
//! - the right chamber switches on c P before the left one switches off (c = co-contraction),
//!   i.e. it is on during [(d - c) P, (2d - c) P) modulo P.
//!
//! So co-contraction is the time both chambers are pressurised at the left-to-right transition,
//! c P; at the right-to-left transition the overlap is (2d - c - 1) P (negative: both vent).
//! The paper's d = 0.55, c = 0.05 satisfy d - c = 1/2: a symmetric antagonistic pattern, each
//! chamber on for 0.55 P = 458 ms of every 833 ms cycle at 1.2 Hz, with a 0.05 P = 41.7 ms
//! overlap at each of the two transitions. Inflating the left chamber bends the body towards
//! positive sensor angle (the sign convention the body model follows).

use crate::error::{ControllerError, check_range};

/// Valve states for the two chambers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ValvePattern {
    pub left_supply_open: bool,
    pub left_exhaust_open: bool,
    pub right_supply_open: bool,
    pub right_exhaust_open: bool,
}

impl ValvePattern {
    /// Both chambers pressurised at once (co-contraction).
    pub fn co_contracting(&self) -> bool {
        self.left_supply_open && self.right_supply_open
    }
}

/// The flapping rhythm: frequency, duty cycle, co-contraction and start time.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct ValveRhythm {
    /// f_flap [Hz].
    pub flap_frequency_hz: f64,
    /// d: fraction of each period a chamber is on.
    pub duty_cycle: f64,
    /// c: overlap at the left-to-right transition, as a fraction of the period.
    pub co_contraction: f64,
    /// Time at which a left on-window starts [s] (sets the start phase of a trial).
    pub start_time_s: f64,
}

impl ValveRhythm {
    /// Checks 0 < f, 0 < d < 1, 0 <= c < d.
    pub fn new(
        flap_frequency_hz: f64,
        duty_cycle: f64,
        co_contraction: f64,
        start_time_s: f64,
    ) -> Result<Self, ControllerError> {
        check_range(
            "rhythm.flap_frequency_hz",
            flap_frequency_hz,
            flap_frequency_hz > 0.0,
            "> 0 Hz",
        )?;
        check_range(
            "rhythm.duty_cycle",
            duty_cycle,
            duty_cycle > 0.0 && duty_cycle < 1.0,
            "in (0, 1)",
        )?;
        check_range(
            "rhythm.co_contraction",
            co_contraction,
            co_contraction >= 0.0 && co_contraction < duty_cycle,
            "in [0, duty_cycle)",
        )?;
        check_range("rhythm.start_time_s", start_time_s, true, "finite")?;
        Ok(Self {
            flap_frequency_hz,
            duty_cycle,
            co_contraction,
            start_time_s,
        })
    }

    /// The paper's rhythm: 1.2 Hz, duty 0.55, 5 % co-contraction.
    pub const fn paper() -> Self {
        Self {
            flap_frequency_hz: 1.2,
            duty_cycle: 0.55,
            co_contraction: 0.05,
            start_time_s: 0.0,
        }
    }

    /// Flapping period [s].
    pub fn period_s(&self) -> f64 {
        1.0 / self.flap_frequency_hz
    }

    /// Overlap at the left-to-right transition [s].
    pub fn left_to_right_overlap_s(&self) -> f64 {
        self.co_contraction * self.period_s()
    }

    /// Overlap at the right-to-left transition [s] (negative: a gap with both chambers venting).
    pub fn right_to_left_overlap_s(&self) -> f64 {
        (2.0 * self.duty_cycle - self.co_contraction - 1.0) * self.period_s()
    }

    /// Valve states at `time_s`.
    pub fn pattern_at(&self, time_s: f64) -> ValvePattern {
        let cycles = (time_s - self.start_time_s) * self.flap_frequency_hz;
        let phase = cycles - libm::floor(cycles);
        let left_on = phase < self.duty_cycle;
        let shifted = phase - (self.duty_cycle - self.co_contraction);
        let right_on = shifted - libm::floor(shifted) < self.duty_cycle;
        ValvePattern {
            left_supply_open: left_on,
            left_exhaust_open: !left_on,
            right_supply_open: right_on,
            right_exhaust_open: !right_on,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_rhythm_has_055_duty_and_two_equal_5_percent_overlaps() {
        let r = ValveRhythm::paper();
        let n = 120_000; // 100 periods
        let (mut left, mut right, mut both) = (0usize, 0usize, 0usize);
        for k in 0..n {
            let v = r.pattern_at(k as f64 * r.period_s() / 1200.0); // 1200 samples a period
            left += usize::from(v.left_supply_open);
            right += usize::from(v.right_supply_open);
            both += usize::from(v.co_contracting());
            assert_ne!(v.left_supply_open, v.left_exhaust_open);
            assert_ne!(v.right_supply_open, v.right_exhaust_open);
        }
        let frac = |c: usize| c as f64 / n as f64;
        assert!((frac(left) - 0.55).abs() < 1e-3);
        assert!((frac(right) - 0.55).abs() < 1e-3);
        assert!((frac(both) - 0.10).abs() < 1e-3); // two transitions of 0.05 P each
        assert!((r.left_to_right_overlap_s() - r.right_to_left_overlap_s()).abs() < 1e-15);
        assert!((r.left_to_right_overlap_s() - 0.05 / 1.2).abs() < 1e-15);
    }

    #[test]
    fn co_contraction_not_below_duty_is_rejected() {
        let e = ValveRhythm::new(1.2, 0.4, 0.5, 0.0).unwrap_err();
        assert!(e.to_string().contains("rhythm.co_contraction"));
    }
}
