//! `flowtank sweep plan | run | status`: a scenario's `[sweep]` planned into hashed units
//! (`flowtank::sweep`), run by worker processes here or by a batch job's array tasks, and
//! their state read back from the folder.

pub mod slurm;

use super::plumbing::{bar_style, cancel_on_ctrl_c, requested_threads};
use super::print_json;
use crate::cli::{RunArgs, SweepGatherArgs, SweepPlanArgs, SweepRunArgs, SweepStatusArgs};
use anyhow::Context;
use flowtank::campaign::journal::Journal;
use flowtank::scenario::LoadedScenario;
use flowtank::sweep::units::host_name;
use flowtank::sweep::{Plan, SweepDir, UnitRecord, UnitState};
use indicatif::ProgressBar;
use std::path::PathBuf;
use std::process::{Command, ExitCode, Stdio};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// `flowtank sweep plan SCENARIO --out DIR`.
pub fn plan(args: &SweepPlanArgs) -> anyhow::Result<ExitCode> {
    let loaded = LoadedScenario::from_file(&args.scenario)?;
    let started = Instant::now();
    let plan = Plan::new(&loaded)?;
    let planning_s = started.elapsed().as_secs_f64();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-sweep", plan.scenario_name)));
    let dir = SweepDir::create(&out, plan, loaded).map_err(anyhow::Error::msg)?;
    let plan = &dir.plan;
    let mut costs: Vec<f64> = plan.units.iter().map(|u| u.estimated_s).collect();
    costs.sort_by(f64::total_cmp);
    let median = costs.get(costs.len() / 2).copied().unwrap_or(0.0);
    if args.json {
        print_json(&serde_json::json!({
            "dir": out.display().to_string(),
            "units": plan.units.len(),
            "trials": plan.trials,
            "axes": plan.axes.iter().map(|a| serde_json::json!({
                "keys": a.keys, "values": a.values.len()
            })).collect::<Vec<_>>(),
            "estimated_total_s": plan.estimated_total_s,
            "estimated_unit_s": {
                "min": costs.first(), "median": median, "max": costs.last()
            },
            "estimate_basis": plan.estimate_basis,
            "planning_s": planning_s,
        }))?;
    } else {
        println!(
            "{} units ({} trials) over {} axes:",
            plan.units.len(),
            plan.trials,
            plan.axes.len()
        );
        for a in &plan.axes {
            println!("  {} ({} values)", a.keys.join(" + "), a.values.len());
        }
        println!(
            "estimated {} per unit (median; {} to {}), {} in all on one worker ({})",
            duration(median),
            duration(costs.first().copied().unwrap_or(0.0)),
            duration(costs.last().copied().unwrap_or(0.0)),
            duration(plan.estimated_total_s),
            plan.estimate_basis
        );
        println!(
            "plan in {} (run: flowtank sweep run {})",
            out.display(),
            out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `1h 02m`, `3m 20s`, `12.0 s`.
fn duration(s: f64) -> String {
    if s >= 3600.0 {
        format!(
            "{}h {:02}m",
            (s / 3600.0) as u64,
            ((s % 3600.0) / 60.0) as u64
        )
    } else if s >= 60.0 {
        format!("{}m {:02}s", (s / 60.0) as u64, (s % 60.0) as u64)
    } else {
        format!("{s:.1} s")
    }
}

/// `A..B` (inclusive) as a range of unit indices within `count`.
fn unit_range(text: &str, count: usize) -> anyhow::Result<std::ops::RangeInclusive<usize>> {
    let (a, b) = text
        .split_once("..")
        .with_context(|| format!("--units {text}: write a range A..B (inclusive)"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<usize>()
            .with_context(|| format!("--units {text}: `{v}` is not a unit index"))
    };
    let (a, b) = (parse(a)?, parse(b)?);
    if a > b || b >= count {
        anyhow::bail!(
            "--units {text}: the plan has units 0 to {}",
            count.saturating_sub(1)
        );
    }
    Ok(a..=b)
}

/// `flowtank sweep run DIR [--unit N | --units A..B]`.
pub fn run(args: &SweepRunArgs) -> anyhow::Result<ExitCode> {
    let dir = SweepDir::open(&args.dir).map_err(anyhow::Error::msg)?;
    if let Some(index) = args.unit {
        return run_unit(&dir, index, args);
    }
    let (cancelled, summary) = run_units(&dir, args)?;
    if args.json {
        print_json(&summary.json(&dir))?;
    } else {
        println!("{}", summary.line());
        for (index, error) in summary.failed.iter().take(10) {
            println!("  unit {index} failed: {error}");
        }
    }
    Ok(summary.exit_code(cancelled))
}

/// Runs the units of `args.units` (all without) that are not finished, in worker processes,
/// a progress bar unless `args.json`; returns whether Ctrl-C cancelled the run and the units'
/// states after it.
pub(crate) fn run_units(dir: &SweepDir, args: &SweepRunArgs) -> anyhow::Result<(bool, Summary)> {
    let _ = dir.remove_stale_partials();
    let count = dir.plan.units.len();
    let range = match &args.units {
        Some(text) => unit_range(text, count)?,
        None => 0..=count.saturating_sub(1),
    };
    let todo: Vec<usize> = range
        .filter(|&i| !matches!(dir.state(i), UnitState::Finished(_)))
        .collect();
    let cores = requested_threads(None);
    let lattice = dir.scenario.scenario.flow.model == flowtank::scenario::FlowModelKind::Lbm;
    let jobs = args
        .jobs
        .unwrap_or(if lattice { 1 } else { cores })
        .clamp(1, todo.len().max(1));
    let threads = args.threads.unwrap_or((cores / jobs).max(1));
    let exe = std::env::current_exe().context("cannot find the flowtank executable")?;
    let cancel = cancel_on_ctrl_c();
    let bar = if args.json {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(todo.len() as u64)
    };
    bar.set_style(bar_style(
        "   sweep [{bar:40}] {pos}/{len} units  {elapsed_precise} (ETA {eta})",
    ));
    let mut queue = todo.iter().copied();
    let mut running: Vec<(usize, std::process::Child)> = Vec::new();
    loop {
        while running.len() < jobs && !cancel.load(Ordering::Relaxed) {
            let Some(index) = queue.next() else { break };
            let mut command = Command::new(&exe);
            command
                .arg("sweep")
                .arg("run")
                .arg(&dir.dir)
                .arg("--unit")
                .arg(index.to_string())
                .arg("--threads")
                .arg(threads.to_string())
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(Stdio::null());
            if let Some(b) = args.backend {
                command.arg("--backend").arg(backend_word(b));
            }
            let child = command
                .spawn()
                .with_context(|| format!("cannot start the worker of unit {index}"))?;
            running.push((index, child));
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
        let mut k = 0;
        while k < running.len() {
            if running[k].1.try_wait()?.is_some() {
                running.swap_remove(k);
                bar.inc(1);
            } else {
                k += 1;
            }
        }
    }
    bar.finish_and_clear();
    Ok((cancel.load(Ordering::Relaxed), summarise(dir)))
}

pub(crate) fn backend_word(b: flowtank_fsi::lbm::BackendChoice) -> &'static str {
    use flowtank_fsi::lbm::BackendChoice;
    match b {
        BackendChoice::Cpu => "cpu",
        BackendChoice::Gpu => "gpu",
        BackendChoice::Auto => "auto",
    }
}

/// Runs one unit in a fresh partial folder and renames it into place when it ends.
fn run_unit(dir: &SweepDir, index: usize, args: &SweepRunArgs) -> anyhow::Result<ExitCode> {
    if let UnitState::Finished(_) = dir.state(index) {
        if !args.json {
            println!("unit {index} is finished already");
        }
        return Ok(ExitCode::SUCCESS);
    }
    let text = dir.unit_text(index).map_err(anyhow::Error::msg)?;
    let hash = dir.plan.units[index].hash.clone();
    let partial = dir.partial_dir(index).map_err(anyhow::Error::msg)?;
    let scenario = partial.join("scenario.toml");
    std::fs::write(&scenario, &text)
        .with_context(|| format!("cannot write {}", scenario.display()))?;
    let started = Instant::now();
    let run_args = RunArgs {
        scenario: Some(scenario),
        out: Some(partial.clone()),
        threads: args.threads,
        json: true,
        backend: args.backend,
        resume: None,
    };
    let outcome = super::run::run(&run_args);
    let host = std::env::var("SLURMD_NODENAME")
        .ok()
        .or_else(|| Some(host_name()));
    let mut record = UnitRecord {
        index,
        hash,
        status: "finished".into(),
        error: None,
        failed_trials: 0,
        wall_s: started.elapsed().as_secs_f64(),
        host,
    };
    match outcome {
        Ok(code) if code == ExitCode::from(130) => {
            // interrupted: nothing of it counts; the next run starts it again
            let _ = std::fs::remove_dir_all(&partial);
            return Ok(code);
        }
        Ok(_) => {
            let results = Journal::in_folder(&partial).results().unwrap_or_default();
            record.failed_trials = results.iter().filter(|r| r.status == "failed").count();
        }
        Err(e) => {
            record.status = "failed".into();
            record.error = Some(format!("{e:#}"));
        }
    }
    dir.finish(index, &partial, &record)
        .map_err(anyhow::Error::msg)?;
    if let Some(e) = &record.error {
        eprintln!("unit {index} failed: {e}");
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// The units by state.
pub(crate) struct Summary {
    pub finished: usize,
    pub failed: Vec<(usize, String)>,
    pub missing: Vec<usize>,
}

fn summarise(dir: &SweepDir) -> Summary {
    let mut s = Summary {
        finished: 0,
        failed: Vec::new(),
        missing: Vec::new(),
    };
    for i in 0..dir.plan.units.len() {
        match dir.state(i) {
            UnitState::Finished(_) => s.finished += 1,
            UnitState::Failed(r) => s.failed.push((i, r.error.unwrap_or_default())),
            UnitState::Missing => s.missing.push(i),
        }
    }
    s
}

/// `0..3, 7, 9..12` of sorted indices.
fn ranges(indices: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut k = 0;
    while k < indices.len() {
        let start = indices[k];
        let mut end = start;
        while k + 1 < indices.len() && indices[k + 1] == end + 1 {
            k += 1;
            end = indices[k];
        }
        out.push(if end == start {
            start.to_string()
        } else {
            format!("{start}..{end}")
        });
        k += 1;
    }
    out.join(", ")
}

impl Summary {
    /// 130 after Ctrl-C, 0 when every unit finished, 1 otherwise.
    pub(crate) fn exit_code(&self, cancelled: bool) -> ExitCode {
        if cancelled {
            ExitCode::from(130)
        } else if self.failed.is_empty() && self.missing.is_empty() {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        }
    }

    pub(crate) fn line(&self) -> String {
        format!(
            "{} units: {} finished, {} failed, {} missing",
            self.finished + self.failed.len() + self.missing.len(),
            self.finished,
            self.failed.len(),
            self.missing.len()
        )
    }

    pub(crate) fn json(&self, dir: &SweepDir) -> serde_json::Value {
        serde_json::json!({
            "dir": dir.dir.display().to_string(),
            "units": dir.plan.units.len(),
            "finished": self.finished,
            "failed": self.failed.iter().map(|(i, e)| serde_json::json!({"unit": i, "error": e})).collect::<Vec<_>>(),
            "missing": self.missing,
        })
    }
}

/// `flowtank sweep status DIR`.
pub fn status(args: &SweepStatusArgs) -> anyhow::Result<ExitCode> {
    let dir = SweepDir::open(&args.dir).map_err(anyhow::Error::msg)?;
    let summary = summarise(&dir);
    if args.json {
        print_json(&summary.json(&dir))?;
        return Ok(ExitCode::SUCCESS);
    }
    println!("{}", summary.line());
    for (index, error) in &summary.failed {
        println!("  unit {index} failed: {error}");
    }
    if !summary.missing.is_empty() {
        println!("  missing: {}", ranges(&summary.missing));
    }
    let rerun: Vec<usize> = summary
        .failed
        .iter()
        .map(|f| f.0)
        .chain(summary.missing.iter().copied())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    if !rerun.is_empty() {
        println!(
            "run the rest here: flowtank sweep run {d} (finished units are skipped); on SLURM: \
             flowtank sweep slurm {d} --missing --submit",
            d = dir.dir.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `flowtank sweep gather DIR [--out OUT] [--partial]`.
pub fn gather(args: &SweepGatherArgs) -> anyhow::Result<ExitCode> {
    let dir = SweepDir::open(&args.dir).map_err(anyhow::Error::msg)?;
    let gathered =
        flowtank::sweep::gather::Gathered::read(&dir, args.partial).map_err(anyhow::Error::msg)?;
    let out = args.out.clone().unwrap_or_else(|| dir.dir.join("gathered"));
    let written = gathered.write(&out).map_err(anyhow::Error::msg)?;
    if args.json {
        print_json(&serde_json::json!({
            "out": out.display().to_string(),
            "files": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        }))?;
    } else {
        println!("gathered into {} ({} files)", out.display(), written.len());
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_lists_read_as_ranges() {
        assert_eq!(ranges(&[0, 1, 2, 5, 7, 8]), "0..2, 5, 7..8");
        assert_eq!(ranges(&[]), "");
    }

    #[test]
    fn unit_ranges_are_inclusive_and_bounded_by_the_plan() {
        assert_eq!(unit_range("2..4", 10).unwrap(), 2..=4);
        assert!(unit_range("4..2", 10).is_err());
        assert!(unit_range("0..10", 10).is_err());
        assert!(unit_range("a..2", 10).is_err());
    }
}
