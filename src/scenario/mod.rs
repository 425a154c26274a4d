//! Scenario files (TOML): what a researcher writes to describe an experiment.
//!
//! Units at this edge follow the paper where they differ from SI (the flow speeds, in cm/s,
//! converted by [`plant::speed_m_s`]). Unknown keys are errors, and every error names the key
//! with its line and column.
//!
//! The stages: [`LoadedScenario`] (the file parsed, its text kept for error locations) ->
//! [`LoadedScenario::check`] -> [`CheckedScenario`] (every check passed, the controllers
//! resolved, the lattice's backend chosen; it hands out the blocks' parameters), which the
//! campaign (`crate::campaign`) or the channel study assembles and runs.

pub mod checked;
pub mod controller;
pub mod disk;
pub mod locate;
pub mod plant;
pub mod protocol;
pub mod tank3d;

use serde::Deserialize;
use std::path::Path;

pub use checked::{CheckedScenario, LatticeBackend, MAX_TRIALS, Study};
pub use controller::{ControlSpec, ControllerSpec, ReferenceSpec, ResolvedController, RhythmSpec};
pub use plant::{FlowModelKind, FlowSpec, SensorSpec, speed_m_s};
pub use protocol::{OutputSpec, ProtocolSpec, SeedSpec, TrialOrder};

use flowtank_sim::fish::FishBodyParams;
use flowtank_sim::pneumatics::PneumaticParams;
use flowtank_sim::rigid::RigidMountParams;

/// A scenario error: where, which key, what is wrong.
///
/// Printed `origin:line:column: `key`: message`; without a place in the file (line 0: a key
/// that is not written at all, nor is any table above it) `origin: `key`: message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}{message}", place(origin, *line, *column), key.as_ref().map(|k| format!("`{k}`: ")).unwrap_or_default())]
pub struct ScenarioError {
    /// File name (or "<embedded>").
    pub origin: String,
    /// Key path, when known.
    pub key: Option<String>,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

fn place(origin: &str, line: usize, column: usize) -> String {
    if line == 0 {
        format!("{origin}: ")
    } else {
        format!("{origin}:{line}:{column}: ")
    }
}

/// A scenario file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name shown in reports.
    #[serde(default)]
    pub name: Option<String>,
    /// Free text (kept for the report of later issues' runs).
    #[serde(default)]
    #[allow(dead_code)]
    pub description: Option<String>,
    /// Envelope reference q*(t) (eq. 1).
    #[serde(default)]
    pub reference: ReferenceSpec,
    /// Valve rhythm.
    #[serde(default)]
    pub rhythm: RhythmSpec,
    /// Control loop: rate, derivative filter, command limits.
    #[serde(default)]
    pub control: ControlSpec,
    /// Controllers under test.
    #[serde(default)]
    pub controllers: Vec<ControllerSpec>,
    /// The fish body (Cosserat rod sections, materials, damping, time step).
    #[serde(default)]
    pub body: FishBodyParams,
    /// Regulator, supply tank, valves, chambers, pressure-to-moment map.
    #[serde(default)]
    pub pneumatics: PneumaticParams,
    /// Bend and force/torque sensors.
    #[serde(default)]
    pub sensor: SensorSpec,
    /// Head cuff, mast attachment, optional carriage.
    #[serde(default)]
    pub rigid: RigidMountParams,
    /// Flow model and the campaign's flow speeds.
    #[serde(default)]
    pub flow: FlowSpec,
    /// Warm-up, closed loop, repetitions, RMSE window.
    #[serde(default)]
    pub protocol: ProtocolSpec,
    /// Seeds.
    #[serde(default)]
    pub seeds: SeedSpec,
    /// What to write.
    #[serde(default)]
    pub outputs: OutputSpec,
    /// The axes of a sweep (`flowtank sweep plan`; `crate::sweep::axes` reads them with their
    /// places in the text).
    #[serde(default)]
    pub sweep: Option<toml::Table>,
}

/// The paper's campaign (`scenarios/paper-flow-sweep.toml`), embedded so that `flowtank run`
/// works with no file at hand.
pub const PAPER_CAMPAIGN: &str = include_str!("../../scenarios/paper-flow-sweep.toml");

/// A parsed scenario with its text, so later errors can point into it.
#[derive(Debug, Clone)]
pub struct LoadedScenario {
    pub origin: String,
    pub text: String,
    pub scenario: Scenario,
}

impl LoadedScenario {
    /// Reads and parses a scenario file.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            origin: origin.clone(),
            key: None,
            line: 0,
            column: 0,
            message: format!("cannot read the scenario file: {e}"),
        })?;
        Self::from_text(origin, text)
    }

    /// The embedded paper campaign ([`PAPER_CAMPAIGN`]).
    ///
    /// # Errors
    /// None in practice (the file is tested); a parse error if it were broken.
    pub fn paper_campaign() -> Result<Self, ScenarioError> {
        Self::from_text(
            "<embedded paper-flow-sweep.toml>".into(),
            PAPER_CAMPAIGN.into(),
        )
    }

    /// Parses scenario text.
    pub fn from_text(origin: String, text: String) -> Result<Self, ScenarioError> {
        match toml::from_str::<Scenario>(&text) {
            Ok(scenario) => Ok(Self {
                origin,
                text,
                scenario,
            }),
            Err(e) => {
                let (line, column) = e
                    .span()
                    .map_or((0, 0), |s| locate::line_column(&text, s.start));
                Err(ScenarioError {
                    origin,
                    key: None,
                    line,
                    column,
                    message: e.message().trim().to_owned(),
                })
            }
        }
    }

    /// An error about `key` (a path such as `controllers[0].learning.pade_order`), located
    /// at the key, or, where it is not written, at the nearest table above it that is.
    /// The message of a key that is not written says so.
    pub fn error_at(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        let (line, column) = locate::span_of(&self.text, key)
            .map_or((0, 0), |s| locate::line_column(&self.text, s.start));
        ScenarioError {
            origin: self.origin.clone(),
            key: Some(key.to_owned()),
            line,
            column,
            message: message.into(),
        }
    }

    /// The number of values of the array at dotted `key` as written (None where the key is
    /// absent or not an array): a fixed-size field silently drops extra values.
    #[must_use]
    pub fn array_len(&self, key: &str) -> Option<usize> {
        let table: toml::Table = toml::from_str(&self.text).ok()?;
        let mut value: Option<&toml::Value> = None;
        for (k, part) in key.split('.').enumerate() {
            value = if k == 0 {
                table.get(part)
            } else {
                value?.get(part)
            };
        }
        value?.as_array().map(Vec::len)
    }

    /// Builds every controller of the scenario, or the first error with its key and place.
    pub fn resolve_controllers(&self) -> Result<Vec<ResolvedController>, ScenarioError> {
        controller::resolve_all(self)
    }
}
