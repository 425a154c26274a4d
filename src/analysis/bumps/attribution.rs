//! Which factor a bump metric follows: the controller (a control artefact) or the flow and
//! the body (a body-fluid mode). A main-effects decomposition of the metric's variance over
//! the study's trials (the sums of squares of a three-way layout, Scheffé 1959, ch. 4): the
//! share between drives (open loop, PID, PID-LRLES), between flow speeds and between flow
//! models, the rest being interactions and the trial-to-trial scatter.
//!
//! On an unbalanced layout (a failed trial) the main-effect sums are not orthogonal and the
//! shares need not add to at most one; each is still the variance its factor's level means
//! explain alone, which is what the attribution reads.

use serde::Serialize;

/// A factor's share needed for a metric to be said to follow it: a majority of the variance.
pub const MAJORITY: f64 = 0.5;

/// One trial's value of a metric at its factor levels.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    pub flow: String,
    pub drive: String,
    pub speed_cm_s: f64,
    pub value: f64,
}

/// The shares of a metric's variance [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Shares {
    pub observations: usize,
    pub drive: f64,
    pub speed: f64,
    pub flow: f64,
    /// 1 minus the three main effects (interactions and scatter; may be negative when the
    /// layout is unbalanced).
    pub rest: f64,
}

/// What a metric follows, by [`MAJORITY`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Follows {
    /// The drive explains a majority and more than speed and flow together.
    Controller,
    /// Speed and flow model together explain a majority and more than the drive.
    FlowAndBody,
    /// Neither: interactions or scatter dominate.
    Neither,
    /// Too few observations or no variance.
    Undetermined,
}

impl Shares {
    #[must_use]
    pub fn follows(&self) -> Follows {
        let fluid = self.speed + self.flow;
        if self.observations < 2 || !(self.drive.is_finite() && fluid.is_finite()) {
            Follows::Undetermined
        } else if self.drive >= MAJORITY && self.drive > fluid {
            Follows::Controller
        } else if fluid >= MAJORITY && fluid > self.drive {
            Follows::FlowAndBody
        } else {
            Follows::Neither
        }
    }
}

/// The shares of `observations`' variance; `None` with fewer than two or no variance.
#[must_use]
pub fn variance_shares(observations: &[Observation]) -> Option<Shares> {
    let values: Vec<f64> = observations
        .iter()
        .map(|o| o.value)
        .filter(|v| v.is_finite())
        .collect();
    let kept: Vec<&Observation> = observations
        .iter()
        .filter(|o| o.value.is_finite())
        .collect();
    if kept.len() < 2 {
        return None;
    }
    let grand = values.iter().sum::<f64>() / values.len() as f64;
    let total: f64 = values.iter().map(|v| (v - grand).powi(2)).sum();
    if total <= 0.0 || !total.is_finite() {
        return None;
    }
    let share = |key: &dyn Fn(&Observation) -> String| {
        let mut levels: Vec<(String, f64, usize)> = Vec::new();
        for o in &kept {
            let k = key(o);
            match levels.iter_mut().find(|l| l.0 == k) {
                Some(l) => {
                    l.1 += o.value;
                    l.2 += 1;
                }
                None => levels.push((k, o.value, 1)),
            }
        }
        levels
            .iter()
            .map(|(_, sum, n)| *n as f64 * (sum / *n as f64 - grand).powi(2))
            .sum::<f64>()
            / total
    };
    let drive = share(&|o| o.drive.clone());
    // speeds as keys at 1e-6 cm/s, as the figures group them
    let speed = share(&|o| format!("{:.6}", o.speed_cm_s));
    let flow = share(&|o| o.flow.clone());
    Some(Shares {
        observations: kept.len(),
        drive,
        speed,
        flow,
        rest: 1.0 - drive - speed - flow,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(f: impl Fn(usize, usize, usize, usize) -> f64) -> Vec<Observation> {
        let mut out = Vec::new();
        for (fi, flow) in ["rom", "lbm"].iter().enumerate() {
            for (di, drive) in ["open loop", "PID", "PID-LRLES"].iter().enumerate() {
                for (si, speed) in [0.0, 13.6, 32.6].iter().enumerate() {
                    for rep in 0..4 {
                        out.push(Observation {
                            flow: (*flow).into(),
                            drive: (*drive).into(),
                            speed_cm_s: *speed,
                            value: f(fi, di, si, rep),
                        });
                    }
                }
            }
        }
        out
    }

    #[test]
    fn a_balanced_layout_splits_its_variance_exactly_by_factor() {
        // additive effects with zero-mean levels: drive +-2 (var 8/3), speed +-1 (var 2/3),
        // flow +-0.5 (0.25), replicate scatter +-0.3 (0.09): total 3.6733...
        let drive = [-2.0, 0.0, 2.0];
        let speed = [-1.0, 0.0, 1.0];
        let flow = [-0.5, 0.5];
        let rep = [-0.3, 0.3, -0.3, 0.3];
        let obs = layout(|f, d, s, r| 5.0 + drive[d] + speed[s] + flow[f] + rep[r]);
        let s = variance_shares(&obs).unwrap();
        let total = 8.0 / 3.0 + 2.0 / 3.0 + 0.25 + 0.09;
        assert!((s.drive - (8.0 / 3.0) / total).abs() < 1e-12, "{s:?}");
        assert!((s.speed - (2.0 / 3.0) / total).abs() < 1e-12, "{s:?}");
        assert!((s.flow - 0.25 / total).abs() < 1e-12, "{s:?}");
        assert!((s.rest - 0.09 / total).abs() < 1e-12, "{s:?}");
        assert_eq!(s.follows(), Follows::Controller);
    }

    #[test]
    fn a_metric_set_by_the_speed_follows_the_flow_and_one_set_by_interaction_neither() {
        let by_speed = layout(|_, d, s, _| [0.1, 0.2, 0.4][s] + 0.001 * d as f64);
        assert_eq!(
            variance_shares(&by_speed).unwrap().follows(),
            Follows::FlowAndBody
        );
        // drive x speed interaction only: every main effect is zero
        let crossed =
            layout(|_, d, s, _| [[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]][d][s]);
        let s = variance_shares(&crossed).unwrap();
        assert!(s.drive.abs() < 1e-12 && s.speed.abs() < 1e-12, "{s:?}");
        assert_eq!(s.follows(), Follows::Neither);
        assert!(variance_shares(&layout(|_, _, _, _| 1.0)).is_none());
        assert!(variance_shares(&by_speed[..1]).is_none());
    }
}
