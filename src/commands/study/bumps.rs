//! `flowtank study bumps [SCENARIO]`: the bump study ([`flowtank::campaign::bumps_study`]).
//! Plans the trials (open loop and each controller, per flow model and speed), runs them (the
//! reduced-order trials in parallel, the lattice ones one at a time: a lattice already uses
//! every core), appends each finished trial to `trials.jsonl` as it ends (a killed study
//! keeps them), then writes bumps.csv, bumps.json, report.md and the figure.

use super::super::plumbing::{
    bar_style, cancel_on_ctrl_c, output_dir, requested_threads, writable_dir,
};
use super::super::print_json;
use crate::cli::BumpsArgs;
use anyhow::{Context, bail};
use flowtank::campaign::bumps_study::{BumpStudy, StudySummary, StudyTrial, summarise};
use flowtank::campaign::journal::write_atomically;
use flowtank::report::outputs::mean_std;
use flowtank::report::{BumpPoint, bumps_figure};
use flowtank::scenario::{FlowModelKind, LoadedScenario};
use flowtank_cosim::Observer;
use indicatif::{ProgressBar, ProgressDrawTarget};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Stops a trial when Ctrl-C was pressed.
struct CancelObserver<'a>(&'a AtomicBool);

impl Observer for CancelObserver<'_> {
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// The flow models of `--flows`, or the scenario's own and, for a lattice scenario, the
/// reduced-order flow beside it.
fn flows(args: &BumpsArgs, loaded: &LoadedScenario) -> anyhow::Result<Vec<FlowModelKind>> {
    let Some(list) = &args.flows else {
        return Ok(match loaded.scenario.flow.model {
            FlowModelKind::Lbm => vec![FlowModelKind::Rom, FlowModelKind::Lbm],
            other => vec![other],
        });
    };
    let mut out = Vec::new();
    for name in list {
        let kind = match name.trim() {
            "rom" => FlowModelKind::Rom,
            "lbm" => FlowModelKind::Lbm,
            other => bail!("--flows {other}: not a flow model (rom, lbm)"),
        };
        if out.contains(&kind) {
            bail!("--flows names {} twice", name.trim());
        }
        out.push(kind);
    }
    if out.is_empty() {
        bail!("--flows is empty: name rom, lbm or both");
    }
    Ok(out)
}

/// The study's options in bumps.json.
#[derive(Serialize)]
struct Options<'a> {
    scenario: &'a str,
    flows: Vec<&'static str>,
    trials: usize,
    complete: bool,
}

/// Runs the study; exit 130 when interrupted (what finished is written).
pub fn run(args: &BumpsArgs) -> anyhow::Result<ExitCode> {
    let loaded = match &args.scenario {
        Some(path) => LoadedScenario::from_file(path)?,
        None => LoadedScenario::paper_campaign()?,
    };
    let kinds = flows(args, &loaded)?;
    let study = BumpStudy::plan(&loaded, &kinds, args.backend)?;
    let name = loaded
        .scenario
        .name
        .clone()
        .unwrap_or_else(|| "scenario".into());
    let out_dir = output_dir(args.out.as_deref(), &format!("{name}-bumps"));
    writable_dir(&out_dir)?;
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("cannot create the output folder {}", out_dir.display()))?;
    let journal_path = out_dir.join("trials.jsonl");
    let journal = Mutex::new(
        std::fs::File::create(&journal_path)
            .with_context(|| format!("cannot create {}", journal_path.display()))?,
    );
    let cancel = cancel_on_ctrl_c();
    let bar = if args.json {
        ProgressBar::with_draw_target(Some(study.jobs.len() as u64), ProgressDrawTarget::hidden())
    } else {
        ProgressBar::new(study.jobs.len() as u64)
    };
    bar.set_style(bar_style(
        "{prefix:>8} [{bar:40}] {pos}/{len} trials  {elapsed_precise} (ETA {eta})",
    ));
    bar.set_prefix("bumps");
    let slots: Mutex<Vec<Option<StudyTrial>>> = Mutex::new(vec![None; study.jobs.len()]);
    let journal_error: Mutex<Option<String>> = Mutex::new(None);
    let lattice = |i: usize| study.flows[study.jobs[i].flow].1.scenario.lattice.is_some();
    // the reduced-order trials in parallel first, then the lattice ones one at a time
    for (parallel, threads) in [(true, requested_threads(args.threads)), (false, 1)] {
        let queue: Vec<usize> = (0..study.jobs.len())
            .filter(|&i| lattice(i) != parallel)
            .collect();
        let next = AtomicUsize::new(0);
        std::thread::scope(|scope| {
            for _ in 0..threads.min(queue.len()).max(1) {
                let (study, queue, next, slots, journal, journal_error, bar, cancel) = (
                    &study,
                    &queue,
                    &next,
                    &slots,
                    &journal,
                    &journal_error,
                    &bar,
                    &cancel,
                );
                scope.spawn(move || {
                    while !cancel.load(Ordering::Relaxed) {
                        let Some(&i) = queue.get(next.fetch_add(1, Ordering::SeqCst)) else {
                            break;
                        };
                        let trial = study.run_job(&study.jobs[i], &mut CancelObserver(cancel));
                        if trial.result.status == "cancelled" {
                            break;
                        }
                        if let Err(e) = append(journal, &trial) {
                            let mut slot = journal_error.lock().unwrap_or_else(|p| p.into_inner());
                            slot.get_or_insert(format!("trials.jsonl: {e}"));
                        }
                        if let Ok(mut s) = slots.lock() {
                            s[i] = Some(trial);
                        }
                        bar.inc(1);
                    }
                });
            }
        });
    }
    bar.finish_and_clear();
    let trials: Vec<StudyTrial> = slots
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
        .into_iter()
        .flatten()
        .collect();
    let complete = trials.len() == study.jobs.len();
    let summary = summarise(&trials);
    let options = Options {
        scenario: &loaded.origin,
        flows: study.flows.iter().map(|f| f.0).collect(),
        trials: study.jobs.len(),
        complete,
    };
    let files = write_outputs(&out_dir, &options, &trials, &summary)?;
    if let Some(e) = journal_error
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
    {
        eprintln!(
            "warning: the trials journal could not be written ({e}); the outputs are complete"
        );
    }
    if args.json {
        #[derive(Serialize)]
        struct Out<'a> {
            options: &'a Options<'a>,
            summary: &'a StudySummary,
            files: Vec<String>,
        }
        print_json(&Out {
            options: &options,
            summary: &summary,
            files: files.iter().map(|f| f.display().to_string()).collect(),
        })?;
    } else {
        for (flow, campaign) in &study.flows {
            if let Some(backend) = campaign.backend() {
                println!("{flow}: lattice-Boltzmann backend {backend}");
            }
        }
        println!(
            "bump study of {}: {} of {} trials ({})",
            loaded.origin,
            trials.len(),
            study.jobs.len(),
            options.flows.join(", ")
        );
        for line in &summary.conclusion {
            println!("- {line}");
        }
        println!("written to {}", out_dir.display());
    }
    Ok(if complete {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(130)
    })
}

/// One finished trial as a JSON line, flushed.
fn append(journal: &Mutex<std::fs::File>, trial: &StudyTrial) -> std::io::Result<()> {
    #[derive(Serialize)]
    struct Line<'a> {
        flow: &'a str,
        drive: &'a str,
        #[serde(flatten)]
        result: &'a flowtank::campaign::TrialResult,
    }
    let mut text = serde_json::to_string(&Line {
        flow: trial.flow,
        drive: &trial.drive,
        result: &trial.result,
    })
    .map_err(std::io::Error::other)?;
    text.push('\n');
    let mut file = journal.lock().unwrap_or_else(|p| p.into_inner());
    file.write_all(text.as_bytes())?;
    file.flush()
}

/// The header of bumps.csv.
const CSV_HEADER: &str = "flow,drive,flow_speed_cm_s,repetition,status,rmse_rad,bump_harmonics,bump_residual_rms_rad,bump_band_power_rad2,bump_band_dominant_hz,bump_flapping_power_rad2,bump_flapping_dominant_hz,bump_modes,bump_strongest_hz,bump_strongest_amplitude_rad,failure,bump_note";

fn csv(trials: &[StudyTrial]) -> String {
    let f = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6e}"));
    let n = |v: Option<usize>| v.map_or(String::new(), |v| v.to_string());
    let q = |t: Option<&str>| format!("\"{}\"", t.unwrap_or_default().replace('"', "'"));
    let mut out = format!("{CSV_HEADER}\n");
    for t in trials {
        let (r, b) = (&t.result, &t.result.bumps);
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            t.flow,
            t.drive,
            r.spec.flow_speed_cm_s,
            r.spec.repetition,
            r.status,
            f(r.rmse_rad),
            n(b.bump_harmonics),
            f(b.bump_residual_rms_rad),
            f(b.bump_band_power_rad2),
            f(b.bump_band_dominant_hz),
            f(b.bump_flapping_power_rad2),
            f(b.bump_flapping_dominant_hz),
            n(b.bump_modes),
            f(b.bump_strongest_hz),
            f(b.bump_strongest_amplitude_rad),
            q(r.failure.as_deref()),
            q(b.bump_note.as_deref()),
        );
    }
    out
}

fn report(options: &Options<'_>, summary: &StudySummary, figure: Option<&str>) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# flowtank study bumps: {}\n", options.scenario);
    if !options.complete {
        let _ = writeln!(md, "**Incomplete:** the study was interrupted.\n");
    }
    let _ = writeln!(
        md,
        "The same body in open loop (the warm-up's command held), under each controller, in the flow models {}, at each speed. Per trial the envelope's residual after the reference's harmonics (as the campaign's bumps table); per condition the thinned errors' KDE lobes and Hartigan's dip. Each metric's variance is split between the drive, the speed and the flow model (main effects); a share of more than half decides what it follows.\n",
        options.flows.join(" and ")
    );
    let _ = writeln!(md, "## Conclusion\n");
    for line in &summary.conclusion {
        let _ = writeln!(md, "- {line}");
    }
    let _ = writeln!(md, "\n## Conditions\n");
    let _ = writeln!(
        md,
        "| flow | drive | U [cm/s] | trials | band power [1e-6 rad²] | dominant [Hz] | trials with a mode | lobes | dip p |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for c in &summary.conditions {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.flow,
            c.drive,
            c.flow_speed_cm_s,
            c.trials,
            mean_std(c.band_power_rad2.as_ref(), 1e6, 2),
            mean_std(c.band_dominant_hz.as_ref(), 1.0, 3),
            c.trials_with_modes,
            c.lobes
                .as_ref()
                .map_or("-".to_owned(), |l| l.lobe_count.to_string()),
            c.lobes
                .as_ref()
                .map_or("-".to_owned(), |l| format!("{:.3}", l.dip_p_value)),
        );
    }
    if let Some(png) = figure {
        let _ = writeln!(md, "\n![{png}]({png})");
    }
    md
}

fn write_outputs(
    dir: &Path,
    options: &Options<'_>,
    trials: &[StudyTrial],
    summary: &StudySummary,
) -> anyhow::Result<Vec<std::path::PathBuf>> {
    let mut files = Vec::new();
    let write = |file: &str, bytes: &[u8], files: &mut Vec<std::path::PathBuf>| {
        let path = dir.join(file);
        write_atomically(&path, bytes)
            .with_context(|| format!("cannot write {}", path.display()))?;
        files.push(path);
        anyhow::Ok(())
    };
    write("bumps.csv", csv(trials).as_bytes(), &mut files)?;
    #[derive(Serialize)]
    struct Json<'a> {
        options: &'a Options<'a>,
        summary: &'a StudySummary,
    }
    write(
        "bumps.json",
        serde_json::to_string_pretty(&Json { options, summary })?.as_bytes(),
        &mut files,
    )?;
    let points: Vec<BumpPoint> = summary
        .conditions
        .iter()
        .filter_map(|c| {
            Some(BumpPoint {
                flow: c.flow.clone(),
                drive: c.drive.clone(),
                flow_speed_cm_s: c.flow_speed_cm_s,
                band_power_rad2: c.band_power_rad2.as_ref()?.mean,
                dominant_hz: c.band_dominant_hz.as_ref()?.mean,
            })
        })
        .filter(|p| p.band_power_rad2 > 0.0)
        .collect();
    let figure = if points.is_empty() {
        None
    } else {
        match bumps_figure(&points, &dir.join("bumps")) {
            Ok(paths) => {
                files.extend(paths);
                Some("bumps.png")
            }
            Err(e) => {
                eprintln!("warning: {e}");
                None
            }
        }
    };
    write(
        "report.md",
        report(options, summary, figure).as_bytes(),
        &mut files,
    )?;
    Ok(files)
}
