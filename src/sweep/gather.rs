//! The units' results merged into one report: `trials.csv` (every unit's rows, after the unit
//! and its axis values), `summary.json` (per unit and per axis), `report.md` (a table per axis
//! and one over the first two) and figures (`figures/`): RMSE over each axis, and over the
//! first axis with a line per value of the second; for a sweep over the caudal fin's
//! aspect ratio and asymmetry, the Strouhal programme's table, maps and orderings
//! ([`programme`]).
//!
//! Everything comes from the units' own outputs (their trials.csv and journals), in unit
//! order, and nothing from where or when they ran (no host, no wall time): the same plan
//! gathers to the same bytes whether its units ran here or on a cluster.

mod programme;

use super::units::{SweepDir, UnitState};
use crate::campaign::TrialResult;
use crate::campaign::journal::Journal;
use crate::report::{AxisMetric, AxisPoint, sweep_axis_figure};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A finished unit's results.
struct UnitResults {
    index: usize,
    /// The unit's value on each axis, as written (TOML).
    values: Vec<String>,
    csv_header: String,
    csv_rows: Vec<String>,
    trials: Vec<TrialResult>,
}

/// The merged sweep.
pub struct Gathered {
    scenario_name: String,
    /// Each axis's keys (joined by ` + `) and its values as written.
    axes: Vec<(String, Vec<String>)>,
    units: Vec<UnitResults>,
    /// Units not finished (missing or failed) when gathered.
    absent: Vec<usize>,
    figures: bool,
}

/// The metrics tabulated over the axes: (name in summary.json, label with unit, value).
type Metric = (&'static str, &'static str, fn(&TrialResult) -> Option<f64>);

const METRICS: [Metric; 3] = [
    ("rmse_rad", "RMSE [rad]", |t| t.rmse_rad),
    ("strouhal", "St", |t| t.swim.strouhal),
    ("mean_thrust_n", "mean thrust [N]", |t| t.swim.mean_thrust_n),
];

/// A TOML value as written in a table cell.
fn written(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A file-name part of axis keys.
fn slug(keys: &str) -> String {
    keys.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// `text` as one CSV field.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

/// Mean and sample standard deviation (0 for one value), summed in order.
fn mean_std(values: &[f64]) -> Option<(f64, f64)> {
    if values.is_empty() {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = if values.len() > 1 {
        values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    Some((mean, var.sqrt()))
}

#[derive(Serialize)]
struct Cell {
    controller: String,
    trials: usize,
    mean: f64,
    std: f64,
}

impl Gathered {
    /// Reads every finished unit of `dir`.
    ///
    /// # Errors
    /// A message naming the units that are not finished (unless `partial`), or a unit whose
    /// outputs cannot be read.
    pub fn read(dir: &SweepDir, partial: bool) -> Result<Self, String> {
        let plan = &dir.plan;
        let mut units = Vec::new();
        let mut absent = Vec::new();
        for unit in &plan.units {
            let UnitState::Finished(_) = dir.state(unit.index) else {
                absent.push(unit.index);
                continue;
            };
            let folder = dir.unit_dir(unit.index);
            let csv = std::fs::read_to_string(folder.join("trials.csv"))
                .map_err(|e| format!("cannot read {}: {e}", folder.join("trials.csv").display()))?;
            let mut lines = csv.lines();
            let csv_header = lines.next().unwrap_or_default().to_owned();
            let trials = Journal::in_folder(&folder)
                .results()
                .map_err(|e| format!("unit {}: {e}", unit.index))?;
            let values = unit
                .point
                .iter()
                .zip(&plan.axes)
                .map(|(&i, axis)| {
                    axis.values
                        .get(i)
                        .map(|vals| vals.iter().map(written).collect::<Vec<_>>().join(" + "))
                        .unwrap_or_default()
                })
                .collect();
            units.push(UnitResults {
                index: unit.index,
                values,
                csv_header,
                csv_rows: lines.map(str::to_owned).collect(),
                trials,
            });
        }
        if !absent.is_empty() && !partial {
            return Err(format!(
                "{} of {} units are not finished (`flowtank sweep status {}`); gather them \
                 when they are, or with --partial",
                absent.len(),
                plan.units.len(),
                dir.dir.display()
            ));
        }
        Ok(Self {
            scenario_name: plan.scenario_name.clone(),
            axes: plan
                .axes
                .iter()
                .map(|a| {
                    (
                        a.keys.join(" + "),
                        a.values
                            .iter()
                            .map(|vals| vals.iter().map(written).collect::<Vec<_>>().join(" + "))
                            .collect(),
                    )
                })
                .collect(),
            units,
            absent,
            figures: dir.scenario.scenario.outputs.figures,
        })
    }

    /// The controllers in the order they first appear.
    fn controllers(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for t in self.units.iter().flat_map(|u| &u.trials) {
            if !out.contains(&t.spec.controller_name) {
                out.push(t.spec.controller_name.clone());
            }
        }
        out
    }

    /// Per controller, the metric's mean and deviation over the completed trials of the units
    /// whose axis `a` has value `v` (and `b` value `w`).
    fn cells(&self, metric: &Metric, select: &dyn Fn(&UnitResults) -> bool) -> Vec<Cell> {
        self.controllers()
            .into_iter()
            .filter_map(|c| {
                let values: Vec<f64> = self
                    .units
                    .iter()
                    .filter(|u| select(u))
                    .flat_map(|u| &u.trials)
                    .filter(|t| t.spec.controller_name == c && t.status == "completed")
                    .filter_map(metric.2)
                    .filter(|v| v.is_finite())
                    .collect();
                mean_std(&values).map(|(mean, std)| Cell {
                    controller: c,
                    trials: values.len(),
                    mean,
                    std,
                })
            })
            .collect()
    }

    fn trials_csv(&self) -> String {
        let mut out = String::new();
        let header = self.units.first().map_or("", |u| u.csv_header.as_str());
        let axes: Vec<String> = self.axes.iter().map(|a| csv_field(&a.0)).collect();
        let _ = writeln!(out, "unit,{},{header}", axes.join(","));
        for u in &self.units {
            let values: Vec<String> = u.values.iter().map(|v| csv_field(v)).collect();
            for row in &u.csv_rows {
                let _ = writeln!(out, "{},{},{row}", u.index, values.join(","));
            }
        }
        out
    }

    fn summary_json(&self) -> serde_json::Value {
        let per_unit: Vec<serde_json::Value> = self
            .units
            .iter()
            .map(|u| {
                let point: BTreeMap<&str, &str> = self
                    .axes
                    .iter()
                    .zip(&u.values)
                    .map(|(a, v)| (a.0.as_str(), v.as_str()))
                    .collect();
                let metrics: BTreeMap<&str, Vec<Cell>> = METRICS
                    .iter()
                    .map(|m| (m.0, self.cells(m, &|x| x.index == u.index)))
                    .collect();
                serde_json::json!({
                    "unit": u.index,
                    "point": point,
                    "trials": u.trials.len(),
                    "failed_trials": u.trials.iter().filter(|t| t.status == "failed").count(),
                    "metrics": metrics,
                })
            })
            .collect();
        let per_axis: Vec<serde_json::Value> = self
            .axes
            .iter()
            .enumerate()
            .map(|(a, (keys, values))| {
                let rows: Vec<serde_json::Value> = values
                    .iter()
                    .map(|v| {
                        let metrics: BTreeMap<&str, Vec<Cell>> = METRICS
                            .iter()
                            .map(|m| (m.0, self.cells(m, &|u| &u.values[a] == v)))
                            .collect();
                        serde_json::json!({"value": v, "metrics": metrics})
                    })
                    .collect();
                serde_json::json!({"axis": keys, "rows": rows})
            })
            .collect();
        serde_json::json!({
            "scenario": self.scenario_name,
            "flowtank_version": env!("CARGO_PKG_VERSION"),
            "complete": self.absent.is_empty(),
            "units": self.units.len() + self.absent.len(),
            "units_gathered": self.units.len(),
            "units_absent": self.absent,
            "trials": self.units.iter().map(|u| u.trials.len()).sum::<usize>(),
            "axes": self.axes.iter().map(|(k, v)| serde_json::json!({"keys": k, "values": v})).collect::<Vec<_>>(),
            "per_unit": per_unit,
            "per_axis": per_axis,
        })
    }

    fn report_md(&self) -> String {
        let mut s = self.axes_report_md();
        if let Some(programme) = programme::Programme::of(self) {
            s.push_str(&programme.markdown());
        }
        s
    }

    fn axes_report_md(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Sweep: {}\n", self.scenario_name);
        let trials: usize = self.units.iter().map(|u| u.trials.len()).sum();
        let _ = writeln!(
            s,
            "{} units gathered of {}, {trials} trials{}.\n",
            self.units.len(),
            self.units.len() + self.absent.len(),
            if self.absent.is_empty() {
                String::new()
            } else {
                format!(" (incomplete: units {:?} not finished)", self.absent)
            }
        );
        for (keys, values) in &self.axes {
            let _ = writeln!(s, "- axis `{keys}`: {}", values.join(", "));
        }
        let fmt = |c: Option<&Cell>| {
            c.map_or("–".to_owned(), |c| {
                format!("{:.4} ± {:.4} (n = {})", c.mean, c.std, c.trials)
            })
        };
        let controllers = self.controllers();
        for (a, (keys, values)) in self.axes.iter().enumerate() {
            for m in &METRICS {
                let _ = writeln!(s, "\n## {} over `{keys}`\n", m.1);
                let _ = writeln!(s, "| {keys} | {} |", controllers.join(" | "));
                let _ = writeln!(s, "|---|{}", "---|".repeat(controllers.len()));
                for v in values {
                    let cells = self.cells(m, &|u| &u.values[a] == v);
                    let row: Vec<String> = controllers
                        .iter()
                        .map(|c| fmt(cells.iter().find(|x| &x.controller == c)))
                        .collect();
                    let _ = writeln!(s, "| {v} | {} |", row.join(" | "));
                }
            }
        }
        if self.axes.len() >= 2 {
            let ((ka, va), (kb, vb)) = (&self.axes[0], &self.axes[1]);
            for c in &controllers {
                let _ = writeln!(
                    s,
                    "\n## RMSE [rad] of {c} over `{ka}` (rows) and `{kb}` (columns)\n"
                );
                let _ = writeln!(s, "| {ka} \\ {kb} | {} |", vb.join(" | "));
                let _ = writeln!(s, "|---|{}", "---|".repeat(vb.len()));
                for x in va {
                    let row: Vec<String> = vb
                        .iter()
                        .map(|y| {
                            let cells = self
                                .cells(&METRICS[0], &|u| &u.values[0] == x && &u.values[1] == y);
                            cells
                                .iter()
                                .find(|k| &k.controller == c)
                                .map_or("–".to_owned(), |k| format!("{:.4}", k.mean))
                        })
                        .collect();
                    let _ = writeln!(s, "| {x} | {} |", row.join(" | "));
                }
            }
        }
        s
    }

    /// Controller `c`'s RMSE at each of `values` of axis `a`, over the units `also` admits.
    fn rmse_points(
        &self,
        c: &str,
        a: usize,
        values: &[String],
        also: &dyn Fn(&UnitResults) -> bool,
    ) -> Vec<AxisPoint> {
        values
            .iter()
            .enumerate()
            .filter_map(|(i, v)| {
                let cells = self.cells(&METRICS[0], &|u| &u.values[a] == v && also(u));
                cells
                    .into_iter()
                    .find(|x| x.controller == c)
                    .map(|x| AxisPoint {
                        value_index: i,
                        mean: x.mean,
                        std: x.std,
                        trials: x.trials,
                    })
            })
            .collect()
    }

    /// Draws RMSE over axis `(keys, values)` with `series` as `figures/<stem>`; nothing for
    /// an axis with no completed trial.
    fn rmse_figure(
        out: &Path,
        stem: &str,
        (keys, values): &(String, Vec<String>),
        series: Vec<(String, Vec<AxisPoint>)>,
    ) -> Result<Vec<PathBuf>, String> {
        let metric = AxisMetric {
            axis: keys.clone(),
            values: values.clone(),
            metric: METRICS[0].1.to_owned(),
            series,
        };
        match sweep_axis_figure(&metric, &out.join("figures").join(stem)) {
            Ok(paths) => Ok(paths),
            Err(crate::report::FigureError::Input { .. }) => Ok(Vec::new()),
            Err(e) => Err(e.to_string()),
        }
    }

    /// RMSE over each axis, one line per controller (`figures/rmse_over_<axis>`), and over
    /// the first axis with a line per controller and value of the second
    /// (`rmse_over_<a>_by_<b>`); the other axes pooled.
    fn figures(&self, out: &Path) -> Result<Vec<PathBuf>, String> {
        let controllers = self.controllers();
        let mut written = Vec::new();
        if let [first, (kb, vb), ..] = self.axes.as_slice() {
            let mut series = Vec::new();
            for c in &controllers {
                for w in vb {
                    let points = self.rmse_points(c, 0, &first.1, &|u| &u.values[1] == w);
                    series.push((format!("{c}, {kb} = {w}"), points));
                }
            }
            let stem = format!("rmse_over_{}_by_{}", slug(&first.0), slug(kb));
            written.extend(Self::rmse_figure(out, &stem, first, series)?);
        }
        for (a, axis) in self.axes.iter().enumerate() {
            let series = controllers
                .iter()
                .map(|c| (c.clone(), self.rmse_points(c, a, &axis.1, &|_| true)))
                .collect();
            let stem = format!("rmse_over_{}", slug(&axis.0));
            written.extend(Self::rmse_figure(out, &stem, axis, series)?);
        }
        Ok(written)
    }

    /// Writes the merged outputs into `out` and returns their paths.
    ///
    /// # Errors
    /// A message naming a file that cannot be written or a figure that cannot be drawn.
    pub fn write(&self, out: &Path) -> Result<Vec<PathBuf>, String> {
        std::fs::create_dir_all(out)
            .map_err(|e| format!("cannot create {}: {e}", out.display()))?;
        let mut written = Vec::new();
        let summary =
            serde_json::to_string_pretty(&self.summary_json()).map_err(|e| e.to_string())?;
        for (name, text) in [
            ("trials.csv", self.trials_csv()),
            ("summary.json", summary + "\n"),
            ("report.md", self.report_md()),
        ] {
            let path = out.join(name);
            super::units::write_atomically(&path, text.as_bytes())?;
            written.push(path);
        }
        if let Some(programme) = programme::Programme::of(self) {
            for (name, text) in [
                ("programme.csv", programme.csv()),
                ("programme.md", programme.markdown()),
            ] {
                let path = out.join(name);
                super::units::write_atomically(&path, text.as_bytes())?;
                written.push(path);
            }
            if self.figures {
                written.extend(programme.figures(out)?);
            }
        }
        if self.figures {
            written.extend(self.figures(out)?);
        }
        Ok(written)
    }
}
