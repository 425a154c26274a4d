//! `flowtank bench fsi`: the realtime factor of one coupled trial of the fish in the 2D
//! lattice-Boltzmann tank, with an optional profile of where its time goes.

use super::{
    TrialTiming, load_average, print_json, process_cpu_time, timed_trial, top_speed_trial,
};
use crate::cli::BenchArgs;
use std::process::ExitCode;

/// The full lattice-Boltzmann campaign, embedded for `bench fsi`.
const LBM_SCENARIO: &str = include_str!("../../../scenarios/paper-flow-sweep-lbm.toml");
/// Its quick variant (`bench fsi --quick`).
const LBM_QUICK_SCENARIO: &str = include_str!("../../../scenarios/paper-flow-sweep-lbm-quick.toml");

/// Realtime factor of one coupled trial: the fish in the lattice-Boltzmann tank of
/// `scenarios/paper-flow-sweep-lbm.toml` (`--quick`: its quick variant) at its top speed,
/// PID-LRLES, for `--steps` milliseconds of simulated time (default 2000, from the trial's
/// start: warm-up included), on `--backend` (cpu by default; gpu when a device is lent).
pub(super) fn fsi(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    use flowtank::campaign::Campaign;
    use flowtank::scenario::LoadedScenario;
    let (origin, text) = if args.quick {
        (
            "<embedded paper-flow-sweep-lbm-quick.toml>",
            LBM_QUICK_SCENARIO,
        )
    } else {
        ("<embedded paper-flow-sweep-lbm.toml>", LBM_SCENARIO)
    };
    let loaded = LoadedScenario::from_text(origin.into(), text.into())?;
    let campaign = Campaign::with_backend(loaded, Some(args.backend))?;
    let spec = top_speed_trial(&campaign)?;
    let simulated_s = args.steps.unwrap_or(2000).max(10) as f64 / 1000.0;
    let s = campaign.scenario.scenario();
    let probe = campaign
        .scenario
        .tank(spec.flow_speed_m_s())
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let units = *probe.units();
    let per_body_step = probe.lattice_steps_per_body_step();
    drop(probe);
    if args.profile {
        flowtank_fsi::profile::enable(Some(process_cpu_time));
    }
    let timing = timed_trial(&campaign, spec, simulated_s);
    flowtank_fsi::profile::disable();
    let TrialTiming {
        reached_s: reached,
        wall_s: wall,
        cpu_seconds,
    } = timing?;
    let totals = args.profile.then(flowtank_fsi::profile::totals);
    let threads = rayon::current_num_threads();
    // the bare kernel on the same grid, operator and threads, in the same call (CPU only: the
    // GPU's kernel is `bench lbm --backend gpu`)
    let bare_kernel_mlups = if campaign.backend().is_some_and(|b| b.starts_with("cpu")) {
        use flowtank_fsi::lbm::storage::Precision;
        let b = flowtank_fsi::lbm::bench::bench_lbm(
            units.nx,
            units.ny,
            threads,
            units.operator,
            Precision::F32,
            200,
        )?;
        Some(b.mlups)
    } else {
        None
    };
    let realtime = reached / wall;
    let cells = (units.nx * units.ny) as f64;
    let lattice_steps = reached / units.dt_s;
    let coupled_mlups = cells * lattice_steps / wall / 1e6;
    let mut out = serde_json::json!({
        "bench": "fsi",
        "metric": "realtime_factor",
        "value": realtime,
        "unit": "simulated s per wall s",
        "realtime_factor": realtime,
        "simulated_s": reached,
        "wall_seconds": wall,
        "scenario": s.name,
        "flow_speed_cm_s": spec.flow_speed_cm_s,
        "controller": spec.controller_name,
        "backend": campaign.backend(),
        "lattice": { "nx": units.nx, "ny": units.ny, "dx_m": units.dx_m, "dt_s": units.dt_s },
        "lattice_steps_per_body_step": per_body_step,
        "body_time_step_s": s.body.time_step_s,
        "coupled_mlups": coupled_mlups,
        "bare_kernel_mlups": bare_kernel_mlups,
        "coupled_to_bare_kernel": bare_kernel_mlups.map(|b| coupled_mlups / b),
        "threads": threads,
        "cpu_seconds": cpu_seconds,
        // busy share of the threads' wall time: 1 when every thread worked all along
        "cpu_utilisation": cpu_seconds.map(|c| c / (wall * threads as f64)),
        "load_average": load_average(),
    });
    let body_steps = (reached / s.body.time_step_s).round().max(1.0);
    let profile = totals.map(|t| profile_breakdown(&t, wall, body_steps));
    if let Some(p) = &profile {
        out["profile"] = p.to_json();
    }
    if args.json {
        print_json(&out)?;
    } else {
        println!(
            "fsi bench: {} at {} cm/s in the {}x{} lattice ({:.1} mm cells) on {}: {reached:.2} s simulated in {wall:.1} s, realtime factor {realtime:.3}",
            spec.controller_name,
            spec.flow_speed_cm_s,
            units.nx,
            units.ny,
            units.dx_m * 1e3,
            campaign.backend().unwrap_or("?"),
        );
        if let Some(p) = &profile {
            print!("{}", p.table());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The profile of one coupled trial, per body step.
struct Breakdown {
    /// (part, ms per body step, share of the trial's wall time, cores busy, calls per body
    /// step)
    rows: Vec<(&'static str, f64, f64, Option<f64>, f64)>,
    rest_ms: f64,
    body_steps: f64,
    wall_ms_per_body_step: f64,
    uploads_per_body_step: f64,
    upload_bytes_per_body_step: f64,
    downloads_per_body_step: f64,
    download_bytes_per_body_step: f64,
}

fn profile_breakdown(t: &flowtank_fsi::profile::Totals, wall_s: f64, body_steps: f64) -> Breakdown {
    // the rod's steps counted by the profile are the body steps (the estimate from the time
    // reached is the fallback)
    let body_steps = t
        .parts
        .iter()
        .find(|p| p.part == flowtank_fsi::profile::Part::RodStep && p.calls > 0)
        .map_or(body_steps, |p| p.calls as f64);
    let per = |x: f64| x / body_steps;
    let rows: Vec<_> = t
        .parts
        .iter()
        .filter(|p| p.calls > 0)
        .map(|p| {
            let busy = (p.cpu_s > 0.0 && p.wall_s > 0.0).then(|| p.cpu_s / p.wall_s);
            (
                p.part.name(),
                per(p.wall_s) * 1e3,
                p.wall_s / wall_s,
                busy,
                per(p.calls as f64),
            )
        })
        .collect();
    let timed: f64 = t.parts.iter().map(|p| p.wall_s).sum();
    Breakdown {
        rows,
        rest_ms: per((wall_s - timed).max(0.0)) * 1e3,
        body_steps,
        wall_ms_per_body_step: per(wall_s) * 1e3,
        uploads_per_body_step: per(t.uploads.0 as f64),
        upload_bytes_per_body_step: per(t.uploads.1 as f64),
        downloads_per_body_step: per(t.downloads.0 as f64),
        download_bytes_per_body_step: per(t.downloads.1 as f64),
    }
}

impl Breakdown {
    fn to_json(&self) -> serde_json::Value {
        let parts: Vec<_> = self
            .rows
            .iter()
            .map(|&(name, ms, share, busy, calls)| {
                serde_json::json!({
                    "part": name,
                    "ms_per_body_step": ms,
                    "share_of_wall": share,
                    "cores_busy": busy,
                    "calls_per_body_step": calls,
                })
            })
            .collect();
        serde_json::json!({
            "body_steps": self.body_steps,
            "parts": parts,
            "untimed_ms_per_body_step": self.rest_ms,
            "wall_ms_per_body_step": self.wall_ms_per_body_step,
            "host_to_device_per_body_step": self.uploads_per_body_step,
            "host_to_device_bytes_per_body_step": self.upload_bytes_per_body_step,
            "device_to_host_per_body_step": self.downloads_per_body_step,
            "device_to_host_bytes_per_body_step": self.download_bytes_per_body_step,
        })
    }

    fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut t = format!(
            "{:<28} {:>12} {:>8} {:>11} {:>10}\n",
            "part", "ms/body step", "share", "cores busy", "calls/step"
        );
        for &(name, ms, share, busy, calls) in &self.rows {
            let busy = busy.map_or_else(|| "-".to_owned(), |b| format!("{b:.2}"));
            let _ = writeln!(
                t,
                "{name:<28} {ms:>12.3} {:>7.1}% {busy:>11} {calls:>10.1}",
                share * 100.0
            );
        }
        let _ = writeln!(
            t,
            "{:<28} {:>12.3} {:>7.1}%",
            "untimed",
            self.rest_ms,
            100.0 * self.rest_ms / self.wall_ms_per_body_step.max(f64::MIN_POSITIVE)
        );
        let _ = writeln!(
            t,
            "{:<28} {:>12.3}",
            "body step (wall)", self.wall_ms_per_body_step
        );
        let _ = writeln!(
            t,
            "host-device transfers per body step: {:.1} uploads ({:.0} B), {:.1} read-backs ({:.0} B)",
            self.uploads_per_body_step,
            self.upload_bytes_per_body_step,
            self.downloads_per_body_step,
            self.download_bytes_per_body_step
        );
        t
    }
}
