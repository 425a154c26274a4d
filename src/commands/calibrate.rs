//! `flowtank calibrate`: fits the plant to a recorded trial with the recorded signal chain in
//! the loop, start-up included; cross-validates (fits the first half of the recording, with
//! the objective's loops, and predicts the second half's closed loop); reports each parameter
//! with its uncertainty; writes the calibrated scenario (never over an existing file without
//! `--force`).

use super::print_json;
use crate::cli::CalibrateArgs;
use anyhow::{Context, bail};
use flowtank::analysis::comparison::{Comparison, compare};
use flowtank::analysis::decomposition::Bands;
use flowtank::analysis::disturbance::DisturbanceSizing;
use flowtank::calibration::fit::{Fit, Uncertainty, fit, uncertainty};
use flowtank::calibration::objective::{Cost, Realisations, Target};
use flowtank::calibration::parameters::{COUNT, PARAMETERS};
use flowtank::calibration::{Calibration, Objective};
use flowtank::measured::RecordedTrial;
use flowtank::scenario::LoadedScenario;
use indicatif::{ProgressBar, ProgressDrawTarget};
use serde::Serialize;
use std::process::ExitCode;

/// The measured trial as a scenario with the recorded signal chain, embedded.
pub const EMBEDDED_BASE: &str = include_str!("../../scenarios/static-water-base.toml");

/// The cross-validation's target: the predicted half's RMSE within 25 % of the recorded one.
pub const CROSS_VALIDATION_TOLERANCE: f64 = 0.25;

/// Fit the first half, predict the second.
#[derive(Debug, Serialize)]
struct CrossValidation {
    fit_window_s: [f64; 2],
    predicted_window_s: [f64; 2],
    fitted: [f64; COUNT],
    /// RMSE of the recording over the fitted half and the predicted half [rad].
    recorded_rmse_rad: [f64; 2],
    /// The same, simulated (mean over the realisations) [rad].
    simulated_rmse_rad: [f64; 2],
    /// RMS of the recorded minus the opened loop's envelope over each half [rad].
    opened_residual_rms_rad: [f64; 2],
    /// With `--objective opened`: the disturbance sized on the fitted half, with which the
    /// closed loop was simulated.
    disturbance: Option<DisturbanceSizing>,
    /// |simulated - recorded| / recorded over the predicted half.
    predicted_rmse_error: f64,
    pass: bool,
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

/// Runs the calibration.
pub fn run(args: &CalibrateArgs) -> anyhow::Result<ExitCode> {
    if args.out.exists() && !args.force {
        bail!(
            "{} exists: give --force to replace it, or --out another file",
            args.out.display()
        );
    }
    if args.max_evaluations < COUNT + 2 {
        bail!(
            "--max-evaluations {} is too few: the start and the simplex alone need {}",
            args.max_evaluations,
            COUNT + 2
        );
    }
    // the result must have somewhere to go before 40 minutes of fitting start
    let folder = match args.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    super::plumbing::writable_dir(&folder)?;
    let recording = RecordedTrial::from_csv(&args.data)?;
    let base = match &args.base {
        Some(p) => LoadedScenario::from_file(p)?,
        None => LoadedScenario::from_text(
            "<embedded static-water-base.toml>".into(),
            EMBEDDED_BASE.into(),
        )?,
    };
    let mut calibration =
        Calibration::new(base, recording, args.realisations).map_err(anyhow::Error::msg)?;
    calibration.objective = args.objective();
    let recorded = calibration.recorded();
    let [t0, t1] = calibration.closed_loop_window_s();
    let whole = Target::new(&recorded, [t0, t1]).map_err(anyhow::Error::msg)?;
    let initial = calibration.initial();
    flowtank::calibration::parameters::check_start(&initial).map_err(anyhow::Error::msg)?;
    let bar = if args.json {
        ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden())
    } else {
        ProgressBar::new_spinner()
    };
    let progress = |stage: &'static str| {
        let bar = bar.clone();
        move |n: usize, cost: f64| {
            bar.set_message(format!("{stage}: {n} evaluations, cost {cost:.3e}"));
            bar.tick();
        }
    };
    let before = calibration
        .simulate(&initial)
        .and_then(|s| whole.cost(&s))
        .map_err(anyhow::Error::msg)?;
    let cross = if args.no_cross_validation {
        None
    } else {
        Some(cross_validate(
            &calibration,
            &recorded,
            initial,
            args.max_evaluations,
            progress("first half"),
        )?)
    };
    let start = cross.as_ref().map_or(initial, |c| c.fitted);
    let fitted = fit(
        &calibration,
        &whole,
        start,
        args.max_evaluations,
        progress("whole recording"),
    )
    .map_err(anyhow::Error::msg)?;
    bar.set_message("uncertainty (curvature of the cost)");
    let spread = if args.no_uncertainty {
        None
    } else {
        Some(uncertainty(&calibration, &whole, &fitted).map_err(anyhow::Error::msg)?)
    };
    let disturbance = sized(&calibration, &fitted.values, [t0, t1]);
    bar.finish_and_clear();
    // both loops, whatever the objective fitted: the report judges both
    let sims = both_loops(&calibration, &fitted.values, disturbance.as_ref())?;
    let judged = whole.cost(&sims).map_err(anyhow::Error::msg)?;
    // over the window `flowtank compare` uses: 10 s after the reference starts, to the end
    let window = [calibration.events.reference_start_s + 10.0, t1];
    let comparison = compare(&recorded, &sims.closed_loop, window, Bands::paper())?;
    if !(fitted.cost.cost.is_finite()
        && fitted.values.iter().all(|v| v.is_finite())
        && comparison.simulated.rmse_rad.is_finite())
    {
        bail!(
            "the fit's figures are not finite (cost {}, RMSE {}): nothing was written",
            fitted.cost.cost,
            comparison.simulated.rmse_rad
        );
    }
    let outcome = Outcome {
        fit: &fitted,
        judged: &judged,
        uncertainty: spread.as_ref(),
        disturbance: disturbance.as_ref(),
        cross: cross.as_ref(),
    };
    let text = calibrated_scenario(
        &calibration,
        &outcome,
        args.max_evaluations,
        args.base.as_deref(),
    )?;
    std::fs::create_dir_all(&folder)
        .with_context(|| format!("cannot create the output folder {}", folder.display()))?;
    std::fs::write(&args.out, text)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    let out = serde_json::json!({
        "data": args.data,
        "written": args.out,
        "realisations": args.realisations,
        "events": calibration.events,
        "window_s": [t0, t1],
        "parameters": PARAMETERS.iter().map(|p| p.key).collect::<Vec<_>>(),
        "initial": initial,
        "before": before,
        "objective": calibration.objective,
        "fit": fitted,
        "both_loops": judged,
        "uncertainty": spread,
        "disturbance": disturbance,
        "cross_validation": cross,
        "comparison": comparison,
    });
    if args.json {
        print_json(&out)?;
    } else {
        print_report(&calibration, &initial, &outcome, &comparison);
        println!("wrote {}", args.out.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn cross_validate(
    calibration: &Calibration,
    recorded: &flowtank::analysis::comparison::TrialSignals,
    initial: [f64; COUNT],
    max_evaluations: usize,
    progress: impl FnMut(usize, f64),
) -> anyhow::Result<CrossValidation> {
    let [t0, t1] = calibration.closed_loop_window_s();
    let mid = 0.5 * (t0 + t1);
    let first = Target::new(recorded, [t0, mid]).map_err(anyhow::Error::msg)?;
    let second = Target::new(recorded, [mid, t1]).map_err(anyhow::Error::msg)?;
    let f =
        fit(calibration, &first, initial, max_evaluations, progress).map_err(anyhow::Error::msg)?;
    // sized on the fitted half only: the predicted half is not seen
    let disturbance = sized(calibration, &f.values, [t0, mid]);
    // both loops, whatever the objective fitted: the closed loop's RMSE is what is predicted
    let sims = both_loops(calibration, &f.values, disturbance.as_ref())?;
    let fitted = first.cost(&sims).map_err(anyhow::Error::msg)?;
    let predicted = second.cost(&sims).map_err(anyhow::Error::msg)?;
    let rmse = |w: [f64; 2]| {
        let e = recorded.window(w[0], w[1]).error_rad();
        (e.iter().map(|x| x * x).sum::<f64>() / e.len().max(1) as f64).sqrt()
    };
    let recorded_rmse_rad = [rmse([t0, mid]), rmse([mid, t1])];
    let simulated_rmse_rad = [
        mean(&fitted.realisation_rmse_rad),
        mean(&predicted.realisation_rmse_rad),
    ];
    let err = (simulated_rmse_rad[1] - recorded_rmse_rad[1]).abs() / recorded_rmse_rad[1];
    Ok(CrossValidation {
        fit_window_s: [t0, mid],
        predicted_window_s: [mid, t1],
        fitted: f.values,
        recorded_rmse_rad,
        simulated_rmse_rad,
        opened_residual_rms_rad: [fitted.open_loop_ms.sqrt(), predicted.open_loop_ms.sqrt()],
        disturbance,
        predicted_rmse_error: err,
        pass: err <= CROSS_VALIDATION_TOLERANCE,
    })
}

/// With `--objective opened`, the regulator disturbance that explains the fitted plant's
/// opened residual over `window_s` (docs/signal-chain.md §8): the opened fit identifies the
/// plant without the disturbance the real stroke carried, and the closed loop it predicts
/// rings only with it. Other objectives fit the closed loop as it is and size nothing. A
/// sizing that fails (a trial, or a reference disturbance that does not reach the envelope)
/// is said on stderr and leaves the base's disturbance: the fit before it is not lost.
fn sized(c: &Calibration, values: &[f64; COUNT], window_s: [f64; 2]) -> Option<DisturbanceSizing> {
    if c.objective != Objective::Opened {
        return None;
    }
    let why = match c.size_disturbance(values, window_s) {
        Ok(s) if s.std_pa().is_finite() && s.std_pa() >= 0.0 => return Some(s),
        Ok(s) => format!(
            "it comes out at {} Pa: the reference disturbance does not reach the envelope",
            s.std_pa()
        ),
        Err(e) => e,
    };
    eprintln!(
        "warning: the regulator disturbance could not be sized over {:.1}..{:.1} s ({why}); \
         the written scenario keeps the base's",
        window_s[0], window_s[1]
    );
    None
}

/// Both loops of `values`: the opened one as fitted (no disturbance), the closed one with the
/// sized disturbance where there is one.
fn both_loops(
    c: &Calibration,
    values: &[f64; COUNT],
    disturbance: Option<&DisturbanceSizing>,
) -> anyhow::Result<Realisations> {
    let mut sims = c.simulate_both(values).map_err(anyhow::Error::msg)?;
    if let Some(d) = disturbance {
        sims.closed_loop = c
            .with_disturbance(d.std_pa())
            .simulate_closed(values)
            .map_err(anyhow::Error::msg)?
            .closed_loop;
    }
    Ok(sims)
}

/// The report's line for a sizing.
fn describe_sizing(d: &DisturbanceSizing) -> String {
    let sub: Vec<String> = d.bands[1..]
        .iter()
        .map(|b| format!("{:.0}", b.std_pa))
        .collect();
    format!(
        "{:.0} Pa ({} s) from the 0.1-0.6 Hz band; {} Pa in 0.1-0.3 / 0.3-0.6 / 0.6-0.9 Hz",
        d.std_pa(),
        d.correlation_time_s,
        sub.join(" / ")
    )
}

/// What a calibration found: the fit, its judgement with both loops, and what the report and
/// the written file say beside them.
struct Outcome<'a> {
    fit: &'a Fit,
    judged: &'a Cost,
    uncertainty: Option<&'a Uncertainty>,
    disturbance: Option<&'a DisturbanceSizing>,
    cross: Option<&'a CrossValidation>,
}

fn print_report(c: &Calibration, initial: &[f64; COUNT], o: &Outcome, comparison: &Comparison) {
    let (f, judged, u, disturbance, cross) =
        (o.fit, o.judged, o.uncertainty, o.disturbance, o.cross);
    println!(
        "calibrated against {} ({} samples; loop closed at {:.3} s), {} realisations per evaluation{}, {} evaluations",
        c.recording.origin,
        c.recording.samples.len(),
        c.events.loop_closed_s,
        c.realisations,
        match c.objective {
            Objective::Closed => " (closed loop)",
            Objective::ClosedAndOpened => " (closed and opened)",
            Objective::Opened => " (opened: the closed loop is a prediction)",
        },
        f.evaluations
    );
    for (k, p) in PARAMETERS.iter().enumerate() {
        let spread = u
            .and_then(|u| u.parameters.get(k))
            .map_or_else(String::new, |q| format!("  ({})", q.describe()));
        println!(
            "  {}: {:.4e} -> {:.4e}{spread}",
            p.key, initial[k], f.values[k]
        );
    }
    println!(
        "  cost {:.4e}; with both loops: envelope {:.3e} rad^2, command {:.3e}, make-up {:.3e}, open loop {:.3e} rad^2; closed-loop realisations' RMSE {:?} rad",
        f.cost.cost,
        judged.envelope_ms,
        judged.command_ms,
        judged.make_up,
        judged.open_loop_ms,
        judged.realisation_rmse_rad
    );
    if let Some(u) = u {
        println!(
            "  residual correlation time {:.2} s, {:.0} independent samples",
            u.correlation_time_s, u.independent_samples
        );
        if !u.at_minimum {
            println!(
                "  the fit is not at a minimum of the cost (Hessian eigenvalues {}): the cost is rough at the 10 % scale",
                eigenvalues(u)
            );
        }
    }
    if let Some(d) = disturbance {
        println!(
            "  regulator disturbance sized from the opened residual (the closed loop runs with it): {}",
            describe_sizing(d)
        );
    }
    if let Some(x) = cross {
        if let Some(d) = &x.disturbance {
            println!(
                "  cross-validation's disturbance, sized on the fitted half: {}",
                describe_sizing(d)
            );
        }
        println!(
            "  cross-validation: fitted {:.1}..{:.1} s (RMSE {:.4} recorded, {:.4} simulated; opened residual {:.4}), predicted {:.1}..{:.1} s (RMSE {:.4} recorded, {:.4} simulated: {:+.0} %, {}; opened residual {:.4})",
            x.fit_window_s[0],
            x.fit_window_s[1],
            x.recorded_rmse_rad[0],
            x.simulated_rmse_rad[0],
            x.opened_residual_rms_rad[0],
            x.predicted_window_s[0],
            x.predicted_window_s[1],
            x.recorded_rmse_rad[1],
            x.simulated_rmse_rad[1],
            100.0 * (x.simulated_rmse_rad[1] - x.recorded_rmse_rad[1]) / x.recorded_rmse_rad[1],
            if x.pass { "within 25 %" } else { "MISSES 25 %" },
            x.opened_residual_rms_rad[1]
        );
    }
    let passed = comparison.agreement.iter().filter(|a| a.pass).count();
    println!(
        "  agreement over the closed loop (the mean of the realisations, `flowtank compare`'s window): {passed} of {} targets",
        comparison.agreement.len()
    );
}

/// The Hessian's eigenvalues, for a report line.
fn eigenvalues(u: &Uncertainty) -> String {
    let v: Vec<String> = u
        .hessian_eigenvalues
        .iter()
        .map(|l| format!("{l:.3e}"))
        .collect();
    v.join(", ")
}

/// Sets `value` at the dotted `key` of a TOML table, creating the tables on the way.
fn set_key(table: &mut toml::Table, key: &str, value: f64) -> anyhow::Result<()> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let leaf = parts.pop().context("an empty key")?;
    let mut t = table;
    for p in parts {
        let entry = t
            .entry(p.to_owned())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry
            .as_table_mut()
            .with_context(|| format!("`{p}` of `{key}` in the base scenario is not a table"))?;
    }
    t.insert(leaf.to_owned(), toml::Value::Float(value));
    Ok(())
}

/// The base scenario with the fitted values, and a header recording the fit.
fn calibrated_scenario(
    c: &Calibration,
    o: &Outcome,
    max_evaluations: usize,
    base: Option<&std::path::Path>,
) -> anyhow::Result<String> {
    let (f, judged, u, disturbance, cross) =
        (o.fit, o.judged, o.uncertainty, o.disturbance, o.cross);
    let mut table: toml::Table = toml::from_str(&c.base.text)?;
    // what the trials ran: the values as the scenario holds them (a parameter's `set` may
    // bound them), and none that the scenario does not use
    let fitted = c.scenario_with(&f.values).scenario;
    for p in &PARAMETERS {
        if (p.applies)(&fitted) {
            set_key(&mut table, p.key, (p.get)(&fitted))?;
        }
    }
    if let Some(d) = disturbance {
        set_key(
            &mut table,
            "pneumatics.regulator.disturbance.std_pa",
            d.std_pa(),
        )?;
        set_key(
            &mut table,
            "pneumatics.regulator.disturbance.correlation_time_s",
            d.correlation_time_s,
        )?;
    }
    table.insert(
        "name".into(),
        toml::Value::String("static-water-calibrated".into()),
    );
    table.insert(
        "description".into(),
        toml::Value::String(
            "The measured static-water PID trial with the plant fitted to it by `flowtank calibrate`"
                .into(),
        ),
    );
    let mut header = String::from(
        "# Written by `flowtank calibrate` from the measured static-water PID trial\n\
         # (shared/data/static-water-pid.csv) with the recorded signal chain in the loop\n\
         # (docs/signal-chain.md), start-up included (src/calibration/objective.rs).\n",
    );
    header.push_str(&format!(
        "# Rerun: flowtank calibrate --data ../shared/data/static-water-pid.csv --out scenarios/static-water-calibrated.toml --force --realisations {} --max-evaluations {max_evaluations} {}{}\n",
        c.realisations,
        c.objective.flag(),
        base.map_or_else(String::new, |b| format!(" --base {}", b.display()))
    ));
    for (k, p) in PARAMETERS.iter().enumerate() {
        let spread = u
            .and_then(|u| u.parameters.get(k))
            .map_or_else(String::new, |q| format!(" ({})", q.describe()));
        header.push_str(&format!("# {} = {:.4e}{spread}\n", p.key, f.values[k]));
    }
    if let Some(u) = u.filter(|u| !u.at_minimum) {
        header.push_str(&format!(
            "# not at a minimum of the cost at the 10 % scale (Hessian eigenvalues {})\n",
            eigenvalues(u)
        ));
    }
    header.push_str(&format!(
        "# cost {:.4e}; realisations' RMSE over the closed loop {:.4} rad (recorded {:.4}); opened loop's envelope differs from the recorded by {:.4} rad RMS\n",
        f.cost.cost,
        mean(&judged.realisation_rmse_rad),
        c.recording
            .rmse_between(c.events.loop_closed_s, c.events.end_s),
        judged.open_loop_ms.sqrt()
    ));
    if let Some(d) = disturbance {
        header.push_str(&format!(
            "# pneumatics.regulator.disturbance: sized from the fitted plant's opened residual over the fit's window, {}\n",
            describe_sizing(d)
        ));
    }
    if let Some(x) = cross {
        header.push_str(&format!(
            "# cross-validation: the first half's fit{} predicts the second half's RMSE {:.4} rad (recorded {:.4}, {:+.0} %)\n",
            x.disturbance.as_ref().map_or_else(String::new, |d| format!(
                " (with the disturbance sized on that half, {:.0} Pa)",
                d.std_pa()
            )),
            x.simulated_rmse_rad[1],
            x.recorded_rmse_rad[1],
            100.0 * (x.simulated_rmse_rad[1] - x.recorded_rmse_rad[1]) / x.recorded_rmse_rad[1]
        ));
    }
    header.push('\n');
    Ok(header + &toml::to_string(&table)?)
}
