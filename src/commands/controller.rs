//! `flowtank controller report` and `flowtank controller presets`.

use super::print_json;
use crate::cli::ReportArgs;
use anyhow::{Context, bail};
use flowtank::scenario::LoadedScenario;
use flowtank_controller::pid::{EFormGains, FFormGains};
use flowtank_controller::presets::{PRESET_NAMES, PresetGains, preset};
use flowtank_controller::report::DesignReport;
use serde::Serialize;
use std::process::ExitCode;

#[derive(Serialize)]
struct PidReport {
    name: String,
    kind: &'static str,
    e_form: EFormGains,
    /// Both F-forms of eq. 5 inverted (empty when the PID's zeros are complex).
    f_forms: Vec<FFormGains>,
    controller_states: usize,
}

#[derive(Serialize)]
struct LrlesReport {
    name: String,
    kind: &'static str,
    feedback: FFormGains,
    e_form_of_pid_block: EFormGains,
    #[serde(flatten)]
    design: DesignReport,
}

/// Picks the gains to analyse and the control step from the arguments.
fn selected(args: &ReportArgs) -> anyhow::Result<(String, PresetGains, f64)> {
    if let Some(path) = &args.scenario {
        let loaded = LoadedScenario::from_file(path)?;
        let controllers = loaded.resolve_controllers()?;
        let chosen = match &args.controller {
            Some(name) => controllers
                .iter()
                .find(|c| &c.name == name)
                .with_context(|| {
                    let names: Vec<_> = controllers.iter().map(|c| c.name.as_str()).collect();
                    format!(
                        "no controller named `{name}` in {}; it has: {}",
                        path.display(),
                        names.join(", ")
                    )
                })?,
            None => controllers
                .iter()
                .find(|c| matches!(c.gains, PresetGains::PidLrles { .. }))
                .or(controllers.first())
                .context("the scenario has no controller")?,
        };
        if !args.json {
            let r = &chosen.reference;
            let h = &chosen.rhythm;
            println!(
                "scenario {} ({}): q* = {} + {} sin(2 pi t / {} + {}) rad; rhythm {} Hz, duty {}, co-contraction {}",
                loaded.scenario.name.as_deref().unwrap_or("(unnamed)"),
                path.display(),
                r.offset_rad,
                r.amplitude_rad,
                r.period_s,
                r.phase_rad,
                h.flap_frequency_hz,
                h.duty_cycle,
                h.co_contraction
            );
        }
        return Ok((
            chosen.name.clone(),
            chosen.gains.clone(),
            chosen.settings.dt_s,
        ));
    }
    let name = args.preset.as_deref().unwrap_or("paper-pid-lrles");
    let Some(p) = preset(name) else {
        bail!(
            "unknown preset `{name}`; known presets: {}",
            PRESET_NAMES.join(", ")
        );
    };
    if !(args.dt_s > 0.0 && args.dt_s.is_finite()) {
        bail!("--dt-s {} must be a positive step in seconds", args.dt_s);
    }
    Ok((p.name.to_owned(), p.gains, args.dt_s))
}

/// Runs the report.
pub fn report(args: &ReportArgs) -> anyhow::Result<ExitCode> {
    let (name, gains, dt_s) = selected(args)?;
    match gains {
        PresetGains::Pid(e_form) => {
            let r = PidReport {
                name,
                kind: "pid",
                e_form,
                f_forms: e_form.to_f_forms().map(|f| f.to_vec()).unwrap_or_default(),
                controller_states: 1,
            };
            if args.json {
                print_json(&r)?;
            } else {
                println!("PID design report: {}", r.name);
                println!(
                    "  e-form (eq. 4): Kp = {}, Ki = {}, Kd = {}",
                    e_form.kp, e_form.ki, e_form.kd
                );
                if r.f_forms.is_empty() {
                    println!("  F-form (eq. 3): none (complex PID zeros, Kp^2 < 4 Ki Kd)");
                }
                for f in &r.f_forms {
                    println!(
                        "  F-form (eq. 3): kp = {:.6}, ki = {:.6}, gamma = {:.6}",
                        f.kp, f.ki, f.gamma
                    );
                }
                println!("  states: 1 (the integrator); no learning filter");
            }
        }
        PresetGains::PidLrles { feedback, learning } => {
            let design =
                DesignReport::new(&learning, dt_s).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
            let r = LrlesReport {
                name,
                kind: "pid-lrles",
                feedback,
                e_form_of_pid_block: feedback.to_e_form(),
                design,
            };
            if args.json {
                print_json(&r)?;
            } else {
                print_lrles(&r);
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_lrles(r: &LrlesReport) {
    let d = &r.design;
    let p = &d.params;
    let weights: Vec<String> = p.cycle_weights.iter().map(|w| format!("{w}")).collect();
    println!("PID-LRLES design report: {}", r.name);
    println!(
        "  PID block (eq. 3): kp = {}, ki = {}, gamma = {}  (e-form Kp = {:.4}, Ki = {:.4}, Kd = {:.4})",
        r.feedback.kp,
        r.feedback.ki,
        r.feedback.gamma,
        r.e_form_of_pid_block.kp,
        r.e_form_of_pid_block.ki,
        r.e_form_of_pid_block.kd
    );
    println!(
        "  learning (eq. 6-8): p = {}, m = {}, alpha_i = ({}), alpha = {} s, beta = {}, mu = {}, T = {} s, dt = {} s",
        p.memory_cycles,
        p.pade_order,
        weights.join(", "),
        p.filter_alpha_s,
        p.filter_beta,
        p.learning_gain,
        p.period_s,
        d.dt_s
    );
    println!(
        "  states: LC {}, controller {} (integrator + LC)",
        d.lc_states, d.controller_states
    );
    println!(
        "  q_pi roots: max real part {:.6e} rad/s (all in the open left half-plane)",
        d.q_pi_max_real_root
    );
    println!(
        "  discrete pole radius (Tustin per mode): {:.12} (1 - {:.3e})",
        d.discrete_pole_radius,
        1.0 - d.discrete_pole_radius
    );
    match d.lc_dc_gain {
        Some(g) => println!(
            "  LC DC gain: {g:.4}   feed-through LC(inf): {:.6}",
            d.lc_feedthrough
        ),
        None => println!(
            "  LC DC gain: unbounded (beta = 1: a pure integrator)   feed-through LC(inf): {:.6}",
            d.lc_feedthrough
        ),
    }
    println!(
        "  realisation vs LC(jw), max relative error over 1e-4..10 rad/s: {:.2e}",
        d.frequency_response_max_rel_error
    );
    println!(
        "  harmonics of w0 = 2 pi / T = {:.5} rad/s:",
        d.harmonics.get(1).map_or(0.0, |h| h.omega_rad_s)
    );
    println!("     k    |LC(j k w0)|   phase [rad]   ideal mu b/(1-beta)   ratio");
    for h in &d.harmonics {
        println!(
            "    {:>2} {:>14.4} {:>13.4} {:>21.4} {:>8.4}",
            h.k, h.gain, h.phase_rad, h.ideal_gain, h.gain_ratio
        );
    }
    let errors: Vec<String> = d
        .pade_phase_error_at_w0
        .iter()
        .map(|e| format!("{}T: {:+.3e} rad", e.delay_periods, e.phase_error_rad))
        .collect();
    println!("  Pade phase error at w0: {}", errors.join(", "));
    println!("  diagnosis: {}", d.diagnosis);
    if !d.suggestions.is_empty() {
        println!("  (p, m) choices that restore the learning gain (>= 90 % of ideal):");
        println!("     p    m   LC states   learned harmonics   |LC(j w0)|/ideal   pole radius");
        for s in &d.suggestions {
            println!(
                "    {:>2} {:>4} {:>11} {:>19} {:>18.4} {:>13.10}",
                s.memory_cycles,
                s.pade_order,
                s.lc_states,
                s.learned_harmonics,
                s.gain_ratio_k1,
                s.discrete_pole_radius
            );
        }
    }
}

#[derive(Serialize)]
struct PresetEntry {
    name: &'static str,
    kind: &'static str,
    description: &'static str,
}

/// Lists the presets.
pub fn presets(json: bool) -> anyhow::Result<ExitCode> {
    let entries: Vec<PresetEntry> = PRESET_NAMES
        .iter()
        .filter_map(|n| preset(n))
        .map(|p| PresetEntry {
            name: p.name,
            kind: match p.gains {
                PresetGains::Pid(_) => "pid",
                PresetGains::PidLrles { .. } => "pid-lrles",
            },
            description: p.description,
        })
        .collect();
    if json {
        print_json(&serde_json::json!({ "presets": entries }))?;
    } else {
        for e in &entries {
            println!("{:<18} {:<10} {}", e.name, e.kind, e.description);
        }
    }
    Ok(ExitCode::SUCCESS)
}
