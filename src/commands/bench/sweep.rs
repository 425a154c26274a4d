//! `flowtank bench sweep`: the local sweep runner's speed-up over one worker on a sweep of
//! short reduced-order units (the embedded paper campaign, one repetition of 10 s after a 1 s
//! warm-up at 22.7 cm/s, over `--steps` seeds, default 8 units of 2 trials), with the CPU
//! utilisation of its worker processes and a check that both runs give the same numbers.

use super::print_json;
use crate::cli::BenchArgs;
use anyhow::{Context, bail};
use flowtank::scenario::PAPER_CAMPAIGN;
use std::path::Path;
use std::process::{Command, ExitCode, Stdio};
use std::time::Instant;

/// CPU seconds of this process's finished children (the worker processes).
fn children_cpu_s() -> f64 {
    use nix::sys::resource::{UsageWho, getrusage};
    getrusage(UsageWho::RUSAGE_CHILDREN).map_or(0.0, |u| {
        let t = |v: nix::sys::time::TimeVal| v.tv_sec() as f64 + v.tv_usec() as f64 * 1e-6;
        t(u.user_time()) + t(u.system_time())
    })
}

/// The benchmark's scenario: the paper's campaign cut short, with `units` seeds as its axis.
fn scenario(units: usize) -> anyhow::Result<String> {
    let mut text = PAPER_CAMPAIGN.to_owned();
    for (from, to) in [
        ("trials_per_condition = 5", "trials_per_condition = 1"),
        ("closed_loop_s = 30.0", "closed_loop_s = 10.0"),
        (
            "rmse_window_s = [10.0, 30.0]",
            "rmse_window_s = [2.0, 10.0]",
        ),
        ("min_s = 10.0 ", "min_s = 1.0 "),
        ("max_s = 10.0", "max_s = 1.0"),
        ("mcap = true", "mcap = false"),
        ("figures = true", "figures = false"),
    ] {
        if !text.contains(from) {
            bail!("bench sweep: the embedded campaign no longer has `{from}`");
        }
        text = text.replacen(from, to, 1);
    }
    Ok(format!(
        "{text}\n[sweep]\n\"seeds.base\" = {{ from = 1, to = {units}, step = 1 }}\n\
         \"flow.speeds_cm_s\" = [[22.7]]\n"
    ))
}

/// Runs `flowtank sweep run DIR --jobs J --threads 1`; wall and children's CPU seconds.
fn timed_run(exe: &Path, dir: &Path, jobs: usize) -> anyhow::Result<(f64, f64)> {
    let cpu0 = children_cpu_s();
    let start = Instant::now();
    let status = Command::new(exe)
        .args(["sweep", "run"])
        .arg(dir)
        .args(["--jobs", &jobs.to_string(), "--threads", "1", "--json"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .context("cannot start `flowtank sweep run`")?;
    let wall = start.elapsed().as_secs_f64();
    if !status.success() {
        bail!(
            "bench sweep: `flowtank sweep run {}` failed ({status})",
            dir.display()
        );
    }
    Ok((wall, children_cpu_s() - cpu0))
}

pub fn run(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    let units = args.steps.unwrap_or(8);
    if !(2..=1000).contains(&units) {
        bail!("bench sweep: --steps is the number of units, from 2 to 1000");
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let exe = std::env::current_exe().context("cannot find the flowtank executable")?;
    let root = std::env::temp_dir().join(format!("flowtank-bench-sweep-{}", std::process::id()));
    let file = root.join("sweep.toml");
    std::fs::create_dir_all(&root).with_context(|| format!("cannot create {}", root.display()))?;
    std::fs::write(&file, scenario(units)?)
        .with_context(|| format!("cannot write {}", file.display()))?;
    let result = (|| -> anyhow::Result<serde_json::Value> {
        // one worker, all, all, one: each figure the faster of its two runs, so that a warm-up
        // or a drift of the machine's speed does not favour either
        let mut runs = Vec::new();
        for (k, jobs) in [1, cores, cores, 1].into_iter().enumerate() {
            let dir = root.join(format!("run-{k}-jobs-{jobs}"));
            let planned = Command::new(&exe)
                .args(["sweep", "plan"])
                .arg(&file)
                .arg("--out")
                .arg(&dir)
                .stdout(Stdio::null())
                .output()
                .context("cannot start `flowtank sweep plan`")?;
            if !planned.status.success() {
                bail!(
                    "bench sweep: planning failed: {}",
                    String::from_utf8_lossy(&planned.stderr)
                );
            }
            let (wall, cpu) = timed_run(&exe, &dir, jobs)?;
            runs.push((jobs, dir, wall, cpu));
        }
        // the same numbers from one worker and from all
        let identical = (0..units).all(|u| {
            let read = |d: &Path| std::fs::read(d.join(format!("units/{u:05}/trials.csv"))).ok();
            let a = read(&runs[0].1);
            a.is_some() && a == read(&runs[1].1)
        });
        let best = |j: usize| {
            runs.iter()
                .filter(|r| r.0 == j)
                .map(|r| (r.2, r.3))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap_or((f64::NAN, f64::NAN))
        };
        let ((one_wall, _), (all_wall, all_cpu)) = (best(1), best(cores));
        let speedup = one_wall / all_wall;
        Ok(serde_json::json!({
            "bench": "sweep",
            "metric": "speedup",
            "value": speedup,
            "unit": "x over one worker",
            "units": units,
            "trials": 2 * units,
            "cores": cores,
            "jobs": cores,
            "wall_one_worker_s": one_wall,
            "wall_all_workers_s": all_wall,
            "cpu_utilisation_all_workers": all_cpu / (all_wall * cores as f64),
            "identical_results": identical,
        }))
    })();
    let _ = std::fs::remove_dir_all(&root);
    let v = result?;
    if args.json {
        print_json(&v)?;
    } else {
        println!(
            "sweep bench: {} units of 2 reduced-order trials: {:.2} s on one worker, {:.2} s on {} \
             ({:.2}x, CPU utilisation {:.2}); the same numbers: {}",
            v["units"],
            v["wall_one_worker_s"].as_f64().unwrap_or(0.0),
            v["wall_all_workers_s"].as_f64().unwrap_or(0.0),
            v["jobs"],
            v["value"].as_f64().unwrap_or(0.0),
            v["cpu_utilisation_all_workers"].as_f64().unwrap_or(0.0),
            v["identical_results"]
        );
    }
    Ok(if v["identical_results"] == true {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
