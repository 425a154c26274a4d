//! The `sbatch` script of a SLURM job array over a plan's units: one array task per line of a
//! units file beside it, each task running `flowtank sweep run DIR --unit N` for its units, so
//! that a task does exactly what a local worker process does.

use super::plan::Plan;
use std::path::Path;

/// What the script asks of the cluster.
#[derive(Debug, Clone, Default)]
pub struct SlurmRequest {
    pub job_name: String,
    pub partition: Option<String>,
    pub account: Option<String>,
    /// SLURM's time format; `None`: from the plan's estimate.
    pub time: Option<String>,
    pub cpus_per_task: usize,
    pub gpus_per_task: Option<usize>,
    pub mem: Option<String>,
    pub array_limit: Option<usize>,
    /// `--backend` passed to each unit's run.
    pub backend: Option<&'static str>,
}

/// The units of each array task: `units` (plan indices) in consecutive groups of `per_task`.
#[must_use]
pub fn tasks(units: &[usize], per_task: usize) -> Vec<Vec<usize>> {
    units
        .chunks(per_task.max(1))
        .map(<[usize]>::to_vec)
        .collect()
}

/// `D-HH:MM:SS` of `seconds`, rounded up to the minute.
#[must_use]
pub fn slurm_time(seconds: f64) -> String {
    let minutes = (seconds.max(0.0) / 60.0).ceil() as u64;
    let (days, rest) = (minutes / 1440, minutes % 1440);
    format!("{days}-{:02}:{:02}:00", rest / 60, rest % 60)
}

/// The default wall-time limit of a task: three times the plan's estimate of its slowest
/// task (the estimate comes from a 2-core development machine's benchmarks), at least 10
/// minutes.
#[must_use]
pub fn default_time(plan: &Plan, tasks: &[Vec<usize>]) -> String {
    let slowest = tasks
        .iter()
        .map(|t| {
            t.iter()
                .filter_map(|&u| plan.units.get(u))
                .map(|u| u.estimated_s)
                .sum::<f64>()
        })
        .fold(0.0, f64::max);
    slurm_time((3.0 * slowest).max(600.0))
}

/// `path` in single quotes for the shell.
fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', r"'\''"))
}

/// The script: `#SBATCH` lines, then each task's loop over its line of `units_file`.
#[must_use]
pub fn sbatch_script(
    request: &SlurmRequest,
    task_count: usize,
    exe: &Path,
    dir: &Path,
    units_file: &Path,
    log_dir: &Path,
) -> String {
    let mut s = String::from("#!/bin/bash\n");
    let mut line = |l: String| {
        s.push_str(&l);
        s.push('\n');
    };
    line(format!("#SBATCH --job-name={}", request.job_name));
    let limit = request
        .array_limit
        .map(|k| format!("%{k}"))
        .unwrap_or_default();
    line(format!(
        "#SBATCH --array=0-{}{limit}",
        task_count.saturating_sub(1)
    ));
    line(format!("#SBATCH --output={}/%A_%a.out", log_dir.display()));
    line(format!(
        "#SBATCH --cpus-per-task={}",
        request.cpus_per_task.max(1)
    ));
    line("#SBATCH --ntasks=1".into());
    if let Some(t) = &request.time {
        line(format!("#SBATCH --time={t}"));
    }
    if let Some(p) = &request.partition {
        line(format!("#SBATCH --partition={p}"));
    }
    if let Some(a) = &request.account {
        line(format!("#SBATCH --account={a}"));
    }
    if let Some(g) = request.gpus_per_task {
        line(format!("#SBATCH --gpus-per-task={g}"));
    }
    if let Some(m) = &request.mem {
        line(format!("#SBATCH --mem={m}"));
    }
    line(String::new());
    line("# written by `flowtank sweep slurm`: task i runs the units on line i + 1 of the".into());
    line(
        "# units file, each as `flowtank sweep run DIR --unit N` (a finished unit is skipped)"
            .into(),
    );
    line("set -u".into());
    line(format!(
        "units=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {})",
        quoted(units_file)
    ));
    line("status=0".into());
    line("for unit in $units; do".into());
    let backend = request
        .backend
        .map(|b| format!(" --backend {b}"))
        .unwrap_or_default();
    line(format!(
        "    {} sweep run {} --unit \"$unit\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\"{backend} || status=$?",
        quoted(exe),
        quoted(dir)
    ));
    line("done".into());
    line("exit $status".into());
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits_round_up_to_the_minute_in_slurm_format() {
        assert_eq!(slurm_time(600.0), "0-00:10:00");
        assert_eq!(slurm_time(61.0), "0-00:02:00");
        assert_eq!(slurm_time(90_000.0), "1-01:00:00");
    }

    #[test]
    fn tasks_take_consecutive_groups_of_units() {
        assert_eq!(
            tasks(&[1, 2, 5, 7, 8], 2),
            [vec![1, 2], vec![5, 7], vec![8]]
        );
        assert_eq!(tasks(&[3], 1), [vec![3]]);
    }

    #[test]
    fn the_script_asks_for_the_array_and_runs_each_unit_of_its_line() {
        let request = SlurmRequest {
            job_name: "flowtank-x".into(),
            cpus_per_task: 2,
            array_limit: Some(4),
            gpus_per_task: Some(1),
            time: Some("0-00:10:00".into()),
            backend: Some("gpu"),
            ..SlurmRequest::default()
        };
        let s = sbatch_script(
            &request,
            8,
            Path::new("/opt/flowtank"),
            Path::new("/scratch/it's"),
            Path::new("/scratch/u.units"),
            Path::new("/scratch/logs"),
        );
        for want in [
            "#SBATCH --array=0-7%4\n",
            "#SBATCH --cpus-per-task=2\n",
            "#SBATCH --gpus-per-task=1\n",
            "#SBATCH --time=0-00:10:00\n",
            "'/opt/flowtank' sweep run '/scratch/it'\\''s' --unit \"$unit\"",
            "--backend gpu",
            "sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" '/scratch/u.units'",
        ] {
            assert!(s.contains(want), "{want} not in\n{s}");
        }
        assert!(!s.contains("--partition"));
    }
}
