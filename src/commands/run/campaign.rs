//! The trials of a campaign (the paper's, or any scenario's) on worker threads, with progress
//! bars, Ctrl-C handling, and the report: summary.json, trials.csv, report.md, figures (PNG,
//! SVG) and one MCAP recording per trial.

use super::super::plumbing::{bar_style, cancel_on_ctrl_c, requested_threads};
use super::super::print_json;
use crate::cli::RunArgs;
use anyhow::Context;
use flowtank::campaign::journal::Journal;
use flowtank::campaign::{Campaign, TrialResult, TrialSpec};
use flowtank::record::{RecordError, TrialRecorder};
use flowtank::report::outputs::{OutputError, write_outputs, write_progress};
use flowtank_cosim::{Observer, Tick};
use flowtank_seam::FieldFrame;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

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
            self.give_up(e);
        }
    }

    fn wants_flow_field(&self, time_s: f64) -> bool {
        self.recorder
            .as_ref()
            .is_some_and(|r| r.wants_flow_field(time_s))
    }

    fn flow_field(&mut self, time_s: f64, field: &FieldFrame) {
        if let Some(r) = &mut self.recorder
            && let Err(e) = r.record_flow_field(time_s, field)
        {
            self.give_up(e);
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// Removes what an earlier run left in `recordings/` that would lie beside this run's
/// results: a new run removes every trial's file; a resume removes the `.partial` recordings
/// of trials killed mid-way (they are run again, and a partial MCAP has no summary a reader
/// can open).
fn remove_stale_recordings(dir: &Path, resuming: bool) -> anyhow::Result<()> {
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))?;
    for entry in entries {
        let path = entry
            .with_context(|| format!("cannot read {}", dir.display()))?
            .path();
        let Some(file) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let stale = file.starts_with("trial-") && (!resuming || file.ends_with(".partial"));
        if stale {
            std::fs::remove_file(&path)
                .with_context(|| format!("cannot remove the stale {}", path.display()))?;
        }
    }
    Ok(())
}

impl RunObserver<'_> {
    /// A write failed (a full disk): the trial goes on without its recording, which is removed
    /// rather than left half-written.
    fn give_up(&mut self, e: RecordError) {
        if let Some(r) = self.recorder.take() {
            r.discard();
        }
        self.record_error = Some(e);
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

/// Runs every trial of `campaign` that `prior` (the results a journal kept, by index) lacks
/// and writes the outputs of all of them into `out_dir`. Each trial's result goes to the
/// journal the moment it finishes and trials.csv and summary.json follow ([`Views`]), so that
/// a killed run keeps every finished trial (`flowtank run --resume`). A write that fails (a
/// full disk) marks its trial (`recording_error`) and the run (not complete) and is said in
/// one line; everything else is kept.
pub fn run(
    campaign: &Campaign,
    args: &RunArgs,
    name: &str,
    out_dir: &Path,
    prior: Vec<TrialResult>,
) -> anyhow::Result<ExitCode> {
    super::super::plumbing::writable_dir(out_dir)?;
    std::fs::create_dir_all(out_dir)
        .with_context(|| format!("cannot create the output folder {}", out_dir.display()))?;
    let journal = Journal::in_folder(out_dir);
    journal.start(&campaign.scenario.loaded.text, args.resume.is_some())?;
    let outputs = campaign.scenario.scenario().outputs.clone();
    let record_dir = out_dir.join("recordings");
    if outputs.mcap {
        std::fs::create_dir_all(&record_dir)
            .with_context(|| format!("cannot create {}", record_dir.display()))?;
        remove_stale_recordings(&record_dir, args.resume.is_some())?;
    }
    let cancel = cancel_on_ctrl_c();
    // a lattice already uses every core (rayon) or the GPU: its trials run one at a time
    let threads = if campaign.scenario.lattice.is_some() {
        1
    } else {
        requested_threads(args.threads).min(campaign.trials.len().max(1))
    };
    let progress = if args.json {
        MultiProgress::with_draw_target(ProgressDrawTarget::hidden())
    } else {
        MultiProgress::new()
    };
    let overall = progress.add(ProgressBar::new(campaign.trials.len() as u64));
    overall.set_style(bar_style(
        "{prefix:>8} [{bar:40}] {pos}/{len} trials  {elapsed_precise} (ETA {eta})",
    ));
    overall.set_prefix("campaign");
    let trial_style = bar_style("{prefix:>8} [{bar:40}] {msg}");
    let p = &campaign.scenario.scenario().protocol;
    let trial_length_ds = ((p.warmup.max_s + p.closed_loop_s) * 10.0) as u64;
    let next = AtomicUsize::new(0);
    let mut slots: Vec<Option<TrialResult>> = vec![None; campaign.trials.len()];
    for r in prior {
        if let Some(slot) = slots.get_mut(r.spec.index) {
            *slot = Some(r);
        }
    }
    overall.set_position(slots.iter().flatten().count() as u64);
    let results: Mutex<Vec<Option<TrialResult>>> = Mutex::new(slots);
    let write_errors: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let views = Mutex::new(Views::default());
    let version = env!("CARGO_PKG_VERSION");
    std::thread::scope(|scope| {
        for worker in 0..threads {
            let (campaign, cancel, next, results, write_errors, views, journal) = (
                campaign,
                &cancel,
                &next,
                &results,
                &write_errors,
                &views,
                &journal,
            );
            let (progress, overall, trial_style, outputs, record_dir, name) = (
                &progress,
                &overall,
                &trial_style,
                &outputs,
                &record_dir,
                name,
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
                    let done = results
                        .lock()
                        .map(|r| r.get(i).is_some_and(Option::is_some))
                        .unwrap_or(false);
                    if done {
                        continue;
                    }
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
                            ("scenario".to_owned(), name.to_owned()),
                            ("flowtank_version".to_owned(), version.to_owned()),
                            (
                                "trial".to_owned(),
                                serde_json::to_string(spec).unwrap_or_default(),
                            ),
                        ]);
                        TrialRecorder::create(
                            &record_dir.join(format!("{}.mcap", slug(spec))),
                            outputs.signal_rate_hz,
                            outputs.scene_rate_hz,
                            outputs.snapshot_rate_hz,
                            metadata,
                        )
                        .map(Some)
                    } else {
                        Ok(None)
                    };
                    let (recorder, mut errors) = match recorder {
                        Ok(r) => (r, Vec::new()),
                        Err(e) => (None, vec![e.to_string()]),
                    };
                    let mut observer = RunObserver {
                        bar: bar.clone(),
                        cancel,
                        recorder,
                        record_error: None,
                        ticks: 0,
                    };
                    let mut result = campaign.run_trial(spec, &mut observer);
                    if let Some(e) = observer.record_error.take() {
                        errors.push(format!("{e} (the recording was not kept)"));
                    }
                    if let Some(r) = observer.recorder.take()
                        && let Err(e) = r.finish()
                    {
                        errors.push(format!("{e} (the recording was not kept)"));
                    }
                    if !errors.is_empty() {
                        result.recording_error = Some(errors.join("; "));
                    }
                    bar.finish_and_clear();
                    overall.inc(1);
                    if let Ok(mut r) = results.lock()
                        && let Ok(mut w) = write_errors.lock()
                    {
                        w.extend(errors);
                        r[i] = Some(result);
                        // the views first, the journal last: a trial in the journal is in
                        // trials.csv too (unless `Views` skipped a rewrite)
                        if let Ok(mut v) = views.lock()
                            && v.due()
                        {
                            let started = Instant::now();
                            let so_far: Vec<TrialResult> = r.iter().flatten().cloned().collect();
                            if let Err(e) = v.write(campaign, &so_far, out_dir, &w, started) {
                                w.push(e.to_string());
                            }
                        }
                        if let Some(done) = &r[i]
                            && let Err(e) = journal.record(done)
                        {
                            w.push(format!("{e} (a resume will run this trial again)"));
                        }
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
    let write_errors = write_errors.into_inner().unwrap_or_default();
    let report = match write_outputs(campaign, &results, out_dir, cancelled, &write_errors) {
        Ok(r) => r,
        Err(e) => {
            for w in &write_errors {
                eprintln!("warning: {w}");
            }
            return Err(e.into());
        }
    };
    if args.json {
        print_json(&report.summary)?;
    } else {
        print!("{}", report.table);
        println!("outputs in {}", out_dir.display());
    }
    for e in &write_errors {
        eprintln!("warning: {e}");
    }
    let failed = results.iter().filter(|r| r.status == "failed").count();
    Ok(if cancelled {
        ExitCode::from(130)
    } else if failed > 0 || !write_errors.is_empty() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// trials.csv and summary.json while the run goes on, rewritten (atomically) after a trial
/// finishes, so that a killed run keeps them with every trial finished before (the journal
/// holds each one as well). Rewriting is whole-file, so its cost grows with the campaign: it
/// is skipped while less than ten times the last rewrite's time has passed since it, which
/// keeps it under a tenth of the run (every trial, for trials that take longer than that).
#[derive(Default)]
struct Views {
    last: Option<(Instant, Duration)>,
}

impl Views {
    /// Whether a rewrite is due now (the results are gathered only then).
    fn due(&self) -> bool {
        self.last.is_none_or(|(at, cost)| at.elapsed() >= cost * 10)
    }

    fn write(
        &mut self,
        campaign: &Campaign,
        so_far: &[TrialResult],
        out_dir: &Path,
        warnings: &[String],
        started: Instant,
    ) -> Result<(), OutputError> {
        let written = write_progress(campaign, so_far, out_dir, warnings);
        // the cost counts gathering the results too
        self.last = Some((Instant::now(), started.elapsed()));
        written
    }
}
