//! `flowtank compare --data CSV [SCENARIO]`: simulates a scenario on a recording's clock and
//! puts the two side by side: the RMSE over the window, the make-up of the error (mean, the
//! reference's harmonics, the flapping band, the 0.1-0.6 Hz band, the rest), the envelope's
//! dominant slow oscillation, the command's statistics, the agreement targets, and a figure.
//! Writes `comparison.json` and `comparison.{png,svg}` into `--out`.

use super::plumbing::output_dir;
use super::print_json;
use crate::cli::CompareArgs;
use anyhow::Context;
use flowtank::analysis::comparison::{Comparison, compare};
use flowtank::analysis::decomposition::Bands;
use flowtank::calibration::replay::{recorded_signals, simulate};
use flowtank::campaign::Campaign;
use flowtank::measured::RecordedTrial;
use flowtank::report::comparison_figure;
use flowtank::scenario::LoadedScenario;
use std::process::ExitCode;

/// The calibrated static-water trial, embedded: `flowtank compare --data FILE` without a
/// scenario compares it.
pub const EMBEDDED_CALIBRATED: &str = include_str!("../../scenarios/static-water-calibrated.toml");

/// Seconds after the reference starts at which the window begins (the protocol's RMSE
/// window starts 10 s into the reference).
pub const WINDOW_AFTER_REFERENCE_START_S: f64 = 10.0;

/// Runs the comparison; exit 1 when an agreement target is missed.
pub fn run(args: &CompareArgs) -> anyhow::Result<ExitCode> {
    let recording = RecordedTrial::from_csv(&args.data)?;
    let events = recording.events()?;
    let loaded = match &args.scenario {
        Some(p) => LoadedScenario::from_file(p)?,
        None => LoadedScenario::from_text(
            "<embedded static-water-calibrated.toml>".into(),
            EMBEDDED_CALIBRATED.into(),
        )?,
    };
    let campaign = Campaign::new(loaded)?;
    let name = campaign
        .scenario
        .scenario()
        .name
        .clone()
        .unwrap_or_else(|| "scenario".into());
    let recorded = recorded_signals(&recording, &events);
    let simulated = simulate(&campaign, args.controller.as_deref(), &recording, &events)
        .map_err(anyhow::Error::msg)?;
    let window = [
        events.reference_start_s + WINDOW_AFTER_REFERENCE_START_S,
        events.end_s,
    ];
    let comparison = compare(&recorded, &simulated, window, Bands::paper())?;
    let out_dir = output_dir(args.out.as_deref(), &format!("compare-{name}"));
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("cannot create the output folder {}", out_dir.display()))?;
    let figures = comparison_figure(
        &recorded,
        &simulated,
        &comparison,
        &out_dir.join("comparison"),
    )
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    let summary = serde_json::json!({
        "data": args.data,
        "scenario": name,
        "controller": args.controller,
        "events": events,
        "comparison": comparison,
        "figures": figures,
    });
    let json_path = out_dir.join("comparison.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    if args.json {
        print_json(&summary)?;
    } else {
        print_table(&comparison);
        println!("outputs in {}", out_dir.display());
    }
    Ok(if comparison.agreement.iter().all(|a| a.pass) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn print_table(c: &Comparison) {
    println!(
        "window {:.3}..{:.3} s of the recording",
        c.window_s[0], c.window_s[1]
    );
    println!(
        "{:<28} {:>12} {:>12} {:>14}  result",
        "quantity", "recorded", "simulated", "tolerance"
    );
    for a in &c.agreement {
        let tol = if a.absolute > 0.0 {
            format!("{:.0} % or {}", 100.0 * a.relative, a.absolute)
        } else {
            format!("{:.0} %", 100.0 * a.relative)
        };
        println!(
            "{:<28} {:>12.4} {:>12.4} {:>14}  {} {}",
            a.quantity,
            a.recorded,
            a.simulated,
            tol,
            if a.pass { "pass" } else { "MISS" },
            a.unit
        );
    }
    let (r, s) = (&c.recorded.command, &c.simulated.command);
    println!(
        "command: mean {:.3} / {:.3}, std {:.3} / {:.3}, range [{:.3}, {:.3}] / [{:.3}, {:.3}], \
         step rms {:.4} / {:.4} (recorded / simulated)",
        r.mean, s.mean, r.std, s.std, r.min, r.max, s.min, s.max, r.step_rms, s.step_rms
    );
    println!(
        "slow envelope oscillation: {:.3} Hz, {:.4} rad / {:.3} Hz, {:.4} rad",
        c.recorded.error.low_band_peak.frequency_hz,
        c.recorded.error.low_band_peak.amplitude,
        c.simulated.error.low_band_peak.frequency_hz,
        c.simulated.error.low_band_peak.amplitude
    );
}
