//! `flowtank sweep slurm --submit` against a real SLURM (slurmctld, slurmd and munge from
//! Debian's slurm-wlm, started on this machine by scripts/slurm-local.sh, loopback only): a
//! job array of 8 units, one task killed on purpose and resubmitted through `sweep status` /
//! `sweep slurm --missing`, every unit's results then compared with a local `sweep run` of
//! the same plan, number for number. Skipped where SLURM is not installed or the test does
//! not run as root, unless `FLOWTANK_REQUIRE_SLURM=1` (as `.ci/run` sets it).

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn flowtank(args: &[&str], conf: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args(args)
        .env("SLURM_CONF", conf)
        .output()
        .expect("the flowtank binary runs")
}

fn json(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "{out:?}");
    serde_json::from_slice(&out.stdout).unwrap()
}

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm-local.sh")
}

/// The cluster, stopped when dropped: whatever the test's outcome, no daemon outlives it.
struct Cluster {
    dir: PathBuf,
}

impl Cluster {
    fn conf(&self) -> PathBuf {
        self.dir.join("slurm.conf")
    }

    fn slurm(&self, program: &str, args: &[&str]) -> String {
        let out = Command::new(program)
            .args(args)
            .env("SLURM_CONF", self.conf())
            .output()
            .unwrap();
        assert!(out.status.success(), "{program} {args:?}: {out:?}");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Waits until job `id` has left the queue (every array task ended).
    fn wait(&self, id: &str, limit: Duration) {
        let start = Instant::now();
        while !self.slurm("squeue", &["-h", "-j", id]).trim().is_empty() {
            assert!(
                start.elapsed() < limit,
                "job {id} still queued after {limit:?}"
            );
            std::thread::sleep(Duration::from_millis(250));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(script())
            .arg("stop")
            .arg(&self.dir)
            .status();
    }
}

fn available() -> bool {
    let installed = ["slurmctld", "slurmd", "munged", "sbatch"].iter().all(|p| {
        Command::new("sh")
            .args(["-c", &format!("command -v {p}")])
            .output()
            .is_ok_and(|o| o.status.success())
    });
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    installed && root
}

/// The paper's campaign cut to one repetition of 20 s after a 1 s warm-up (a unit of two
/// trials takes a few seconds on one core), without recordings or figures, on 8 points.
fn scenario(dir: &Path) -> PathBuf {
    let text = include_str!("../scenarios/paper-flow-sweep.toml")
        .replace("trials_per_condition = 5", "trials_per_condition = 1")
        .replace("closed_loop_s = 30.0", "closed_loop_s = 20.0")
        .replace(
            "rmse_window_s = [10.0, 30.0]",
            "rmse_window_s = [2.0, 20.0]",
        )
        .replace("min_s = 10.0 ", "min_s = 1.0 ")
        .replace("max_s = 10.0", "max_s = 1.0")
        .replace("mcap = true", "mcap = false")
        .replace("figures = true", "figures = false");
    let path = dir.join("sweep.toml");
    std::fs::write(
        &path,
        format!(
            "{text}\n[sweep]\n\"reference.amplitude_rad\" = [0.1, 0.12, 0.14, 0.15]\n\
             \"flow.speeds_cm_s\" = [[0.0], [22.7]]\n"
        ),
    )
    .unwrap();
    path
}

#[test]
fn a_sweep_runs_as_a_slurm_job_array_survives_a_killed_task_and_equals_the_local_run() {
    if !available() {
        assert!(
            std::env::var("FLOWTANK_REQUIRE_SLURM").as_deref() != Ok("1"),
            "FLOWTANK_REQUIRE_SLURM=1 but slurm-wlm is not installed or this is not root"
        );
        eprintln!("skipped: slurm-wlm (slurmctld, slurmd, munged, sbatch) or root missing");
        return;
    }
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sweep-slurm");
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let cluster = Cluster {
        dir: root.join("cluster"),
    };
    let started = Command::new("bash")
        .arg(script())
        .arg("start")
        .arg(&cluster.dir)
        .output()
        .unwrap();
    assert!(
        started.status.success(),
        "the cluster did not start: {started:?}"
    );
    let conf = cluster.conf();
    let file = scenario(&root);
    let (on_slurm, local) = (root.join("slurm"), root.join("local"));
    for dir in [&on_slurm, &local] {
        let plan = json(&flowtank(
            &[
                "sweep",
                "plan",
                file.to_str().unwrap(),
                "--out",
                dir.to_str().unwrap(),
                "--json",
            ],
            &conf,
        ));
        assert_eq!(plan["units"], 8);
    }
    let d = on_slurm.to_str().unwrap();
    let submitted = json(&flowtank(
        &["sweep", "slurm", d, "--submit", "--json"],
        &conf,
    ));
    assert_eq!(submitted["tasks"], 8);
    let job = submitted["job_id"].as_str().unwrap().to_owned();

    // kill one task that has just started (seen running for the first time, its unit not
    // finished): a task picked late in its unit could finish before the cancel lands
    let start = Instant::now();
    let mut seen: Vec<String> = Vec::new();
    let killed = loop {
        assert!(start.elapsed() < Duration::from_secs(120), "no task ran");
        let running = cluster.slurm("squeue", &["-h", "-j", &job, "-t", "RUNNING", "-o", "%i"]);
        let task = running.lines().map(str::trim).find_map(|id| {
            let k: usize = id.rsplit_once('_')?.1.parse().ok()?;
            (!seen.iter().any(|s| s == id)
                && !on_slurm.join("units").join(format!("{k:05}")).exists())
            .then(|| (id.to_owned(), k))
        });
        if let Some(t) = task {
            break t;
        }
        seen.extend(running.lines().map(|l| l.trim().to_owned()));
        std::thread::sleep(Duration::from_millis(20));
    };
    cluster.slurm("scancel", &[&killed.0]);
    cluster.wait(&job, Duration::from_secs(300));
    let status = json(&flowtank(&["sweep", "status", d, "--json"], &conf));
    assert_eq!(status["finished"], 7, "{status}");
    assert_eq!(status["missing"], serde_json::json!([killed.1]), "{status}");
    let text = flowtank(&["sweep", "status", d], &conf);
    assert!(
        String::from_utf8_lossy(&text.stdout).contains("sweep slurm"),
        "{text:?}"
    );

    // the missing unit only, resubmitted
    let again = json(&flowtank(
        &["sweep", "slurm", d, "--missing", "--submit", "--json"],
        &conf,
    ));
    assert_eq!(again["tasks"], 1);
    cluster.wait(again["job_id"].as_str().unwrap(), Duration::from_secs(120));
    let status = json(&flowtank(&["sweep", "status", d, "--json"], &conf));
    assert_eq!(status["finished"], 8, "{status}");

    // the same plan run here: every unit's numbers equal
    let out = flowtank(&["sweep", "run", local.to_str().unwrap(), "--json"], &conf);
    assert!(out.status.success(), "{out:?}");
    for unit in 0..8 {
        let read = |dir: &Path| {
            std::fs::read_to_string(dir.join(format!("units/{unit:05}/trials.csv"))).unwrap()
        };
        assert_eq!(read(&on_slurm), read(&local), "unit {unit}");
    }
    // gathered, the same bytes as the local run's
    for dir in [&on_slurm, &local] {
        let out = flowtank(&["sweep", "gather", dir.to_str().unwrap()], &conf);
        assert!(out.status.success(), "{out:?}");
    }
    for file in ["trials.csv", "summary.json", "report.md"] {
        let read = |dir: &Path| std::fs::read(dir.join("gathered").join(file)).unwrap();
        assert_eq!(read(&on_slurm), read(&local), "{file}");
    }
    // the tasks ran under SLURM: their records name the node
    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(on_slurm.join("units/00000/unit.json")).unwrap())
            .unwrap();
    assert!(record["host"].as_str().is_some_and(|h| !h.is_empty()));
    assert!(on_slurm.join("slurm/array-1.sbatch").exists());
}
