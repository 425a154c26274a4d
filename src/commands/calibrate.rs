//! `flowtank calibrate`: fits the plant to the measured static-water PID trial and writes the
//! calibrated scenario.

use super::print_json;
use crate::cli::CalibrateArgs;
use anyhow::{Context, bail};
use flowtank::calibration::{Calibration, FitQuality, PARAMETERS, nelder_mead};
use flowtank::measured::RecordedTrial;
use flowtank::scenario::LoadedScenario;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::process::ExitCode;

/// The measured trial as a scenario, embedded.
pub const EMBEDDED_BASE: &str = include_str!("../../scenarios/static-water-base.toml");

/// File time at which the measured trial's loop closes [s] (the logged command leaves its
/// open-loop value 0.979 between 3.80 and 3.81 s).
pub const CLOSED_LOOP_START_FILE_S: f64 = 3.8;

/// Runs the calibration.
pub fn run(args: &CalibrateArgs) -> anyhow::Result<ExitCode> {
    let data = RecordedTrial::from_csv(&args.data)?;
    let base = match &args.base {
        Some(p) => LoadedScenario::from_file(p)?,
        None => LoadedScenario::from_text(
            "<embedded static-water-base.toml>".into(),
            EMBEDDED_BASE.into(),
        )?,
    };
    if args.max_evaluations < 3 {
        bail!(
            "--max-evaluations {} is too few: the simplex alone needs 3",
            args.max_evaluations
        );
    }
    let calibration = Calibration {
        base,
        data,
        closed_loop_start_file_s: CLOSED_LOOP_START_FILE_S,
    };
    let initial = calibration.initial();
    let before = calibration.evaluate(initial).map_err(anyhow::Error::msg)?;
    let bar = if args.json {
        ProgressBar::with_draw_target(
            Some(args.max_evaluations as u64),
            ProgressDrawTarget::hidden(),
        )
    } else {
        ProgressBar::new(args.max_evaluations as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "calibrate [{bar:40}] {pos}/{len} simulations  {msg}  (ETA {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let (best, _) = nelder_mead::minimize(
        |x: [f64; 2]| {
            bar.inc(1);
            calibration
                .evaluate([x[0].exp(), x[1].exp()])
                .ok()
                .map(|q| q.cost)
        },
        [initial[0].ln(), initial[1].ln()],
        [std::f64::consts::LN_2, std::f64::consts::LN_2],
        args.max_evaluations,
        |_, cost| bar.set_message(format!("cost {cost:.3e}")),
    );
    bar.finish_and_clear();
    let fitted = [best[0].exp(), best[1].exp()];
    let after = calibration.evaluate(fitted).map_err(anyhow::Error::msg)?;
    let text = calibrated_scenario(&calibration, fitted, &before, &after)?;
    std::fs::write(&args.out, text)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    let out = serde_json::json!({
        "data": args.data,
        "written": args.out,
        "parameters": PARAMETERS,
        "initial": initial,
        "fitted": fitted,
        "before": before,
        "after": after,
    });
    if args.json {
        print_json(&out)?;
    } else {
        println!(
            "calibrated against {} ({} samples)",
            args.data.display(),
            calibration.data.samples.len()
        );
        for (name, (a, b)) in PARAMETERS.iter().zip(initial.iter().zip(fitted)) {
            println!("  {name}: {a:.4e} -> {b:.4e}");
        }
        print_quality("before", &before);
        print_quality("after ", &after);
        println!("wrote {}", args.out.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn print_quality(label: &str, q: &FitQuality) {
    println!(
        "  {label}: envelope RMSE vs reference {:.4} rad (measured {:.4}), envelope correlation {:.3}, |q_sim - q_meas| rms {:.4} rad, command rms difference {:.4}",
        q.simulated_rmse_rad,
        q.measured_rmse_rad,
        q.envelope_correlation,
        q.envelope_rms_difference_rad,
        q.command_rms_difference
    );
}

/// The base scenario with the fitted values, and a header recording the fit.
fn calibrated_scenario(
    c: &Calibration,
    fitted: [f64; 2],
    before: &FitQuality,
    after: &FitQuality,
) -> anyhow::Result<String> {
    let mut table: toml::Table = toml::from_str(&c.base.text)?;
    let section = |t: &mut toml::Table, key: &str| -> anyhow::Result<toml::Table> {
        Ok(match t.remove(key) {
            Some(toml::Value::Table(s)) => s,
            Some(_) => bail!("`{key}` in the base scenario is not a table"),
            None => toml::Table::new(),
        })
    };
    let mut pneumatics = section(&mut table, "pneumatics")?;
    let mut actuation = section(&mut pneumatics, "actuation")?;
    actuation.insert(
        "moment_gain_n_m_per_pa".into(),
        toml::Value::Float(fitted[0]),
    );
    pneumatics.insert("actuation".into(), toml::Value::Table(actuation));
    table.insert("pneumatics".into(), toml::Value::Table(pneumatics));
    let mut body = section(&mut table, "body")?;
    body.insert("damping_time_s".into(), toml::Value::Float(fitted[1]));
    table.insert("body".into(), toml::Value::Table(body));
    table.insert(
        "name".into(),
        toml::Value::String("static-water-calibrated".into()),
    );
    table.insert(
        "description".into(),
        toml::Value::String("The measured static-water PID trial with the plant fitted to it by `flowtank calibrate`".into()),
    );
    let header = format!(
        "# Written by `flowtank calibrate` from the measured static-water PID trial\n\
         # (shared/data/static-water-pid.csv): a least-squares fit of the simulated envelope and\n\
         # command to the measured ones over the closed-loop window (see src/calibration/).\n\
         # Rerun: flowtank calibrate --data ../shared/data/static-water-pid.csv --out scenarios/static-water-calibrated.toml\n\
         # Fitted: {} = {:.6e}, {} = {:.6e}.\n\
         # Envelope RMSE vs reference over the window: simulated {:.4} rad (before the fit {:.4}),\n\
         # measured {:.4} rad; correlation of simulated and measured envelope {:.3} (before {:.3}).\n\n",
        PARAMETERS[0],
        fitted[0],
        PARAMETERS[1],
        fitted[1],
        after.simulated_rmse_rad,
        before.simulated_rmse_rad,
        after.measured_rmse_rad,
        after.envelope_correlation,
        before.envelope_correlation
    );
    Ok(header + &toml::to_string(&table)?)
}
