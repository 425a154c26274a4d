//! `flowtank run SCENARIO` of a scenario with `[sweep]` axes: the sweep here, in one command.
//! It plans the units into the output folder (as `flowtank sweep plan`), runs those not
//! finished in worker processes (as `flowtank sweep run`) and gathers every finished one's
//! results beside the plan (as `flowtank sweep gather`). Rerunning the same command skips the
//! finished units, so a killed sweep loses only its running units; the same folder serves a
//! cluster (`flowtank sweep slurm OUT`).

use crate::cli::{RunArgs, SweepRunArgs};
use crate::commands::plumbing::output_dir;
use crate::commands::print_json;
use anyhow::Context;
use flowtank::scenario::LoadedScenario;
use flowtank::sweep::gather::Gathered;
use flowtank::sweep::{Plan, SweepDir};
use std::path::Path;
use std::process::ExitCode;

/// Plans, runs and gathers the sweep of `loaded` into `--out` (default `out/<name>`), or
/// completes the sweep planned in `resume`.
pub(super) fn run(
    args: &RunArgs,
    loaded: Option<LoadedScenario>,
    resume: Option<&Path>,
) -> anyhow::Result<ExitCode> {
    let dir = match (loaded, resume) {
        (_, Some(folder)) => SweepDir::open(folder).map_err(anyhow::Error::msg)?,
        (Some(loaded), None) => {
            let plan = Plan::new(&loaded)?;
            let out = output_dir(args.out.as_deref(), &plan.scenario_name);
            SweepDir::create(&out, plan, loaded).map_err(anyhow::Error::msg)?
        }
        (None, None) => anyhow::bail!("a sweep needs its scenario or its folder"),
    };
    if !args.json {
        eprintln!(
            "sweep: {} units ({} trials) in {}; rerun this command to complete it, or run \
             its units on a cluster with `flowtank sweep slurm {}`",
            dir.plan.units.len(),
            dir.plan.trials,
            dir.dir.display(),
            dir.dir.display()
        );
    }
    let run_args = SweepRunArgs {
        dir: dir.dir.clone(),
        unit: None,
        units: None,
        jobs: None,
        threads: args.threads,
        backend: args.backend,
        json: args.json,
    };
    let (cancelled, summary) = crate::commands::sweep::run_units(&dir, &run_args)?;
    let code = summary.exit_code(cancelled);
    // what finished is gathered even when some units failed or Ctrl-C stopped the rest
    let written = if summary.finished > 0 {
        let gathered = Gathered::read(&dir, true).map_err(anyhow::Error::msg)?;
        gathered
            .write(&dir.dir)
            .map_err(anyhow::Error::msg)
            .with_context(|| format!("gathering the sweep in {}", dir.dir.display()))?
    } else {
        Vec::new()
    };
    if args.json {
        print_json(&serde_json::json!({
            "sweep": summary.json(&dir),
            "gathered": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        }))?;
    } else {
        println!("{}", summary.line());
        for (index, error) in summary.failed.iter().take(10) {
            println!("  unit {index} failed: {error}");
        }
        if !written.is_empty() {
            println!(
                "gathered into {} (report.md, trials.csv, summary.json{})",
                dir.dir.display(),
                if written.len() > 3 { ", figures/" } else { "" }
            );
        }
    }
    Ok(code)
}
