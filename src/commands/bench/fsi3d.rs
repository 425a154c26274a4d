//! `flowtank bench fsi3d`: the realtime factor of one coupled trial with the fish's surface in
//! the 3D tank (`scenarios/fish-lbm3d-quick.toml`, embedded: the calibrated fish, 6 mm cells,
//! PID-LRLES at 32.6 cm/s) on the CPU path, beside the bare D3Q19 kernel on the same grid,
//! operator and threads in the same call. A lent device runs the same command once the 3D tank
//! has its open ends and local forces on the GPU (issue 19).

use super::{TrialTiming, load_average, print_json, timed_trial, top_speed_trial};
use crate::cli::BenchArgs;
use flowtank_fsi::FlowModel;
use flowtank_fsi::lbm::storage::Precision;
use flowtank_fsi::lbm3d::bench::bench_lbm3;
use flowtank_fsi::lbm3d::{DEFAULT_MEMORY_LIMIT_BYTES, Streaming};
use std::process::ExitCode;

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
    let spec = top_speed_trial(&campaign)?;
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
    let TrialTiming {
        reached_s: reached,
        wall_s: wall,
        cpu_seconds,
    } = timed_trial(&campaign, spec, simulated_s)?;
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
