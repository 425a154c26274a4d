//! `flowtank run` on a scenario with `flow.model = "lbm"`: the lattice-Boltzmann channel of
//! `[flow.lbm]` (with its obstacle) at each flow speed of `flow.speeds_cm_s`, headless with a
//! progress bar per speed. Writes, per speed, `forces-<v>cm_s.csv` (t, F_x, F_y per unit depth,
//! c_D, c_L), the snapshots (`recordings/channel-<v>cm_s.mcap` with `foxglove.Grid`, `.npy`
//! stacks of ux, uy, vorticity and pressure) and one `summary.json` for the study. A diverging
//! run ends with its time and cause while the other speeds go on; Ctrl-C closes every file and
//! marks the summary incomplete (exit 130).

use super::print_json;
use crate::cli::RunArgs;
use anyhow::Context;
use flowtank::analysis::forces::{ForceSample, ForceStatistics, statistics};
use flowtank::record::snapshots::{SnapshotGrid, SnapshotWriter};
use flowtank::scenario::LoadedScenario;
use flowtank_fsi::lbm::gpu::select_backend;
use flowtank_fsi::lbm::{ChannelFlow, LbmError, Placement};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Fields of the snapshots, in this order.
const FIELDS: [&str; 4] = ["ux_m_s", "uy_m_s", "vorticity_1_s", "pressure_pa"];

/// Statistics start after this fraction of the run (the impulsive start's transient).
const STATISTICS_FROM: f64 = 0.2;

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

/// Runs the channel-flow study of a scenario.
pub fn run(loaded: &LoadedScenario, args: &RunArgs, name: &str) -> anyhow::Result<ExitCode> {
    let s = &loaded.scenario;
    let params = &s.flow.lbm;
    if params.obstacle.is_none() {
        return Err(loaded
            .error_at(
                "flow.lbm",
                "a channel-flow study needs an obstacle: add `[flow.lbm.obstacle]` (the body is \
                 not coupled to the lattice-Boltzmann flow yet)",
            )
            .into());
    }
    if s.flow.speeds_cm_s.is_empty() {
        return Err(loaded
            .error_at("flow.speeds_cm_s", "give at least one flow speed")
            .into());
    }
    // the backend once for the study: `--backend` over `flow.lbm.backend`
    let choice = args.backend.unwrap_or(params.backend);
    let selected = select_backend(choice).map_err(|e| {
        anyhow::anyhow!("{e}").context(format!("backend `{}` was asked for", choice.name()))
    })?;
    let placement = selected
        .placement(params.precision)
        .map_err(|e| loaded.error_at("flow.lbm.precision", e.to_string()))?;
    if !args.json {
        eprintln!("lattice-Boltzmann backend: {}", selected.describe());
    }
    // every speed is set up once before anything runs, so a bad parameter stops the study
    // before any time is spent
    for &v in &s.flow.speeds_cm_s {
        ChannelFlow::on(&placement, params, v / 100.0, s.flow.water)
            .map_err(|e| scenario_error(loaded, &e))?;
    }
    let out_dir = super::run::output_dir(args, name);
    let record_dir = out_dir.join("recordings");
    std::fs::create_dir_all(&record_dir)
        .with_context(|| format!("cannot create the output folder {}", record_dir.display()))?;
    let cancel = super::run::cancel_on_ctrl_c();
    let threads = super::run::requested_threads(args);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the worker threads")?;
    let mut results = Vec::new();
    for &v in &s.flow.speeds_cm_s {
        if cancel.load(Ordering::Relaxed) {
            break;
        }
        let r = pool
            .install(|| run_speed(loaded, args, &placement, v, &out_dir, &record_dir, &cancel))?;
        results.push(r);
    }
    let cancelled = cancel.load(Ordering::Relaxed);
    let summary = serde_json::json!({
        "scenario": name,
        "kind": "lbm-channel",
        "incomplete": cancelled,
        "threads": threads,
        "backend": selected.describe(),
        "adapter": selected.adapter(),
        "speeds": results,
    });
    let summary_path = out_dir.join("summary.json");
    std::fs::write(&summary_path, serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("cannot write {}", summary_path.display()))?;
    if args.json {
        print_json(&summary)?;
    } else {
        println!(
            "{:>10} {:>10} {:>9} {:>9} {:>9} {:>8}  status",
            "speed cm/s", "simulated", "c_D mean", "c_L rms", "f_shed Hz", "St"
        );
        for r in &results {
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
        println!("outputs in {}", out_dir.display());
    }
    let failed = results.iter().any(|r| r.status == "failed");
    Ok(if cancelled {
        ExitCode::from(130)
    } else if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// The scenario key of a channel-flow set-up error.
fn scenario_error(loaded: &LoadedScenario, e: &LbmError) -> flowtank::scenario::ScenarioError {
    let key = match e {
        LbmError::InvalidParameter { name, .. } => match *name {
            n if n.starts_with("obstacle.") => format!("flow.lbm.{n}"),
            n if n.starts_with("turbulence.") => "flow.lbm.turbulence".to_owned(),
            "duration_s" | "ramp_s" | "sponge_m" | "length_m" => format!("flow.lbm.{name}"),
            // names inside the solver that differ from the scenario's keys
            "height_m" => "flow.lbm.width_m".to_owned(),
            "sponge width (cells)" => "flow.lbm.sponge_m".to_owned(),
            "sponge.strength" => "flow.lbm.sponge_strength".to_owned(),
            "velocity_m_s" => "flow.lbm.velocity_scale_m_s".to_owned(),
            "lattice_velocity" => "flow.lbm.lattice_velocity".to_owned(),
            _ => "flow.lbm".to_owned(),
        },
        LbmError::Mach { .. } => "flow.lbm.lattice_velocity".to_owned(),
        LbmError::Resolution { .. } | LbmError::Tau { .. } => "flow.lbm.cells_across".to_owned(),
        _ => "flow.lbm".to_owned(),
    };
    loaded.error_at(&key, e.to_string())
}

fn run_speed(
    loaded: &LoadedScenario,
    args: &RunArgs,
    placement: &Placement,
    speed_cm_s: f64,
    out_dir: &Path,
    record_dir: &Path,
    cancel: &AtomicBool,
) -> anyhow::Result<SpeedResult> {
    let s = &loaded.scenario;
    let mut flow = ChannelFlow::on(placement, &s.flow.lbm, speed_cm_s / 100.0, s.flow.water)
        .map_err(|e| scenario_error(loaded, &e))?;
    let u = *flow.units();
    let total = flow.total_steps();
    let tag = format!("{speed_cm_s:.1}cm_s");
    let bar = if args.json {
        ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden())
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>10} [{bar:40}] {percent:>3}%  {elapsed_precise} (ETA {eta})  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_prefix(format!("{speed_cm_s} cm/s"));
    let forces_path = out_dir.join(format!("forces-{tag}.csv"));
    let mut forces_csv = std::io::BufWriter::new(
        std::fs::File::create(&forces_path)
            .with_context(|| format!("cannot create {}", forces_path.display()))?,
    );
    writeln!(forces_csv, "t_s,fx_n_per_m,fy_n_per_m,c_d,c_l")?;
    let outputs = &s.outputs;
    let every = |rate_hz: f64| {
        if rate_hz > 0.0 {
            ((1.0 / (rate_hz * u.dt_s)).round() as u64).max(1)
        } else {
            u64::MAX
        }
    };
    let force_every = every(outputs.signal_rate_hz);
    // snapshots on the clock (k / rate), so that their times do not drift with dt's rounding
    let snapshot_period_s = if outputs.snapshot_rate_hz > 0.0 {
        1.0 / outputs.snapshot_rate_hz
    } else {
        f64::INFINITY
    };
    let mut next_snapshot = 1_u64;
    let mut snapshots = if outputs.mcap && outputs.snapshot_rate_hz > 0.0 {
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
    let mut samples: Vec<ForceSample> = Vec::new();
    let started = std::time::Instant::now();
    let mut status = "completed";
    let mut error = None;
    let write_snapshot =
        |flow: &mut ChannelFlow, w: &mut Option<SnapshotWriter>| -> anyhow::Result<()> {
            if let Some(w) = w {
                let f = flow.snapshot()?;
                w.write(
                    f.time_s,
                    &[&f.ux_m_s, &f.uy_m_s, &f.vorticity_1_s, &f.pressure_pa],
                )?;
            }
            Ok(())
        };
    write_snapshot(&mut flow, &mut snapshots)?;
    // a device error ends this speed like a divergence: its record so far is kept
    let fail = |status: &mut &'static str, error: &mut Option<String>, e: LbmError| {
        *status = "failed";
        *error = Some(e.to_string());
    };
    // steps run in blocks up to the next event (the divergence check every 500 steps, the next
    // snapshot, the end), their forces recorded per step: on a GPU that is one read-back per
    // block instead of one per force sample
    let snapshot_step = |k: u64| -> u64 {
        let t = k as f64 * snapshot_period_s - 0.5 * u.dt_s;
        if t.is_finite() {
            (t / u.dt_s).ceil().max(1.0) as u64
        } else {
            u64::MAX
        }
    };
    while flow.steps() < total {
        if cancel.load(Ordering::Relaxed) {
            status = "cancelled";
            break;
        }
        let n0 = flow.steps();
        let next_check = (n0 / 500 + 1) * 500;
        let block = total
            .min(next_check)
            .min(snapshot_step(next_snapshot).max(n0 + 1))
            - n0;
        let forces = match flow.advance_recording_forces(block) {
            Ok(f) => f,
            Err(e) => {
                fail(&mut status, &mut error, e);
                break;
            }
        };
        for (k, f) in forces.iter().enumerate() {
            let n = n0 + k as u64 + 1;
            if !n.is_multiple_of(force_every) {
                continue;
            }
            let (c_d, c_l) = flow.coefficients_of(*f);
            let sample = ForceSample {
                t_s: n as f64 * u.dt_s,
                fx_n_per_m: f[0],
                fy_n_per_m: f[1],
                c_d,
                c_l,
            };
            writeln!(
                forces_csv,
                "{},{},{},{},{}",
                sample.t_s, sample.fx_n_per_m, sample.fy_n_per_m, sample.c_d, sample.c_l
            )?;
            samples.push(sample);
        }
        let n = flow.steps();
        if n % 500 == 0 || n == total {
            if let Err(e) = flow.check_finite() {
                fail(&mut status, &mut error, e);
                break;
            }
            bar.set_position(n);
            if let Some(last) = samples.last() {
                bar.set_message(format!("t = {:.2} s, c_D = {:.3}", last.t_s, last.c_d));
            }
        }
        if n >= snapshot_step(next_snapshot) {
            write_snapshot(&mut flow, &mut snapshots)?;
            next_snapshot += 1;
        }
    }
    bar.finish_and_clear();
    forces_csv.flush()?;
    let mut files = vec![forces_path];
    if let Some(w) = snapshots {
        let written = w.finish()?;
        files.extend(written.paths().into_iter().map(Path::to_path_buf));
    }
    // a diverging run keeps its record; the statistics use the finite samples before it
    samples.retain(|x| x.c_d.is_finite() && x.c_l.is_finite());
    let from = STATISTICS_FROM * s.flow.lbm.duration_s;
    let stats =
        (samples.iter().filter(|x| x.t_s >= from).count() > 1).then(|| statistics(&samples, from));
    let width = flow.obstacle_frontal_width_m();
    let speed = speed_cm_s / 100.0;
    let strouhal = stats
        .as_ref()
        .map(|st| st.shedding_frequency_hz * width / speed)
        .filter(|v| v.is_finite());
    Ok(SpeedResult {
        flow_speed_cm_s: speed_cm_s,
        status,
        error,
        simulated_s: flow.time_s(),
        wall_s: started.elapsed().as_secs_f64(),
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
    })
}
