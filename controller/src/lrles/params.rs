//! Parameters of the learning filter, validated before any design work.

use crate::error::{ControllerError, check_range};
use alloc::vec::Vec;

/// The LRLES parameters of eq. 6-8 (Table 2 for the paper's values).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct LrlesParams {
    /// p: number of past reference periods remembered.
    pub memory_cycles: usize,
    /// m: order of the [m, m] Padé approximant of each delay.
    pub pade_order: usize,
    /// alpha_i, i = 1..p: positive weights summing to 1.
    pub cycle_weights: Vec<f64>,
    /// alpha [s]: time constant of the stabilising filter beta / (alpha s + 1), in [0, 1).
    pub filter_alpha_s: f64,
    /// beta: gain of the stabilising filter, in (0, 1].
    pub filter_beta: f64,
    /// mu > 0: learning gain.
    pub learning_gain: f64,
    /// T [s]: the reference period (the delays are i T).
    pub period_s: f64,
}

/// Tolerance on sum(alpha_i) = 1.
pub const WEIGHT_SUM_TOLERANCE: f64 = 1e-9;

impl LrlesParams {
    /// Checks every parameter and returns the first violation with its name.
    pub fn validate(&self) -> Result<(), ControllerError> {
        let p = self.memory_cycles;
        if p == 0 {
            return Err(ControllerError::OutOfRange {
                name: "memory_cycles",
                value: 0.0,
                expected: ">= 1 (p in eq. 7)",
            });
        }
        if self.pade_order == 0 {
            return Err(ControllerError::OutOfRange {
                name: "pade_order",
                value: 0.0,
                expected: ">= 1 (m in eq. 6)",
            });
        }
        if self.cycle_weights.len() != p {
            return Err(ControllerError::WeightCount {
                expected: p,
                got: self.cycle_weights.len(),
            });
        }
        for (index, &value) in self.cycle_weights.iter().enumerate() {
            if !value.is_finite() || value <= 0.0 {
                return Err(ControllerError::NonPositiveWeight {
                    index,
                    number: index + 1,
                    value,
                });
            }
        }
        let sum: f64 = self.cycle_weights.iter().sum();
        if libm::fabs(sum - 1.0) > WEIGHT_SUM_TOLERANCE {
            return Err(ControllerError::WeightSum { sum });
        }
        check_range(
            "filter_alpha_s",
            self.filter_alpha_s,
            (0.0..1.0).contains(&self.filter_alpha_s),
            "in [0, 1) s (eq. 8)",
        )?;
        check_range(
            "filter_beta",
            self.filter_beta,
            self.filter_beta > 0.0 && self.filter_beta <= 1.0,
            "in (0, 1] (eq. 8)",
        )?;
        check_range(
            "learning_gain",
            self.learning_gain,
            self.learning_gain > 0.0,
            "> 0 (mu in eq. 8)",
        )?;
        check_range("period_s", self.period_s, self.period_s > 0.0, "> 0 s")?;
        if self.filter_alpha_s == 0.0 && self.pade_order.is_multiple_of(2) {
            return Err(ControllerError::EvenPadeOrderWithoutFilter {
                m: self.pade_order,
                feedthrough: if self.filter_beta < 1.0 {
                    -self.learning_gain * self.b() / (1.0 - self.filter_beta)
                } else {
                    f64::NEG_INFINITY
                },
            });
        }
        Ok(())
    }

    /// b = sum i alpha_i (eq. 8).
    pub fn b(&self) -> f64 {
        self.cycle_weights
            .iter()
            .enumerate()
            .map(|(i, a)| (i + 1) as f64 * a)
            .sum()
    }

    /// Number of states of LC(s): deg q_pi = p m (+1 when alpha > 0).
    pub fn lc_states(&self) -> usize {
        self.memory_cycles * self.pade_order + usize::from(self.filter_alpha_s > 0.0)
    }

    /// LC(inf): -mu b / (1 - beta (-1)^m) when alpha = 0 (biproper), 0 when alpha > 0.
    pub fn feedthrough(&self) -> f64 {
        if self.filter_alpha_s > 0.0 {
            0.0
        } else {
            let sign = if self.pade_order.is_multiple_of(2) {
                1.0
            } else {
                -1.0
            };
            -self.learning_gain * self.b() / (1.0 - self.filter_beta * sign)
        }
    }

    /// The ideal repetitive-control gain mu b / (1 - beta): |LC| at every harmonic k w0 if the
    /// delays were exact (infinite when beta = 1).
    pub fn ideal_harmonic_gain(&self) -> f64 {
        self.learning_gain * self.b() / (1.0 - self.filter_beta)
    }

    /// The paper's design (Table 2) for reference period `period_s`.
    pub fn paper(period_s: f64) -> Self {
        Self {
            memory_cycles: 3,
            pade_order: 7,
            cycle_weights: alloc::vec![0.3, 0.2, 0.5],
            filter_alpha_s: 0.0,
            filter_beta: 0.99,
            learning_gain: 0.495,
            period_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_design_is_valid_with_21_states_and_the_known_feedthrough() {
        let p = LrlesParams::paper(30.0);
        p.validate().unwrap();
        assert_eq!(p.lc_states(), 21);
        assert!((p.b() - 2.2).abs() < 1e-15);
        assert!((p.feedthrough() + 0.5472361809045226).abs() < 1e-15);
        assert!((p.ideal_harmonic_gain() - 108.9).abs() < 1e-9);
    }

    #[test]
    fn each_invalid_design_is_rejected_with_its_parameter() {
        let base = LrlesParams::paper(30.0);
        let cases: [(LrlesParams, &str); 8] = [
            (
                LrlesParams {
                    cycle_weights: alloc::vec![0.3, 0.2, 0.4],
                    ..base.clone()
                },
                "sum to 0.9",
            ),
            (
                LrlesParams {
                    cycle_weights: alloc::vec![0.5, 0.5],
                    ..base.clone()
                },
                "has 2 entries",
            ),
            (
                LrlesParams {
                    cycle_weights: alloc::vec![1.2, -0.2, 0.0],
                    ..base.clone()
                },
                "alpha_2",
            ),
            (
                LrlesParams {
                    pade_order: 8,
                    ..base.clone()
                },
                "-108.9",
            ),
            (
                LrlesParams {
                    filter_beta: 1.5,
                    ..base.clone()
                },
                "filter_beta",
            ),
            (
                LrlesParams {
                    filter_alpha_s: 1.0,
                    ..base.clone()
                },
                "filter_alpha_s",
            ),
            (
                LrlesParams {
                    learning_gain: 0.0,
                    ..base.clone()
                },
                "learning_gain",
            ),
            (
                LrlesParams {
                    memory_cycles: 0,
                    ..base.clone()
                },
                "memory_cycles",
            ),
        ];
        for (params, needle) in cases {
            let msg = params.validate().unwrap_err().to_string();
            assert!(msg.contains(needle), "`{msg}` should mention `{needle}`");
        }
        // Even m is fine once alpha > 0 makes LC strictly proper.
        LrlesParams {
            pade_order: 8,
            filter_alpha_s: 0.05,
            ..base
        }
        .validate()
        .unwrap();
    }
}
