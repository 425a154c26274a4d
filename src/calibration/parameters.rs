//! The plant parameters a calibration fits: each a scenario key, its admissible range, and how
//! to read and set it on a parsed scenario. They are the ones the recorded trial is sensitive
//! to (docs/signal-chain.md §5): the chambers' moment gain (the plant's static gain), the
//! supply and exhaust valves' conductances (how fast a chamber fills and empties, which shapes
//! the stroke), the body's damping, the regulator's lag (with the envelope estimator's, the
//! loop's slow dynamics) and the chambers' threshold pressure (the recording's quasi-static
//! gain crosses zero at a drive of about 0.37 bar, docs/signal-chain.md §5). Two more are the
//! experiment's initial conditions, which the recording leaves unknown and its start-up
//! depends on: the warm-up's drive and when the target's envelope estimator started
//! (docs/signal-chain.md §8).

use crate::scenario::Scenario;

/// One fitted parameter.
#[derive(Clone, Copy)]
pub struct Parameter {
    /// The scenario key.
    pub key: &'static str,
    /// Admissible range (the fit works on the logarithm, so both are > 0).
    pub bounds: [f64; 2],
    pub get: fn(&Scenario) -> f64,
    pub set: fn(&mut Scenario, f64),
    /// Whether the scenario uses it (a fitted value that it does not is not written).
    pub applies: fn(&Scenario) -> bool,
}

impl Parameter {
    /// Whether `value` lies within the bounds (false for NaN), to the rounding of the fit's
    /// logarithms (exp(ln 10) is 10 + 2e-15).
    #[must_use]
    pub fn admits(&self, value: f64) -> bool {
        const ROUNDING: f64 = 1e-12;
        value >= self.bounds[0] * (1.0 - ROUNDING) && value <= self.bounds[1] * (1.0 + ROUNDING)
    }
}

impl std::fmt::Debug for Parameter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Parameter")
            .field("key", &self.key)
            .field("bounds", &self.bounds)
            .finish_non_exhaustive()
    }
}

/// The parameters, in the order of a fit's vectors.
pub const PARAMETERS: [Parameter; 8] = [
    Parameter {
        key: "pneumatics.actuation.moment_gain_n_m_per_pa",
        bounds: [1e-7, 5e-6],
        get: |s| s.pneumatics.actuation.moment_gain_n_m_per_pa,
        set: |s, v| s.pneumatics.actuation.moment_gain_n_m_per_pa = v,
        applies: |_| true,
    },
    Parameter {
        key: "pneumatics.supply_valve.orifice.sonic_conductance_m3_per_s_pa",
        bounds: [1e-10, 5e-8],
        get: |s| {
            s.pneumatics
                .supply_valve
                .orifice
                .sonic_conductance_m3_per_s_pa
        },
        set: |s, v| {
            s.pneumatics
                .supply_valve
                .orifice
                .sonic_conductance_m3_per_s_pa = v
        },
        applies: |_| true,
    },
    Parameter {
        key: "pneumatics.exhaust_valve.orifice.sonic_conductance_m3_per_s_pa",
        bounds: [1e-10, 5e-8],
        get: |s| {
            s.pneumatics
                .exhaust_valve
                .orifice
                .sonic_conductance_m3_per_s_pa
        },
        set: |s, v| {
            s.pneumatics
                .exhaust_valve
                .orifice
                .sonic_conductance_m3_per_s_pa = v
        },
        applies: |_| true,
    },
    Parameter {
        key: "body.damping_time_s",
        bounds: [1e-3, 0.2],
        get: |s| s.body.damping_time_s,
        set: |s, v| s.body.damping_time_s = v,
        applies: |_| true,
    },
    Parameter {
        key: "pneumatics.regulator.time_constant_s",
        // up to 2 s: a lag of 1 s already slows the loop's oscillation to the recorded 0.25 Hz
        bounds: [5e-3, 2.0],
        get: |s| s.pneumatics.regulator.time_constant_s,
        set: |s, v| s.pneumatics.regulator.time_constant_s = v,
        applies: |_| true,
    },
    Parameter {
        key: "pneumatics.actuation.threshold_gauge_pa",
        // 0.01 to 0.7 bar: above the drive floor (0.71 bar) no command would bend the body
        bounds: [1e3, 0.7e5],
        get: |s| s.pneumatics.actuation.threshold_gauge_pa,
        set: |s, v| s.pneumatics.actuation.threshold_gauge_pa = v,
        applies: |_| true,
    },
    // The experiment's start, not the plant: what the fish was doing when the loop closed is
    // unknown (the logged command and angle before the closing are stale values of an earlier
    // run, docs/signal-chain.md §4) and shapes the recorded start-up, most of the error.
    Parameter {
        key: "protocol.warmup.command",
        // below the drive floor (0.71) every command drives the same
        bounds: [0.6, 1.2],
        get: |s| s.protocol.warmup.command,
        set: |s, v| s.protocol.warmup.command = v,
        applies: |_| true,
    },
    Parameter {
        key: "protocol.warmup.estimator_start_before_closing_s",
        bounds: [0.05, 10.0],
        // unset, the estimator starts with the warm-up: its length, within the bounds
        get: |s| {
            s.protocol
                .warmup
                .estimator_start_before_closing_s
                .unwrap_or(s.protocol.warmup.min_s)
                .clamp(0.05, 10.0)
        },
        // never beyond the warm-up, and only where it has a fixed length
        set: |s, v| {
            if fixed_warmup(s) {
                s.protocol.warmup.estimator_start_before_closing_s =
                    Some(v.min(s.protocol.warmup.min_s));
            }
        },
        applies: fixed_warmup,
    },
];

/// Whether the warm-up has a fixed length (`min_s = max_s`), which a restart of the estimator
/// before the closing needs: otherwise that parameter does not apply.
fn fixed_warmup(s: &Scenario) -> bool {
    s.protocol.warmup.min_s == s.protocol.warmup.max_s
}

/// Number of fitted parameters.
pub const COUNT: usize = PARAMETERS.len();

/// The parameters' values in `scenario`.
#[must_use]
pub fn values_of(scenario: &Scenario) -> [f64; COUNT] {
    PARAMETERS.map(|p| (p.get)(scenario))
}

/// `scenario` with `values` set.
pub fn set_values(scenario: &mut Scenario, values: &[f64; COUNT]) {
    for (p, &v) in PARAMETERS.iter().zip(values) {
        (p.set)(scenario, v);
    }
}

/// The first value outside its bounds, as an error naming the key.
///
/// # Errors
/// A value lies outside its parameter's bounds (the fit works on logarithms, so a value of 0
/// cannot start it).
pub fn check_start(values: &[f64; COUNT]) -> Result<(), String> {
    match PARAMETERS.iter().zip(values).find(|(p, v)| !p.admits(**v)) {
        Some((p, &v)) => Err(format!(
            "{} = {v:e} in the base scenario lies outside the fit's range [{:e}, {:e}]: start \
             the calibration from a value within it",
            p.key, p.bounds[0], p.bounds[1]
        )),
        None => Ok(()),
    }
}

/// Whether every value lies within its bounds.
#[must_use]
pub fn within_bounds(values: &[f64; COUNT]) -> bool {
    PARAMETERS.iter().zip(values).all(|(p, &v)| p.admits(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_start_outside_the_bounds_is_refused_by_key() {
        let mut v = PARAMETERS.map(|p| (p.bounds[0] * p.bounds[1]).sqrt());
        assert!(check_start(&v).is_ok());
        v[COUNT - 1] = 0.0;
        let e = check_start(&v).unwrap_err();
        assert!(e.contains(PARAMETERS[COUNT - 1].key), "{e}");
    }

    #[test]
    fn every_parameter_reads_back_what_was_set() {
        let mut s = crate::scenario::LoadedScenario::from_text(
            "<embedded>".into(),
            crate::scenario::PAPER_CAMPAIGN.into(),
        )
        .expect("the embedded campaign parses")
        .scenario;
        let v = PARAMETERS.map(|p| (p.bounds[0] * p.bounds[1]).sqrt());
        set_values(&mut s, &v);
        assert_eq!(values_of(&s), v);
    }

    /// A start on a bound (the estimator's start, unset, is the warm-up's 10 s) comes back
    /// from the fit's logarithm a rounding away from it, and is still admitted.
    #[test]
    fn a_value_on_a_bound_is_admitted_after_the_logarithms_round_trip() {
        for p in &PARAMETERS {
            for b in p.bounds {
                assert!(p.admits(b.ln().exp()), "{} at {b:e}", p.key);
            }
            assert!(!p.admits(p.bounds[1] * 1.001) && !p.admits(p.bounds[0] * 0.999));
        }
    }

    /// The estimator's restart needs a warm-up of fixed length: on any other the parameter
    /// sets nothing and is not written, so that the scenario stays valid.
    #[test]
    fn the_estimator_start_does_not_apply_to_a_warm_up_of_varying_length() {
        let mut s = crate::scenario::LoadedScenario::from_text(
            "<embedded>".into(),
            crate::scenario::PAPER_CAMPAIGN.into(),
        )
        .expect("the embedded campaign parses")
        .scenario;
        s.protocol.warmup.min_s = 3.0;
        s.protocol.warmup.max_s = 20.0;
        let p = PARAMETERS
            .iter()
            .find(|p| p.key == "protocol.warmup.estimator_start_before_closing_s")
            .expect("the parameter is fitted");
        (p.set)(&mut s, 1.5);
        assert!(!(p.applies)(&s));
        assert_eq!(s.protocol.warmup.estimator_start_before_closing_s, None);
        assert!(s.protocol.warmup.validate().is_ok());
        // and with a fixed length it is set, never beyond the warm-up
        s.protocol.warmup.max_s = 3.0;
        (p.set)(&mut s, 5.0);
        assert_eq!(
            s.protocol.warmup.estimator_start_before_closing_s,
            Some(3.0)
        );
        assert!(s.protocol.warmup.validate().is_ok());
    }
}
