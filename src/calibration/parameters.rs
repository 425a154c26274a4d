//! The plant parameters a calibration fits: each a scenario key, its admissible range, and how
//! to read and set it on a parsed scenario. They are the ones the recorded trial is sensitive
//! to (docs/signal-chain.md §5): the chambers' moment gain (the plant's static gain), the
//! supply and exhaust valves' conductances (how fast a chamber fills and empties, which shapes
//! the stroke), the body's damping, and the regulator's lag (with the envelope estimator's,
//! the loop's slow dynamics).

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
pub const PARAMETERS: [Parameter; 5] = [
    Parameter {
        key: "pneumatics.actuation.moment_gain_n_m_per_pa",
        bounds: [1e-7, 5e-6],
        get: |s| s.pneumatics.actuation.moment_gain_n_m_per_pa,
        set: |s, v| s.pneumatics.actuation.moment_gain_n_m_per_pa = v,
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
    },
    Parameter {
        key: "body.damping_time_s",
        bounds: [1e-3, 0.2],
        get: |s| s.body.damping_time_s,
        set: |s, v| s.body.damping_time_s = v,
    },
    Parameter {
        key: "pneumatics.regulator.time_constant_s",
        bounds: [5e-3, 1.0],
        get: |s| s.pneumatics.regulator.time_constant_s,
        set: |s, v| s.pneumatics.regulator.time_constant_s = v,
    },
];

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

/// Whether every value lies within its bounds.
#[must_use]
pub fn within_bounds(values: &[f64; COUNT]) -> bool {
    PARAMETERS
        .iter()
        .zip(values)
        .all(|(p, &v)| v >= p.bounds[0] && v <= p.bounds[1])
}
