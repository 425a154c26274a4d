//! A validation case: one measured quantity against an independent reference.

use serde::Serialize;

/// How `measured` is judged against `reference` and `tolerance`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Comparison {
    /// |measured - reference| <= tolerance.
    Absolute,
    /// |measured - reference| <= tolerance |reference|.
    Relative,
    /// measured <= reference (an upper bound; tolerance is 0).
    AtMost,
    /// measured >= reference (a lower bound; tolerance is 0).
    AtLeast,
}

/// One line of `flowtank validate`.
#[derive(Debug, Clone, Serialize)]
pub struct Case {
    pub suite: String,
    pub case: String,
    pub quantity: String,
    pub reference: f64,
    pub measured: f64,
    pub tolerance: f64,
    pub unit: String,
    pub comparison: Comparison,
    pub pass: bool,
    /// Where the reference value comes from (paper, equation, published benchmark, analytic).
    pub source: String,
}

impl Case {
    /// Builds a case and decides `pass`. A non-finite measurement always fails.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        suite: &str,
        case: &str,
        quantity: &str,
        reference: f64,
        measured: f64,
        tolerance: f64,
        unit: &str,
        comparison: Comparison,
        source: &str,
    ) -> Self {
        let pass = measured.is_finite()
            && match comparison {
                Comparison::Absolute => (measured - reference).abs() <= tolerance,
                Comparison::Relative => (measured - reference).abs() <= tolerance * reference.abs(),
                Comparison::AtMost => measured <= reference,
                Comparison::AtLeast => measured >= reference,
            };
        Self {
            suite: suite.to_owned(),
            case: case.to_owned(),
            quantity: quantity.to_owned(),
            reference,
            measured,
            tolerance,
            unit: unit.to_owned(),
            comparison,
            pass,
            source: source.to_owned(),
        }
    }

    /// A case whose measurement could not be made (the solver returned an error): it fails and
    /// carries the reason in `source`.
    pub fn failed(
        suite: &str,
        case: &str,
        quantity: &str,
        reference: f64,
        unit: &str,
        why: &str,
    ) -> Self {
        Self {
            suite: suite.to_owned(),
            case: case.to_owned(),
            quantity: quantity.to_owned(),
            reference,
            measured: f64::NAN,
            tolerance: 0.0,
            unit: unit.to_owned(),
            comparison: Comparison::Absolute,
            pass: false,
            source: format!("measurement failed: {why}"),
        }
    }
}

/// Builder that fixes suite and case names for a group of quantities.
pub struct CaseBuilder<'a> {
    pub suite: &'a str,
    pub case: &'a str,
    pub source: &'a str,
}

impl CaseBuilder<'_> {
    /// |measured - reference| <= tolerance.
    pub fn absolute(
        &self,
        quantity: &str,
        reference: f64,
        measured: f64,
        tolerance: f64,
        unit: &str,
    ) -> Case {
        Case::new(
            self.suite,
            self.case,
            quantity,
            reference,
            measured,
            tolerance,
            unit,
            Comparison::Absolute,
            self.source,
        )
    }

    /// |measured - reference| <= tolerance |reference|.
    pub fn relative(
        &self,
        quantity: &str,
        reference: f64,
        measured: f64,
        tolerance: f64,
        unit: &str,
    ) -> Case {
        Case::new(
            self.suite,
            self.case,
            quantity,
            reference,
            measured,
            tolerance,
            unit,
            Comparison::Relative,
            self.source,
        )
    }

    /// measured <= bound.
    pub fn at_most(&self, quantity: &str, bound: f64, measured: f64, unit: &str) -> Case {
        Case::new(
            self.suite,
            self.case,
            quantity,
            bound,
            measured,
            0.0,
            unit,
            Comparison::AtMost,
            self.source,
        )
    }

    /// measured >= bound.
    pub fn at_least(&self, quantity: &str, bound: f64, measured: f64, unit: &str) -> Case {
        Case::new(
            self.suite,
            self.case,
            quantity,
            bound,
            measured,
            0.0,
            unit,
            Comparison::AtLeast,
            self.source,
        )
    }
}
