//! The controller part of a scenario: reference, rhythm, loop settings and controllers.
//!
//! ```toml
//! [reference]          # eq. 1
//! offset_rad = 0.6
//! amplitude_rad = 0.15
//! period_s = 30.0
//!
//! [rhythm]
//! flap_frequency_hz = 1.2
//! duty_cycle = 0.55
//! co_contraction = 0.05
//!
//! [control]
//! rate_hz = 1000.0
//! derivative_filter_s = 0.010
//! command = { bias = 0.0, min = 0.0, max = 1.1 }
//!
//! [[controllers]]
//! name = "PID"
//! preset = "paper-pid"           # or kind = "pid" with Kp, Ki, Kd (or kp, ki, gamma)
//!
//! [[controllers]]
//! name = "PID-LRLES"
//! kind = "pid-lrles"
//! kp = 0.01
//! ki = 0.3
//! gamma = 4.0
//! [controllers.learning]
//! memory_cycles = 3
//! pade_order = 7
//! cycle_weights = [0.3, 0.2, 0.5]
//! filter_alpha_s = 0.0
//! filter_beta = 0.99
//! learning_gain = 0.495
//! ```
//! A preset may be refined: keys given next to `preset` override its values.

use super::{LoadedScenario, ScenarioError};
use flowtank_controller::ControllerError;
use flowtank_controller::build::LoopSettings;
use flowtank_controller::envelope::EnvelopeKind;
use flowtank_controller::lrles::LrlesParams;
use flowtank_controller::lrles::design::LrlesDesign;
use flowtank_controller::pid::{EFormGains, FFormGains};
use flowtank_controller::presets::{PRESET_NAMES, PresetGains, preset};
use flowtank_controller::reference::EnvelopeReference;
use flowtank_controller::saturation::CommandLimits;
use flowtank_controller::tracking::LearningSign;
use flowtank_controller::valves::ValveRhythm;
use serde::Deserialize;

/// Highest control rate a scenario may ask for [Hz] (the paper's loop runs at 1 kHz).
pub const MAX_CONTROL_RATE_HZ: f64 = 100_000.0;
/// Largest envelope window, in control ticks per flapping period.
pub const MAX_SAMPLES_PER_FLAPPING_PERIOD: f64 = 1.0e7;

/// `[reference]`: q*(t) = offset + amplitude sin(2 pi t / period + phase).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReferenceSpec {
    pub offset_rad: f64,
    pub amplitude_rad: f64,
    pub period_s: f64,
    pub phase_rad: f64,
}

impl Default for ReferenceSpec {
    fn default() -> Self {
        let r = EnvelopeReference::paper_flow_study();
        Self {
            offset_rad: r.offset_rad,
            amplitude_rad: r.amplitude_rad,
            period_s: r.period_s,
            phase_rad: r.phase_rad,
        }
    }
}

/// `[rhythm]`: the valve pattern (see `flowtank_controller::valves` for what duty and
/// co-contraction mean in time).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RhythmSpec {
    pub flap_frequency_hz: f64,
    pub duty_cycle: f64,
    pub co_contraction: f64,
}

impl Default for RhythmSpec {
    fn default() -> Self {
        let r = ValveRhythm::paper();
        Self {
            flap_frequency_hz: r.flap_frequency_hz,
            duty_cycle: r.duty_cycle,
            co_contraction: r.co_contraction,
        }
    }
}

/// `[control.command]`: bias and saturation of the regulator command, and the output stage's
/// drive range.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CommandSpec {
    pub bias: f64,
    pub min: f64,
    pub max: f64,
    /// The output stage coerces the command into [drive_min, drive_max] on its way to the
    /// regulator; the logged command and the integrator see the command itself (the lab's
    /// target: [0.71, 2.0]; default: unbounded).
    pub drive_min: f64,
    pub drive_max: f64,
}

impl Default for CommandSpec {
    fn default() -> Self {
        let c = CommandLimits::regulator_default();
        Self {
            bias: c.bias,
            min: c.min,
            max: c.max,
            drive_min: f64::NEG_INFINITY,
            drive_max: f64::INFINITY,
        }
    }
}

/// `[control]`: loop rate, derivative filter, anti-windup, command limits, the envelope
/// estimator.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlSpec {
    pub rate_hz: f64,
    /// Time constant of the derivative's filter [s]; 0 differentiates raw, one tick at a time,
    /// as the lab's target does.
    pub derivative_filter_s: f64,
    /// Conditional integration at the command limits (the lab's target has none).
    pub anti_windup: bool,
    pub command: CommandSpec,
    /// `[control.envelope]`: `estimator = "sliding-max"` (the paper's, default) or
    /// `"peak-filter"` (the lab's target, with its constants).
    pub envelope: EnvelopeKind,
}

impl Default for ControlSpec {
    fn default() -> Self {
        let s = LoopSettings::default();
        Self {
            rate_hz: 1.0 / s.dt_s,
            derivative_filter_s: s.derivative_filter_s,
            anti_windup: s.limits.anti_windup,
            command: CommandSpec::default(),
            envelope: EnvelopeKind::default(),
        }
    }
}

/// Which law a controller entry uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    Pid,
    PidLrles,
}

/// `[controllers.learning]`: the LRLES parameters (eq. 6-8); unset keys keep the preset's or
/// Table 2's values.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningSpec {
    pub memory_cycles: Option<usize>,
    pub pade_order: Option<usize>,
    pub cycle_weights: Option<Vec<f64>>,
    pub filter_alpha_s: Option<f64>,
    pub filter_beta: Option<f64>,
    pub learning_gain: Option<f64>,
}

/// One `[[controllers]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Label in reports (defaults to the preset or kind).
    pub name: Option<String>,
    /// A preset from `flowtank controller presets`.
    pub preset: Option<String>,
    /// `pid` or `pid-lrles` (implied by a preset).
    pub kind: Option<ControllerKind>,
    /// e-form gains (eq. 4).
    #[serde(rename = "Kp")]
    pub kp_e: Option<f64>,
    #[serde(rename = "Ki")]
    pub ki_e: Option<f64>,
    #[serde(rename = "Kd")]
    pub kd_e: Option<f64>,
    /// F-form gains (eq. 3).
    pub kp: Option<f64>,
    pub ki: Option<f64>,
    pub gamma: Option<f64>,
    /// Learning filter (PID-LRLES only).
    pub learning: Option<LearningSpec>,
}

/// A controller ready to build: gains, loop settings, reference and rhythm.
#[derive(Debug, Clone)]
pub struct ResolvedController {
    pub name: String,
    pub gains: PresetGains,
    pub settings: LoopSettings,
    pub reference: EnvelopeReference,
    pub rhythm: ValveRhythm,
    /// The envelope estimator.
    pub envelope: EnvelopeKind,
    /// The output stage's drive range [command units].
    pub drive_range: [f64; 2],
}

/// Scenario key of a parameter named in a controller error.
pub(crate) fn key_of(error: &ControllerError, entry: &str) -> String {
    let learning = |k: &str| format!("{entry}.learning.{k}");
    match error {
        ControllerError::OutOfRange { name, .. } => match *name {
            "kp" | "ki" | "gamma" | "Kp" | "Ki" | "Kd" => format!("{entry}.{name}"),
            "memory_cycles" | "pade_order" | "filter_alpha_s" | "filter_beta" | "learning_gain" => {
                learning(name)
            }
            "period_s" => "reference.period_s".to_owned(),
            "derivative_filter_s" => "control.derivative_filter_s".to_owned(),
            "dt_s" => "control.rate_hz".to_owned(),
            other if other.starts_with("command.") || other.starts_with("envelope.") => {
                format!("control.{other}")
            }
            other => other.to_owned(),
        },
        ControllerError::WeightCount { .. } | ControllerError::WeightSum { .. } => {
            learning("cycle_weights")
        }
        ControllerError::NonPositiveWeight { index, .. } => {
            format!("{entry}.learning.cycle_weights[{index}]")
        }
        ControllerError::EvenPadeOrderWithoutFilter { .. } => learning("pade_order"),
        ControllerError::UnstableLearningFilter { .. }
        | ControllerError::RootsUnresolved { .. }
        | ControllerError::DiscreteUnstable { .. } => format!("{entry}.learning"),
        ControllerError::NoRealFForm { .. } => entry.to_owned(),
    }
}

fn merge_learning(base: &LrlesParams, spec: &LearningSpec) -> LrlesParams {
    LrlesParams {
        memory_cycles: spec.memory_cycles.unwrap_or(base.memory_cycles),
        pade_order: spec.pade_order.unwrap_or(base.pade_order),
        cycle_weights: spec
            .cycle_weights
            .clone()
            .unwrap_or_else(|| base.cycle_weights.clone()),
        filter_alpha_s: spec.filter_alpha_s.unwrap_or(base.filter_alpha_s),
        filter_beta: spec.filter_beta.unwrap_or(base.filter_beta),
        learning_gain: spec.learning_gain.unwrap_or(base.learning_gain),
        period_s: base.period_s,
    }
}

fn resolve_gains(
    scenario: &LoadedScenario,
    spec: &ControllerSpec,
    entry: &str,
) -> Result<PresetGains, ScenarioError> {
    let from_preset = match &spec.preset {
        Some(name) => Some(preset(name).ok_or_else(|| {
            scenario.error_at(
                &format!("{entry}.preset"),
                format!(
                    "unknown preset `{name}`; known presets: {}",
                    PRESET_NAMES.join(", ")
                ),
            )
        })?),
        None => None,
    };
    let kind = match (spec.kind, &from_preset) {
        (Some(k), _) => k,
        (None, Some(p)) => match p.gains {
            PresetGains::Pid(_) => ControllerKind::Pid,
            PresetGains::PidLrles { .. } => ControllerKind::PidLrles,
        },
        (None, None) => {
            return Err(scenario.error_at(
                entry,
                "give a `preset` or a `kind` (\"pid\" or \"pid-lrles\")",
            ));
        }
    };
    let e_given = spec.kp_e.is_some() || spec.ki_e.is_some() || spec.kd_e.is_some();
    let f_given = spec.kp.is_some() || spec.ki.is_some() || spec.gamma.is_some();
    if e_given && f_given {
        return Err(scenario.error_at(
            entry,
            "give the gains either in e-form (Kp, Ki, Kd; eq. 4) or in F-form (kp, ki, gamma; eq. 3), not both",
        ));
    }
    let to_err = |e: ControllerError| scenario.error_at(&key_of(&e, entry), e.to_string());
    match kind {
        ControllerKind::Pid => {
            if spec.learning.is_some() {
                return Err(scenario.error_at(
                    &format!("{entry}.learning"),
                    "a `pid` controller has no learning filter; use kind = \"pid-lrles\"",
                ));
            }
            let base = match from_preset.map(|p| p.gains) {
                Some(PresetGains::Pid(g)) => g,
                Some(PresetGains::PidLrles { feedback, .. }) => feedback.to_e_form(),
                None => EFormGains {
                    kp: 0.0,
                    ki: 0.0,
                    kd: 0.0,
                },
            };
            let gains = if f_given {
                let f = base.to_f_forms().map(|f| f[0]).unwrap_or(FFormGains {
                    kp: 0.0,
                    ki: 0.0,
                    gamma: 0.0,
                });
                FFormGains::new(
                    spec.kp.unwrap_or(f.kp),
                    spec.ki.unwrap_or(f.ki),
                    spec.gamma.unwrap_or(f.gamma),
                )
                .map_err(to_err)?
                .to_e_form()
            } else {
                EFormGains::new(
                    spec.kp_e.unwrap_or(base.kp),
                    spec.ki_e.unwrap_or(base.ki),
                    spec.kd_e.unwrap_or(base.kd),
                )
                .map_err(to_err)?
            };
            Ok(PresetGains::Pid(gains))
        }
        ControllerKind::PidLrles => {
            if e_given {
                return Err(scenario.error_at(
                    entry,
                    "PID-LRLES takes F-form gains (kp, ki, gamma; eq. 3), not Kp, Ki, Kd",
                ));
            }
            let (base_f, base_l) = match from_preset.map(|p| p.gains) {
                Some(PresetGains::PidLrles { feedback, learning }) => (feedback, learning),
                _ => match preset("paper-pid-lrles").map(|p| p.gains) {
                    Some(PresetGains::PidLrles { feedback, learning }) => (feedback, learning),
                    _ => (
                        FFormGains {
                            kp: 0.0,
                            ki: 0.0,
                            gamma: 0.0,
                        },
                        LrlesParams::paper(30.0),
                    ),
                },
            };
            let feedback = FFormGains::new(
                spec.kp.unwrap_or(base_f.kp),
                spec.ki.unwrap_or(base_f.ki),
                spec.gamma.unwrap_or(base_f.gamma),
            )
            .map_err(to_err)?;
            let mut learning = merge_learning(
                &base_l,
                spec.learning.as_ref().unwrap_or(&LearningSpec::default()),
            );
            learning.period_s = scenario.scenario.reference.period_s;
            learning.validate().map_err(to_err)?;
            // Resolving checks the design too (q_pi Hurwitz, poles resolved): a scenario that
            // resolves can be built.
            LrlesDesign::new(&learning).map_err(to_err)?;
            Ok(PresetGains::PidLrles { feedback, learning })
        }
    }
}

/// Largest |offset| + amplitude of the reference envelope [rad]: a right angle.
pub const MAX_REFERENCE_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// Resolves the shared sections and every controller.
pub fn resolve_all(scenario: &LoadedScenario) -> Result<Vec<ResolvedController>, ScenarioError> {
    let s = &scenario.scenario;
    let at = |key: &str, e: ControllerError| scenario.error_at(key, e.to_string());
    let r = &s.reference;
    let reference = EnvelopeReference::new(r.offset_rad, r.amplitude_rad, r.period_s, r.phase_rad)
        .map_err(|e| at(&key_of(&e, "reference"), e))?;
    if r.offset_rad.abs() + r.amplitude_rad.abs() > MAX_REFERENCE_RAD {
        return Err(scenario.error_at(
            "reference.amplitude_rad",
            format!(
                "offset {} + amplitude {} rad asks the envelope beyond {MAX_REFERENCE_RAD:.3} rad \
                 (pi/2: a tail bent past a right angle either way is not a swimming stroke)",
                r.offset_rad, r.amplitude_rad
            ),
        ));
    }
    let h = &s.rhythm;
    let rhythm = ValveRhythm::new(h.flap_frequency_hz, h.duty_cycle, h.co_contraction, 0.0)
        .map_err(|e| at(&key_of(&e, "rhythm"), e))?;
    let c = &s.control;
    if !(c.rate_hz > 0.0 && c.rate_hz <= MAX_CONTROL_RATE_HZ) {
        return Err(scenario.error_at(
            "control.rate_hz",
            format!(
                "{} Hz: the control rate must be in (0, {MAX_CONTROL_RATE_HZ}] Hz",
                c.rate_hz
            ),
        ));
    }
    // The envelope is a sliding maximum over one flapping period: the loop must sample a
    // period at least twice, and the window's buffer stays bounded.
    let samples_per_period = c.rate_hz / h.flap_frequency_hz;
    if samples_per_period < 2.0 {
        return Err(scenario.error_at(
            "control.rate_hz",
            format!(
                "{} Hz samples the {} Hz flapping fewer than twice a period: the envelope cannot be reconstructed",
                c.rate_hz, h.flap_frequency_hz
            ),
        ));
    }
    if samples_per_period > MAX_SAMPLES_PER_FLAPPING_PERIOD {
        return Err(scenario.error_at(
            "rhythm.flap_frequency_hz",
            format!(
                "{} Hz is too slow for a {} Hz loop: the envelope window would hold {samples_per_period:.0} samples (at most {MAX_SAMPLES_PER_FLAPPING_PERIOD:.0})",
                h.flap_frequency_hz, c.rate_hz
            ),
        ));
    }
    let limits = CommandLimits::new(c.command.bias, c.command.min, c.command.max)
        .map_err(|e| at(&key_of(&e, "control"), e))?
        .with_anti_windup(c.anti_windup);
    let (drive_min, drive_max) = (c.command.drive_min, c.command.drive_max);
    if drive_min.is_nan() || drive_max.is_nan() || drive_min >= drive_max {
        return Err(scenario.error_at(
            "control.command.drive_min",
            format!("[{drive_min}, {drive_max}]: the drive range needs drive_min < drive_max"),
        ));
    }
    if let EnvelopeKind::PeakFilter(p) = &c.envelope {
        p.validate().map_err(|e| at(&key_of(&e, "control"), e))?;
    }
    if !(c.derivative_filter_s >= 0.0 && c.derivative_filter_s.is_finite()) {
        return Err(scenario.error_at(
            "control.derivative_filter_s",
            format!(
                "{} s: the derivative filter time constant must be >= 0",
                c.derivative_filter_s
            ),
        ));
    }
    let settings = LoopSettings {
        dt_s: 1.0 / c.rate_hz,
        derivative_filter_s: c.derivative_filter_s,
        limits,
        learning_sign: LearningSign::Corrected,
    };
    if s.controllers.is_empty() {
        return Err(scenario.error_at("controllers", "the scenario has no [[controllers]] entry"));
    }
    let resolved: Vec<ResolvedController> = s
        .controllers
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            let entry = format!("controllers[{i}]");
            let gains = resolve_gains(scenario, spec, &entry)?;
            let name = spec
                .name
                .clone()
                .or_else(|| spec.preset.clone())
                .unwrap_or_else(|| match gains {
                    PresetGains::Pid(_) => "PID".to_owned(),
                    PresetGains::PidLrles { .. } => "PID-LRLES".to_owned(),
                });
            Ok(ResolvedController {
                name,
                gains,
                settings,
                reference,
                rhythm,
                envelope: c.envelope,
                drive_range: [drive_min, drive_max],
            })
        })
        .collect::<Result<_, _>>()?;
    // a comparison "PID vs PID" cannot be told apart in any output
    for (i, c) in resolved.iter().enumerate() {
        if let Some(j) = resolved[..i].iter().position(|d| d.name == c.name) {
            let key = if s.controllers[i].name.is_some() {
                format!("controllers[{i}].name")
            } else {
                format!("controllers[{i}]")
            };
            return Err(scenario.error_at(
                &key,
                format!(
                    "controller `{}` is named like controller {j}: give each a distinct `name`",
                    c.name
                ),
            ));
        }
    }
    Ok(resolved)
}
