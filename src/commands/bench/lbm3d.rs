//! `flowtank bench lbm3d`: the D3Q19 CPU kernel (`flowtank_fsi::lbm3d`) against a copy
//! bandwidth measured in the same call, counted as `bench lbm` counts it.

use super::{load_average, print_json};
use crate::cli::BenchArgs;
use anyhow::{Context, bail};
use flowtank_fsi::lbm::BackendChoice;
use flowtank_fsi::lbm::storage::Precision;
use flowtank_fsi::lbm3d::bench::{Lbm3Bench, bench_lbm3};
use flowtank_fsi::lbm3d::{DEFAULT_MEMORY_LIMIT_BYTES, Operator3, Streaming};
use std::process::ExitCode;

/// The benchmark lattice: 128³ cells, periodic. Its two f32 lattices take 2 x 19 planes of
/// 8 MiB (304 MiB), ten times the 32 MiB L3 of the development machine and far above any
/// laptop or server L3 per core, so every step streams from memory, as the 2D bench's
/// 2048 x 1024 (144 MiB) does. A cube keeps the 2 x 128 rim cells of a layer a small share
/// (1.6 %) of its 16384 cells.
pub const LBM3_BENCH_DIMS: [usize; 3] = [128, 128, 128];

/// Relaxation time of the benchmark lattice (the 2D bench's).
const TAU: f64 = 0.6;

/// The target: the kernel at 0.8 of the copy bandwidth, D3Q19 f32, 2 threads.
pub const LBM3_TARGET_ROOFLINE_FRACTION: f64 = 0.8;

/// The target for the high-Reynolds operator (the regularised Smagorinsky BGK).
pub const LBM3_HIGH_RE_TARGET_ROOFLINE_FRACTION: f64 = 0.6;

/// BGK, TRT (Lambda = 3/16), the recursive-regularised BGK and, the high-Re operator, the
/// same with the Smagorinsky eddy viscosity (C_s = 0.1 as in 2D), all at [`TAU`].
fn bench_operators() -> [Operator3; 4] {
    [
        Operator3::Bgk { tau: TAU },
        Operator3::trt(TAU),
        Operator3::RegularizedBgk { tau: TAU },
        Operator3::RegularizedSmagorinskyBgk {
            tau: TAU,
            smagorinsky_constant: flowtank_fsi::lbm::collision::DEFAULT_SMAGORINSKY_CONSTANT,
        },
    ]
}

/// The device benchmark's lattice on real hardware: 256³ f32 periodic, two lattices of 1.27 GB
/// (far beyond any GPU cache, within an 8 GB card); a software adapter (lavapipe, only with
/// `--backend gpu`) gets 32³.
pub const LBM3_GPU_BENCH_DIMS: [usize; 3] = [256, 256, 256];

/// `bench lbm3d --backend gpu`: BGK, TRT and the regularised BGK on the device against a
/// device copy measured in the same run.
fn run_gpu(
    args: &BenchArgs,
    ctx: &std::sync::Arc<flowtank_fsi::lbm::gpu::GpuContext>,
    steps: u64,
) -> anyhow::Result<ExitCode> {
    use flowtank_fsi::lbm3d::gpu::DeviceStorage3;
    use flowtank_fsi::lbm3d::gpu::bench::bench_gpu3_with_storage;
    let dims = if ctx.adapter().is_hardware() {
        LBM3_GPU_BENCH_DIMS
    } else {
        [32, 32, 32]
    };
    let b = bench_gpu3_with_storage(
        ctx,
        dims,
        &bench_operators(),
        steps,
        &[DeviceStorage3::F32, DeviceStorage3::F16],
    )?;
    let bgk = |storage: &str| {
        b.cases
            .iter()
            .find(|c| c.operator == "bgk" && c.storage == storage)
            .cloned()
            .with_context(|| format!("the BGK {storage} case ran"))
    };
    let headline = bgk("f32")?;
    let f16 = bgk("f16")?;
    let target = LBM3_TARGET_ROOFLINE_FRACTION;
    let [nx, ny, nz] = dims;
    let out = serde_json::json!({
        "bench": "lbm3d",
        "metric": "mlups",
        "value": headline.mlups,
        "unit": "MLUPS",
        "mlups": headline.mlups,
        "roofline_fraction": headline.roofline_fraction,
        "bytes_per_update": headline.bytes_per_update,
        "effective_gb_s": headline.effective_gb_s,
        "copy_gb_s": b.copy_gb_s,
        "copy": "device-to-device copy_buffer_to_buffer, 2 x 256 MiB, both buffers counted",
        "backend": "gpu",
        "adapter": b.adapter,
        "lattice": { "nx": nx, "ny": ny, "nz": nz, "model": "D3Q19", "precision": "f32" },
        "target_roofline_fraction": target,
        "meets_target": headline.roofline_fraction >= target,
        "f16": {
            "mlups": f16.mlups,
            "bytes_per_cell": f16.bytes_per_cell,
            "roofline_fraction": f16.roofline_fraction,
            "speed_vs_f32": f16.mlups / headline.mlups,
        },
        "cases": b.cases,
    });
    if args.json {
        print_json(&out)?;
    } else {
        for c in &b.cases {
            println!(
                "  {} {} ({} B/cell) {nx}x{ny}x{nz}: {:.0} MLUPS, {:.1} GB/s effective, roofline fraction {:.2}",
                c.operator,
                c.storage,
                c.bytes_per_cell,
                c.mlups,
                c.effective_gb_s,
                c.roofline_fraction
            );
        }
        println!(
            "lbm3d GPU bench on {} (headline BGK f32 {nx}x{ny}x{nz}): {:.0} MLUPS, copy {:.1} GB/s, roofline fraction {:.2} (target {target})",
            b.adapter.name, headline.mlups, b.copy_gb_s, headline.roofline_fraction
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// BGK, TRT (Lambda = 3/16) and the recursive-regularised BGK, f32, with two lattices at 1 and
/// 2 threads and in place (one lattice, the AA pattern) at 2, each against its own copy
/// measurement; the headline is BGK with two lattices at 2 threads, `in_place` the same
/// operator in place. `--steps` sets the timed steps per case (default 20).
pub fn run(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    // every setting checked before anything runs
    if args.quick || args.profile {
        bail!("bench lbm3d takes --steps, --json and --backend only (no --quick or --profile)");
    }
    let steps = args.steps.unwrap_or(20);
    if steps == 0 {
        bail!("bench lbm3d: --steps must be at least 1");
    }
    if args.backend != BackendChoice::Cpu {
        use flowtank_fsi::lbm::gpu::{Selected, select_backend};
        match select_backend(args.backend)? {
            Selected::Gpu(ctx) => return run_gpu(args, &ctx, steps as u64),
            Selected::Cpu { reason } => {
                if !args.json {
                    eprintln!("bench lbm3d --backend auto: {reason}; benchmarking the CPU path");
                }
            }
        }
    }
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(2);
    let operators = bench_operators();
    let [nx, ny, nz] = LBM3_BENCH_DIMS;
    let load_before = load_average();
    let mut cases: Vec<Lbm3Bench> = Vec::new();
    for operator in operators {
        let runs = (1..=threads)
            .map(|t| (t, Streaming::TwoLattices))
            .chain([(threads, Streaming::InPlace)]);
        for (t, streaming) in runs {
            let b = bench_lbm3(
                LBM3_BENCH_DIMS,
                t,
                operator,
                Precision::F32,
                streaming,
                steps as u64,
                DEFAULT_MEMORY_LIMIT_BYTES,
            )?;
            if !args.json {
                println!(
                    "  {} f32 {nx}x{ny}x{nz} {} ({:.1} B/cell), {t} thread(s): {:.1} MLUPS (median step {:.1}), {:.1} GB/s effective, copy {:.1} GB/s, roofline fraction {:.2}",
                    b.operator,
                    b.streaming.name(),
                    b.bytes_per_cell,
                    b.mlups,
                    b.mlups_median_step,
                    b.effective_gb_s,
                    b.copy_gb_s,
                    b.roofline_fraction
                );
            }
            cases.push(b);
        }
    }
    let load_after = load_average();
    let find = |name: &str, streaming: Streaming| {
        cases
            .iter()
            .find(|b| b.operator == name && b.threads == threads && b.streaming == streaming)
            .cloned()
            .with_context(|| format!("the {name} cases ran"))
    };
    let headline = find("bgk", Streaming::TwoLattices)?;
    let in_place = find("bgk", Streaming::InPlace)?;
    let high_re_name = "regularized-smagorinsky-bgk";
    let high_re = [
        find(high_re_name, Streaming::TwoLattices)?,
        find(high_re_name, Streaming::InPlace)?,
    ];
    let high_re_target = LBM3_HIGH_RE_TARGET_ROOFLINE_FRACTION;
    let target = LBM3_TARGET_ROOFLINE_FRACTION;
    let out = serde_json::json!({
        "bench": "lbm3d",
        "metric": "mlups",
        "value": headline.mlups,
        "unit": "MLUPS",
        "mlups": headline.mlups,
        "roofline_fraction": headline.roofline_fraction,
        "roofline_fraction_median_step": headline.roofline_fraction_median_step,
        "bytes_per_update": headline.bytes_per_update,
        "effective_gb_s": headline.effective_gb_s,
        "copy_gb_s": headline.copy_gb_s,
        "bytes_per_cell": headline.bytes_per_cell,
        "in_place": {
            "mlups": in_place.mlups,
            "roofline_fraction": in_place.roofline_fraction,
            "bytes_per_cell": in_place.bytes_per_cell,
            "copy_gb_s": in_place.copy_gb_s,
            "speed_over_two_lattices": in_place.mlups / headline.mlups,
            "meets_target": in_place.roofline_fraction >= target,
        },
        "backend": "cpu",
        "lattice": { "nx": nx, "ny": ny, "nz": nz, "model": "D3Q19", "precision": "f32" },
        "threads": threads,
        "target_roofline_fraction": target,
        "meets_target": headline.roofline_fraction >= target,
        "high_re_operator": {
            "name": high_re_name,
            "target_roofline_fraction": high_re_target,
            "cases": high_re.iter().map(|b| serde_json::json!({
                "streaming": b.streaming.name(),
                "mlups": b.mlups,
                "roofline_fraction": b.roofline_fraction,
                "meets_target": b.roofline_fraction >= high_re_target,
            })).collect::<Vec<_>>(),
        },
        "load_average_before": load_before,
        "load_average_after": load_after,
        "cases": cases.iter().map(|b| {
            let mut v = serde_json::to_value(b).unwrap_or_default();
            v["operator_name"] = serde_json::json!(b.operator);
            v["streaming"] = serde_json::json!(b.streaming.name());
            v
        }).collect::<Vec<_>>(),
    });
    if args.json {
        print_json(&out)?;
    } else {
        if let (Some(a), Some(b)) = (&load_before, &load_after) {
            println!(
                "  load average (1, 5, 15 min) before {a:?}, after {b:?}: above ~{threads} other work shared the cores"
            );
        }
        println!(
            "lbm3d bench (headline BGK f32 {nx}x{ny}x{nz}, {threads} threads): {:.1} MLUPS, {} B/update, {:.1} GB/s of a {:.1} GB/s copy: roofline fraction {:.2} (target {target}: {})",
            headline.mlups,
            headline.bytes_per_update,
            headline.effective_gb_s,
            headline.copy_gb_s,
            headline.roofline_fraction,
            if headline.roofline_fraction >= target {
                "met"
            } else {
                "NOT met"
            }
        );
        println!(
            "  in place (one lattice, {:.1} B/cell against {:.1}): {:.1} MLUPS, {:.2}x the two-lattice kernel, roofline fraction {:.2}",
            in_place.bytes_per_cell,
            headline.bytes_per_cell,
            in_place.mlups,
            in_place.mlups / headline.mlups,
            in_place.roofline_fraction
        );
        for b in &high_re {
            println!(
                "  high-Re {high_re_name} {}: {:.1} MLUPS, roofline fraction {:.2} (target {high_re_target}: {})",
                b.streaming.name(),
                b.mlups,
                b.roofline_fraction,
                if b.roofline_fraction >= high_re_target {
                    "met"
                } else {
                    "NOT met"
                }
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
