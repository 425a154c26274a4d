//! The channel-flow study in the 3D tank (`flow.lbm.depth_m` with `[flow.lbm.obstacle]`): the
//! D3Q19 tank ([`ChannelFlow3`]) at each flow speed, headless with a progress bar per speed.
//! Writes, per speed:
//!
//! | file | content |
//! | --- | --- |
//! | `forces-<v>cm_s.csv` | t, F_x, F_y, F_z [N], c_D, c_L, c_Z on the obstacle's frontal area |
//! | `recordings/channel-<v>cm_s-<plane>.mcap` | the plane's fields as `foxglove.Grid`, placed in the tank frame (x-y planes at their height, x-z planes turned upright) |
//! | `recordings/channel-<v>cm_s-<plane>_<field>.npy` | `<f4`, `(frames, rows, nx)` per field, `_t.npy` the times |
//! | `recordings/channel-<v>cm_s-volume/volume_<k>.vti` | whole fields (velocity, pressure, vorticity, Q) for ParaView |
//! | `recordings/channel-<v>cm_s.pvd` | the ParaView collection of the `.vti` files, rewritten after each |
//! | `recordings/channel-<v>cm_s-volume_<field>.npy` | `<f4`, `(frames, nz, ny, nx)` per field, `_t.npy` the times |
//!
//! and one `summary.json`. Planes are `xy-z<height>mm` and `xz-y<distance>mm`
//! (`outputs.planes_z_m`, `outputs.planes_y_m`). A diverging run ends with its time and cause
//! while the other speeds go on; Ctrl-C closes every file and marks the summary incomplete.

use super::speeds::{SnapshotClock, SpeedOutcome, force_stride, progress_bar, run_speeds};
use crate::cli::RunArgs;
use anyhow::Context;
use flowtank::analysis::forces::{ForceSample, ForceStatistics, statistics};
use flowtank::record::npy::{NpyDtype, NpyStackWriter};
use flowtank::record::snapshots::{GridPose, SnapshotGrid, SnapshotWriter};
use flowtank::scenario::{CheckedScenario, speed_m_s};
use flowtank_fsi::lbm3d::vti::{VtiOptions, write_pvd};
use flowtank_fsi::lbm3d::{ChannelFlow3, FlowVolume, PLANE_FIELDS, Plane3};
use indicatif::ProgressBar;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Statistics start after this fraction of the run (the impulsive start's transient).
const STATISTICS_FROM: f64 = 0.2;

/// Lattice steps between divergence checks (and progress updates).
const CHECK_EVERY_STEPS: u64 = 200;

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
    nz: usize,
    dx_m: f64,
    dt_s: f64,
    tau: f64,
    mach: f64,
    operator: &'static str,
    bytes_per_cell: f64,
    reynolds_body: Option<f64>,
    frontal_area_m2: f64,
    statistics: Option<ForceStatistics>,
    c_z_mean: Option<f64>,
    strouhal: Option<f64>,
    files: Vec<PathBuf>,
}

/// Runs the 3D channel-flow study of a checked scenario into `out_dir`.
pub fn run(
    checked: &CheckedScenario,
    args: &RunArgs,
    name: &str,
    out_dir: &Path,
) -> anyhow::Result<ExitCode> {
    run_speeds(
        checked,
        args,
        name,
        out_dir,
        "lbm-channel-3d",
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
        "{:>10} {:>10} {:>9} {:>9} {:>9} {:>9} {:>8}  status",
        "speed cm/s", "simulated", "c_D mean", "c_L rms", "c_Z mean", "f_shed Hz", "St"
    );
    for r in results {
        let st = r.statistics.as_ref();
        println!(
            "{:>10.2} {:>9.3}s {:>9.4} {:>9.4} {:>9.4} {:>9.3} {:>8.3}  {}{}",
            r.flow_speed_cm_s,
            r.simulated_s,
            st.map_or(f64::NAN, |s| s.c_d_mean),
            st.map_or(f64::NAN, |s| s.c_l_rms),
            r.c_z_mean.unwrap_or(f64::NAN),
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
    let mut flow = checked.channel3(speed_m_s(speed_cm_s))?;
    let bar = progress_bar(
        args.json,
        format!("{speed_cm_s} cm/s (3D)"),
        flow.total_steps(),
    );
    let tag = format!("{speed_cm_s:.1}cm_s");
    let mut outputs = Outputs3::create(checked, &flow, &tag, out_dir, record_dir)?;
    let started = std::time::Instant::now();
    outputs.snapshots(&flow, true, true)?;
    let (status, error) = step(&mut flow, &mut outputs, &bar, cancel)?;
    bar.finish_and_clear();
    let wall_s = started.elapsed().as_secs_f64();
    let (mut samples, c_z, files) = outputs.finish()?;
    let s = checked.scenario();
    let u = *flow.units();
    samples.retain(|x| x.c_d.is_finite() && x.c_l.is_finite());
    let from = STATISTICS_FROM * s.flow.lbm.duration_s;
    let window: Vec<f64> = samples
        .iter()
        .zip(&c_z)
        .filter(|(x, _)| x.t_s >= from)
        .map(|(_, z)| *z)
        .collect();
    let stats = (window.len() > 1).then(|| statistics(&samples, from));
    let speed = speed_m_s(speed_cm_s);
    let obstacle = flow.obstacle().copied();
    let strouhal = stats
        .as_ref()
        .zip(obstacle)
        .map(|(st, o)| st.shedding_frequency_hz * o.length_m / speed)
        .filter(|v| v.is_finite());
    Ok(SpeedResult {
        flow_speed_cm_s: speed_cm_s,
        status,
        error,
        simulated_s: flow.time_s(),
        wall_s,
        nx: u.nx,
        ny: u.ny,
        nz: flow.dims()[2],
        dx_m: u.dx_m,
        dt_s: u.dt_s,
        tau: u.operator.tau(),
        mach: u.mach * speed / flow.params().velocity_scale_m_s.max(speed),
        operator: flow.operator().name(),
        bytes_per_cell: flow.bytes_per_cell(),
        reynolds_body: obstacle
            .filter(|_| speed > 0.0)
            .map(|o| speed * o.length_m / s.flow.water.kinematic_viscosity_m2_s),
        frontal_area_m2: obstacle.map_or(0.0, |o| o.frontal_area_m2),
        statistics: stats,
        c_z_mean: (!window.is_empty()).then(|| window.iter().sum::<f64>() / window.len() as f64),
        strouhal,
        files,
    })
}

/// The whole-field snapshots: `.vti` files with their `.pvd` collection and `.npy` stacks.
struct Volumes {
    dir: PathBuf,
    pvd: PathBuf,
    entries: Vec<(f64, String)>,
    stacks: Vec<NpyStackWriter>,
    times: NpyStackWriter,
    paths: Vec<PathBuf>,
}

impl Volumes {
    fn create(record_dir: &Path, stem: &str, dims: [usize; 3]) -> anyhow::Result<Self> {
        let dir = record_dir.join(format!("{stem}-volume"));
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        let [nx, ny, nz] = dims;
        let mut paths = Vec::new();
        let mut stacks = Vec::new();
        for f in PLANE_FIELDS {
            let p = record_dir.join(format!("{stem}-volume_{f}.npy"));
            stacks.push(NpyStackWriter::create(&p, &[nz, ny, nx], NpyDtype::F32)?);
            paths.push(p);
        }
        let t = record_dir.join(format!("{stem}-volume_t.npy"));
        let times = NpyStackWriter::create(&t, &[], NpyDtype::F64)?;
        paths.push(t);
        let pvd = record_dir.join(format!("{stem}.pvd"));
        paths.push(pvd.clone());
        Ok(Self {
            dir,
            pvd,
            entries: Vec::new(),
            stacks,
            times,
            paths,
        })
    }

    fn write(&mut self, v: &FlowVolume) -> anyhow::Result<()> {
        let k = self.entries.len();
        let file = self.dir.join(format!("volume_{k:06}.vti"));
        let mut w = std::io::BufWriter::new(
            std::fs::File::create(&file)
                .with_context(|| format!("cannot create {}", file.display()))?,
        );
        v.write_vti(&mut w, VtiOptions::default())?;
        w.flush()
            .with_context(|| format!("cannot write {}", file.display()))?;
        for (stack, field) in self.stacks.iter_mut().zip(v.scalars()) {
            stack.append_f64(field)?;
        }
        self.times.append_f64(&[v.time_s])?;
        let dir_name = self
            .dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        self.entries
            .push((v.time_s, format!("{dir_name}/volume_{k:06}.vti")));
        self.paths.push(file);
        // the collection is rewritten after each file, so a killed run leaves a valid one
        let tmp = self.pvd.with_extension("pvd.partial");
        let mut w = std::io::BufWriter::new(
            std::fs::File::create(&tmp)
                .with_context(|| format!("cannot create {}", tmp.display()))?,
        );
        let entries: Vec<(f64, &str)> =
            self.entries.iter().map(|(t, f)| (*t, f.as_str())).collect();
        write_pvd(&mut w, &entries)?;
        w.flush()
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        drop(w);
        std::fs::rename(&tmp, &self.pvd)
            .with_context(|| format!("cannot write {}", self.pvd.display()))?;
        Ok(())
    }

    fn finish(self) -> anyhow::Result<Vec<PathBuf>> {
        for s in self.stacks {
            s.finish()?;
        }
        self.times.finish()?;
        if self.entries.is_empty() {
            let mut w = std::fs::File::create(&self.pvd)
                .with_context(|| format!("cannot create {}", self.pvd.display()))?;
            write_pvd(&mut w, &[])?;
        }
        Ok(self.paths)
    }
}

/// What one speed writes while it runs.
struct Outputs3 {
    forces_path: PathBuf,
    forces_csv: std::io::BufWriter<std::fs::File>,
    force_every: u64,
    samples: Vec<ForceSample>,
    c_z: Vec<f64>,
    planes: Vec<(Plane3, SnapshotWriter)>,
    volumes: Option<Volumes>,
    plane_clock: SnapshotClock,
    volume_clock: SnapshotClock,
    dt_s: f64,
}

impl Outputs3 {
    fn create(
        checked: &CheckedScenario,
        flow: &ChannelFlow3,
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
        writeln!(forces_csv, "t_s,fx_n,fy_n,fz_n,c_d,c_l,c_z")?;
        let force_every = force_stride(outputs.signal_rate_hz, u.dt_s);
        let stem = format!("channel-{tag}");
        let [nx, ny, nz] = flow.dims();
        let dx = u.dx_m;
        let mut planes = Vec::new();
        if outputs.mcap && outputs.snapshot_rate_hz > 0.0 {
            for (name, plane) in checked.planes3(flow) {
                let (rows, pose) = match plane {
                    Plane3::Xy { z } => (ny, GridPose::xy_at((z as f64 + 0.5) * dx)),
                    Plane3::Xz { y } => (nz, GridPose::xz_at((y as f64 + 0.5) * dx)),
                };
                let writer = SnapshotWriter::create_in_plane(
                    record_dir,
                    &format!("{stem}-{name}"),
                    SnapshotGrid {
                        nx,
                        ny: rows,
                        dx_m: dx,
                        origin_m: [0.0, 0.0],
                    },
                    pose,
                    &PLANE_FIELDS,
                )?;
                planes.push((plane, writer));
            }
        }
        let volumes = if outputs.volume_rate_hz > 0.0 {
            Some(Volumes::create(record_dir, &stem, flow.dims())?)
        } else {
            None
        };
        Ok(Self {
            forces_path,
            forces_csv,
            force_every,
            samples: Vec::new(),
            c_z: Vec::new(),
            planes,
            volumes,
            plane_clock: SnapshotClock::new(outputs.snapshot_rate_hz, u.dt_s),
            volume_clock: SnapshotClock::new(outputs.volume_rate_hz, u.dt_s),
            dt_s: u.dt_s,
        })
    }

    /// The step of the next snapshot of either kind.
    fn next_snapshot_step(&self) -> u64 {
        self.plane_clock
            .next_step()
            .min(self.volume_clock.next_step())
    }

    /// The planes and/or the whole fields now.
    fn snapshots(&mut self, flow: &ChannelFlow3, planes: bool, volume: bool) -> anyhow::Result<()> {
        let planes = planes && !self.planes.is_empty();
        let volume = volume && self.volumes.is_some();
        if !(planes || volume) {
            return Ok(());
        }
        let v = flow.volume();
        if planes {
            for (plane, w) in &mut self.planes {
                let fields = v.plane_fields(*plane)?;
                let slices: Vec<&[f32]> = fields.iter().map(Vec::as_slice).collect();
                w.write(v.time_s, &slices)?;
            }
        }
        if volume && let Some(vols) = &mut self.volumes {
            vols.write(&v)?;
        }
        Ok(())
    }

    /// The forces of steps `n0 + 1 ..`, one per step: those on the signal clock are written.
    fn forces(&mut self, flow: &ChannelFlow3, n0: u64, forces: &[[f64; 3]]) -> anyhow::Result<()> {
        for (k, f) in forces.iter().enumerate() {
            let n = n0 + k as u64 + 1;
            if !n.is_multiple_of(self.force_every) {
                continue;
            }
            let [c_d, c_l, c_z] = flow.coefficients_of(*f);
            let t_s = n as f64 * self.dt_s;
            writeln!(
                self.forces_csv,
                "{t_s},{},{},{},{c_d},{c_l},{c_z}",
                f[0], f[1], f[2]
            )?;
            // the 2D statistics read c_D and c_L; the force columns hold newtons here
            self.samples.push(ForceSample {
                t_s,
                fx_n_per_m: f[0],
                fy_n_per_m: f[1],
                c_d,
                c_l,
            });
            self.c_z.push(c_z);
        }
        Ok(())
    }

    /// Closes the files: the samples, their c_Z and the paths written.
    fn finish(mut self) -> anyhow::Result<(Vec<ForceSample>, Vec<f64>, Vec<PathBuf>)> {
        self.forces_csv.flush()?;
        let mut files = vec![self.forces_path];
        for (_, w) in self.planes {
            let written = w.finish()?;
            files.extend(written.paths().into_iter().map(Path::to_path_buf));
        }
        if let Some(v) = self.volumes {
            files.extend(v.finish()?);
        }
        Ok((self.samples, self.c_z, files))
    }
}

/// Steps the tank to its end (or a divergence, or Ctrl-C) in blocks up to the next event,
/// recording the forces per step. A divergence ends this speed with its status; its record
/// so far is kept.
fn step(
    flow: &mut ChannelFlow3,
    outputs: &mut Outputs3,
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
        let forces = flow.advance_recording_forces(block);
        outputs.forces(flow, n0, &forces)?;
        let n = flow.steps();
        if n.is_multiple_of(CHECK_EVERY_STEPS) || n == total {
            if let Err(e) = flow.check_finite() {
                return Ok(("failed", Some(e.to_string())));
            }
            bar.set_position(n);
            if let Some(last) = outputs.samples.last() {
                bar.set_message(format!("t = {:.3} s, c_D = {:.3}", last.t_s, last.c_d));
            }
        }
        let planes = n >= outputs.plane_clock.next_step();
        let volume = n >= outputs.volume_clock.next_step();
        if planes || volume {
            if let Err(e) = flow.check_finite() {
                return Ok(("failed", Some(e.to_string())));
            }
            outputs.snapshots(flow, planes, volume)?;
            if planes {
                outputs.plane_clock.next += 1;
            }
            if volume {
                outputs.volume_clock.next += 1;
            }
        }
    }
    Ok(("completed", None))
}
