//! summary.json: the run's status, version and seeds, the scenario text and everything
//! resolved from it, every trial (its RMSE and swimming metrics: flapping frequency, tail
//! excursion, St, thrust, mast torques), the per-condition statistics (of the RMSE, f,
//! A_tail, St and thrust), the tests, the figures and the warnings.

use super::Run;
use std::path::PathBuf;

/// The JSON value (also printed by `--json`).
pub(super) fn summary_json(
    run: &Run,
    figure_files: &[PathBuf],
    warnings: &[&String],
) -> serde_json::Value {
    let (campaign, results, cancelled, complete) =
        (run.campaign, run.results, run.cancelled, run.complete);
    let s = &campaign.scenario.scenario();
    let (conditions, tests) = (&run.conditions, &run.tests);
    serde_json::json!({
        "scenario": s.name,
        "complete": complete,
        "cancelled": cancelled,
        "running": run.running,
        "flowtank_version": env!("CARGO_PKG_VERSION"),
        "seeds": { "base": s.seeds.base },
        "scenario_text": campaign.scenario.loaded.text,
        "resolved": {
            "controllers": campaign.scenario.controllers.iter().map(|c| serde_json::json!({
                "name": c.name,
                "gains": format!("{:?}", c.gains),
                "reference": c.reference,
                "rhythm": c.rhythm,
                "dt_s": c.settings.dt_s,
                "derivative_filter_s": c.settings.derivative_filter_s,
                "command_limits": c.settings.limits,
                "drive_range": c.drive_range,
                "envelope": c.envelope,
            })).collect::<Vec<_>>(),
            "body": s.body,
            "pneumatics": s.pneumatics,
            "sensor_bend": s.sensor.bend,
            "sensor_force_torque": s.sensor.force_torque,
            "rigid": s.rigid,
            "flow_speeds_cm_s": s.flow.speeds_cm_s,
            "water": s.flow.water,
            "flow_model": s.flow.model,
            "rom": s.flow.rom,
            "lbm": (s.flow.model == crate::scenario::FlowModelKind::Lbm).then(|| serde_json::json!({
                "channel": s.flow.lbm,
                "immersed": s.flow.immersed,
                "backend": campaign.backend(),
            })),
            "protocol": {
                "trials_per_condition": s.protocol.trials_per_condition,
                "closed_loop_s": s.protocol.closed_loop_s,
                "rmse_window_s": s.protocol.rmse_window_s,
                "warmup": s.protocol.warmup,
                "random_start_phase": s.protocol.random_start_phase,
            },
        },
        "trials": results,
        "conditions": conditions,
        "strouhal_efficient_band": crate::report::EFFICIENT_STROUHAL_BAND,
        "comparisons": tests,
        "figures": figure_files,
        "warnings": warnings,
    })
}
