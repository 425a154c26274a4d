//! `flowtank bench fsi3d`: the realtime factor of one coupled trial with the fish's surface in
//! the 3D tank (`scenarios/fish-lbm3d-quick.toml`, embedded: the calibrated fish, 6 mm cells,
//! PID-LRLES at 32.6 cm/s) on the CPU path, beside the bare D3Q19 kernel on the same grid,
//! operator and threads in the same call. A lent device runs the same command once the 3D tank
//! has its open ends and local forces on the GPU (issue 19).

use super::{Span, load_average, print_json, process_cpu_seconds};
use crate::cli::BenchArgs;
use anyhow::{Context, bail};
use flowtank_fsi::FlowModel;
use flowtank_fsi::lbm::storage::Precision;
use flowtank_fsi::lbm3d::bench::bench_lbm3;
use flowtank_fsi::lbm3d::{DEFAULT_MEMORY_LIMIT_BYTES, Streaming};
use std::process::ExitCode;
use std::time::Instant;

/// The fish in the 3D tank, embedded for `bench fsi3d`.
const FISH_3D_SCENARIO: &str = include_str!("../../../scenarios/fish-lbm3d-quick.toml");

/// One coupled trial for `--steps` milliseconds (default 500, warm-up included).
pub fn run(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    use flowtank::campaign::Campaign;
    use flowtank::scenario::LoadedScenario;
    let loaded = LoadedScenario::from_text(
        "<embedded fish-lbm3d-quick.toml>".into(),
        FISH_3D_SCENARIO.into(),
    )?;
    let campaign = Campaign::with_backend(loaded, Some(args.backend))?;
    let spec = campaign
        .trials
        .iter()
        .filter(|t| t.controller_name == "PID-LRLES")
        .max_by(|a, b| a.flow_speed_cm_s.total_cmp(&b.flow_speed_cm_s))
        .context("the scenario has a PID-LRLES trial")?;
    let simulated_s = args.steps.unwrap_or(500).max(10) as f64 / 1000.0;
    let s = campaign.scenario.scenario();
    let mut probe = campaign
        .scenario
        .tank3(spec.flow_speed_m_s())
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let units = *probe.units();
    let dims = probe.channel_flow().dims();
    let operator = probe.channel_flow().operator();
    let per_body_step = probe.lattice_steps_per_body_step();
    let name = probe.name();
    drop(probe);
    let mut span = Span {
        until_s: simulated_s,
        reached_s: 0.0,
    };
    let cpu_before = process_cpu_seconds();
    let start = Instant::now();
    let result = campaign.run_trial(spec, &mut span);
    let wall = start.elapsed().as_secs_f64();
    let cpu_seconds = process_cpu_seconds().zip(cpu_before).map(|(a, b)| a - b);
    if let Some(f) = &result.failure {
        bail!("the benchmark trial failed: {f}");
    }
    let threads = rayon::current_num_threads();
    let bare = bench_lbm3(
        dims,
        threads,
        operator,
        Precision::F32,
        Streaming::TwoLattices,
        50,
        DEFAULT_MEMORY_LIMIT_BYTES,
    )?;
    let reached = span.reached_s + 1.0 / s.control.rate_hz;
    let realtime = reached / wall;
    let cells = dims.iter().map(|&n| n as f64).product::<f64>();
    let coupled_mlups = cells * (reached / units.dt_s) / wall / 1e6;
    let out = serde_json::json!({
        "bench": "fsi3d",
        "metric": "realtime_factor",
        "value": realtime,
        "unit": "simulated s per wall s",
        "realtime_factor": realtime,
        "simulated_s": reached,
        "wall_seconds": wall,
        "scenario": s.name,
        "flow_model": name,
        "flow_speed_cm_s": spec.flow_speed_cm_s,
        "controller": spec.controller_name,
        "backend": campaign.backend(),
        "lattice": { "nx": dims[0], "ny": dims[1], "nz": dims[2], "dx_m": units.dx_m, "dt_s": units.dt_s },
        "lattice_steps_per_body_step": per_body_step,
        "body_time_step_s": s.body.time_step_s,
        "coupled_mlups": coupled_mlups,
        "bare_kernel_mlups": bare.mlups,
        "coupled_to_bare_kernel": coupled_mlups / bare.mlups,
        "threads": threads,
        "cpu_seconds": cpu_seconds,
        "cpu_utilisation": cpu_seconds.map(|c| c / (wall * threads as f64)),
        "load_average": load_average(),
    });
    if args.json {
        print_json(&out)?;
    } else {
        println!(
            "fsi3d bench: {} at {} cm/s in the {}x{}x{} tank ({:.1} mm cells) on {}: {reached:.2} s \
             simulated in {wall:.1} s, realtime factor {realtime:.4}; coupled {coupled_mlups:.1} \
             MLUPS, the bare kernel {:.1} MLUPS",
            spec.controller_name,
            spec.flow_speed_cm_s,
            dims[0],
            dims[1],
            dims[2],
            units.dx_m * 1e3,
            campaign.backend().unwrap_or("?"),
            bare.mlups,
        );
    }
    Ok(ExitCode::SUCCESS)
}
