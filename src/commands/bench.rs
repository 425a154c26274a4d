//! `flowtank bench NAME`: measured speed figures, printed as `{"bench","metric","value","unit",...}`.

use super::print_json;
use crate::cli::BenchArgs;
use anyhow::{Context, bail};
use flowtank_controller::block::{EnvelopeController, SensorSample};
use flowtank_controller::build::{LoopSettings, build_tracking};
use flowtank_controller::presets::preset;
use flowtank_controller::reference::EnvelopeReference;
use flowtank_controller::valves::ValveRhythm;
use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

mod fsi;
mod fsi3d;
mod lbm3d;
mod sweep;

/// Runs a benchmark by name.
pub fn run(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    match args.name.as_str() {
        "controller" => controller(args),
        "body" => body(args),
        "trial" => trial(args),
        "lbm" => lbm(args),
        "lbm3d" => lbm3d::run(args),
        "fsi" => fsi::fsi(args),
        "fsi3d" => fsi3d::run(args),
        "dmd" => dmd_bench(args),
        "sweep" => sweep::run(args),
        other => {
            bail!(
                "unknown benchmark `{other}`; benchmarks: controller, body, trial, lbm, lbm3d, fsi, fsi3d, dmd, sweep"
            )
        }
    }
}

/// ns per PID-LRLES step (the paper's design, 21 LC states), measured on the tracking law alone
/// and on the whole controller block (envelope reconstructor + law + valve rhythm).
fn controller(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    let steps = args.steps.unwrap_or(5_000_000).max(1000);
    let gains = preset("paper-pid-lrles")
        .context("preset paper-pid-lrles")?
        .gains;
    let reference = EnvelopeReference::paper_flow_study();
    let settings = LoopSettings::default();
    let mut law = build_tracking(&gains, reference, settings)?;
    let lc_states = law.state_count() - 1;
    let dt = settings.dt_s;
    // A plausible envelope: the reference plus a small periodic error, so no branch is idle.
    let envelope = |k: usize| {
        let t = k as f64 * dt;
        reference.value_rad(t) + 0.02 * (7.0 * t).sin()
    };
    let warm = steps / 10;
    for k in 0..warm {
        black_box(law.step(k as f64 * dt, envelope(k)));
    }
    let start = Instant::now();
    for k in warm..warm + steps {
        black_box(law.step(black_box(k as f64 * dt), black_box(envelope(k))));
    }
    let law_ns = start.elapsed().as_secs_f64() * 1e9 / steps as f64;

    let mut block = EnvelopeController::new(
        build_tracking(&gains, reference, settings)?,
        ValveRhythm::paper(),
    )?;
    let start = Instant::now();
    for k in 0..steps {
        let t = k as f64 * dt;
        // 100 Hz sensor under the 1 kHz loop.
        let sample_k = k - k % 10;
        let ts = sample_k as f64 * dt;
        let angle = envelope(sample_k) * (std::f64::consts::TAU * 1.2 * ts).sin();
        black_box(block.step_closed_loop(
            t,
            t,
            black_box(SensorSample {
                sample_time_s: ts,
                angle_rad: angle,
            }),
        ));
    }
    let block_ns = start.elapsed().as_secs_f64() * 1e9 / steps as f64;
    let budget_ns = dt * 1e9;
    let out = serde_json::json!({
        "bench": "controller",
        "metric": "ns_per_step",
        "value": law_ns,
        "unit": "ns",
        "preset": "paper-pid-lrles",
        "lc_states": lc_states,
        "steps": steps,
        "block_ns_per_step": block_ns,
        "realtime_budget_ns": budget_ns,
        "headroom": budget_ns / law_ns,
        "target_ns": 1000.0,
        "meets_target": law_ns < 1000.0,
    });
    if args.json {
        print_json(&out)?;
    } else {
        println!(
            "controller bench: PID-LRLES (paper preset, {lc_states} LC states), {steps} steps"
        );
        println!(
            "  tracking law:     {law_ns:.1} ns/step  ({:.0}x headroom on the {budget_ns:.0} ns budget)",
            budget_ns / law_ns
        );
        println!("  controller block: {block_ns:.1} ns/step  (envelope + law + valves)");
        println!(
            "  target: < 1000 ns/step: {}",
            if law_ns < 1000.0 { "met" } else { "NOT met" }
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Realtime factor of the fish plant (rod, both chambers cycling at 1.2 Hz, sensors, mount) on
/// one thread; `--steps` sets the simulated milliseconds (default 10 s).
fn body(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    let sim_seconds = args.steps.map_or(10.0, |s| s.max(100) as f64 * 1e-3);
    let r = flowtank_cosim::bench::bench_body(sim_seconds)?;
    let out = serde_json::json!({
        "bench": "body",
        "metric": "realtime_factor",
        "value": r.realtime_factor,
        "unit": "simulated s per wall s",
        "realtime_factor": r.realtime_factor,
        "steps_per_s": r.steps_per_s,
        "dt_s": r.dt_s,
        "elements": r.elements,
        "newton_iterations_per_step": r.newton_iterations_per_step,
        "peak_bending_angle_rad": r.peak_bending_angle_rad,
        "peak_chamber_gauge_pa": r.peak_chamber_gauge_pa,
        "sim_seconds": r.sim_seconds,
        "wall_seconds": r.wall_seconds,
        "threads": 1,
        "target": 50.0,
        "meets_target": r.realtime_factor >= 50.0,
    });
    if args.json {
        print_json(&out)?;
    } else {
        println!(
            "body bench: {} elements, dt = {} s, {} s simulated, both chambers cycling at 1.2 Hz",
            r.elements, r.dt_s, r.sim_seconds
        );
        println!(
            "  realtime factor {:.1} ({:.0} steps/s, {:.2} Newton iterations per step), target >= 50: {}",
            r.realtime_factor,
            r.steps_per_s,
            r.newton_iterations_per_step,
            if r.realtime_factor >= 50.0 {
                "met"
            } else {
                "NOT met"
            }
        );
        println!(
            "  peak bending angle {:.3} rad, peak chamber pressure {:.2} bar gauge",
            r.peak_bending_angle_rad,
            r.peak_chamber_gauge_pa / 1e5
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// One 30 s closed-loop PID-LRLES trial of the paper's campaign (the embedded scenario, the
/// reduced-order flow at 32.6 cm/s, its open-loop warm-up excluded from the figure) on one
/// thread.
fn trial(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    use flowtank::campaign::Campaign;
    use flowtank::scenario::LoadedScenario;
    use flowtank_cosim::{Observer, Stage, Tick};
    struct Clock {
        closed_loop_started: Option<Instant>,
    }
    impl Observer for Clock {
        fn tick(&mut self, tick: &Tick<'_>) {
            if tick.stage == Stage::ClosedLoop && self.closed_loop_started.is_none() {
                self.closed_loop_started = Some(Instant::now());
            }
        }
    }
    let campaign = Campaign::new(LoadedScenario::paper_campaign()?)?;
    let spec = campaign
        .trials
        .iter()
        .filter(|t| t.controller_name == "PID-LRLES")
        .max_by(|a, b| a.flow_speed_cm_s.total_cmp(&b.flow_speed_cm_s))
        .context("the embedded scenario has a PID-LRLES trial")?;
    let closed_loop_s = campaign.scenario.scenario().protocol.closed_loop_s;
    let mut clock = Clock {
        closed_loop_started: None,
    };
    let result = campaign.run_trial(spec, &mut clock);
    let wall = clock
        .closed_loop_started
        .map_or(f64::NAN, |t| t.elapsed().as_secs_f64());
    if let Some(f) = &result.failure {
        bail!("the benchmark trial failed: {f}");
    }
    let realtime = closed_loop_s / wall;
    let out = serde_json::json!({
        "bench": "trial",
        "metric": "realtime_factor",
        "value": realtime,
        "unit": "simulated s per wall s",
        "realtime_factor": realtime,
        "closed_loop_s": closed_loop_s,
        "wall_seconds": wall,
        "flow_speed_cm_s": spec.flow_speed_cm_s,
        "controller": spec.controller_name,
        "warmup_s": result.warmup_s,
        "rmse_rad": result.rmse_rad,
        "threads": 1,
        "target": 20.0,
        "meets_target": realtime >= 20.0,
    });
    if args.json {
        print_json(&out)?;
    } else {
        println!(
            "trial bench: {} at {} cm/s, 30 s closed loop in the reduced-order flow: realtime factor {realtime:.1} (target >= 20: {})",
            spec.controller_name,
            spec.flow_speed_cm_s,
            if realtime >= 20.0 { "met" } else { "NOT met" }
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Stops a benchmark trial at `until_s` of simulated time (`bench fsi`, `bench fsi3d`).
struct Span {
    until_s: f64,
    reached_s: f64,
}

impl flowtank_cosim::Observer for Span {
    fn tick(&mut self, tick: &flowtank_cosim::Tick<'_>) {
        self.reached_s = tick.time_s;
    }
    fn cancelled(&self) -> bool {
        self.reached_s + 1e-9 >= self.until_s
    }
}

/// The campaign's PID-LRLES trial at its top speed: the one `bench fsi` and `bench fsi3d` time.
///
/// # Errors
/// A scenario without a PID-LRLES trial.
fn top_speed_trial(
    campaign: &flowtank::campaign::Campaign,
) -> anyhow::Result<&flowtank::campaign::TrialSpec> {
    campaign
        .trials
        .iter()
        .filter(|t| t.controller_name == "PID-LRLES")
        .max_by(|a, b| a.flow_speed_cm_s.total_cmp(&b.flow_speed_cm_s))
        .context("the scenario has a PID-LRLES trial")
}

/// What timing a benchmark trial gave.
struct TrialTiming {
    /// Simulated time reached, the last tick included [s].
    reached_s: f64,
    /// Wall time [s].
    wall_s: f64,
    /// The process's CPU time over the trial [s], where the platform gives it.
    cpu_seconds: Option<f64>,
}

/// Runs `spec` of `campaign` for `until_s` of simulated time (from the trial's start, warm-up
/// included) and times it.
///
/// # Errors
/// The trial's failure.
fn timed_trial(
    campaign: &flowtank::campaign::Campaign,
    spec: &flowtank::campaign::TrialSpec,
    until_s: f64,
) -> anyhow::Result<TrialTiming> {
    let mut span = Span {
        until_s,
        reached_s: 0.0,
    };
    let cpu_before = process_cpu_seconds();
    let start = Instant::now();
    let result = campaign.run_trial(spec, &mut span);
    let wall_s = start.elapsed().as_secs_f64();
    let cpu_seconds = process_cpu_seconds().zip(cpu_before).map(|(a, b)| a - b);
    if let Some(f) = &result.failure {
        bail!("the benchmark trial failed: {f}");
    }
    Ok(TrialTiming {
        reached_s: span.reached_s + 1.0 / campaign.scenario.scenario().control.rate_hz,
        wall_s,
        cpu_seconds,
    })
}

/// Roofline fraction the high-Re operators must reach (f32, 2048 x 1024, 2 threads).
const HIGH_RE_TARGET_ROOFLINE_FRACTION: f64 = 0.65;

/// The CPU lattice-Boltzmann kernel on periodic D2Q9 lattices (f32; BGK, TRT and the high-Re
/// operators Smagorinsky-BGK, recursive-regularised BGK and regularised Smagorinsky-BGK, at
/// 2048 x 1024 and 1024 x 1024, 1 and 2 threads), each against a copy bandwidth measured in the
/// same call.
///
/// The headline `mlups` and `roofline_fraction` are BGK, f32, 2048 x 1024, 2 threads (target
/// 0.85). `high_re_operator` holds the slower of `smagorinsky-bgk` and `regularized-bgk` in
/// that configuration against [`HIGH_RE_TARGET_ROOFLINE_FRACTION`], and every high-Re
/// operator's figures under `operators`. `--steps` sets the timed steps per case (default 40).
fn lbm(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    use flowtank_fsi::lbm::BackendChoice;
    use flowtank_fsi::lbm::gpu::{Selected, select_backend};
    match args.backend {
        BackendChoice::Cpu => lbm_cpu(args),
        choice => match select_backend(choice)? {
            Selected::Gpu(ctx) => lbm_gpu(args, &ctx),
            Selected::Cpu { reason } => {
                if !args.json {
                    eprintln!("bench lbm --backend auto: {reason}; benchmarking the CPU path");
                }
                lbm_cpu(args)
            }
        },
    }
}

/// Relaxation time of the benchmark lattices.
const LBM_BENCH_TAU: f64 = 0.6;

/// The operators both lbm benchmarks time: BGK, TRT and the three high-Re ones.
fn lbm_bench_operators() -> [flowtank_fsi::lbm::Operator; 5] {
    use flowtank_fsi::lbm::Operator;
    use flowtank_fsi::lbm::collision::DEFAULT_SMAGORINSKY_CONSTANT;
    let (tau, c) = (LBM_BENCH_TAU, DEFAULT_SMAGORINSKY_CONSTANT);
    [
        Operator::Bgk { tau },
        Operator::Trt { tau, magic: 0.25 },
        Operator::SmagorinskyBgk {
            tau,
            smagorinsky_constant: c,
        },
        Operator::RegularizedBgk { tau },
        Operator::RegularizedSmagorinskyBgk {
            tau,
            smagorinsky_constant: c,
        },
    ]
}

/// `bench lbm --backend gpu`: the wgpu kernels against a device-to-device copy.
fn lbm_gpu(
    args: &BenchArgs,
    ctx: &std::sync::Arc<flowtank_fsi::lbm::gpu::GpuContext>,
) -> anyhow::Result<ExitCode> {
    use flowtank_fsi::lbm::collision::Operator;
    use flowtank_fsi::lbm::gpu::DeviceStorage;
    use flowtank_fsi::lbm::gpu::bench::{bench_gpu, time_case};
    let steps = args.steps.unwrap_or(64).max(1) as u64;
    let tau = LBM_BENCH_TAU;
    let operators = lbm_bench_operators();
    if !args.json {
        eprintln!("GPU adapter: {}", ctx.adapter());
    }
    let (nx, ny) = if args.quick { (256, 128) } else { (2048, 1024) };
    let sizes: &[(usize, usize)] = if args.quick {
        &[(256, 128)]
    } else {
        &[(2048, 1024), (1024, 1024)]
    };
    let mut b = bench_gpu(
        ctx,
        sizes,
        &operators,
        &[DeviceStorage::F32, DeviceStorage::F16],
        steps,
    )?;
    if !args.quick {
        // a lattice larger than one 128 MiB binding (144 MiB in f32): the per-plane bindings
        b.cases.push(time_case(
            ctx,
            2048,
            2048,
            Operator::Bgk { tau },
            DeviceStorage::F32,
            steps,
            b.copy_gb_s,
        )?);
    }
    let headline = b
        .cases
        .iter()
        .find(|x| x.operator == "bgk" && x.storage == "f32" && x.nx == nx && x.ny == ny)
        .cloned()
        .context("the BGK f32 headline case ran")?;
    let high_re = b
        .cases
        .iter()
        .filter(|x| {
            x.storage == "f32"
                && x.nx == nx
                && x.ny == ny
                && ["smagorinsky-bgk", "regularized-bgk"].contains(&x.operator)
        })
        .min_by(|a, b| a.roofline_fraction.total_cmp(&b.roofline_fraction))
        .cloned()
        .context("a high-Re case ran")?;
    let out = serde_json::json!({
        "bench": "lbm",
        "backend": "gpu",
        "adapter": b.adapter,
        "metric": "mlups",
        "value": headline.mlups,
        "unit": "MLUPS",
        "mlups": headline.mlups,
        "roofline_fraction": headline.roofline_fraction,
        "bytes_per_update": headline.bytes_per_update,
        "effective_gb_s": headline.effective_gb_s,
        "copy_gb_s": b.copy_gb_s,
        "copy": "device-to-device copy_buffer_to_buffer, 2 x 256 MiB, both buffers counted",
        "target_roofline_fraction": 0.8,
        "quick": args.quick,
        "headline": format!("bgk f32 {nx}x{ny}"),
        "high_re_operator": high_re,
        "cases": b.cases,
    });
    if args.json {
        print_json(&out)?;
    } else {
        for x in &b.cases {
            println!(
                "  {} {} {}x{}: {:.0} MLUPS, {} B/update, {:.1} GB/s effective, roofline fraction {:.2}",
                x.operator,
                x.storage,
                x.nx,
                x.ny,
                x.mlups,
                x.bytes_per_update,
                x.effective_gb_s,
                x.roofline_fraction
            );
        }
        println!(
            "lbm GPU bench on {} (headline BGK f32 {nx}x{ny}): {:.0} MLUPS, copy {:.1} GB/s, roofline fraction {:.2} (target 0.8)",
            b.adapter.name, headline.mlups, b.copy_gb_s, headline.roofline_fraction
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `bench lbm` on the CPU: the rayon kernel against a STREAM copy.
fn lbm_cpu(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    use flowtank_fsi::lbm::Streaming;
    use flowtank_fsi::lbm::bench::{LbmBench, bench_lbm_streaming};
    use flowtank_fsi::lbm::storage::Precision;
    let steps = args.steps.unwrap_or(40).max(1) as u64;
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(2);
    let operators = lbm_bench_operators();
    let high_re = ["smagorinsky-bgk", "regularized-bgk"];
    let load_before = load_average();
    let mut cases: Vec<LbmBench> = Vec::new();
    for (nx, ny) in [(2048, 1024), (1024, 1024)] {
        for operator in operators {
            // in place (one lattice, the AA pattern) on the headline grid at full threads
            let in_place = (nx == 2048).then_some((threads, Streaming::InPlace));
            let runs = (1..=threads)
                .map(|t| (t, Streaming::TwoLattices))
                .chain(in_place);
            for (t, streaming) in runs {
                let b = bench_lbm_streaming(nx, ny, t, operator, Precision::F32, streaming, steps)?;
                if !args.json {
                    println!(
                        "  {} f32 {nx}x{ny} {}, {t} thread(s): {:.0} MLUPS, {:.1} GB/s effective, copy {:.1} GB/s, roofline fraction {:.2}",
                        b.operator,
                        b.streaming.name(),
                        b.mlups,
                        b.effective_gb_s,
                        b.copy_gb_s,
                        b.roofline_fraction
                    );
                }
                cases.push(b);
            }
        }
    }
    let find_streaming = |name: &str, streaming: Streaming| {
        cases
            .iter()
            .find(|b| {
                b.operator == name
                    && b.nx == 2048
                    && b.threads == threads
                    && b.streaming == streaming
            })
            .cloned()
            .with_context(|| format!("the {name} 2048x1024 case ran"))
    };
    let find = |name: &str| find_streaming(name, Streaming::TwoLattices);
    let headline = find("bgk")?;
    let in_place = find_streaming("bgk", Streaming::InPlace)?;
    let mut high_re_cases = Vec::new();
    for name in [
        "smagorinsky-bgk",
        "regularized-bgk",
        "regularized-smagorinsky-bgk",
    ] {
        high_re_cases.push(find(name)?);
    }
    let slowest = high_re_cases
        .iter()
        .filter(|b| high_re.contains(&b.operator))
        .min_by(|a, b| a.roofline_fraction.total_cmp(&b.roofline_fraction))
        .cloned()
        .context("a high-Re case ran")?;
    let target = HIGH_RE_TARGET_ROOFLINE_FRACTION;
    let load_after = load_average();
    let out = serde_json::json!({
        "bench": "lbm",
        "metric": "mlups",
        "value": headline.mlups,
        "unit": "MLUPS",
        "mlups": headline.mlups,
        "roofline_fraction": headline.roofline_fraction,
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
        },
        "backend": "cpu",
        "target_roofline_fraction": 0.85,
        "load_average_before": load_before,
        "load_average_after": load_after,
        "high_re_operator": {
            "name": slowest.operator,
            "precision": slowest.precision,
            "nx": slowest.nx,
            "ny": slowest.ny,
            "threads": slowest.threads,
            "mlups": slowest.mlups,
            "roofline_fraction": slowest.roofline_fraction,
            "roofline_fraction_median_step": slowest.roofline_fraction_median_step,
            "target_roofline_fraction": target,
            "meets_target": slowest.roofline_fraction >= target,
            "selection": "the slower of smagorinsky-bgk and regularized-bgk",
            "operators": high_re_cases.iter().map(|b| serde_json::json!({
                "name": b.operator,
                "mlups": b.mlups,
                "roofline_fraction": b.roofline_fraction,
                "roofline_fraction_median_step": b.roofline_fraction_median_step,
                "meets_target": b.roofline_fraction >= target,
            })).collect::<Vec<_>>(),
        },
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
            "lbm bench (headline BGK f32 2048x1024, {threads} threads): {:.0} MLUPS, roofline fraction {:.2} (target 0.85)",
            headline.mlups, headline.roofline_fraction
        );
        println!(
            "  in place (one lattice, {:.1} B/cell against {:.1}): {:.0} MLUPS, {:.2}x the two-lattice kernel, roofline fraction {:.2}",
            in_place.bytes_per_cell,
            headline.bytes_per_cell,
            in_place.mlups,
            in_place.mlups / headline.mlups,
            in_place.roofline_fraction
        );
        for b in &high_re_cases {
            println!(
                "  high-Re {} f32 2048x1024, {threads} threads: {:.0} MLUPS, roofline fraction {:.2} (target {target}: {})",
                b.operator,
                b.mlups,
                b.roofline_fraction,
                if b.roofline_fraction >= target {
                    "met"
                } else {
                    "NOT met"
                }
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The 1, 5 and 15 minute load averages from `/proc/loadavg` (None where it cannot be read):
/// the benchmark's figures are only meaningful on an otherwise idle machine.
/// User plus system CPU time of this process so far [s].
fn process_cpu_seconds() -> Option<f64> {
    use nix::sys::resource::{UsageWho, getrusage};
    let u = getrusage(UsageWho::RUSAGE_SELF).ok()?;
    let secs = |t: nix::sys::time::TimeVal| t.tv_sec() as f64 + t.tv_usec() as f64 * 1e-6;
    Some(secs(u.user_time()) + secs(u.system_time()))
}

/// The process's CPU time, all threads (`CLOCK_PROCESS_CPUTIME_ID`): the profile's clock.
fn process_cpu_time() -> Option<std::time::Duration> {
    use nix::time::{ClockId, clock_gettime};
    let t = clock_gettime(ClockId::CLOCK_PROCESS_CPUTIME_ID).ok()?;
    Some(std::time::Duration::new(
        u64::try_from(t.tv_sec()).ok()?,
        u32::try_from(t.tv_nsec()).ok()?,
    ))
}

fn load_average() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let mut it = text.split_whitespace().map(str::parse::<f64>);
    Some([it.next()?.ok()?, it.next()?.ok()?, it.next()?.ok()?])
}

/// The process's peak resident memory [bytes] (Linux: `VmHWM` of /proc/self/status), if known.
fn peak_resident_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// Seconds of `flowtank analyse dmd`'s decomposition (the default rank rule, then the six
/// leading modes) of a 600 x 300 stack of `--steps` frames (default 200; float32, a travelling
/// and a decaying standing wave with 1 % noise), against the 30 s target of issue 17, and the
/// process's peak memory over the stack's own size.
fn dmd_bench(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    use flowtank::analysis::dmd::{DmdOptions, dmd};
    let (nx, ny) = (600usize, 300usize);
    let frames = args.steps.unwrap_or(200).max(3);
    let dt_s = 0.02;
    let mut state: u64 = 2026;
    let mut stack: Vec<f32> = Vec::new();
    stack
        .try_reserve_exact(frames * nx * ny)
        .context("cannot hold the benchmark's stack")?;
    for f in 0..frames {
        let t = f as f64 * dt_s;
        for j in 0..ny {
            let y = j as f64 / ny as f64;
            for i in 0..nx {
                let x = i as f64 / nx as f64;
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                let noise = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.035;
                let v = (std::f64::consts::TAU * (3.0 * x - 1.2 * t)).cos()
                    * (std::f64::consts::PI * y).sin()
                    + 0.4
                        * (std::f64::consts::PI * x).sin()
                        * (std::f64::consts::TAU * (y - 2.4 * t)).cos()
                        * (-0.2 * t).exp()
                    + noise;
                #[allow(clippy::cast_possible_truncation)] // stored as float32, as the stacks are
                stack.push(v as f32);
            }
        }
    }
    let stack_bytes = (stack.len() * std::mem::size_of::<f32>()) as u64;
    let views: Vec<&[f32]> = stack.chunks_exact(nx * ny).collect();
    let before = peak_resident_bytes();
    let start = Instant::now();
    let result = dmd(&views, dt_s, &DmdOptions::default())?;
    let leading: Vec<usize> = (0..result.modes.len().min(6)).collect();
    let modes = result.modes(&views, &leading)?;
    let seconds = start.elapsed().as_secs_f64();
    black_box(&modes);
    let peak = peak_resident_bytes();
    let out = serde_json::json!({
        "bench": "dmd",
        "metric": "seconds",
        "value": seconds,
        "unit": "s",
        "frames": frames,
        "grid": [ny, nx],
        "rank": result.rank.rank,
        "threads": rayon::current_num_threads(),
        "stack_bytes": stack_bytes,
        "peak_resident_bytes_before": before,
        "peak_resident_bytes": peak,
        "peak_over_stack": peak.map(|p| p as f64 / stack_bytes as f64),
        "target_s": 30.0,
        "meets_target": seconds < 30.0,
    });
    if args.json {
        print_json(&out)?;
    } else {
        println!(
            "dmd bench: {frames} frames of {ny} x {nx} (float32, {:.0} MB), rank {}, {} threads",
            stack_bytes as f64 / 1e6,
            result.rank.rank,
            rayon::current_num_threads()
        );
        println!(
            "  decomposition and 6 modes: {seconds:.2} s (target < 30 s: {})",
            if seconds < 30.0 { "met" } else { "NOT met" }
        );
        if let Some(p) = peak {
            println!(
                "  peak resident memory {:.0} MB, {:.2} times the stack",
                p as f64 / 1e6,
                p as f64 / stack_bytes as f64
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
