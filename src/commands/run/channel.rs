//! The channel-flow study of a scenario with `flow.model = "lbm"` and `[flow.lbm.obstacle]`:
//! the lattice-Boltzmann channel of `[flow.lbm]` at each flow speed of `flow.speeds_cm_s`,
//! headless with a progress bar per speed. Writes, per speed, `forces-<v>cm_s.csv` (t, F_x,
//! F_y per unit depth, c_D, c_L), the snapshots (`recordings/channel-<v>cm_s.mcap` with
//! `foxglove.Grid`, `.npy` stacks of ux, uy, vorticity and pressure) and one `summary.json` for
//! the study. A diverging run ends with its time and cause while the other speeds go on;
//! Ctrl-C closes every file and marks the summary incomplete (exit 130).
//!
//! One speed's stages: the channel is built ([`CheckedScenario::channel`]), its outputs opened
//! ([`SpeedOutputs`]), the lattice stepped in blocks up to the next event ([`step`]), and the
//! statistics taken over the finite samples after the start-up transient ([`result`]).

use super::speeds::{SnapshotClock, SpeedOutcome, force_stride, progress_bar, run_speeds};
use crate::cli::RunArgs;
use anyhow::Context;
use flowtank::analysis::forces::{ForceSample, ForceStatistics, statistics};
use flowtank::record::snapshots::{SnapshotGrid, SnapshotWriter};
use flowtank::scenario::{CheckedScenario, speed_m_s};
use flowtank_fsi::lbm::ChannelFlow;
use indicatif::ProgressBar;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Fields of the snapshots, in this order.
const FIELDS: [&str; 4] = ["ux_m_s", "uy_m_s", "vorticity_1_s", "pressure_pa"];

/// Statistics start after this fraction of the run (the impulsive start's transient).
const STATISTICS_FROM: f64 = 0.2;

/// Lattice steps between divergence checks (and progress updates).
const CHECK_EVERY_STEPS: u64 = 500;

/// One speed's outcome in `summary.json`.
#[derive(Debug, Serialize)]
struct SpeedResult {
    flow_speed_cm_s: f64,
    status: &'static str,
    error: Option<String>,
    simulated_s: f64,
    wall_s: f64,
    nx: usize,
    ny: usize,
    dx_m: f64,
    dt_s: f64,
    tau: f64,
    mach: f64,
    operator: &'static str,
    reynolds_body: Option<f64>,
    frontal_width_m: f64,
    statistics: Option<ForceStatistics>,
    strouhal: Option<f64>,
    files: Vec<PathBuf>,
}

/// Runs the channel-flow study of a checked scenario into `out_dir`.
pub fn run(
    checked: &CheckedScenario,
    args: &RunArgs,
    name: &str,
    out_dir: &Path,
) -> anyhow::Result<ExitCode> {
    checked
        .lattice
        .as_ref()
        .context("a channel-flow study runs on the lattice")?;
    run_speeds(
        checked,
        args,
        name,
        out_dir,
        "lbm-channel",
        |v, record_dir, cancel| run_speed(checked, args, v, out_dir, record_dir, cancel),
        print_table,
    )
}

impl SpeedOutcome for SpeedResult {
    fn failed(&self) -> bool {
        self.status == "failed"
    }
}

fn print_table(results: &[SpeedResult]) {
    println!(
        "{:>10} {:>10} {:>9} {:>9} {:>9} {:>8}  status",
        "speed cm/s", "simulated", "c_D mean", "c_L rms", "f_shed Hz", "St"
    );
    for r in results {
        let st = r.statistics.as_ref();
        println!(
            "{:>10.2} {:>9.2}s {:>9.4} {:>9.4} {:>9.3} {:>8.3}  {}{}",
            r.flow_speed_cm_s,
            r.simulated_s,
            st.map_or(f64::NAN, |s| s.c_d_mean),
            st.map_or(f64::NAN, |s| s.c_l_rms),
            st.map_or(f64::NAN, |s| s.shedding_frequency_hz),
            r.strouhal.unwrap_or(f64::NAN),
            r.status,
            r.error
                .as_ref()
                .map(|e| format!(": {e}"))
                .unwrap_or_default()
        );
    }
}

/// One speed: build, open the outputs, step, take the statistics.
fn run_speed(
    checked: &CheckedScenario,
    args: &RunArgs,
    speed_cm_s: f64,
    out_dir: &Path,
    record_dir: &Path,
    cancel: &AtomicBool,
) -> anyhow::Result<SpeedResult> {
    let mut flow = checked.channel(speed_m_s(speed_cm_s))?;
    let bar = progress_bar(args.json, format!("{speed_cm_s} cm/s"), flow.total_steps());
    let tag = format!("{speed_cm_s:.1}cm_s");
    let mut outputs = SpeedOutputs::create(checked, &flow, &tag, out_dir, record_dir)?;
    let started = std::time::Instant::now();
    outputs.snapshot(&mut flow)?;
    let (status, error) = step(&mut flow, &mut outputs, &bar, cancel)?;
    bar.finish_and_clear();
    let end = End {
        status,
        error,
        wall_s: started.elapsed().as_secs_f64(),
    };
    let (samples, files) = outputs.finish()?;
    Ok(result(checked, &flow, speed_cm_s, end, samples, files))
}

/// What one speed writes while it runs: the forces' CSV (and its samples, for the
/// statistics) at `outputs.signal_rate_hz`, the snapshots at `outputs.snapshot_rate_hz`.
struct SpeedOutputs {
    forces_path: PathBuf,
    forces_csv: std::io::BufWriter<std::fs::File>,
    /// Every this many steps a force sample.
    force_every: u64,
    samples: Vec<ForceSample>,
    snapshots: Option<SnapshotWriter>,
    clock: SnapshotClock,
    dt_s: f64,
}

impl SpeedOutputs {
    fn create(
        checked: &CheckedScenario,
        flow: &ChannelFlow,
        tag: &str,
        out_dir: &Path,
        record_dir: &Path,
    ) -> anyhow::Result<Self> {
        let u = *flow.units();
        let outputs = &checked.scenario().outputs;
        let forces_path = out_dir.join(format!("forces-{tag}.csv"));
        let mut forces_csv = std::io::BufWriter::new(
            std::fs::File::create(&forces_path)
                .with_context(|| format!("cannot create {}", forces_path.display()))?,
        );
        writeln!(forces_csv, "t_s,fx_n_per_m,fy_n_per_m,c_d,c_l")?;
        let force_every = force_stride(outputs.signal_rate_hz, u.dt_s);
        let snapshots = if outputs.mcap && outputs.snapshot_rate_hz > 0.0 {
            Some(SnapshotWriter::create(
                record_dir,
                &format!("channel-{tag}"),
                SnapshotGrid {
                    nx: u.nx,
                    ny: u.ny,
                    dx_m: u.dx_m,
                    origin_m: [0.0, 0.0],
                },
                &FIELDS,
            )?)
        } else {
            None
        };
        Ok(Self {
            forces_path,
            forces_csv,
            force_every,
            samples: Vec::new(),
            snapshots,
            clock: SnapshotClock::new(outputs.snapshot_rate_hz, u.dt_s),
            dt_s: u.dt_s,
        })
    }

    /// The step of the next snapshot.
    fn next_snapshot_step(&self) -> u64 {
        self.clock.next_step()
    }

    fn snapshot(&mut self, flow: &mut ChannelFlow) -> anyhow::Result<()> {
        if let Some(w) = &mut self.snapshots {
            let f = flow.snapshot()?;
            w.write(
                f.time_s,
                &[&f.ux_m_s, &f.uy_m_s, &f.vorticity_1_s, &f.pressure_pa],
            )?;
        }
        Ok(())
    }

    /// The forces of steps `n0 + 1 ..`, one per step: those on the signal clock are written.
    fn forces(&mut self, flow: &ChannelFlow, n0: u64, forces: &[[f64; 2]]) -> anyhow::Result<()> {
        for (k, f) in forces.iter().enumerate() {
            let n = n0 + k as u64 + 1;
            if !n.is_multiple_of(self.force_every) {
                continue;
            }
            let (c_d, c_l) = flow.coefficients_of(*f);
            let sample = ForceSample {
                t_s: n as f64 * self.dt_s,
                fx_n_per_m: f[0],
                fy_n_per_m: f[1],
                c_d,
                c_l,
            };
            writeln!(
                self.forces_csv,
                "{},{},{},{},{}",
                sample.t_s, sample.fx_n_per_m, sample.fy_n_per_m, sample.c_d, sample.c_l
            )?;
            self.samples.push(sample);
        }
        Ok(())
    }

    /// Closes the files: the samples and the paths written.
    fn finish(mut self) -> anyhow::Result<(Vec<ForceSample>, Vec<PathBuf>)> {
        self.forces_csv.flush()?;
        let mut files = vec![self.forces_path];
        if let Some(w) = self.snapshots {
            let written = w.finish()?;
            files.extend(written.paths().into_iter().map(Path::to_path_buf));
        }
        Ok((self.samples, files))
    }
}

/// Steps the lattice to its end (or a failure, or Ctrl-C) in blocks up to the next event (the
/// divergence check, the next snapshot, the end), recording the forces per step: on a GPU that
/// is one read-back per block instead of one per force sample. A device error or divergence
/// ends this speed with its status; its record so far is kept.
fn step(
    flow: &mut ChannelFlow,
    outputs: &mut SpeedOutputs,
    bar: &ProgressBar,
    cancel: &AtomicBool,
) -> anyhow::Result<(&'static str, Option<String>)> {
    let total = flow.total_steps();
    while flow.steps() < total {
        if cancel.load(Ordering::Relaxed) {
            return Ok(("cancelled", None));
        }
        let n0 = flow.steps();
        let next_check = (n0 / CHECK_EVERY_STEPS + 1) * CHECK_EVERY_STEPS;
        let block = total
            .min(next_check)
            .min(outputs.next_snapshot_step().max(n0 + 1))
            - n0;
        let forces = match flow.advance_recording_forces(block) {
            Ok(f) => f,
            Err(e) => return Ok(("failed", Some(e.to_string()))),
        };
        outputs.forces(flow, n0, &forces)?;
        let n = flow.steps();
        if n.is_multiple_of(CHECK_EVERY_STEPS) || n == total {
            if let Err(e) = flow.check_finite() {
                return Ok(("failed", Some(e.to_string())));
            }
            bar.set_position(n);
            if let Some(last) = outputs.samples.last() {
                bar.set_message(format!("t = {:.2} s, c_D = {:.3}", last.t_s, last.c_d));
            }
        }
        if n >= outputs.next_snapshot_step() {
            outputs.snapshot(flow)?;
            outputs.clock.next += 1;
        }
    }
    Ok(("completed", None))
}

/// How a speed's run ended.
struct End {
    status: &'static str,
    error: Option<String>,
    wall_s: f64,
}

/// The speed's record: the statistics over the finite samples after the start-up transient
/// (a diverging run's statistics use the samples before it).
fn result(
    checked: &CheckedScenario,
    flow: &ChannelFlow,
    speed_cm_s: f64,
    end: End,
    mut samples: Vec<ForceSample>,
    files: Vec<PathBuf>,
) -> SpeedResult {
    let s = checked.scenario();
    let u = *flow.units();
    samples.retain(|x| x.c_d.is_finite() && x.c_l.is_finite());
    let from = STATISTICS_FROM * s.flow.lbm.duration_s;
    let stats =
        (samples.iter().filter(|x| x.t_s >= from).count() > 1).then(|| statistics(&samples, from));
    let width = flow.obstacle_frontal_width_m();
    let speed = speed_m_s(speed_cm_s);
    let strouhal = stats
        .as_ref()
        .map(|st| st.shedding_frequency_hz * width / speed)
        .filter(|v| v.is_finite());
    SpeedResult {
        flow_speed_cm_s: speed_cm_s,
        status: end.status,
        error: end.error,
        simulated_s: flow.time_s(),
        wall_s: end.wall_s,
        nx: u.nx,
        ny: u.ny,
        dx_m: u.dx_m,
        dt_s: u.dt_s,
        tau: u.operator.tau(),
        mach: u.mach * speed / flow.params().velocity_scale_m_s.max(speed),
        operator: u.operator.name(),
        reynolds_body: (speed > 0.0)
            .then(|| speed * flow.obstacle_length_m() / s.flow.water.kinematic_viscosity_m2_s),
        frontal_width_m: width,
        statistics: stats,
        strouhal,
        files,
    }
}
