//! The checked scenario: every check a scenario must pass before anything runs, done once, and
//! the block parameters resolved from it (what the campaign or the channel study assembles).
//!
//! [`LoadedScenario::check`] decides which study the scenario describes ([`Study`]), checks it
//! as a whole (flow speeds, protocol, recording rates, the lattice's backend) and then builds
//! every block a run would build (plant, controllers, schedule, flow model at every speed), so
//! that a setting every trial would fail on is refused up front with its key, line and column.

use flowtank_controller::block::EnvelopeController;
use flowtank_controller::build::build_tracking;
use flowtank_cosim::PlantSchedule;
use flowtank_fsi::FlowError;
use flowtank_fsi::coupling::LbmTank;
use flowtank_fsi::lbm::gpu::{AdapterSummary, select_backend};
use flowtank_fsi::lbm::{BackendChoice, ChannelFlow, LbmError, Placement};
use flowtank_fsi::rom::{ReducedOrderFlow, RomParams};
use flowtank_sim::SimError;
use flowtank_sim::plant::{FishPlant, FishPlantParams};

use super::plant::{FlowModelKind, MAX_TANK_SPEED_CM_S, speed_m_s};
use super::{LoadedScenario, ResolvedController, Scenario, ScenarioError};

/// Most trials a campaign may hold.
pub const MAX_TRIALS: usize = 100_000;
/// Longest closed-loop stage [s].
pub const MAX_CLOSED_LOOP_S: f64 = 3600.0;
/// Longest body step [s].
pub const MAX_BODY_STEP_S: f64 = 5e-3;

/// What a scenario describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Study {
    /// The paper's protocol: trials of the fish under each controller at each flow speed.
    Trials,
    /// A lattice-Boltzmann channel with a fixed obstacle and no body (`flow.model = "lbm"` with
    /// `[flow.lbm.obstacle]`): forces and snapshots per flow speed.
    Channel,
    /// The same study in the 3D tank (`flow.lbm.depth_m` set): forces, snapshot planes and
    /// whole-field snapshots per flow speed ([`super::tank3d`]).
    Channel3,
}

/// Where the lattice runs, chosen once per run.
#[derive(Debug, Clone)]
pub struct LatticeBackend {
    pub placement: Placement,
    /// The backend in words ("cpu (f32)", the GPU adapter).
    pub description: String,
    /// The GPU adapter, when the lattice runs on one.
    pub adapter: Option<AdapterSummary>,
}

/// A scenario that passed every check, with its resolved controllers and lattice backend.
#[derive(Debug, Clone)]
pub struct CheckedScenario {
    pub loaded: LoadedScenario,
    pub study: Study,
    /// The controllers of `[[controllers]]` (trials only; empty for a channel study).
    pub controllers: Vec<ResolvedController>,
    /// Where the lattice runs (`flow.model = "lbm"` only).
    pub lattice: Option<LatticeBackend>,
}

impl LoadedScenario {
    /// Checks the scenario as a whole and builds every block once, with the lattice on
    /// `backend` (`--backend`) instead of the scenario's `flow.lbm.backend`.
    ///
    /// # Errors
    /// The first setting that a run would fail on, with its key, line and column.
    pub fn check(self, backend: Option<BackendChoice>) -> Result<CheckedScenario, ScenarioError> {
        let s = &self.scenario;
        let lbm = s.flow.model == FlowModelKind::Lbm;
        let study = match (
            lbm,
            s.flow.lbm.obstacle.is_some(),
            s.flow.lbm.depth_m.is_some(),
        ) {
            (true, true, false) => Study::Channel,
            (true, true, true) => Study::Channel3,
            _ => Study::Trials,
        };
        // the fish's trials in the 3D tank: `flow.lbm.depth_m` without an obstacle
        let fish_3d = lbm && study == Study::Trials && s.flow.lbm.depth_m.is_some();
        if s.sweep.is_some() {
            return Err(self.error_at(
                "sweep",
                "a scenario with [sweep] axes is planned into units and run by `flowtank sweep \
                 plan SCENARIO --out DIR` then `flowtank sweep run DIR`",
            ));
        }
        check_name(&self)?;
        check_speeds(&self)?;
        let controllers = match study {
            Study::Trials => self.resolve_controllers()?,
            Study::Channel | Study::Channel3 => Vec::new(),
        };
        super::tank3d::check_3d_outputs(&self, study)?;
        let lattice = if study == Study::Channel3 || fish_3d {
            Some(super::tank3d::lattice_backend_3d(&self, backend)?)
        } else if lbm {
            check_lattice_size(&self, host_available_bytes())?;
            Some(lattice_backend(&self, backend)?)
        } else {
            None
        };
        let checked = CheckedScenario {
            loaded: self,
            study,
            controllers,
            lattice,
        };
        match study {
            Study::Trials => checked.check_trials()?,
            Study::Channel => checked.check_channel()?,
            Study::Channel3 => checked.check_channel3()?,
        }
        Ok(checked)
    }
}

impl CheckedScenario {
    /// The scenario as written.
    #[must_use]
    pub fn scenario(&self) -> &Scenario {
        &self.loaded.scenario
    }

    /// An error about `key`, placed in the scenario's text.
    pub fn error_at(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        self.loaded.error_at(key, message)
    }

    /// The lattice's placement (`flow.model = "lbm"`).
    #[must_use]
    pub fn placement(&self) -> Option<&Placement> {
        self.lattice.as_ref().map(|l| &l.placement)
    }

    /// The plant's parameters, its sensors' noise seeded with `bend_seed` and `ft_seed`, the
    /// regulator's disturbance with `disturbance_seed`.
    #[must_use]
    pub fn plant_params(
        &self,
        bend_seed: u64,
        ft_seed: u64,
        disturbance_seed: u64,
    ) -> FishPlantParams {
        let s = self.scenario();
        let mut body = s.body.clone();
        // The body carries the strip added mass for the ROM's implicit reactive force, or as
        // the lattice coupling's stabilisation (`flow.immersed.added_mass_stabilisation`).
        body.hydrodynamic_added_mass = match s.flow.model {
            FlowModelKind::Rom => s.flow.rom.reactive,
            FlowModelKind::Lbm => s.flow.immersed.added_mass_stabilisation,
            FlowModelKind::None => false,
        };
        if s.flow.model == FlowModelKind::Lbm {
            body.hydrodynamic_added_mass_factor = s.flow.immersed.added_mass_factor;
        }
        if self.is_fish_3d() {
            // the water the 3D tank's diffuse sheets drag along in pitch: the 4-point kernel's
            // width (fsi::coupling::tank3d)
            let lbm = &s.flow.lbm;
            body.hydrodynamic_pitch_entrainment_m = 4.0 * lbm.width_m / lbm.cells_across as f64;
        }
        body.water_density_kg_m3 = s.flow.water.density_kg_m3;
        let mut bend = s.sensor.bend;
        bend.seed = bend_seed;
        let mut ft = s.sensor.force_torque;
        ft.seed = ft_seed;
        let mut pneumatics = s.pneumatics;
        pneumatics.regulator.disturbance.seed = disturbance_seed;
        FishPlantParams {
            body,
            pneumatics,
            bend_sensor: bend,
            force_torque_sensor: ft,
            mount: s.rigid,
        }
    }

    /// The reduced-order flow's parameters.
    #[must_use]
    pub fn rom_params(&self) -> RomParams {
        let rom = &self.scenario().flow.rom;
        RomParams {
            // The body carries the strip added mass (see FishBodyParams::hydrodynamic_added_mass).
            added_mass_in_body: rom.reactive,
            ..rom.clone()
        }
    }

    /// The fish tank at `flow_speed_m_s` (`flow.model = "lbm"` without an obstacle).
    ///
    /// # Errors
    /// The tank's refusal by key; no lattice backend (another flow model).
    pub fn tank(&self, flow_speed_m_s: f64) -> Result<LbmTank, FlowError> {
        let s = self.scenario();
        let placement = self
            .placement()
            .ok_or_else(|| FlowError::BadBody("the lattice's backend was not chosen".into()))?;
        LbmTank::new(
            placement,
            &s.flow.lbm,
            s.flow.immersed,
            flow_speed_m_s,
            s.flow.water,
            s.body.time_step_s,
        )
    }

    /// The channel-flow study at `flow_speed_m_s` (`flow.model = "lbm"` with an obstacle).
    ///
    /// # Errors
    /// The channel's refusal, placed at its scenario key.
    pub fn channel(&self, flow_speed_m_s: f64) -> Result<ChannelFlow, ScenarioError> {
        let s = self.scenario();
        let placement = self
            .placement()
            .ok_or_else(|| self.error_at("flow.model", "the channel study needs the lattice"))?;
        ChannelFlow::on(placement, &s.flow.lbm, flow_speed_m_s, s.flow.water)
            .map_err(|e| self.error_at(&lbm_key(&e), e.to_string()))
    }

    /// The trials' checks: protocol, recording rates, and every block built once.
    fn check_trials(&self) -> Result<(), ScenarioError> {
        let s = self.scenario();
        self.check_fin_planform()?;
        self.check_3d_immersed_keys()?;
        let p = &s.protocol;
        if p.trials_per_condition == 0 {
            return Err(self.error_at("protocol.trials_per_condition", "must be at least 1"));
        }
        if !(p.closed_loop_s.is_finite()
            && p.closed_loop_s > 0.0
            && p.closed_loop_s <= MAX_CLOSED_LOOP_S)
        {
            return Err(self.error_at(
                "protocol.closed_loop_s",
                format!(
                    "{:?} s: must be in (0, {MAX_CLOSED_LOOP_S}] s (an hour of tank time; the \
                     paper's trials are 30 s)",
                    p.closed_loop_s
                ),
            ));
        }
        if let Some(n) = self.loaded.array_len("protocol.rmse_window_s")
            && n != 2
        {
            return Err(self.error_at(
                "protocol.rmse_window_s",
                format!("{n} values: the RMSE window is [start, end], two values"),
            ));
        }
        let dt = s.body.time_step_s;
        if !(dt.is_finite() && dt > 0.0 && dt <= MAX_BODY_STEP_S) {
            return Err(self.error_at(
                "body.time_step_s",
                format!(
                    "{dt} s: must be in (0, {MAX_BODY_STEP_S}] s (the rod's bending error is \
                     2.1 % of its RMS at 4 ms and grows with the step, README \"Measured \
                     figures\")"
                ),
            ));
        }
        let cmd = &s.control.command;
        let warm = p.warmup.command;
        if !(warm >= cmd.min && warm <= cmd.max) {
            return Err(self.error_at(
                "protocol.warmup.command",
                format!(
                    "{warm} lies outside the command range [{}, {}] (control.command.min, max): \
                     the open-loop warm-up would drive what the controller never can",
                    cmd.min, cmd.max
                ),
            ));
        }
        let [t1, t2] = p.rmse_window_s;
        if !(t1.is_finite() && t2.is_finite() && 0.0 <= t1 && t1 < t2 && t2 <= p.closed_loop_s) {
            return Err(self.error_at(
                "protocol.rmse_window_s",
                format!(
                    "[{t1}, {t2}] s must satisfy 0 <= t1 < t2 <= protocol.closed_loop_s = {}",
                    p.closed_loop_s
                ),
            ));
        }
        p.warmup.validate().map_err(|e| self.sim_error(e))?;
        self.check_flow_models()?;
        s.flow
            .speeds_cm_s
            .len()
            .checked_mul(p.trials_per_condition)
            .and_then(|n| n.checked_mul(self.controllers.len()))
            .filter(|&n| n <= MAX_TRIALS)
            .ok_or_else(|| {
                self.error_at(
                    "protocol.trials_per_condition",
                    format!(
                        "{} speeds x {} trials x {} controllers: a campaign may have at most \
                         {MAX_TRIALS} trials",
                        s.flow.speeds_cm_s.len(),
                        p.trials_per_condition,
                        self.controllers.len()
                    ),
                )
            })?;
        self.check_recording_rates()?;
        self.check_blocks()
    }

    /// Every speed's flow model once, so a bad flow setting stops the campaign before any
    /// trial runs.
    fn check_flow_models(&self) -> Result<(), ScenarioError> {
        let s = self.scenario();
        match s.flow.model {
            FlowModelKind::Rom => {
                ReducedOrderFlow::new(self.rom_params(), s.flow.water, 0.0, 0)
                    .map_err(|e| self.flow_error(e))?;
            }
            FlowModelKind::Lbm if self.is_fish_3d() => {
                for &v in &s.flow.speeds_cm_s {
                    self.tank3(speed_m_s(v)).map_err(|e| self.flow_error(e))?;
                }
            }
            FlowModelKind::Lbm => {
                for &v in &s.flow.speeds_cm_s {
                    self.tank(speed_m_s(v)).map_err(|e| self.flow_error(e))?;
                }
            }
            FlowModelKind::None => {}
        }
        Ok(())
    }

    fn check_recording_rates(&self) -> Result<(), ScenarioError> {
        let o = &self.scenario().outputs;
        for (key, rate) in [
            ("outputs.signal_rate_hz", o.signal_rate_hz),
            ("outputs.scene_rate_hz", o.scene_rate_hz),
        ] {
            if !(rate.is_finite() && rate > 0.0) {
                return Err(self.error_at(key, format!("{rate} Hz: a recording rate must be > 0")));
            }
        }
        // The flow-field frames of a trial whose flow model resolves the field (0: none).
        let rate = o.snapshot_rate_hz;
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(self.error_at(
                "outputs.snapshot_rate_hz",
                format!("{rate} Hz: the snapshot rate must be >= 0 (0: no snapshots)"),
            ));
        }
        Ok(())
    }

    /// The plant, each controller block and its schedule, built once.
    fn check_blocks(&self) -> Result<(), ScenarioError> {
        let plant = FishPlant::new(&self.plant_params(0, 0, 0)).map_err(|e| self.sim_error(e))?;
        for (i, c) in self.controllers.iter().enumerate() {
            let entry = format!("controllers[{i}]");
            let tracking = build_tracking(&c.gains, c.reference, c.settings).map_err(|e| {
                self.error_at(&super::controller::key_of(&e, &entry), e.to_string())
            })?;
            EnvelopeController::with_envelope(tracking, c.rhythm, c.envelope)
                .and_then(|b| b.with_drive_range(c.drive_range[0], c.drive_range[1]))
                .map_err(|e| {
                    self.error_at(&super::controller::key_of(&e, "control"), e.to_string())
                })?;
            PlantSchedule::new(c.settings.dt_s, &plant)
                .map_err(|e| self.error_at("body.time_step_s", e.to_string()))?;
        }
        Ok(())
    }

    /// Every speed's channel set up once, so a bad parameter stops the study before any time
    /// is spent.
    fn check_channel(&self) -> Result<(), ScenarioError> {
        for &v in &self.scenario().flow.speeds_cm_s {
            self.channel(speed_m_s(v))?;
        }
        Ok(())
    }

    fn sim_error(&self, e: SimError) -> ScenarioError {
        match &e {
            SimError::InvalidParameter { name, .. } => self.error_at(&sim_key(name), e.to_string()),
            SimError::Diverged { .. } => self.error_at("body", e.to_string()),
        }
    }

    fn flow_error(&self, e: FlowError) -> ScenarioError {
        match &e {
            // the lattice's own names (no section) are keys of [flow.lbm]
            FlowError::InvalidParameter { name, .. } if !name.contains('.') => {
                self.error_at(&format!("flow.lbm.{name}"), e.to_string())
            }
            FlowError::InvalidParameter { name, .. } => self.error_at(name, e.to_string()),
            _ => self.error_at("flow", e.to_string()),
        }
    }
}

/// The flow speeds: at least one, each within the tank's range.
/// Bytes a lattice cell needs at the least on the host: two population arrays of the D2Q9
/// lattice (9 values each, f32 at the least) and the immersed boundary's three f64 fields.
pub const MIN_LATTICE_BYTES_PER_CELL: u64 = 2 * 9 * 4 + 3 * 8;

/// Refuses a lattice the host cannot hold (`available_bytes`, when known) before any of it is
/// allocated, naming `flow.lbm.cells_across` and the bytes it would need; the cell count is
/// computed in checked arithmetic so that no size wraps around.
fn check_lattice_size(
    scenario: &LoadedScenario,
    available_bytes: Option<u64>,
) -> Result<(), ScenarioError> {
    let lbm = &scenario.scenario.flow.lbm;
    let across = lbm.cells_across;
    if !(lbm.width_m.is_finite() && lbm.width_m > 0.0 && lbm.length_m.is_finite()) {
        // the lattice's own checks name these keys
        return Ok(());
    }
    let along = (lbm.length_m * across as f64 / lbm.width_m).round();
    let cells = if along.is_finite() && along >= 0.0 && along < u64::MAX as f64 {
        (along as u64).checked_mul(across as u64)
    } else {
        None
    };
    let bytes = cells.and_then(|c| c.checked_mul(MIN_LATTICE_BYTES_PER_CELL));
    let too_big = match (bytes, available_bytes) {
        (None, _) => true,
        (Some(b), Some(avail)) => b > avail,
        (Some(_), None) => false,
    };
    if too_big {
        let need = bytes.map_or_else(
            || "more bytes than a 64-bit count holds".to_owned(),
            |b| format!("at least {b} bytes ({:.3e} GB)", b as f64 / 1e9),
        );
        let have = available_bytes.map_or_else(String::new, |a| {
            format!(
                "; this machine has {a} bytes ({:.3e} GB) available",
                a as f64 / 1e9
            )
        });
        return Err(scenario.error_at(
            "flow.lbm.cells_across",
            format!(
                "{across} cells across a {} x {} m tank make {along:.0} x {across} cells, which \
                 need {need}{have}: use fewer cells",
                lbm.length_m, lbm.width_m
            ),
        ));
    }
    Ok(())
}

/// The memory this host has available (Linux: `MemAvailable` of /proc/meminfo), if known.
pub(super) fn host_available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// Longest scenario name [bytes]: a folder name every common file system takes.
pub const MAX_NAME_BYTES: usize = 200;

/// The scenario's `name` names its output folder (`out/<name>`): it must be one plain path
/// component, so that no name writes outside `out/`.
fn check_name(scenario: &LoadedScenario) -> Result<(), ScenarioError> {
    let Some(name) = scenario.scenario.name.as_deref() else {
        return Ok(());
    };
    let problem = if name.is_empty() {
        Some("is empty")
    } else if name.len() > MAX_NAME_BYTES {
        Some("is longer than 200 bytes")
    } else if name == "." || name == ".." {
        Some("is a relative folder, not a name")
    } else if name.contains(['/', '\\']) {
        Some("contains a path separator")
    } else if name.chars().any(char::is_control) {
        Some("contains a control character")
    } else if name.starts_with('-') {
        Some("starts with `-` (it would read as an option)")
    } else {
        None
    };
    match problem {
        Some(why) => Err(scenario.error_at(
            "name",
            format!(
                "the name {name:?} {why}: a scenario's name names its output folder out/<name> \
                 and must be one plain file name (letters, digits, `-`, `_`, `.`); give --out \
                 to write elsewhere"
            ),
        )),
        None => Ok(()),
    }
}

fn check_speeds(scenario: &LoadedScenario) -> Result<(), ScenarioError> {
    let speeds = &scenario.scenario.flow.speeds_cm_s;
    for (i, v) in speeds.iter().enumerate() {
        if !(v.is_finite() && *v >= 0.0 && *v <= MAX_TANK_SPEED_CM_S) {
            return Err(scenario.error_at(
                &format!("flow.speeds_cm_s[{i}]"),
                format!("{v} cm/s is outside the tank's range [0, {MAX_TANK_SPEED_CM_S}] cm/s"),
            ));
        }
    }
    if speeds.is_empty() {
        return Err(scenario.error_at("flow.speeds_cm_s", "give at least one flow speed"));
    }
    for (i, v) in speeds.iter().enumerate() {
        if let Some(j) = speeds[..i].iter().position(|w| w == v) {
            return Err(scenario.error_at(
                &format!("flow.speeds_cm_s[{i}]"),
                format!(
                    "{v} cm/s is also flow.speeds_cm_s[{j}]: each speed is one condition \
                     (more trials of it: protocol.trials_per_condition)"
                ),
            ));
        }
    }
    Ok(())
}

/// The lattice's backend, chosen once: `--backend` over `flow.lbm.backend`.
fn lattice_backend(
    scenario: &LoadedScenario,
    backend: Option<BackendChoice>,
) -> Result<LatticeBackend, ScenarioError> {
    let params = &scenario.scenario.flow.lbm;
    let choice = backend.unwrap_or(params.backend);
    let selected = select_backend(choice).map_err(|e| {
        scenario.error_at(
            "flow.lbm.backend",
            format!("backend `{}` was asked for: {e}", choice.name()),
        )
    })?;
    let placement = selected
        .placement(params.precision)
        .map_err(|e| scenario.error_at("flow.lbm.precision", e.to_string()))?;
    Ok(LatticeBackend {
        placement,
        description: selected.describe(),
        adapter: selected.adapter().cloned(),
    })
}

/// The scenario key of a body parameter's name.
fn sim_key(name: &str) -> String {
    let known = [
        "body.",
        "pneumatics.",
        "sensor.",
        "rigid.",
        "flow.",
        "protocol.",
    ];
    if known.iter().any(|k| name.starts_with(k)) {
        name.to_owned()
    } else if name.starts_with("regulator") || name.starts_with("valves") {
        format!("pneumatics.{name}")
    } else {
        format!("body.{name}")
    }
}

/// The scenario key of a channel-flow set-up error.
pub(super) fn lbm_key(e: &LbmError) -> String {
    match e {
        LbmError::InvalidParameter { name, .. } => match *name {
            n if n.starts_with("obstacle.") => format!("flow.lbm.{n}"),
            n if n.starts_with("turbulence.") => "flow.lbm.turbulence".to_owned(),
            "duration_s"
            | "ramp_s"
            | "sponge_m"
            | "length_m"
            | "smagorinsky_constant"
            | "magic" => format!("flow.lbm.{name}"),
            // names inside the solver that differ from the scenario's keys
            "height_m" => "flow.lbm.width_m".to_owned(),
            "sponge width (cells)" => "flow.lbm.sponge_m".to_owned(),
            "sponge.strength" => "flow.lbm.sponge_strength".to_owned(),
            "velocity_m_s" => "flow.lbm.velocity_scale_m_s".to_owned(),
            "lattice_velocity" => "flow.lbm.lattice_velocity".to_owned(),
            _ => "flow.lbm".to_owned(),
        },
        LbmError::Mach { .. } => "flow.lbm.lattice_velocity".to_owned(),
        LbmError::Resolution { .. } | LbmError::Tau { .. } => "flow.lbm.cells_across".to_owned(),
        _ => "flow.lbm".to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str) -> Result<CheckedScenario, ScenarioError> {
        LoadedScenario::from_text("test.toml".into(), text.into())?.check(None)
    }

    #[test]
    fn a_trial_count_that_overflows_is_refused_by_key_not_wrapped() {
        // 5 speeds x 2^63 trials x 1 controller wraps a usize product to a small number
        let e = check(
            "[[controllers]]\nname = \"PID\"\npreset = \"paper-pid\"\n\
             [protocol]\ntrials_per_condition = 9223372036854775808\n",
        )
        .unwrap_err();
        assert_eq!(
            e.key.as_deref(),
            Some("protocol.trials_per_condition"),
            "{e}"
        );
        assert!(e.message.contains("at most 100000"), "{e}");
        assert_eq!((e.line, e.column), (5, 24), "{e}");
    }

    #[test]
    fn a_key_that_is_not_written_is_named_without_a_false_place() {
        let e = check("name = \"no controllers\"\n[flow]\nspeeds_cm_s = [0.0]\n").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("controllers"), "{e}");
        let text = e.to_string();
        assert!(text.starts_with("test.toml: `controllers`: "), "{text}");
        assert!(!text.contains(":0:0"), "{text}");
    }

    const TANK: &str = "[[controllers]]\nname = \"PID\"\npreset = \"paper-pid\"\n\
        [flow]\nmodel = \"lbm\"\nspeeds_cm_s = [0.0]\n[flow.lbm]\nbackend = \"cpu\"\n\
        length_m = 1.2\nwidth_m = 0.6\ncells_across = CELLS\n";

    #[test]
    fn a_lattice_the_host_cannot_hold_is_refused_by_key_with_the_bytes_before_allocating() {
        // 2e6 x 1e6 cells: at least 96 B each, 1.92e14 bytes; no host of today has them, so the
        // refusal does not depend on this machine (and the lattice is never allocated)
        let e = check(&TANK.replace("CELLS", "1000000")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("flow.lbm.cells_across"), "{e}");
        assert!(e.message.contains("at least 192000000000000 bytes"), "{e}");
        assert_eq!((e.line, e.column), (11, 16), "{e}");
        // a count that does not fit 64 bits is refused, not wrapped
        let e = check(&TANK.replace("CELLS", "9223372036854775807")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("flow.lbm.cells_across"), "{e}");
        assert!(e.message.contains("64-bit"), "{e}");
    }

    #[test]
    fn a_smagorinsky_constant_beyond_the_literatures_is_refused_at_its_key() {
        let text = TANK.replace("CELLS", "60")
            + "operator = \"smagorinsky-bgk\"\nsmagorinsky_constant = 1e6\n[body]\ntime_step_s = 0.001\n";
        let e = check(&text).unwrap_err();
        assert_eq!(
            e.key.as_deref(),
            Some("flow.lbm.smagorinsky_constant"),
            "{e}"
        );
        assert_eq!((e.line, e.column), (13, 24), "{e}");
    }

    #[test]
    fn the_lattice_size_is_weighed_against_the_memory_available() {
        // 600 x 300 cells: 180 000 x 96 B = 17.28 MB
        let loaded =
            LoadedScenario::from_text("t.toml".into(), TANK.replace("CELLS", "300")).unwrap();
        assert!(check_lattice_size(&loaded, Some(17_280_000)).is_ok());
        let e = check_lattice_size(&loaded, Some(17_279_999)).unwrap_err();
        assert!(e.message.contains("17280000 bytes"), "{e}");
        assert!(e.message.contains("17279999 bytes"), "{e}");
        assert!(check_lattice_size(&loaded, None).is_ok());
    }

    #[test]
    fn a_flow_speed_outside_the_tank_is_refused_with_its_index() {
        let e = check("[flow]\nspeeds_cm_s = [0.0, 151.0]\n").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("flow.speeds_cm_s[1]"), "{e}");
        let e = check("[flow]\nspeeds_cm_s = []\n").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("flow.speeds_cm_s"), "{e}");
    }

    #[test]
    fn the_study_is_the_channel_only_with_the_lattice_and_an_obstacle() {
        let trials = check(
            "[[controllers]]\nname = \"PID\"\npreset = \"paper-pid\"\n[flow]\nspeeds_cm_s = [0.0]\n",
        )
        .unwrap();
        assert_eq!(trials.study, Study::Trials);
        assert!(trials.lattice.is_none() && !trials.controllers.is_empty());
        let channel = check(
            "[flow]\nmodel = \"lbm\"\nspeeds_cm_s = [10.0]\n[flow.lbm]\nbackend = \"cpu\"\n\
             length_m = 0.4\nwidth_m = 0.2\ncells_across = 40\nduration_s = 0.1\nsponge_m = [0.02, 0.05]\n\
             [flow.lbm.obstacle]\nshape = \"circle\"\ncenter_m = [0.1, 0.1]\ndiameter_m = 0.02\n",
        )
        .unwrap();
        assert_eq!(channel.study, Study::Channel);
        assert!(channel.lattice.is_some() && channel.controllers.is_empty());
    }

    #[test]
    fn the_recorded_signal_chain_is_checked_by_key() {
        let pid = "[[controllers]]\nname = \"PID\"\npreset = \"paper-pid\"\n[flow]\nspeeds_cm_s = [0.0]\n";
        let ok = check(&format!(
            "{pid}[control]\nderivative_filter_s = 0.0\nanti_windup = false\n\
             [control.command]\nmin = -inf\nmax = inf\ndrive_min = 0.71\ndrive_max = 2.0\n\
             [control.envelope]\nestimator = \"peak-filter\"\nwidth = 10\n\
             [protocol.warmup]\nclosing = \"from-zero\"\n"
        ))
        .unwrap();
        let c = &ok.controllers[0];
        assert_eq!(c.drive_range, [0.71, 2.0]);
        assert!(!c.settings.limits.anti_windup);
        let e = check(&format!(
            "{pid}[control.envelope]\nestimator = \"peak-filter\"\nwidth = 2\n"
        ))
        .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("control.envelope.width"), "{e}");
        let e = check(&format!(
            "{pid}[control.command]\ndrive_min = 2.0\ndrive_max = 1.0\n"
        ))
        .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("control.command.drive_min"), "{e}");
        // an unknown estimator is a parse error at its line
        let e = check(&format!(
            "{pid}[control.envelope]\nestimator = \"median\"\n"
        ))
        .unwrap_err();
        assert_eq!(e.line, 7, "{e}");
    }
}
