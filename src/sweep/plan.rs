//! The plan of a sweep: its axes checked value by value, one unit per point, each unit's
//! scenario resolved and hashed, and the estimated cost; written as `plan.json` beside the
//! scenario as written (`scenario.toml`), from which every unit's text is rebuilt.
//!
//! The manifest stays small: per unit its axis indices, its trial count, its estimated
//! seconds and the SHA-256 of its resolved scenario text and flowtank's version, never the
//! text itself. The hash is what recognises a unit's result wherever and whenever it ran.

use super::axes::Axes;
use super::resolve::{axis_error, resolved_table, sweep_error, unit_text};
use crate::scenario::{LoadedScenario, Scenario, ScenarioError};
use flowtank_fsi::lbm::BackendChoice;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The manifest's format.
pub const PLAN_FORMAT: u32 = 1;

/// Realtime factor of one reduced-order trial on one core (`flowtank bench trial`: 20.9 on
/// this project's 2-core development machine, 2026-12-24): the estimate's basis.
pub const ROM_REALTIME_FACTOR: f64 = 20.9;

/// Cell updates per second of the coupled lattice trial on the CPU path
/// (`flowtank bench fsi --backend cpu`: 120-158 coupled MLUPS on 2 threads there, 2026-12-24).
pub const LATTICE_CELL_UPDATES_PER_S: f64 = 1.2e8;

/// Cell updates per second of the fish's coupled trial in the 3D tank on the CPU path
/// (`flowtank bench fsi3d`: 32-34 coupled MLUPS on 2 threads there, 2026-12-25).
pub const LATTICE_CELL_UPDATES_PER_S_3D: f64 = 3.3e7;

/// Whether a unit runs the fish in the 3D tank (`flow.lbm.depth_m` without an obstacle).
fn fish_3d(s: &Scenario) -> bool {
    s.flow.model == crate::scenario::FlowModelKind::Lbm
        && s.flow.lbm.depth_m.is_some()
        && s.flow.lbm.obstacle.is_none()
}

/// One axis in the manifest: its keys and their values (as JSON) at each index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanAxis {
    pub keys: Vec<String>,
    pub values: Vec<Vec<serde_json::Value>>,
}

/// One unit: a point of the grid, run as a scenario of its own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanUnit {
    pub index: usize,
    /// The index into each axis.
    pub point: Vec<usize>,
    /// SHA-256 (hex) of flowtank's version and the unit's resolved scenario text.
    pub hash: String,
    pub trials: usize,
    pub estimated_s: f64,
}

/// The manifest (`plan.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub format: u32,
    pub flowtank_version: String,
    pub scenario_name: String,
    /// SHA-256 (hex) of the scenario as written.
    pub scenario_sha256: String,
    pub axes: Vec<PlanAxis>,
    pub units: Vec<PlanUnit>,
    pub trials: usize,
    pub estimated_total_s: f64,
    /// How the estimate was made.
    pub estimate_basis: String,
    /// The lattice's steps per simulated second of the first unit (a lattice sweep only).
    pub lattice_steps_per_s: Option<f64>,
}

/// SHA-256 of `bytes` as lower-case hex.
#[must_use]
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// The hash of a unit's resolved scenario text under this flowtank.
#[must_use]
pub fn unit_hash(text: &str) -> String {
    sha256_hex(format!("flowtank {}\n{text}", env!("CARGO_PKG_VERSION")).as_bytes())
}

/// A resolved unit: its text and what it parses to.
pub struct ResolvedUnit {
    pub text: String,
    pub scenario: Scenario,
}

/// Resolves point `p` of `axes` over `base` (the base scenario's table).
///
/// # Errors
/// A [`ScenarioError`] at `[sweep]` entry `blame` (or, without one, the first key the point
/// sets) when the point cannot be set or its scenario does not parse.
pub fn resolve_point(
    loaded: &LoadedScenario,
    base: &toml::Table,
    axes: &Axes,
    p: usize,
    blame: Option<&str>,
) -> Result<ResolvedUnit, ScenarioError> {
    let assignments = axes.assignments(p);
    let at = |key: &str, message: String| {
        let key = blame.unwrap_or(key);
        sweep_error(loaded, key, entry_offset(loaded, key), message)
    };
    let table = resolved_table(base, &assignments).map_err(|(key, m)| at(&key, m))?;
    let text = unit_text(&table).map_err(|m| sweep_error(loaded, "sweep", 0, m))?;
    let scenario = toml::from_str::<Scenario>(&text).map_err(|e| {
        // the unit's own text is not the user's: name the entries this point sets
        let first = assignments.first().map_or("sweep", |(k, _)| k.as_str());
        at(
            first,
            format!(
                "the scenario with {} does not parse: {}",
                describe(&assignments),
                e.message().trim()
            ),
        )
    })?;
    Ok(ResolvedUnit { text, scenario })
}

/// `key = value, ...` of a point, for messages.
fn describe(assignments: &[(String, toml::Value)]) -> String {
    assignments
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Byte offset of entry `key` of `[sweep]` in the text (0 where not found).
fn entry_offset(loaded: &LoadedScenario, key: &str) -> usize {
    let Ok(root) = toml::de::DeTable::parse(&loaded.text) else {
        return 0;
    };
    let Some(sweep) = root.get_ref().get("sweep") else {
        return 0;
    };
    match sweep.get_ref() {
        toml::de::DeValue::Table(t) => t
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == key)
            .map_or(sweep.span().start, |(k, _)| k.span().start),
        _ => sweep.span().start,
    }
}

/// The trials of a scenario's campaign (controllers x speeds x repetitions).
fn trial_count(s: &Scenario) -> usize {
    s.controllers
        .len()
        .max(1)
        .saturating_mul(s.flow.speeds_cm_s.len())
        .saturating_mul(s.protocol.trials_per_condition)
}

/// Seconds one trial of `s` is simulated at the most.
fn simulated_s(s: &Scenario) -> f64 {
    s.protocol.warmup.max_s + s.protocol.closed_loop_s
}

/// The lattice's cells of `s` (its tank's section at `cells_across`).
fn lattice_cells(s: &Scenario) -> f64 {
    let lbm = &s.flow.lbm;
    let plane =
        (lbm.length_m * lbm.cells_across as f64 / lbm.width_m).round() * lbm.cells_across as f64;
    match lbm.depth_m {
        Some(depth) => plane * (depth * lbm.cells_across as f64 / lbm.width_m).round(),
        None => plane,
    }
}

/// Lattice steps per simulated second of the fish in the 3D tank: the lattice's step from
/// its Mach scaling (`u_lattice = U dt / dx` at `velocity_scale_m_s`), rounded down to a whole
/// number of steps per body step as the coupling sub-cycles.
fn lattice_steps_per_s_3d(s: &Scenario) -> f64 {
    let lbm = &s.flow.lbm;
    let dx = lbm.width_m / lbm.cells_across as f64;
    let dt = lbm.lattice_velocity * dx / lbm.velocity_scale_m_s;
    let body_dt = s.body.time_step_s;
    (body_dt / dt).ceil().max(1.0) / body_dt
}

impl Plan {
    /// Plans the sweep of `loaded`: checks every axis value (each with the other axes at
    /// their first value, through the same checks as `flowtank run`), then resolves and hashes
    /// every point.
    ///
    /// # Errors
    /// A [`ScenarioError`] naming the `[sweep]` entry (with its line and column) and the value
    /// that is refused, or the scenario's own error; a scenario without `[sweep]`.
    pub fn new(loaded: &LoadedScenario) -> Result<Self, ScenarioError> {
        let axes = Axes::from_text(&loaded.text).map_err(|e| axis_error(loaded, e))?;
        if axes.is_empty() {
            return Err(loaded.error_at(
                "sweep",
                "the scenario has no [sweep] axes (`flowtank run` runs a single scenario)",
            ));
        }
        let base: toml::Table = toml::from_str(&loaded.text).map_err(|e| ScenarioError {
            origin: loaded.origin.clone(),
            key: None,
            line: 0,
            column: 0,
            message: e.message().trim().to_owned(),
        })?;
        // every value of every axis through the run's checks, the others at their first
        let mut lattice_steps_per_s = None;
        for (a, axis) in axes.axes.iter().enumerate() {
            for v in 0..axis.values.len() {
                let mut point = 0;
                for (b, other) in axes.axes.iter().enumerate() {
                    point = point * other.values.len() + if a == b { v } else { 0 };
                }
                let unit = resolve_point(loaded, &base, &axes, point, Some(&axis.keys[0]))?;
                let assignments = axes.assignments(point);
                let unit_loaded = LoadedScenario {
                    origin: format!("{} (sweep point {point})", loaded.origin),
                    text: unit.text,
                    scenario: unit.scenario,
                };
                let checked = unit_loaded.check(Some(BackendChoice::Cpu)).map_err(|e| {
                    let key = &axis.keys[0];
                    sweep_error(
                        loaded,
                        key,
                        entry_offset(loaded, key),
                        format!(
                            "with {}: {}{}",
                            describe(&assignments[..]),
                            e.key.map(|k| format!("`{k}`: ")).unwrap_or_default(),
                            e.message
                        ),
                    )
                })?;
                if lattice_steps_per_s.is_none() && checked.is_fish_3d() {
                    lattice_steps_per_s = Some(lattice_steps_per_s_3d(checked.scenario()));
                }
                if lattice_steps_per_s.is_none()
                    && checked.lattice.is_some()
                    && let Some(speed) = checked.scenario().flow.speeds_cm_s.first()
                    && let Ok(tank) = checked.tank(crate::scenario::speed_m_s(*speed))
                {
                    lattice_steps_per_s = Some(1.0 / tank.units().dt_s);
                }
            }
        }
        let count = axes.point_count().unwrap_or(0);
        let mut units = Vec::with_capacity(count);
        for p in 0..count {
            let unit = resolve_point(loaded, &base, &axes, p, None)?;
            let trials = trial_count(&unit.scenario);
            let seconds = simulated_s(&unit.scenario) * trials as f64;
            let estimated_s = match lattice_steps_per_s {
                Some(_) if fish_3d(&unit.scenario) => {
                    seconds * lattice_steps_per_s_3d(&unit.scenario) * lattice_cells(&unit.scenario)
                        / LATTICE_CELL_UPDATES_PER_S_3D
                }
                Some(rate) if unit.scenario.flow.model == crate::scenario::FlowModelKind::Lbm => {
                    seconds * rate * lattice_cells(&unit.scenario) / LATTICE_CELL_UPDATES_PER_S
                }
                _ => seconds / ROM_REALTIME_FACTOR,
            };
            units.push(PlanUnit {
                index: p,
                point: axes.indices(p),
                hash: unit_hash(&unit.text),
                trials,
                estimated_s,
            });
        }
        let plan_axes = axes
            .axes
            .iter()
            .map(|a| PlanAxis {
                keys: a.keys.clone(),
                values: a
                    .values
                    .iter()
                    .map(|vals| {
                        vals.iter()
                            .map(|v| serde_json::to_value(v).unwrap_or(serde_json::Value::Null))
                            .collect()
                    })
                    .collect(),
            })
            .collect();
        Ok(Self {
            format: PLAN_FORMAT,
            flowtank_version: env!("CARGO_PKG_VERSION").to_owned(),
            scenario_name: loaded
                .scenario
                .name
                .clone()
                .unwrap_or_else(|| "scenario".into()),
            scenario_sha256: sha256_hex(loaded.text.as_bytes()),
            axes: plan_axes,
            trials: units.iter().map(|u| u.trials).sum(),
            estimated_total_s: units.iter().map(|u| u.estimated_s).sum(),
            estimate_basis: match lattice_steps_per_s {
                Some(_) if fish_3d(&loaded.scenario) => format!(
                    "3D lattice trials at {:.0} M cell updates/s (the CPU path's coupled rate \
                     on a 2-core machine, `flowtank bench fsi3d`)",
                    LATTICE_CELL_UPDATES_PER_S_3D / 1e6
                ),
                Some(_) => format!(
                    "lattice trials at {:.0} M cell updates/s (the CPU path's coupled rate on a \
                     2-core machine, `flowtank bench fsi`); a GPU is faster",
                    LATTICE_CELL_UPDATES_PER_S / 1e6
                ),
                None => format!(
                    "reduced-order trials at realtime factor {ROM_REALTIME_FACTOR} per core \
                     (`flowtank bench trial`)"
                ),
            },
            lattice_steps_per_s,
            units,
        })
    }
}
