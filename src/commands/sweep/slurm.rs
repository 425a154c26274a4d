//! `flowtank sweep slurm DIR [...] [--submit]`: the job array's script and units file under
//! `DIR/slurm/`, and its submission with `sbatch`.

use super::super::print_json;
use super::backend_word;
use crate::cli::SweepSlurmArgs;
use anyhow::Context;
use flowtank::scenario::FlowModelKind;
use flowtank::sweep::slurm::{SlurmRequest, default_time, sbatch_script, tasks};
use flowtank::sweep::units::write_atomically;
use flowtank::sweep::{SweepDir, UnitState};
use std::process::{Command, ExitCode};

/// Writes (and with `--submit` submits) the job array.
pub fn run(args: &SweepSlurmArgs) -> anyhow::Result<ExitCode> {
    let dir = SweepDir::open(&args.dir).map_err(anyhow::Error::msg)?;
    // the compute nodes resolve the paths: absolute ones
    let abs_dir = std::fs::canonicalize(&dir.dir)
        .with_context(|| format!("cannot resolve {}", dir.dir.display()))?;
    let exe = std::env::current_exe().context("cannot find the flowtank executable")?;
    let units: Vec<usize> = (0..dir.plan.units.len())
        .filter(|&i| !args.missing || !matches!(dir.state(i), UnitState::Finished(_)))
        .collect();
    if units.is_empty() {
        if !args.json {
            println!("every unit is finished: nothing to submit");
        } else {
            print_json(&serde_json::json!({"tasks": 0, "units": 0, "job_id": null}))?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    let groups = tasks(&units, args.units_per_task);
    let lattice = dir.scenario.scenario.flow.model == FlowModelKind::Lbm;
    let request = SlurmRequest {
        job_name: format!("flowtank-{}", dir.plan.scenario_name),
        partition: args.partition.clone(),
        account: args.account.clone(),
        time: Some(
            args.time
                .clone()
                .unwrap_or_else(|| default_time(&dir.plan, &groups)),
        ),
        cpus_per_task: args.cpus_per_task.unwrap_or(if lattice { 4 } else { 1 }),
        gpus_per_task: args.gpus_per_task,
        mem: args.mem.clone(),
        array_limit: args.array_limit,
        backend: (lattice && args.gpus_per_task.is_some_and(|g| g > 0))
            .then(|| backend_word(flowtank_fsi::lbm::BackendChoice::Gpu)),
    };
    let slurm_dir = abs_dir.join("slurm");
    std::fs::create_dir_all(&slurm_dir)
        .with_context(|| format!("cannot create {}", slurm_dir.display()))?;
    // a new name per script, so that a resubmission keeps the first one's files
    let n = (0..)
        .find(|k| !slurm_dir.join(format!("array-{k}.sbatch")).exists())
        .unwrap_or(0);
    let script_path = slurm_dir.join(format!("array-{n}.sbatch"));
    let units_path = slurm_dir.join(format!("array-{n}.units"));
    let lines: String = groups
        .iter()
        .map(|g| {
            let words: Vec<String> = g.iter().map(usize::to_string).collect();
            format!("{}\n", words.join(" "))
        })
        .collect();
    write_atomically(&units_path, lines.as_bytes()).map_err(anyhow::Error::msg)?;
    let script = sbatch_script(
        &request,
        groups.len(),
        &exe,
        &abs_dir,
        &units_path,
        &slurm_dir,
    );
    write_atomically(&script_path, script.as_bytes()).map_err(anyhow::Error::msg)?;
    let job_id = if args.submit {
        let out = Command::new("sbatch")
            .arg("--parsable")
            .arg(&script_path)
            .output()
            .context("cannot run sbatch (is SLURM's client on the PATH?)")?;
        if !out.status.success() {
            anyhow::bail!(
                "sbatch refused {}: {}",
                script_path.display(),
                String::from_utf8_lossy(&out.stderr).trim()
            );
        }
        let text = String::from_utf8_lossy(&out.stdout);
        let id = text.trim().split(';').next().unwrap_or("").to_owned();
        if id.is_empty() {
            anyhow::bail!("sbatch printed no job id for {}", script_path.display());
        }
        Some(id)
    } else {
        None
    };
    if args.json {
        print_json(&serde_json::json!({
            "script": script_path.display().to_string(),
            "units_file": units_path.display().to_string(),
            "tasks": groups.len(),
            "units": units.len(),
            "time": request.time,
            "job_id": job_id,
        }))?;
    } else {
        println!(
            "{} array tasks over {} units: {}",
            groups.len(),
            units.len(),
            script_path.display()
        );
        match &job_id {
            Some(id) => println!(
                "submitted job {id} (follow: squeue -j {id}; then flowtank sweep status {})",
                dir.dir.display()
            ),
            None => println!("submit: sbatch {}", script_path.display()),
        }
    }
    Ok(ExitCode::SUCCESS)
}
