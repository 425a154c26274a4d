//! The Strouhal programme's outputs (issue 20; the paper's section "Shape-driven
//! Strouhal-number modulation"): a sweep whose axes include the caudal fin's preset
//! `body.fin_planform.aspect_ratio` and `body.fin_planform.asymmetry` is mapped over
//! (AR, eps) at each flow speed and controller:
//!
//! - `programme.csv`: one row per (AR, eps, U, controller), the mean and sample deviation over
//!   its completed trials of St from the tail (geometric) and from the wake (DMD frequency x
//!   wake width), the flapping and wake frequencies, the tail excursion, the mean thrust, the
//!   mast's pitch torque (mean and amplitude), the body's torsion angle (mean and amplitude),
//!   the envelope RMSE and the wake's DMD amplitudes at f_flap, 2 f_flap and 3 f_flap;
//! - `programme.md` (and its section of report.md): the same as tables per speed, and the
//!   ordering of the pitch torque across the fins from homocercal to the most asymmetric at
//!   each aspect ratio, with the measured numbers (the comparison the paper's Fig. 1c invites;
//!   its values are in a figure, not in the text, so the ordering is stated, not scored);
//! - `figures/programme_st_<U>_<controller>` and `programme_pitch_torque_<U>_<controller>`:
//!   St (the efficient band 0.2-0.4 outlined) and the mean pitch torque as maps over
//!   (AR, eps).
//!
//! AR and eps are the axis values as written: a preset of the family has exactly the aspect
//! ratio and asymmetry it names (`sim::fin_planform`, tested there).

use super::{Gathered, csv_field, mean_std, slug};
use crate::campaign::TrialResult;
use crate::report::{FigureError, ProgrammeMap, programme_map_figure};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The aspect ratio's axis key.
pub const ASPECT_RATIO_KEY: &str = "body.fin_planform.aspect_ratio";
/// The asymmetry's axis key.
pub const ASYMMETRY_KEY: &str = "body.fin_planform.asymmetry";

/// The efficient band of St for swimming and flying animals (Taylor, Nudds & Thomas 2003;
/// Triantafyllou, Triantafyllou & Grosenbaugh 1993: 0.2-0.4), as the paper quotes it.
pub const EFFICIENT_STROUHAL_BAND: [f64; 2] = [0.2, 0.4];

type Metric = (&'static str, fn(&TrialResult) -> Option<f64>);

/// The columns of programme.csv, each a mean and a deviation.
const METRICS: [Metric; 14] = [
    ("strouhal", |t| t.swim.strouhal),
    ("wake_strouhal", |t| t.wake.wake_strouhal),
    ("flapping_frequency_hz", |t| t.swim.flapping_frequency_hz),
    ("wake_dominant_hz", |t| t.wake.wake_dominant_hz),
    ("tail_excursion_m", |t| t.swim.tail_excursion_m),
    ("mean_thrust_n", |t| t.swim.mean_thrust_n),
    ("pitch_torque_mean_n_m", |t| t.swim.pitch_torque_mean_n_m),
    ("pitch_torque_amplitude_n_m", |t| {
        t.swim.pitch_torque_amplitude_n_m
    }),
    ("torsion_mean_rad", |t| t.swim.torsion_mean_rad),
    ("torsion_amplitude_rad", |t| t.swim.torsion_amplitude_rad),
    ("rmse_rad", |t| t.rmse_rad),
    ("wake_amplitude_f1_1_s", |t| harmonic(t, 0)),
    ("wake_amplitude_f2_1_s", |t| harmonic(t, 1)),
    ("wake_amplitude_f3_1_s", |t| harmonic(t, 2)),
];

/// The amplitude of the wake's DMD mode at (k + 1) f_flap [1/s].
fn harmonic(t: &TrialResult, k: usize) -> Option<f64> {
    t.wake
        .wake_harmonic_amplitudes_1_s
        .as_ref()
        .and_then(|a| a.get(k).copied().flatten())
}

/// Index of a metric in [`METRICS`].
fn metric(name: &str) -> usize {
    METRICS.iter().position(|m| m.0 == name).unwrap_or(0)
}

/// One point of the programme: a fin at a speed under a controller.
#[derive(Debug, Clone)]
struct Point {
    aspect_ratio: f64,
    asymmetry: f64,
    speed_cm_s: f64,
    controller: String,
    trials: usize,
    /// Per metric, (mean, deviation) over the trials that have it.
    values: Vec<Option<(f64, f64)>>,
}

/// The programme's points and its grid's values in their axis order.
pub(super) struct Programme {
    aspect_ratios: Vec<f64>,
    asymmetries: Vec<f64>,
    speeds_cm_s: Vec<f64>,
    controllers: Vec<String>,
    points: Vec<Point>,
}

/// An axis's values as numbers (None when one is not a number).
fn numbers(values: &[String]) -> Option<Vec<f64>> {
    values
        .iter()
        .map(|v| v.trim().parse::<f64>().ok())
        .collect()
}

impl Programme {
    /// The programme of a sweep over both fin keys; None for any other sweep.
    pub(super) fn of(g: &Gathered) -> Option<Self> {
        let find = |key: &str| g.axes.iter().position(|(k, _)| k == key);
        let (a, e) = (find(ASPECT_RATIO_KEY)?, find(ASYMMETRY_KEY)?);
        let aspect_ratios = numbers(&g.axes[a].1)?;
        let asymmetries = numbers(&g.axes[e].1)?;
        let controllers = g.controllers();
        let mut speeds_cm_s: Vec<f64> = Vec::new();
        for t in g.units.iter().flat_map(|u| &u.trials) {
            if !speeds_cm_s.contains(&t.spec.flow_speed_cm_s) {
                speeds_cm_s.push(t.spec.flow_speed_cm_s);
            }
        }
        speeds_cm_s.sort_by(f64::total_cmp);
        let mut points = Vec::new();
        for (i, &ar) in aspect_ratios.iter().enumerate() {
            for (j, &eps) in asymmetries.iter().enumerate() {
                let units: Vec<_> = g
                    .units
                    .iter()
                    .filter(|u| u.values[a] == g.axes[a].1[i] && u.values[e] == g.axes[e].1[j])
                    .collect();
                for &speed in &speeds_cm_s {
                    for c in &controllers {
                        let trials: Vec<&TrialResult> = units
                            .iter()
                            .flat_map(|u| &u.trials)
                            .filter(|t| {
                                t.status == "completed"
                                    && &t.spec.controller_name == c
                                    && t.spec.flow_speed_cm_s == speed
                            })
                            .collect();
                        if trials.is_empty() {
                            continue;
                        }
                        let values = METRICS
                            .iter()
                            .map(|m| {
                                let v: Vec<f64> = trials
                                    .iter()
                                    .filter_map(|t| m.1(t))
                                    .filter(|v| v.is_finite())
                                    .collect();
                                mean_std(&v)
                            })
                            .collect();
                        points.push(Point {
                            aspect_ratio: ar,
                            asymmetry: eps,
                            speed_cm_s: speed,
                            controller: c.clone(),
                            trials: trials.len(),
                            values,
                        });
                    }
                }
            }
        }
        Some(Self {
            aspect_ratios,
            asymmetries,
            speeds_cm_s,
            controllers,
            points,
        })
    }

    fn point(&self, ar: f64, eps: f64, speed: f64, c: &str) -> Option<&Point> {
        self.points.iter().find(|p| {
            p.aspect_ratio == ar && p.asymmetry == eps && p.speed_cm_s == speed && p.controller == c
        })
    }

    fn mean(&self, ar: f64, eps: f64, speed: f64, c: &str, m: usize) -> Option<f64> {
        self.point(ar, eps, speed, c)
            .and_then(|p| p.values[m])
            .map(|v| v.0)
    }

    /// programme.csv: a row per point, each metric's mean and deviation.
    pub(super) fn csv(&self) -> String {
        let mut out = String::from("aspect_ratio,asymmetry,flow_speed_cm_s,controller,trials");
        for m in &METRICS {
            let _ = write!(out, ",{0}_mean,{0}_std", m.0);
        }
        out.push('\n');
        for p in &self.points {
            let _ = write!(
                out,
                "{},{},{},{},{}",
                p.aspect_ratio,
                p.asymmetry,
                p.speed_cm_s,
                csv_field(&p.controller),
                p.trials
            );
            for v in &p.values {
                match v {
                    Some((mean, std)) => {
                        let _ = write!(out, ",{mean:.6e},{std:.6e}");
                    }
                    None => out.push_str(",,"),
                }
            }
            out.push('\n');
        }
        out
    }

    /// The tables per speed and the pitch torque's ordering across the fins.
    pub(super) fn markdown(&self) -> String {
        let mut s = String::from("\n## The Strouhal programme over (AR, eps)\n\n");
        let _ = writeln!(
            s,
            "St = f A_tail / U from the tail; St_wake = f_wake A_wake / U from the wake's DMD \
             frequency and width; the efficient band is {}-{}. Means over the completed \
             trials (n); pitch torque on the mast about `y`, torsion head clamp to tail.",
            EFFICIENT_STROUHAL_BAND[0], EFFICIENT_STROUHAL_BAND[1]
        );
        let cell = |p: &Point, name: &str, digits: usize| {
            p.values[metric(name)].map_or("–".to_owned(), |(m, _)| format!("{m:.digits$}"))
        };
        let sci = |p: &Point, name: &str| {
            p.values[metric(name)].map_or("–".to_owned(), |(m, _)| format!("{m:.3e}"))
        };
        for &speed in &self.speeds_cm_s {
            for c in &self.controllers {
                let _ = writeln!(s, "\n### {speed} cm/s, {c}\n");
                let _ = writeln!(
                    s,
                    "| AR | eps | n | St | St_wake | thrust [N] | pitch torque [N m] | pitch \
                     amplitude [N m] | torsion [rad] | torsion amplitude [rad] | RMSE [rad] | \
                     wake DMD at f, 2f, 3f [1/s] |"
                );
                let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
                for p in self
                    .points
                    .iter()
                    .filter(|p| p.speed_cm_s == speed && &p.controller == c)
                {
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                        p.aspect_ratio,
                        p.asymmetry,
                        p.trials,
                        cell(p, "strouhal", 3),
                        cell(p, "wake_strouhal", 3),
                        sci(p, "mean_thrust_n"),
                        sci(p, "pitch_torque_mean_n_m"),
                        sci(p, "pitch_torque_amplitude_n_m"),
                        sci(p, "torsion_mean_rad"),
                        sci(p, "torsion_amplitude_rad"),
                        cell(p, "rmse_rad", 4),
                        [
                            "wake_amplitude_f1_1_s",
                            "wake_amplitude_f2_1_s",
                            "wake_amplitude_f3_1_s"
                        ]
                        .map(|k| sci(p, k))
                        .join(" / "),
                    );
                }
                s.push_str(&self.ordering(speed, c));
            }
        }
        s
    }

    /// At each aspect ratio, the fins ordered by |eps| and their mean pitch torques, and
    /// whether its magnitude grows with the asymmetry.
    fn ordering(&self, speed: f64, c: &str) -> String {
        let mut s = String::from(
            "\nPitch torque from homocercal to the most asymmetric fin (cf. the paper's Fig. 1c):\n",
        );
        let pitch = metric("pitch_torque_mean_n_m");
        let mut eps = self.asymmetries.clone();
        eps.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
        for &ar in &self.aspect_ratios {
            let torques: Vec<(f64, f64)> = eps
                .iter()
                .filter_map(|&e| self.mean(ar, e, speed, c, pitch).map(|t| (e, t)))
                .collect();
            if torques.len() < 2 {
                continue;
            }
            let listed: Vec<String> = torques
                .iter()
                .map(|(e, t)| format!("eps {e}: {t:+.3e} N m"))
                .collect();
            let growing = torques.windows(2).all(|w| w[1].1.abs() >= w[0].1.abs());
            let _ = writeln!(
                s,
                "- AR {ar}: {}; |pitch torque| {} with |eps|",
                listed.join(", "),
                if growing {
                    "grows"
                } else {
                    "does not grow monotonically"
                }
            );
        }
        s
    }

    /// The maps: St with its efficient band, and the mean pitch torque, per speed and
    /// controller (a map with no value is not drawn).
    pub(super) fn figures(&self, out: &Path) -> Result<Vec<PathBuf>, String> {
        let mut written = Vec::new();
        for &speed in &self.speeds_cm_s {
            for c in &self.controllers {
                for (name, label, band, stem) in [
                    (
                        "strouhal",
                        "St",
                        Some(EFFICIENT_STROUHAL_BAND),
                        "programme_st",
                    ),
                    (
                        "pitch_torque_mean_n_m",
                        "mean pitch torque [N m]",
                        None,
                        "programme_pitch_torque",
                    ),
                ] {
                    let m = metric(name);
                    let values: Vec<Vec<Option<f64>>> = self
                        .asymmetries
                        .iter()
                        .map(|&e| {
                            self.aspect_ratios
                                .iter()
                                .map(|&ar| self.mean(ar, e, speed, c, m))
                                .collect()
                        })
                        .collect();
                    if values.iter().flatten().all(Option::is_none) {
                        continue;
                    }
                    let map = ProgrammeMap {
                        title: format!("{label} at {speed} cm/s, {c}"),
                        metric: label.to_owned(),
                        aspect_ratios: self.aspect_ratios.clone(),
                        asymmetries: self.asymmetries.clone(),
                        values,
                        band,
                    };
                    let file = format!("{stem}_{}_{}", slug(&format!("{speed}")), slug(c));
                    match programme_map_figure(&map, &out.join("figures").join(file)) {
                        Ok(paths) => written.extend(paths),
                        Err(FigureError::Input { .. }) => {}
                        Err(e) => return Err(e.to_string()),
                    }
                }
            }
        }
        Ok(written)
    }
}
