//! The GPU path against the CPU path on the same small cases: a periodic decay (every
//! operator), Poiseuille between walls with Guo forcing (no-slip and free-slip), the
//! Schäfer-Turek 2D-1 channel at coarse resolution (obstacle forces reduced on the device), and
//! the tank channel (turbulent inlet, convective outlet, absorbing layers, plate, Smagorinsky).
//! Also f16 storage's accuracy cost, mass conservation, the divergence check and the limit
//! errors.
//!
//! These run on whatever adapter wgpu finds: lavapipe in CI (`.ci/run` installs it and sets
//! `FLOWTANK_REQUIRE_GPU=1`, so a missing adapter fails there); on a machine without a driver
//! they skip with a message.
//!
//! Agreement bound ("to f32 rounding"): both paths collide in f32 in the same operation order,
//! but the GPU compiler may fuse multiply-adds and the CPU compiler vectorises differently, so
//! the two f32 runs drift apart by rounding. Each case therefore also runs the CPU path in f64,
//! and the bound is `max |f_gpu - f_cpu32| <= 3 max |f_cpu32 - f_cpu64|`: the GPU is as close
//! to the CPU as the CPU's own f32 rounding (measured ratios 0.5-2, see the printed lines).

#![cfg(feature = "gpu")]

use flowtank_fsi::lbm::domain::Sponge;
use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm::gpu::{DeviceStorage, GpuContext, GpuError, GpuLbm};
use flowtank_fsi::lbm::{
    Boundaries, Channel, Inlet, Lbm, Operator, Outlet, Profile, Real, Shape, Turbulence,
};
use std::sync::{Arc, OnceLock};

/// The shared device, or `None` (skip) where there is no adapter and CI does not require one.
fn device() -> Option<Arc<GpuContext>> {
    static CTX: OnceLock<Result<Arc<GpuContext>, GpuError>> = OnceLock::new();
    match CTX.get_or_init(GpuContext::new) {
        Ok(c) => Some(Arc::clone(c)),
        Err(e) => {
            assert!(
                std::env::var("FLOWTANK_REQUIRE_GPU").as_deref() != Ok("1"),
                "FLOWTANK_REQUIRE_GPU=1 but no GPU adapter: {e}"
            );
            eprintln!("skipping the GPU test: {e}");
            None
        }
    }
}

fn max_difference<A: Real, B: Real>(a: &Lbm<A>, b: &Lbm<B>) -> f64 {
    let (a, b) = (a.populations().planes(), b.populations().planes());
    a.iter()
        .zip(b.iter())
        .flat_map(|(p, q)| p.iter().zip(q.iter()))
        .map(|(x, y)| (x.to_f64() - y.to_f64()).abs())
        .fold(0.0, f64::max)
}

/// `(max |gpu - cpu32|, max |cpu32 - cpu64|)` over the populations; also checks that the GPU,
/// which stores `f - w` (see `shaders/lbm_collision.wgsl`), is closer to the f64 run than the
/// CPU's f32 path: `max |gpu - cpu64| <= max |cpu32 - cpu64| / 2` (measured: 0.01-0.2 of it;
/// the host copy of the GPU state is itself rounded to f32 once).
fn differences(cpu: &Lbm<f32>, cpu64: &Lbm<f64>, gpu: &mut GpuLbm) -> (f64, f64) {
    let host = gpu.download().expect("download");
    let (d_gpu, d_round) = (max_difference(cpu, host), max_difference(cpu, cpu64));
    let d_exact = max_difference(host, cpu64);
    eprintln!("  max |f_gpu - f_cpu64| = {d_exact:.2e}");
    assert!(d_exact <= 0.5 * d_round, "{d_exact:e} vs {d_round:e}");
    (d_gpu, d_round)
}

/// The agreement bound of the module docs.
fn assert_within_rounding(case: &str, (d_gpu, d_round): (f64, f64)) {
    eprintln!(
        "{case}: max |f_gpu - f_cpu32| = {d_gpu:.2e}, f32 rounding max |f_cpu32 - f_cpu64| = \
         {d_round:.2e} (ratio {:.2})",
        d_gpu / d_round
    );
    assert!(
        d_round > 0.0,
        "{case}: the f64 run must differ from the f32 one"
    );
    assert!(
        d_gpu <= 3.0 * d_round,
        "{case}: {d_gpu:e} vs rounding {d_round:e}"
    );
}

fn shear_wave(n: usize) -> impl Fn(usize, usize) -> (f64, f64, f64) {
    move |x, y| {
        let k = 2.0 * std::f64::consts::PI / n as f64;
        (
            1.0 + 0.001 * (k * (x + y) as f64).cos(),
            0.03 * (k * y as f64).sin(),
            0.02 * (k * x as f64).sin(),
        )
    }
}

fn operators() -> [Operator; 6] {
    [
        Operator::Bgk { tau: 0.8 },
        Operator::Trt {
            tau: 0.6,
            magic: 0.25,
        },
        Operator::SmagorinskyBgk {
            tau: 0.51,
            smagorinsky_constant: 0.1,
        },
        Operator::RegularizedBgk { tau: 0.52 },
        Operator::RegularizedSmagorinskyBgk {
            tau: 0.505,
            smagorinsky_constant: 0.1,
        },
        Operator::IncompressibleTrt {
            tau: 0.7,
            magic: 3.0 / 16.0,
        },
    ]
}

#[test]
fn periodic_decay_matches_the_cpu_for_every_operator() {
    let Some(ctx) = device() else { return };
    let n = 48;
    for op in operators() {
        for force in [[0.0, 0.0], [2e-6, -1e-6]] {
            let mut cpu = Lbm::<f32>::new(n, n, op, Boundaries::Periodic, force).expect("cpu");
            cpu.init_equilibrium(shear_wave(n));
            let mut cpu64 = Lbm::<f64>::new(n, n, op, Boundaries::Periodic, force).expect("cpu");
            cpu64.init_equilibrium(shear_wave(n));
            let mut gpu = GpuLbm::new(
                &ctx,
                n,
                n,
                op,
                Boundaries::Periodic,
                force,
                DeviceStorage::F32,
            )
            .expect("gpu");
            gpu.init_equilibrium(shear_wave(n)).expect("init");
            cpu.run(300);
            cpu64.run(300);
            gpu.run(300).expect("run");
            let case = format!("decay {} force {force:?}", op.name());
            assert_within_rounding(&case, differences(&cpu, &cpu64, &mut gpu));
            assert!(gpu.is_finite().expect("finite"));
        }
    }
}

#[test]
fn mass_is_conserved_on_the_device() {
    let Some(ctx) = device() else { return };
    let n = 64;
    let op = Operator::Bgk { tau: 0.7 };
    let mut gpu = GpuLbm::new(
        &ctx,
        n,
        n,
        op,
        Boundaries::Periodic,
        [0.0; 2],
        DeviceStorage::F32,
    )
    .expect("gpu");
    gpu.init_equilibrium(shear_wave(n)).expect("init");
    let mut cpu = Lbm::<f32>::new(n, n, op, Boundaries::Periodic, [0.0; 2]).expect("cpu");
    cpu.init_equilibrium(shear_wave(n));
    let m0 = gpu.total_mass().expect("mass");
    let c0 = cpu.total_mass();
    gpu.run(500).expect("run");
    cpu.run(500);
    let rel = (gpu.total_mass().expect("mass") - m0).abs() / m0;
    let rel_cpu = (cpu.total_mass() - c0).abs() / c0;
    // collisions conserve mass exactly in exact arithmetic: the drift is f32 rounding, the
    // same size on both paths
    eprintln!("mass drift over 500 steps: gpu {rel:.2e}, cpu f32 {rel_cpu:.2e}");
    assert!(
        rel < 3.0 * rel_cpu.max(1e-7) && rel < 1e-5,
        "{rel:e} vs {rel_cpu:e}"
    );
}

/// Poiseuille between plates driven by a body force: GPU = CPU, and both = the parabola with
/// the known slip (as the CPU suite checks to 1e-9 in f64; here f32).
#[test]
fn poiseuille_matches_the_cpu_and_the_parabola() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (4, 24);
    for op in [
        Operator::Bgk { tau: 0.9 },
        Operator::Trt {
            tau: 0.9,
            magic: 3.0 / 16.0,
        },
    ] {
        // a force well above f32 rounding of f ~ 0.1 (at g = 1e-6 the f32 profile is off by 4e-3
        // of u_c on both paths)
        let g = 2e-5;
        let mut cpu = Lbm::<f32>::new(nx, ny, op, Boundaries::ChannelWalls, [g, 0.0]).expect("cpu");
        let mut cpu64 =
            Lbm::<f64>::new(nx, ny, op, Boundaries::ChannelWalls, [g, 0.0]).expect("cpu");
        let mut gpu = GpuLbm::new(
            &ctx,
            nx,
            ny,
            op,
            Boundaries::ChannelWalls,
            [g, 0.0],
            DeviceStorage::F32,
        )
        .expect("gpu");
        gpu.init_equilibrium(|_, _| (1.0, 0.0, 0.0)).expect("init");
        cpu.run(6000);
        cpu64.run(6000);
        gpu.run(6000).expect("run");
        let (d_gpu, d_round) = differences(&cpu, &cpu64, &mut gpu);
        let f = gpu.macroscopic().expect("fields");
        let nu = op.viscosity();
        let h = ny as f64;
        let u_c = g * h * h / (8.0 * nu);
        let lambda = op.magic();
        let slip = g * (16.0 * lambda - 3.0) / (24.0 * nu);
        let error = |ux: &[f64]| {
            (0..ny)
                .map(|y| {
                    let yy = y as f64 + 0.5;
                    let exact = g / (2.0 * nu) * yy * (h - yy) + slip;
                    (ux[y * nx] - exact).abs() / u_c
                })
                .fold(0.0, f64::max)
        };
        let (e_gpu, e_cpu, e_64) = (
            error(&f.ux),
            error(&cpu.macroscopic().ux),
            error(&cpu64.macroscopic().ux),
        );
        eprintln!(
            "poiseuille {}: |f_gpu - f_cpu32| {d_gpu:.2e}, |f_cpu32 - f_cpu64| {d_round:.2e}; \
             profile error of u_c: gpu {e_gpu:.2e}, cpu f32 {e_cpu:.2e}, cpu f64 {e_64:.2e}",
            op.name()
        );
        // at steady state the f32 runs sit on slightly different fixed points (their density
        // levels drift apart by rounding: the populations differ by up to 6x the f32-f64 gap
        // for TRT), so the steady velocity is what is compared: the GPU is as close to the
        // parabola as the CPU in f32
        assert!(
            e_gpu <= 3.0 * e_cpu && e_gpu < 1e-3,
            "{e_gpu:e} vs {e_cpu:e}"
        );
        assert!(d_gpu < 1e-5, "{d_gpu:e}");
    }
}

#[test]
fn free_slip_walls_match_the_cpu() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (32, 20);
    let op = Operator::Bgk { tau: 0.7 };
    let mut cpu = Lbm::<f32>::new(nx, ny, op, Boundaries::FreeSlipWalls, [1e-6, 0.0]).expect("cpu");
    cpu.init_equilibrium(shear_wave(nx));
    let mut cpu64 =
        Lbm::<f64>::new(nx, ny, op, Boundaries::FreeSlipWalls, [1e-6, 0.0]).expect("cpu");
    cpu64.init_equilibrium(shear_wave(nx));
    let mut gpu = GpuLbm::new(
        &ctx,
        nx,
        ny,
        op,
        Boundaries::FreeSlipWalls,
        [1e-6, 0.0],
        DeviceStorage::F32,
    )
    .expect("gpu");
    gpu.init_equilibrium(shear_wave(nx)).expect("init");
    cpu.run(400);
    cpu64.run(400);
    gpu.run(400).expect("run");
    assert_within_rounding("free-slip", differences(&cpu, &cpu64, &mut gpu));
}

/// Schäfer-Turek 2D-1 geometry at 10 cells per diameter (220 x 41): parabolic inlet, pressure
/// outlet, Bouzidi cylinder, incompressible TRT.
fn schafer_turek_channel() -> (usize, usize, Operator, Channel, Profile) {
    let d = 10.0;
    let (nx, ny) = (220, 41);
    let u_max = 0.1;
    let nu = 2.0 / 3.0 * u_max * d / 20.0;
    let op = Operator::IncompressibleTrt {
        tau: 3.0 * nu + 0.5,
        magic: 0.25,
    };
    let profile = Profile::Parabolic {
        max_velocity: u_max,
    };
    let channel = Channel {
        walls: Boundaries::ChannelWalls,
        inlet: Some(Inlet {
            profile,
            ramp_steps: 0,
            turbulence: None,
        }),
        outlet: Outlet::Pressure,
        obstacles: vec![Shape::Circle {
            center: [20.0, 20.0],
            radius: 5.0,
        }],
        sponge: None,
        wall_rule: WallRule::Bouzidi,
    };
    (nx, ny, op, channel, profile)
}

#[test]
fn schafer_turek_coarse_forces_match_the_cpu() {
    let Some(ctx) = device() else { return };
    let (nx, ny, op, channel, profile) = schafer_turek_channel();
    let init = move |_: usize, y: usize| (1.0, profile.at(y as f64 + 0.5, ny as f64), 0.0);
    let mut cpu = Lbm::<f32>::channel(nx, ny, op, channel.clone(), [0.0; 2]).expect("cpu");
    cpu.init_equilibrium(init);
    let mut cpu64 = Lbm::<f64>::channel(nx, ny, op, channel.clone(), [0.0; 2]).expect("cpu");
    cpu64.init_equilibrium(init);
    let mut gpu =
        GpuLbm::channel(&ctx, nx, ny, op, channel, [0.0; 2], DeviceStorage::F32).expect("gpu");
    gpu.init_equilibrium(init).expect("init");
    let (mut worst_gpu, mut worst_round) = (0.0_f64, 0.0_f64);
    for _ in 0..20 {
        cpu.run(100);
        cpu64.run(100);
        gpu.run(100).expect("run");
        let a = cpu.mean_obstacle_forces()[0];
        let b = gpu.mean_obstacle_forces().expect("forces")[0];
        let c = cpu64.mean_obstacle_forces()[0];
        worst_gpu = worst_gpu.max((a[0] - b[0]).abs().max((a[1] - b[1]).abs()));
        worst_round = worst_round.max((a[0] - c[0]).abs().max((a[1] - c[1]).abs()));
    }
    assert_within_rounding(
        "schafer-turek 2D-1, 10 cells/D, 2000 steps",
        differences(&cpu, &cpu64, &mut gpu),
    );
    let drag = cpu.mean_obstacle_forces()[0][0];
    eprintln!(
        "schafer-turek forces: max |F_gpu - F_cpu32| = {worst_gpu:.2e}, f32 rounding \
         {worst_round:.2e}, drag {drag:.4e}"
    );
    // the device reduction sums f32 deviations from rest (exact rest part added on the host)
    assert!(
        worst_gpu <= 3.0 * worst_round,
        "{worst_gpu:e} vs {worst_round:e}"
    );
    // the per-step history is the CPU's last two steps
    let h = gpu.force_history(2).expect("history");
    assert_eq!(h.len(), 2);
    assert!(((h[1][0][0] - cpu.obstacle_forces()[0][0]) / drag).abs() < 1e-4);
}

#[test]
fn tank_channel_matches_the_cpu() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (160, 60);
    let op = Operator::SmagorinskyBgk {
        tau: 0.502,
        smagorinsky_constant: 0.1,
    };
    for outlet in [Outlet::Convective, Outlet::Pressure] {
        let channel = Channel {
            walls: Boundaries::FreeSlipWalls,
            inlet: Some(Inlet {
                profile: Profile::Uniform { velocity: 0.05 },
                ramp_steps: 50,
                turbulence: Some(Turbulence {
                    intensity: 0.02,
                    length_scale: 8.0,
                    seed: 7,
                }),
            }),
            outlet,
            obstacles: vec![Shape::Plate {
                center: [50.0, 30.0],
                length: 24.0,
                thickness: 3.0,
                angle_rad: 0.2,
            }],
            sponge: Some(Sponge {
                inlet_cells: 6,
                outlet_cells: 12,
                strength: 0.2,
            }),
            wall_rule: WallRule::Bouzidi,
        };
        let mut cpu = Lbm::<f32>::channel(nx, ny, op, channel.clone(), [0.0; 2]).expect("cpu");
        let mut cpu64 = Lbm::<f64>::channel(nx, ny, op, channel.clone(), [0.0; 2]).expect("cpu");
        let mut gpu =
            GpuLbm::channel(&ctx, nx, ny, op, channel, [0.0; 2], DeviceStorage::F32).expect("gpu");
        cpu.run(600);
        cpu64.run(600);
        gpu.run(600).expect("run");
        assert_within_rounding(
            &format!("tank channel, {outlet:?} outlet"),
            differences(&cpu, &cpu64, &mut gpu),
        );
        let (a, b, c) = (
            cpu.mean_obstacle_forces()[0],
            gpu.mean_obstacle_forces().expect("forces")[0],
            cpu64.mean_obstacle_forces()[0],
        );
        let fd = (a[0] - b[0]).abs().max((a[1] - b[1]).abs());
        let fr = (a[0] - c[0]).abs().max((a[1] - c[1]).abs());
        eprintln!("tank channel forces: |F_gpu - F_cpu32| {fd:.2e}, f32 rounding {fr:.2e}");
        assert!(fd <= 3.0 * fr, "{fd:e} vs {fr:e}");
        let (fa, fb) = (cpu.macroscopic(), gpu.macroscopic().expect("fields"));
        let du = fa
            .ux
            .iter()
            .zip(&fb.ux)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(du < 1e-4 * 0.05, "{du:e}");
    }
}

/// f16 storage (shifted by the weights): the accuracy cost on the decay of a shear wave,
/// against the f32 device run.
#[test]
fn f16_storage_costs_little_accuracy() {
    let Some(ctx) = device() else { return };
    let n = 64;
    let op = Operator::Bgk { tau: 0.8 };
    let mut runs = Vec::new();
    for storage in [DeviceStorage::F32, DeviceStorage::F16] {
        let mut gpu =
            GpuLbm::new(&ctx, n, n, op, Boundaries::Periodic, [0.0; 2], storage).expect("gpu");
        gpu.init_equilibrium(shear_wave(n)).expect("init");
        gpu.run(400).expect("run");
        runs.push(gpu.macroscopic().expect("fields"));
    }
    let amplitude = runs[0].ux.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let err = runs[0]
        .ux
        .iter()
        .zip(&runs[1].ux)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / amplitude;
    eprintln!(
        "f16 vs f32 storage after 400 steps: max |du| = {err:.2e} of the amplitude {amplitude:.3e}"
    );
    assert!(err > 0.0, "f16 storage must differ from f32");
    assert!(err < 2e-2, "{err:e}");
}

#[test]
fn a_diverged_lattice_is_detected_on_the_device() {
    let Some(ctx) = device() else { return };
    let mut gpu = GpuLbm::new(
        &ctx,
        16,
        16,
        Operator::Bgk { tau: 0.8 },
        Boundaries::Periodic,
        [0.0; 2],
        DeviceStorage::F32,
    )
    .expect("gpu");
    gpu.init_populations(|x, y| {
        let mut f = flowtank_fsi::lbm::lattice::equilibrium(1.0, 0.0, 0.0);
        if (x, y) == (5, 9) {
            f[3] = f64::NAN;
        }
        f
    })
    .expect("init");
    assert!(gpu.is_finite().is_ok_and(|f| !f));
    let mut ok = GpuLbm::new(
        &ctx,
        16,
        16,
        Operator::Bgk { tau: 0.8 },
        Boundaries::Periodic,
        [0.0; 2],
        DeviceStorage::F32,
    )
    .expect("gpu");
    ok.run(10).expect("run");
    assert!(ok.is_finite().is_ok_and(|f| f));
}

#[test]
fn a_lattice_beyond_the_adapter_limits_is_refused_by_name() {
    let Some(ctx) = device() else { return };
    // a plane larger than one storage binding
    let max = ctx.limits().max_storage_buffer_binding_size;
    let side = ((max / 4) as f64).sqrt() as usize + 64;
    let err = GpuLbm::new(
        &ctx,
        side,
        side,
        Operator::Bgk { tau: 0.8 },
        Boundaries::Periodic,
        [0.0; 2],
        DeviceStorage::F32,
    );
    match err {
        Err(e @ GpuError::Limit { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("max_storage_buffer_binding_size"), "{msg}");
        }
        other => panic!("expected a limit error, got {other:?}"),
    }
    // and the CPU set-up checks come first
    let bad = GpuLbm::new(
        &ctx,
        16,
        16,
        Operator::Bgk { tau: 0.4 },
        Boundaries::Periodic,
        [0.0; 2],
        DeviceStorage::F32,
    );
    assert!(matches!(bad, Err(GpuError::Lbm(_))));
}

/// A 2048 x 2048 f32 lattice is 144 MiB, more than one 128 MiB storage binding of lavapipe:
/// each plane is its own binding, so it runs, and gives the CPU's answer.
#[test]
fn a_lattice_larger_than_one_binding_runs() {
    let Some(ctx) = device() else { return };
    let n = 2048;
    let bytes = (n * n * 9 * 4) as u64;
    assert!(bytes > 128 << 20);
    let op = Operator::Bgk { tau: 0.7 };
    let mut cpu = Lbm::<f32>::new(n, n, op, Boundaries::Periodic, [0.0; 2]).expect("cpu");
    cpu.init_equilibrium(shear_wave(n));
    let mut cpu64 = Lbm::<f64>::new(n, n, op, Boundaries::Periodic, [0.0; 2]).expect("cpu");
    cpu64.init_equilibrium(shear_wave(n));
    let mut gpu = GpuLbm::new(
        &ctx,
        n,
        n,
        op,
        Boundaries::Periodic,
        [0.0; 2],
        DeviceStorage::F32,
    )
    .expect("a lattice above one binding's size");
    gpu.init_equilibrium(shear_wave(n)).expect("init");
    cpu.run(3);
    cpu64.run(3);
    gpu.run(3).expect("run");
    assert_within_rounding(
        &format!("2048 x 2048 ({} MiB), 3 steps", bytes >> 20),
        differences(&cpu, &cpu64, &mut gpu),
    );
}

/// Local force densities (the immersed boundary's entry point) on both paths: the same
/// populations to f32 rounding, and the device's momentum gain is the local force.
#[test]
fn local_forces_match_the_cpu() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (40, 30);
    let op = Operator::Trt {
        tau: 0.6,
        magic: 0.25,
    };
    let forces: Vec<((usize, usize), [f64; 2])> = (10..20)
        .map(|x| ((x, 15), [2e-5, -1e-5 * (x as f64 - 15.0) / 5.0]))
        .collect();
    let mut cpu = Lbm::<f32>::new(nx, ny, op, Boundaries::FreeSlipWalls, [0.0; 2]).expect("cpu");
    let mut cpu64 = Lbm::<f64>::new(nx, ny, op, Boundaries::FreeSlipWalls, [0.0; 2]).expect("cpu");
    let mut gpu = GpuLbm::new(
        &ctx,
        nx,
        ny,
        op,
        Boundaries::FreeSlipWalls,
        [0.0; 2],
        DeviceStorage::F32,
    )
    .expect("gpu");
    cpu.set_local_forces(&forces).expect("cpu forces");
    cpu64.set_local_forces(&forces).expect("cpu forces");
    gpu.set_local_forces(&forces).expect("gpu forces");
    cpu.run(300);
    cpu64.run(300);
    gpu.run(300).expect("run");
    assert_within_rounding("local forces", differences(&cpu, &cpu64, &mut gpu));
    let (a, b) = (cpu64.macroscopic(), gpu.macroscopic().expect("fields"));
    let du =
        a.ux.iter()
            .zip(&b.ux)
            .chain(a.uy.iter().zip(&b.uy))
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
    eprintln!("local forces: max |u_gpu - u_cpu64| = {du:.2e}");
    assert!(du < 1e-8, "{du:e}");
    // removing them stops the forcing on the device too
    gpu.set_local_forces(&[]).expect("clear");
    cpu64.set_local_forces(&[]).expect("clear");
    cpu64.run(10);
    gpu.run(10).expect("run");
    let (a, b) = (cpu64.macroscopic(), gpu.macroscopic().expect("fields"));
    assert!(a.ux.iter().zip(&b.ux).all(|(p, q)| (p - q).abs() < 1e-8));
}
