//! `flowtank compare --data CSV [SCENARIO]`: simulates a scenario on a recording's clock and
//! puts the two side by side: the RMSE over the window, the make-up of the error (mean, the
//! reference's harmonics, the flapping band, the 0.1-0.6 Hz band, the rest), the envelope's
//! dominant slow oscillation, the command's statistics, the agreement targets, and a figure.
//! Writes `comparison.json`, `comparison.{png,svg}` and the two trials' signals side by side
//! (`signals.csv`, on the recording's samples) into `--out`.

use super::plumbing::{output_dir, writable_dir};
use super::print_json;
use crate::cli::CompareArgs;
use anyhow::Context;
use flowtank::analysis::comparison::{Comparison, TrialSignals, compare, envelope_residual};
use flowtank::analysis::decomposition::{Bands, Decomposition};
use flowtank::analysis::disturbance::DisturbanceSizing;
use flowtank::calibration::disturbance::sized_disturbance;
use flowtank::calibration::replay::{Loop, recorded_signals, simulate_realisations};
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
    if let Some(out) = &args.out {
        writable_dir(out)?;
    }
    let recording = RecordedTrial::from_csv(&args.data)?;
    let events = recording.events()?;
    let mut loaded = match &args.scenario {
        Some(p) => LoadedScenario::from_file(p)?,
        None => LoadedScenario::from_text(
            "<embedded static-water-calibrated.toml>".into(),
            EMBEDDED_CALIBRATED.into(),
        )?,
    };
    if args.realisations == 0 {
        anyhow::bail!("--realisations 0: at least one realisation is needed");
    }
    if args.realisations > 1 {
        // as the calibration does: the trial's start phase and every random stream seeded
        // apart per realisation, from the scenario's base seed
        loaded.scenario.protocol.trials_per_condition = args.realisations;
        loaded.scenario.protocol.random_start_phase = true;
    }
    let sizing_base = args.size_disturbance.then(|| loaded.clone());
    let campaign = Campaign::new(loaded)?;
    let name = campaign
        .scenario
        .scenario()
        .name
        .clone()
        .unwrap_or_else(|| "scenario".into());
    let recorded = recorded_signals(&recording, &events);
    let mode = if args.open_loop {
        Loop::RecordedCommand
    } else {
        Loop::Closed
    };
    let realisations = simulate_realisations(
        &campaign,
        args.controller.as_deref(),
        &recording,
        &events,
        mode,
    )
    .map_err(anyhow::Error::msg)?;
    let simulated = realisations
        .first()
        .context("the scenario simulated no realisation")?;
    let window = [
        events.reference_start_s + WINDOW_AFTER_REFERENCE_START_S,
        events.end_s,
    ];
    let comparison = compare(&recorded, &realisations, window, Bands::paper())?;
    let residual = envelope_residual(&recorded, simulated, window, Bands::paper())?;
    let sizing = sizing_base
        .map(|base| {
            sized_disturbance(
                &base,
                args.controller.as_deref(),
                &recording,
                &events,
                &recorded,
                window,
            )
        })
        .transpose()
        .map_err(anyhow::Error::msg)?;
    let out_dir = output_dir(args.out.as_deref(), &format!("compare-{name}"));
    writable_dir(&out_dir)?;
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("cannot create the output folder {}", out_dir.display()))?;
    let figures = comparison_figure(
        &recorded,
        simulated,
        &comparison,
        &out_dir.join("comparison"),
    )
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    let summary = serde_json::json!({
        "data": args.data,
        "scenario": name,
        "controller": args.controller,
        "loop": if args.open_loop { "recorded command" } else { "closed" },
        "realisations": args.realisations,
        "events": events,
        "comparison": comparison,
        "envelope_residual": residual,
        "disturbance_sizing": sizing,
        "figures": figures,
    });
    write_signals(&out_dir.join("signals.csv"), &recorded, simulated)?;
    let json_path = out_dir.join("comparison.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    if args.json {
        print_json(&summary)?;
    } else {
        if args.open_loop {
            println!("loop opened: the plant driven by the recorded command");
        }
        print_table(&comparison);
        print_residual(&residual);
        if let Some(s) = &sizing {
            print_sizing(s);
        }
        println!("outputs in {}", out_dir.display());
    }
    Ok(
        if args.open_loop || comparison.agreement.iter().all(|a| a.pass) {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        },
    )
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
    if c.realisations.len() > 1 {
        let rmse: Vec<f64> = c.realisations.iter().map(|r| r.rmse_rad).collect();
        let lo = rmse.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = rmse.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let f_rec = c.recorded.error.low_band_peak.frequency_hz;
        let lines: Vec<String> = c
            .realisations
            .iter()
            .map(|r| format!("{:.3}", r.low_band_peak.frequency_hz))
            .collect();
        let near = c
            .realisations
            .iter()
            .filter(|r| (r.low_band_peak.frequency_hz - f_rec).abs() <= 0.2 * f_rec)
            .count();
        println!(
            "{} realisations (the targets judge their mean): RMSE {lo:.4}..{hi:.4} rad; each one's slow line {} Hz ({near} within 20 % of the recorded)",
            c.realisations.len(),
            lines.join(", ")
        );
    }
}

fn print_sizing(s: &DisturbanceSizing) {
    let sub: Vec<String> = s.bands[1..]
        .iter()
        .map(|b| format!("{:.0}", b.std_pa))
        .collect();
    println!(
        "the disturbance that would explain the residual (an upper bound; correlation time {} s): \
         {:.0} Pa from the 0.1-0.6 Hz band; {} Pa in 0.1-0.3 / 0.3-0.6 / 0.6-0.9 Hz",
        s.correlation_time_s,
        s.std_pa(),
        sub.join(" / ")
    );
}

fn print_residual(r: &Decomposition) {
    let h: Vec<String> = r
        .harmonics
        .iter()
        .map(|h| format!("{:.4}", h.amplitude))
        .collect();
    println!(
        "recorded - simulated envelope: rms {:.4}, mean {:+.4}, harmonics {}, flapping band \
         {:.4}, low band {:.4}, rest {:.4} rad; strongest slow line {:.3} Hz ({:.4} rad)",
        r.total_rms,
        r.mean,
        h.join(" / "),
        r.flapping_band_rms,
        r.low_band_rms,
        r.rest_rms,
        r.low_band_peak.frequency_hz,
        r.low_band_peak.amplitude
    );
}

/// The recorded and simulated signals on the recorded samples' file times (a simulated value
/// missing at a time is left empty).
fn write_signals(
    path: &std::path::Path,
    recorded: &TrialSignals,
    simulated: &TrialSignals,
) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    let mut text = String::from(
        "time_s,reference_rad,recorded_envelope_rad,simulated_envelope_rad,recorded_command,\
         simulated_command\n",
    );
    let dt = if recorded.time_s.len() > 1 {
        recorded.time_s[1] - recorded.time_s[0]
    } else {
        1e-3
    };
    let mut j = 0;
    for (i, &t) in recorded.time_s.iter().enumerate() {
        while j < simulated.time_s.len() && simulated.time_s[j] < t - 0.5 * dt {
            j += 1;
        }
        let (q, u) = if j < simulated.time_s.len() && (simulated.time_s[j] - t).abs() <= 0.5 * dt {
            (
                format!("{:.6}", simulated.envelope_rad[j]),
                format!("{:.6}", simulated.command[j]),
            )
        } else {
            (String::new(), String::new())
        };
        let _ = writeln!(
            text,
            "{t:.3},{:.6},{:.6},{q},{:.6},{u}",
            recorded.reference_rad[i], recorded.envelope_rad[i], recorded.command[i]
        );
    }
    let tmp = path.with_extension("csv.partial");
    std::fs::write(&tmp, text).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
}
