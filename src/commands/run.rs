//! `flowtank run [SCENARIO] [--out DIR]`: the paper's campaign (or any scenario's), with
//! progress bars, Ctrl-C handling, and the report: summary.json, trials.csv, report.md,
//! figures (PNG, SVG) and one MCAP recording per trial.

use super::print_json;
use crate::cli::RunArgs;
use anyhow::Context;
use flowtank::campaign::results::{Comparison, comparisons, condition_summaries};
use flowtank::campaign::{Campaign, TrialResult, TrialSpec};
use flowtank::record::{RecordError, TrialRecorder};
use flowtank::report::{TrialSeries, TrialStatistic, error_statistics_figure, tracking_figure};
use flowtank::scenario::LoadedScenario;
use flowtank_sim::cosim::{Observer, Tick};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// The paper's campaign, embedded so that `flowtank run` works with no file at hand.
pub const EMBEDDED_SCENARIO: &str = include_str!("../../scenarios/paper-flow-sweep.toml");

/// Progress, recording and cancellation of one trial.
struct RunObserver<'a> {
    bar: ProgressBar,
    cancel: &'a AtomicBool,
    recorder: Option<TrialRecorder>,
    record_error: Option<RecordError>,
    ticks: u64,
}

impl Observer for RunObserver<'_> {
    fn tick(&mut self, tick: &Tick<'_>) {
        self.ticks += 1;
        if self.ticks.is_multiple_of(200) {
            self.bar.set_position((tick.time_s * 10.0) as u64);
        }
        if let Some(r) = &mut self.recorder
            && let Err(e) = r.record(tick)
        {
            self.record_error = Some(e);
            self.recorder = None;
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

fn slug(spec: &TrialSpec) -> String {
    let controller: String = spec
        .controller_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    format!(
        "trial-{:03}-{}-{:.1}cm_s-rep{}",
        spec.index, controller, spec.flow_speed_cm_s, spec.repetition
    )
}

/// Runs a scenario.
pub fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let loaded = match &args.scenario {
        Some(path) => LoadedScenario::from_file(path)?,
        None => LoadedScenario::from_text(
            "<embedded paper-flow-sweep.toml>".into(),
            EMBEDDED_SCENARIO.into(),
        )?,
    };
    let name = loaded
        .scenario
        .name
        .clone()
        .unwrap_or_else(|| "scenario".into());
    let campaign = Campaign::new(loaded)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&name));
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("cannot create the output folder {}", out_dir.display()))?;
    let outputs = campaign.scenario.scenario.outputs.clone();
    let record_dir = out_dir.join("recordings");
    if outputs.mcap {
        std::fs::create_dir_all(&record_dir)
            .with_context(|| format!("cannot create {}", record_dir.display()))?;
    }
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let cancel = Arc::clone(&cancel);
        // A second handler cannot be installed (e.g. in tests); Ctrl-C then stops the process.
        let _ = ctrlc::set_handler(move || cancel.store(true, Ordering::Relaxed));
    }
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, campaign.trials.len().max(1));
    let progress = if args.json {
        MultiProgress::with_draw_target(ProgressDrawTarget::hidden())
    } else {
        MultiProgress::new()
    };
    let overall = progress.add(ProgressBar::new(campaign.trials.len() as u64));
    overall.set_style(
        ProgressStyle::with_template(
            "{prefix:>8} [{bar:40}] {pos}/{len} trials  {elapsed_precise} (ETA {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    overall.set_prefix("campaign");
    let trial_style = ProgressStyle::with_template("{prefix:>8} [{bar:40}] {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    let p = &campaign.scenario.scenario.protocol;
    let trial_length_ds = ((p.warmup.max_s + p.closed_loop_s) * 10.0) as u64;
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<TrialResult>>> = Mutex::new(vec![None; campaign.trials.len()]);
    let record_errors: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let version = env!("CARGO_PKG_VERSION");
    std::thread::scope(|scope| {
        for worker in 0..threads {
            let (campaign, cancel, next, results, record_errors) =
                (&campaign, &cancel, &next, &results, &record_errors);
            let (progress, overall, trial_style, outputs, record_dir, name) = (
                &progress,
                &overall,
                &trial_style,
                &outputs,
                &record_dir,
                &name,
            );
            scope.spawn(move || {
                loop {
                    if cancel.load(Ordering::Relaxed) {
                        break;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(spec) = campaign.trials.get(i) else {
                        break;
                    };
                    let bar = progress.add(ProgressBar::new(trial_length_ds));
                    bar.set_style(trial_style.clone());
                    bar.set_prefix(format!("worker {worker}"));
                    bar.set_message(format!(
                        "trial {}: {} at {} cm/s, repetition {} (simulated s x 10)",
                        spec.index + 1,
                        spec.controller_name,
                        spec.flow_speed_cm_s,
                        spec.repetition + 1
                    ));
                    let recorder = if outputs.mcap {
                        let metadata = BTreeMap::from([
                            ("scenario".to_owned(), name.clone()),
                            ("flowtank_version".to_owned(), version.to_owned()),
                            (
                                "trial".to_owned(),
                                serde_json::to_string(spec).unwrap_or_default(),
                            ),
                        ]);
                        match TrialRecorder::create(
                            &record_dir.join(format!("{}.mcap", slug(spec))),
                            outputs.signal_rate_hz,
                            outputs.scene_rate_hz,
                            metadata,
                        ) {
                            Ok(r) => Some(r),
                            Err(e) => {
                                if let Ok(mut v) = record_errors.lock() {
                                    v.push(e.to_string());
                                }
                                None
                            }
                        }
                    } else {
                        None
                    };
                    let mut observer = RunObserver {
                        bar: bar.clone(),
                        cancel,
                        recorder,
                        record_error: None,
                        ticks: 0,
                    };
                    let result = campaign.run_trial(spec, &mut observer);
                    let mut errors = Vec::new();
                    if let Some(e) = observer.record_error.take() {
                        errors.push(e.to_string());
                    }
                    if let Some(r) = observer.recorder.take()
                        && let Err(e) = r.finish()
                    {
                        errors.push(e.to_string());
                    }
                    if !errors.is_empty()
                        && let Ok(mut v) = record_errors.lock()
                    {
                        v.extend(errors);
                    }
                    bar.finish_and_clear();
                    overall.inc(1);
                    if let Ok(mut r) = results.lock() {
                        r[i] = Some(result);
                    }
                }
            });
        }
    });
    overall.finish();
    let cancelled = cancel.load(Ordering::Relaxed);
    let results: Vec<TrialResult> = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a worker thread panicked"))?
        .into_iter()
        .flatten()
        .collect();
    let record_errors = record_errors.into_inner().unwrap_or_default();
    let report = write_report(&campaign, &results, &out_dir, cancelled, &record_errors)?;
    if args.json {
        print_json(&report.summary)?;
    } else {
        print!("{}", report.table);
        println!("outputs in {}", out_dir.display());
        for e in &record_errors {
            eprintln!("warning: {e}");
        }
    }
    let failed = results.iter().filter(|r| r.status == "failed").count();
    Ok(if cancelled {
        ExitCode::from(130)
    } else if failed > 0 || !record_errors.is_empty() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

struct Report {
    summary: serde_json::Value,
    table: String,
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("-".to_owned(), |v| format!("{v:.4}"))
}

fn write_report(
    campaign: &Campaign,
    results: &[TrialResult],
    out_dir: &Path,
    cancelled: bool,
    record_errors: &[String],
) -> anyhow::Result<Report> {
    let s = &campaign.scenario.scenario;
    let names: Vec<String> = campaign
        .controllers
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let conditions = condition_summaries(results, &s.flow.speeds_cm_s, &names);
    let tests: Vec<Comparison> = comparisons(results, &names);
    let complete = !cancelled
        && results.len() == campaign.trials.len()
        && results.iter().all(|r| r.status == "completed");
    // trials.csv
    let mut csv = String::from(
        "index,flow_speed_cm_s,controller,repetition,status,warmup_s,warmup_steady,rmse_rad,start_phase_s,sensor_seed,turbulence_seed,failure\n",
    );
    for r in results {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{:.4},{},{},{:.6},{},{},\"{}\"",
            r.spec.index,
            r.spec.flow_speed_cm_s,
            r.spec.controller_name,
            r.spec.repetition,
            r.status,
            r.warmup_s,
            r.warmup_steady,
            r.rmse_rad.map_or(String::new(), |v| format!("{v:.6}")),
            r.spec.start_phase_s,
            r.spec.sensor_seed,
            r.spec.turbulence_seed,
            r.failure.clone().unwrap_or_default().replace('"', "'")
        );
    }
    write(out_dir.join("trials.csv"), &csv)?;
    // figures
    let mut figure_files = Vec::new();
    let mut figure_errors = Vec::new();
    if s.outputs.figures {
        let series: Vec<TrialSeries> = results
            .iter()
            .filter(|r| r.status == "completed")
            .map(|r| TrialSeries {
                flow_speed_m_s: r.spec.flow_speed_cm_s / 100.0,
                controller: r.spec.controller_name.clone(),
                trial: r.spec.repetition,
                time_s: r.series.time_s.clone(),
                bending_angle_rad: r.series.bending_angle_rad.clone(),
                envelope_rad: r.series.envelope_rad.clone(),
                reference_rad: r.series.reference_rad.clone(),
            })
            .collect();
        let stats: Vec<TrialStatistic> = results
            .iter()
            .filter_map(|r| {
                Some(TrialStatistic {
                    flow_speed_m_s: r.spec.flow_speed_cm_s / 100.0,
                    controller: r.spec.controller_name.clone(),
                    trial: r.spec.repetition,
                    rmse_rad: r.rmse_rad?,
                    errors_rad: r.window_errors_rad.clone(),
                })
            })
            .collect();
        match tracking_figure(&series, &out_dir.join("tracking")) {
            Ok(files) => figure_files.extend(files),
            Err(e) => figure_errors.push(e.to_string()),
        }
        match error_statistics_figure(&stats, &out_dir.join("error-statistics")) {
            Ok(files) => figure_files.extend(files),
            Err(e) => figure_errors.push(e.to_string()),
        }
    }
    // report.md and the table printed on the terminal
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# flowtank run: {}\n",
        s.name.as_deref().unwrap_or("scenario")
    );
    if !complete {
        let _ = writeln!(
            md,
            "**Incomplete report:** {} of {} trials completed{}.\n",
            results.iter().filter(|r| r.status == "completed").count(),
            campaign.trials.len(),
            if cancelled { " (interrupted)" } else { "" }
        );
    }
    let _ = writeln!(
        md,
        "Flow model `{:?}`, {} trials per condition, RMSE (eq. 10) over [{}, {}] s of the {} s closed loop. Simulated values, the paper's Table 3 in parentheses; the lower simulated mean per speed in bold.\n",
        s.flow.model,
        s.protocol.trials_per_condition,
        s.protocol.rmse_window_s[0],
        s.protocol.rmse_window_s[1],
        s.protocol.closed_loop_s
    );
    let mut table = String::new();
    let _ = write!(table, "| U [cm/s] |");
    for n in &names {
        let _ = write!(
            table,
            " {n}: mean RMSE [rad] (paper) | {n}: std | {n}: IQR |"
        );
    }
    let _ = writeln!(table);
    let _ = write!(table, "|---|");
    for _ in &names {
        let _ = write!(table, "---|---|---|");
    }
    let _ = writeln!(table);
    for &speed in &s.flow.speeds_cm_s {
        let row: Vec<_> = conditions
            .iter()
            .filter(|c| c.flow_speed_cm_s == speed)
            .collect();
        let best = row
            .iter()
            .filter_map(|c| c.rmse.map(|r| r.mean))
            .fold(f64::INFINITY, f64::min);
        let _ = write!(table, "| {speed} |");
        for c in &row {
            let mean = c.rmse.map(|r| r.mean);
            let mean_text = fmt_opt(mean);
            let mean_text = if mean == Some(best) && row.len() > 1 {
                format!("**{mean_text}**")
            } else {
                mean_text
            };
            let paper = c
                .paper_mean_rmse_rad
                .map_or(String::new(), |p| format!(" ({p:.3})"));
            let _ = write!(
                table,
                " {mean_text}{paper} | {} | {} |",
                fmt_opt(c.rmse.map(|r| r.std)),
                fmt_opt(c.rmse.map(|r| r.iqr))
            );
        }
        let _ = writeln!(table);
    }
    for t in &tests {
        match &t.wilcoxon {
            Some(w) => {
                let _ = writeln!(
                    table,
                    "\nPaired Wilcoxon signed-rank test, {} vs {}, per-trial RMSE pooled over speeds: n_pairs = {}, statistic = {}, p = {:.3e} ({:?}){}.",
                    t.baseline,
                    t.candidate,
                    t.n_pairs,
                    w.statistic,
                    w.p_value,
                    w.method,
                    t.paper_p_value.map_or(String::new(), |p| format!(
                        "; the paper reports p = {p:.1e}"
                    ))
                );
            }
            None => {
                let _ = writeln!(
                    table,
                    "\nPaired Wilcoxon test {} vs {}: not computed ({}).",
                    t.baseline,
                    t.candidate,
                    t.wilcoxon_error.as_deref().unwrap_or("no pairs")
                );
            }
        }
    }
    md.push_str(&table);
    let failures: Vec<_> = results.iter().filter(|r| r.status == "failed").collect();
    if !failures.is_empty() {
        let _ = writeln!(md, "\n## Failed trials\n");
        for r in failures {
            let _ = writeln!(
                md,
                "- trial {} ({} at {} cm/s): {}",
                r.spec.index,
                r.spec.controller_name,
                r.spec.flow_speed_cm_s,
                r.failure.as_deref().unwrap_or("")
            );
        }
    }
    if !figure_files.is_empty() {
        let _ = writeln!(md, "\n## Figures\n");
        for f in figure_files
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "png"))
        {
            if let Some(file) = f.file_name() {
                let _ = writeln!(md, "![{0}]({0})", file.to_string_lossy());
            }
        }
    }
    for e in figure_errors.iter().chain(record_errors) {
        let _ = writeln!(md, "\nWarning: {e}");
    }
    write(out_dir.join("report.md"), &md)?;
    let summary = serde_json::json!({
        "scenario": s.name,
        "complete": complete,
        "cancelled": cancelled,
        "flowtank_version": env!("CARGO_PKG_VERSION"),
        "seeds": { "base": s.seeds.base },
        "scenario_text": campaign.scenario.text,
        "resolved": {
            "controllers": campaign.controllers.iter().map(|c| serde_json::json!({
                "name": c.name,
                "gains": format!("{:?}", c.gains),
                "reference": c.reference,
                "rhythm": c.rhythm,
                "dt_s": c.settings.dt_s,
                "derivative_filter_s": c.settings.derivative_filter_s,
                "command_limits": c.settings.limits,
            })).collect::<Vec<_>>(),
            "body": s.body,
            "pneumatics": s.pneumatics,
            "sensor_bend": s.sensor.bend,
            "sensor_force_torque": s.sensor.force_torque,
            "rigid": s.rigid,
            "flow_speeds_cm_s": s.flow.speeds_cm_s,
            "water": s.flow.water,
            "rom": s.flow.rom,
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
        "comparisons": tests,
        "figures": figure_files,
        "warnings": figure_errors.iter().chain(record_errors).collect::<Vec<_>>(),
    });
    write(
        out_dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary)?,
    )?;
    Ok(Report { summary, table })
}

fn write(path: PathBuf, text: &str) -> anyhow::Result<()> {
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
}
