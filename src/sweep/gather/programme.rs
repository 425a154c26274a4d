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
//! AR and eps are the axis values as written, from two axes (a grid) or one zipped pair (a
//! list of fins): a preset of the family has exactly the aspect ratio and asymmetry it names
//! (`sim::fin_planform`, tested there).

use super::{Gathered, UnitResults, csv_field, mean_std, slug};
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

/// Unit `u`'s value of `key`, a number, from the axis whose keys include it (zipped keys and
/// their values are joined by ` + `); None where no axis has it or it is not a number.
fn value_of(g: &Gathered, u: &UnitResults, key: &str) -> Option<f64> {
    g.axes.iter().enumerate().find_map(|(a, (keys, _))| {
        let k = keys.split(" + ").position(|k| k == key)?;
        u.values.get(a)?.split(" + ").nth(k)?.trim().parse().ok()
    })
}

/// `v` appended unless `list` holds it.
fn push_new(list: &mut Vec<f64>, v: f64) {
    if !list.contains(&v) {
        list.push(v);
    }
}

impl Programme {
    /// The programme of a sweep over both fin keys, as two axes (a grid) or zipped into one
    /// (a list of fins); None for any other sweep or before any unit has finished. The
    /// values keep the order the units first give them (the axes' order).
    pub(super) fn of(g: &Gathered) -> Option<Self> {
        let fins: Vec<(f64, f64)> = g
            .units
            .iter()
            .map(|u| {
                Some((
                    value_of(g, u, ASPECT_RATIO_KEY)?,
                    value_of(g, u, ASYMMETRY_KEY)?,
                ))
            })
            .collect::<Option<_>>()?;
        if fins.is_empty() {
            return None;
        }
        let (mut aspect_ratios, mut asymmetries) = (Vec::new(), Vec::new());
        for &(ar, eps) in &fins {
            push_new(&mut aspect_ratios, ar);
            push_new(&mut asymmetries, eps);
        }
        let controllers = g.controllers();
        let mut speeds_cm_s: Vec<f64> = Vec::new();
        for t in g.units.iter().flat_map(|u| &u.trials) {
            if !speeds_cm_s.contains(&t.spec.flow_speed_cm_s) {
                speeds_cm_s.push(t.spec.flow_speed_cm_s);
            }
        }
        speeds_cm_s.sort_by(f64::total_cmp);
        let mut points = Vec::new();
        for &ar in &aspect_ratios {
            for &eps in &asymmetries {
                let units: Vec<_> = g
                    .units
                    .iter()
                    .zip(&fins)
                    .filter(|(_, f)| **f == (ar, eps))
                    .map(|(u, _)| u)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::TrialSpec;
    use crate::sweep::gather::UnitResults;

    /// A completed trial at `speed` with St `st` and mean pitch torque `pitch`.
    fn trial(index: usize, speed: f64, st: f64, pitch: f64) -> TrialResult {
        let mut t = TrialResult::from_outcome(
            TrialSpec {
                index,
                condition: 0,
                flow_speed_cm_s: speed,
                controller: 0,
                controller_name: "PID-LRLES".into(),
                repetition: index,
                start_phase_s: 0.0,
                sensor_seed: 1,
                force_torque_seed: 2,
                pressure_disturbance_seed: 3,
                turbulence_seed: 4,
            },
            Err(flowtank_cosim::TrialError::Setup("a test trial".into())),
            &crate::campaign::TrialAnalysis {
                window_s: [0.0, 1.0],
                reference_frequency_hz: 1.0 / 30.0,
                flapping_frequency_hz: 1.2,
            },
        );
        t.status = "completed";
        t.swim.strouhal = Some(st);
        t.swim.pitch_torque_mean_n_m = Some(pitch);
        t
    }

    fn unit(index: usize, values: &[&str], trials: Vec<TrialResult>) -> UnitResults {
        UnitResults {
            index,
            values: values.iter().map(|v| (*v).to_owned()).collect(),
            csv_header: String::new(),
            csv_rows: Vec::new(),
            trials,
        }
    }

    fn gathered(axes: Vec<(&str, Vec<&str>)>, units: Vec<UnitResults>) -> Gathered {
        Gathered {
            scenario_name: "p".into(),
            axes: axes
                .into_iter()
                .map(|(k, v)| (k.to_owned(), v.into_iter().map(str::to_owned).collect()))
                .collect(),
            units,
            absent: Vec::new(),
            figures: false,
        }
    }

    #[test]
    fn a_grid_of_fins_averages_each_points_trials_and_orders_the_pitch_torque_by_asymmetry() {
        let g = gathered(
            vec![
                (ASPECT_RATIO_KEY, vec!["2.0", "4.0"]),
                (ASYMMETRY_KEY, vec!["0.0", "-0.5"]),
            ],
            vec![
                unit(
                    0,
                    &["2.0", "0.0"],
                    vec![trial(0, 32.6, 0.3, -0.1), trial(1, 32.6, 0.5, -0.3)],
                ),
                unit(1, &["2.0", "-0.5"], vec![trial(0, 32.6, 0.2, -0.4)]),
                unit(2, &["4.0", "0.0"], vec![trial(0, 32.6, 0.25, -0.2)]),
                unit(3, &["4.0", "-0.5"], vec![trial(0, 32.6, 0.35, -0.1)]),
            ],
        );
        let p = Programme::of(&g).unwrap();
        assert_eq!(
            (p.aspect_ratios.clone(), p.asymmetries.clone()),
            (vec![2.0, 4.0], vec![0.0, -0.5])
        );
        let st = metric("strouhal");
        // the mean and the sample deviation of the point's two trials
        let v = p.point(2.0, 0.0, 32.6, "PID-LRLES").unwrap().values[st].unwrap();
        assert!(
            (v.0 - 0.4).abs() < 1e-15 && (v.1 - 0.02f64.sqrt()).abs() < 1e-15,
            "{v:?}"
        );
        let csv = p.csv();
        assert_eq!(csv.lines().count(), 5, "{csv}");
        assert!(
            csv.lines()
                .nth(1)
                .unwrap()
                .starts_with("2,0,32.6,PID-LRLES,2,4.000000e-1,")
        );
        let md = p.markdown();
        assert!(md.contains("- AR 2: eps 0: -2.000e-1 N m, eps -0.5: -4.000e-1 N m; |pitch torque| grows with |eps|"), "{md}");
        assert!(md.contains("- AR 4: eps 0: -2.000e-1 N m, eps -0.5: -1.000e-1 N m; |pitch torque| does not grow"), "{md}");
    }

    #[test]
    fn a_zipped_list_of_fins_is_a_programme_with_the_grids_other_cells_empty() {
        let zipped = "body.fin_planform.aspect_ratio + body.fin_planform.asymmetry";
        let g = gathered(
            vec![(zipped, vec!["2.0 + 0.0", "4.0 + -0.5"])],
            vec![
                unit(0, &["2.0 + 0.0"], vec![trial(0, 22.7, 0.3, -0.1)]),
                unit(1, &["4.0 + -0.5"], vec![trial(0, 22.7, 0.4, -0.2)]),
            ],
        );
        let p = Programme::of(&g).unwrap();
        assert_eq!(p.points.len(), 2);
        assert!(p.point(2.0, -0.5, 22.7, "PID-LRLES").is_none());
        assert_eq!(
            p.mean(4.0, -0.5, 22.7, "PID-LRLES", metric("strouhal")),
            Some(0.4)
        );
        // a sweep without the fin keys is not a programme
        let other = gathered(
            vec![("reference.amplitude_rad", vec!["0.1"])],
            vec![unit(0, &["0.1"], vec![trial(0, 0.0, 0.3, 0.0)])],
        );
        assert!(Programme::of(&other).is_none());
    }
}
