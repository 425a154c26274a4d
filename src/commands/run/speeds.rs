//! What the channel-flow studies (the 2D mid-plane, [`super::channel`], and the 3D tank,
//! [`super::channel3d`]) share: the loop over the flow speeds with its worker pool, Ctrl-C and
//! `summary.json`, a speed's progress bar, the snapshot clock and the force-sample stride.

use super::super::plumbing::{bar_style, cancel_on_ctrl_c, requested_threads};
use super::super::print_json;
use crate::cli::RunArgs;
use anyhow::Context;
use flowtank::scenario::CheckedScenario;
use indicatif::{ProgressBar, ProgressDrawTarget};
use serde::Serialize;
use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// One speed's record in `summary.json`.
pub(super) trait SpeedOutcome: Serialize {
    /// Whether the speed failed (diverged, or a device error).
    fn failed(&self) -> bool;
}

/// Runs `speed(v, record_dir, cancel)` for each flow speed of the scenario on the requested
/// worker threads (stopping at Ctrl-C), writes `summary.json` (`kind`, whether it is
/// incomplete, the threads, the lattice's backend and adapter, every speed's record) and
/// prints it as JSON or through `table`. Exit 130 when cancelled, 1 when a speed failed.
pub(super) fn run_speeds<R: SpeedOutcome + Send>(
    checked: &CheckedScenario,
    args: &RunArgs,
    name: &str,
    out_dir: &Path,
    kind: &str,
    speed: impl Fn(f64, &Path, &AtomicBool) -> anyhow::Result<R> + Sync,
    table: impl Fn(&[R]),
) -> anyhow::Result<ExitCode> {
    let record_dir = out_dir.join("recordings");
    super::super::plumbing::writable_dir(&record_dir)?;
    std::fs::create_dir_all(&record_dir)
        .with_context(|| format!("cannot create the output folder {}", record_dir.display()))?;
    let cancel = cancel_on_ctrl_c();
    let threads = requested_threads(args.threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the worker threads")?;
    let mut results = Vec::new();
    for &v in &checked.scenario().flow.speeds_cm_s {
        if cancel.load(Ordering::Relaxed) {
            break;
        }
        results.push(pool.install(|| speed(v, &record_dir, &cancel))?);
    }
    let cancelled = cancel.load(Ordering::Relaxed);
    let lattice = checked.lattice.as_ref();
    let summary = serde_json::json!({
        "scenario": name,
        "kind": kind,
        "incomplete": cancelled,
        "threads": threads,
        "backend": lattice.map(|l| l.description.clone()),
        "adapter": lattice.and_then(|l| l.adapter.clone()),
        "speeds": results,
    });
    let summary_path = out_dir.join("summary.json");
    std::fs::write(&summary_path, serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("cannot write {}", summary_path.display()))?;
    if args.json {
        print_json(&summary)?;
    } else {
        table(&results);
        println!("outputs in {}", out_dir.display());
    }
    Ok(if cancelled {
        ExitCode::from(130)
    } else if results.iter().any(SpeedOutcome::failed) {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// A speed's progress bar over `total_steps` (hidden under `--json`), prefixed `prefix`.
pub(super) fn progress_bar(hidden: bool, prefix: String, total_steps: u64) -> ProgressBar {
    let bar = if hidden {
        ProgressBar::with_draw_target(Some(total_steps), ProgressDrawTarget::hidden())
    } else {
        ProgressBar::new(total_steps)
    };
    bar.set_style(bar_style(
        "{prefix:>10} [{bar:40}] {percent:>3}%  {elapsed_precise} (ETA {eta})  {msg}",
    ));
    bar.set_prefix(prefix);
    bar
}

/// Every how many lattice steps of `dt_s` a force sample falls at `signal_rate_hz` (never
/// for a rate of 0).
pub(super) fn force_stride(signal_rate_hz: f64, dt_s: f64) -> u64 {
    if signal_rate_hz > 0.0 {
        ((1.0 / (signal_rate_hz * dt_s)).round() as u64).max(1)
    } else {
        u64::MAX
    }
}

/// Snapshots on the clock `k / rate` (the first step at or after it), so that their times do
/// not drift with the rounding of `dt`; a rate of 0 never fires.
#[derive(Debug, Clone, Copy)]
pub(super) struct SnapshotClock {
    period_s: f64,
    /// The index of the next snapshot (0 is taken at the start).
    pub(super) next: u64,
    dt_s: f64,
}

impl SnapshotClock {
    pub(super) fn new(rate_hz: f64, dt_s: f64) -> Self {
        Self {
            period_s: if rate_hz > 0.0 {
                1.0 / rate_hz
            } else {
                f64::INFINITY
            },
            next: 1,
            dt_s,
        }
    }

    /// The step of the next snapshot.
    pub(super) fn next_step(&self) -> u64 {
        let t = self.next as f64 * self.period_s - 0.5 * self.dt_s;
        if t.is_finite() {
            (t / self.dt_s).ceil().max(1.0) as u64
        } else {
            u64::MAX
        }
    }
}
