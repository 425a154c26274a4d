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
    Boundaries, Channel, Inlet, LatticeSolver, Lbm, LbmError, Operator, Outlet, Profile, Real,
    Shape, Turbulence,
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

/// A few hundred scattered cells of an `nx` x `ny` lattice (a fixed LCG), the four corners,
/// cells of the first and last rows and columns (next to the walls and the periodic seam), and
/// `extra`; sorted order is not assumed by the read-out, so they stay shuffled.
fn scattered_cells(nx: usize, ny: usize, count: usize, extra: &[usize]) -> Vec<usize> {
    let mut cells = Vec::with_capacity(count + extra.len() + 4 * 16);
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    for _ in 0..count {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        cells.push((s >> 33) as usize % (nx * ny));
    }
    for k in 0..16 {
        let x = k * (nx - 1) / 15;
        let y = k * (ny - 1) / 15;
        cells.extend([x, (ny - 1) * nx + x, y * nx, y * nx + nx - 1]);
    }
    cells.extend_from_slice(extra);
    cells
}

/// `(max |rho_a - rho_b|, max |u_a - u_b|)` over the listed moments.
fn moment_gaps(a: &[[f64; 3]], b: &[[f64; 3]]) -> (f64, f64) {
    a.iter().zip(b).fold((0.0, 0.0), |(dr, du), (p, q)| {
        (
            dr.max((p[0] - q[0]).abs()),
            du.max((p[1] - q[1]).abs()).max((p[2] - q[2]).abs()),
        )
    })
}

/// The moments of `fields` at `cells`.
fn fields_at(f: &flowtank_fsi::lbm::Fields, cells: &[usize]) -> Vec<[f64; 3]> {
    cells
        .iter()
        .map(|&c| [f.rho[c], f.ux[c], f.uy[c]])
        .collect()
}

/// The largest speed component of a field (the scale of the relative bound).
fn speed_scale(f: &flowtank_fsi::lbm::Fields) -> f64 {
    f.ux.iter()
        .chain(&f.uy)
        .fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// The read-out at a list of cells on the device against the full download of the same GPU
/// lattice and against the CPU f64 lattice of the same set-up: walls of each kind, a uniform
/// force and local forces, f32 and f16 storage. Bounds: against the same lattice's
/// `macroscopic()` (f64 sums of the same stored values) `|drho| <= 1e-6` and
/// `|du| <= 1e-6 max|u|` (f32 rounding of the device's sums and division); against the CPU f64
/// run (f32 storage) the gap may not exceed the full download's own gap to it plus that bound.
#[test]
fn macroscopic_at_matches_the_full_read_out_and_the_cpu() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (64, 40);
    let op = Operator::Trt {
        tau: 0.6,
        magic: 0.25,
    };
    let force = [2e-5, -3e-6];
    let local: Vec<((usize, usize), [f64; 2])> = (20..36)
        .flat_map(|x| (17..21).map(move |y| (x, y)))
        .map(|(x, y)| ((x, y), [-4e-5 * (x as f64 - 28.0) / 8.0, 3e-5]))
        .collect();
    let local_cells: Vec<usize> = local.iter().map(|&((x, y), _)| y * nx + x).collect();
    let cells = scattered_cells(nx, ny, 300, &local_cells);
    for walls in [
        Boundaries::Periodic,
        Boundaries::ChannelWalls,
        Boundaries::FreeSlipWalls,
    ] {
        let mut cpu64 = Lbm::<f64>::new(nx, ny, op, walls, force).expect("cpu");
        cpu64.init_equilibrium(shear_wave(nx));
        cpu64.set_local_forces(&local).expect("cpu forces");
        cpu64.run(40);
        let reference = cpu64.macroscopic_at(&cells).expect("cpu at");
        for storage in [DeviceStorage::F32, DeviceStorage::F16] {
            let mut gpu = GpuLbm::new(&ctx, nx, ny, op, walls, force, storage).expect("gpu");
            gpu.init_equilibrium(shear_wave(nx)).expect("init");
            gpu.set_local_forces(&local).expect("gpu forces");
            // recorded steps still pending: the read-out submits them first
            for _ in 0..40 {
                gpu.step().expect("step");
            }
            let at = gpu.macroscopic_at(&cells).expect("gpu at");
            let full = gpu.macroscopic().expect("fields");
            let scale = speed_scale(&full);
            let (dr, du) = moment_gaps(&at, &fields_at(&full, &cells));
            eprintln!(
                "macroscopic_at {walls:?} {}: vs macroscopic() |drho| {dr:.2e}, |du| {du:.2e} \
                 ({:.2e} of max|u| {scale:.2e})",
                storage.name(),
                du / scale
            );
            assert!(dr <= 1e-6, "{dr:e}");
            assert!(du <= 1e-6 * scale, "{du:e} vs {scale:e}");
            if storage == DeviceStorage::F32 {
                let (fr, fu) = moment_gaps(&fields_at(&full, &cells), &reference);
                let (ar, au) = moment_gaps(&at, &reference);
                eprintln!(
                    "  vs cpu f64: |drho| {ar:.2e} (full read-out {fr:.2e}), |du| {au:.2e} \
                     (full read-out {fu:.2e})"
                );
                assert!(ar <= fr + 1e-6 && au <= fu + 1e-6 * scale, "{ar:e} {au:e}");
                assert!(au < 1e-7, "{au:e}");
            }
        }
    }
}

/// The channel's boundary cells (inlet, outlet of both kinds, obstacle links) and the cells
/// inside the obstacle: the read-out applies the same rules as the full download, and gives
/// rest (`[1, 0, 0]`) inside the obstacle, as `macroscopic()` does.
#[test]
fn macroscopic_at_follows_the_channel_rules() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (120, 48);
    let op = Operator::SmagorinskyBgk {
        tau: 0.52,
        smagorinsky_constant: 0.1,
    };
    let force = [1e-6, 0.0];
    for outlet in [Outlet::Pressure, Outlet::Convective] {
        let channel = Channel {
            walls: Boundaries::FreeSlipWalls,
            inlet: Some(Inlet {
                profile: Profile::Uniform { velocity: 0.05 },
                ramp_steps: 20,
                turbulence: Some(Turbulence {
                    intensity: 0.02,
                    length_scale: 8.0,
                    seed: 3,
                }),
            }),
            outlet,
            obstacles: vec![Shape::Circle {
                center: [40.0, 23.0],
                radius: 6.0,
            }],
            sponge: Some(Sponge {
                inlet_cells: 4,
                outlet_cells: 10,
                strength: 0.2,
            }),
            wall_rule: WallRule::Bouzidi,
        };
        let local: Vec<((usize, usize), [f64; 2])> = (70..80)
            .map(|x| ((x, 30), [0.0, 2e-5 * (x as f64 - 75.0) / 5.0]))
            .collect();
        let mut cpu64 = Lbm::<f64>::channel(nx, ny, op, channel.clone(), force).expect("cpu");
        let mut gpu =
            GpuLbm::channel(&ctx, nx, ny, op, channel, force, DeviceStorage::F32).expect("gpu");
        cpu64.set_local_forces(&local).expect("cpu forces");
        gpu.set_local_forces(&local).expect("gpu forces");
        cpu64.run(150);
        gpu.run(150).expect("run");
        let d = cpu64.domain().expect("channel");
        let (mut boundary, mut solid) = (Vec::new(), Vec::new());
        for y in 0..ny {
            for x in 0..nx {
                if d.is_solid(x, y) {
                    solid.push(y * nx + x);
                } else if d.is_boundary_cell(x, y) {
                    boundary.push(y * nx + x);
                }
            }
        }
        assert!(boundary.iter().any(|&c| c % nx == 0), "inlet cells");
        assert!(boundary.iter().any(|&c| c % nx == nx - 1), "outlet cells");
        assert!(
            boundary.iter().any(|&c| (c % nx).abs_diff(40) < 10),
            "obstacle cells"
        );
        let extra: Vec<usize> = boundary
            .iter()
            .chain(&solid)
            .copied()
            .chain(local.iter().map(|&((x, y), _)| y * nx + x))
            .collect();
        let cells = scattered_cells(nx, ny, 300, &extra);
        let at = gpu.macroscopic_at(&cells).expect("gpu at");
        let full = gpu.macroscopic().expect("fields");
        let scale = speed_scale(&full);
        let (dr, du) = moment_gaps(&at, &fields_at(&full, &cells));
        let reference = cpu64.macroscopic_at(&cells).expect("cpu at");
        let (fr, fu) = moment_gaps(&fields_at(&full, &cells), &reference);
        let (ar, au) = moment_gaps(&at, &reference);
        eprintln!(
            "macroscopic_at channel {outlet:?} ({} boundary, {} solid cells): vs macroscopic() \
             |drho| {dr:.2e}, |du| {du:.2e} ({:.2e} of max|u| {scale:.2e}); vs cpu f64 |drho| \
             {ar:.2e} (full {fr:.2e}), |du| {au:.2e} (full {fu:.2e})",
            boundary.len(),
            solid.len(),
            du / scale
        );
        assert!(dr <= 1e-6, "{dr:e}");
        assert!(du <= 1e-6 * scale, "{du:e} vs {scale:e}");
        assert!(ar <= fr + 1e-6 && au <= fu + 1e-6 * scale, "{ar:e} {au:e}");
        for (k, &c) in cells.iter().enumerate() {
            if d.is_solid(c % nx, c / nx) {
                assert_eq!(at[k], [1.0, 0.0, 0.0], "solid cell {c}");
            }
        }
    }
}

/// The read-out's buffers grow for a longer list and are reused for shorter ones; an empty
/// list reads nothing; an index outside the lattice is refused with the CPU's error.
#[test]
fn macroscopic_at_reuses_its_buffers_and_refuses_bad_indices() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (48, 32);
    let op = Operator::Bgk { tau: 0.8 };
    let mut gpu = GpuLbm::new(
        &ctx,
        nx,
        ny,
        op,
        Boundaries::ChannelWalls,
        [1e-5, 0.0],
        DeviceStorage::F32,
    )
    .expect("gpu");
    gpu.init_equilibrium(shear_wave(nx)).expect("init");
    gpu.run(20).expect("run");
    let all: Vec<usize> = (0..nx * ny).rev().collect();
    let full = gpu.macroscopic().expect("fields");
    let scale = speed_scale(&full);
    for n in [7, nx * ny, 3, 300] {
        let cells = &all[..n];
        let at = gpu.macroscopic_at(cells).expect("at");
        assert_eq!(at.len(), n);
        let (dr, du) = moment_gaps(&at, &fields_at(&full, cells));
        assert!(dr <= 1e-6 && du <= 1e-6 * scale, "{n} cells: {dr:e} {du:e}");
    }
    assert!(gpu.macroscopic_at(&[]).expect("empty").is_empty());
    let cpu = Lbm::<f64>::new(nx, ny, op, Boundaries::ChannelWalls, [1e-5, 0.0]).expect("cpu");
    let bad = [5, nx * ny, 7];
    let cpu_err = cpu.macroscopic_at(&bad).expect_err("cpu refuses");
    match gpu.macroscopic_at(&bad) {
        Err(GpuError::Lbm(e)) => assert_eq!(e, cpu_err),
        other => panic!("expected the CPU's refusal, got {other:?}"),
    }
    let solver: &mut dyn LatticeSolver = &mut gpu;
    assert_eq!(solver.macroscopic_at(&bad), Err(cpu_err));
    // the lattice is untouched and still reads
    assert!(solver.macroscopic_at(&[0, nx * ny - 1]).is_ok());
}

/// What the immersed boundary saves per step: the read-out of 2048 cells against a full
/// `macroscopic()` of a 512 x 256 lattice on the same device (printed; the read-out must be the
/// faster).
#[test]
fn macroscopic_at_is_cheaper_than_the_full_read_out() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (512, 256);
    let op = Operator::Bgk { tau: 0.6 };
    let mut gpu = GpuLbm::new(
        &ctx,
        nx,
        ny,
        op,
        Boundaries::ChannelWalls,
        [1e-6, 0.0],
        DeviceStorage::F32,
    )
    .expect("gpu");
    gpu.run(4).expect("run");
    // a marker ring's support: 2048 cells in a 64 x 32 block
    let cells: Vec<usize> = (0..2048)
        .map(|k| (100 + k / 64) * nx + 200 + k % 64)
        .collect();
    let _ = gpu.macroscopic_at(&cells).expect("warm-up");
    let _ = gpu.macroscopic().expect("warm-up");
    let reps = 20;
    let t = std::time::Instant::now();
    for _ in 0..reps {
        std::hint::black_box(gpu.macroscopic_at(&cells).expect("at"));
    }
    let at = t.elapsed().as_secs_f64() / f64::from(reps);
    let reps_full = 5;
    let t = std::time::Instant::now();
    for _ in 0..reps_full {
        std::hint::black_box(gpu.macroscopic().expect("full"));
    }
    let full = t.elapsed().as_secs_f64() / f64::from(reps_full);
    eprintln!(
        "on {}: macroscopic_at(2048 cells) {:.3} ms per call, macroscopic() of 512 x 256 {:.2} \
         ms ({:.0}x)",
        ctx.adapter(),
        at * 1e3,
        full * 1e3,
        full / at
    );
    assert!(at < full, "{at} vs {full}");
}

/// The CPU lattice's `macroscopic_at` is `macroscopic()` at those cells, bit for bit (a box
/// with local forces and a channel with inlet, outlet, obstacle), through the trait too, and
/// refuses an index outside the lattice. Needs no device.
#[test]
fn cpu_macroscopic_at_is_the_full_read_out_bit_for_bit() {
    let (nx, ny) = (40, 24);
    let op = Operator::Trt {
        tau: 0.6,
        magic: 0.25,
    };
    let local: Vec<((usize, usize), [f64; 2])> = (10..20)
        .map(|x| ((x, 12), [1e-5, -2e-5 * (x as f64 - 15.0) / 5.0]))
        .collect();
    let mut boxed =
        Lbm::<f32>::new(nx, ny, op, Boundaries::ChannelWalls, [1e-5, 0.0]).expect("box");
    boxed.init_equilibrium(shear_wave(nx));
    boxed.set_local_forces(&local).expect("forces");
    boxed.run(30);
    let (schafer_nx, schafer_ny, st_op, channel, _) = schafer_turek_channel();
    let mut channel =
        Lbm::<f64>::channel(schafer_nx, schafer_ny, st_op, channel, [0.0; 2]).expect("channel");
    channel
        .set_local_forces(&[((60, 20), [1e-5, 1e-5])])
        .expect("forces");
    channel.run(50);
    let lattices: [&mut dyn LatticeSolver; 2] = [&mut boxed, &mut channel];
    for solver in lattices {
        let n = solver.nx() * solver.ny();
        let cells: Vec<usize> = (0..n).rev().chain([0, n - 1, 17]).collect();
        let full = solver.macroscopic().expect("full");
        let at = solver.macroscopic_at(&cells).expect("at");
        for (k, &c) in cells.iter().enumerate() {
            let want = [full.rho[c], full.ux[c], full.uy[c]];
            assert!(
                at[k]
                    .iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{} cell {c}: {:?} vs {want:?}",
                solver.describe(),
                at[k]
            );
        }
        assert!(solver.macroscopic_at(&[]).expect("empty").is_empty());
        match solver.macroscopic_at(&[3, n]) {
            Err(LbmError::InvalidParameter { name, value, .. }) => {
                assert_eq!(name, "cell index");
                assert_eq!(value, n as f64);
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
    }
}

/// Local forces at cells next to an obstacle (the boundary kernel collides them under their
/// total force, as the CPU's boundary pass does: a beam clamped to a cylinder stays closed)
/// and in the bulk: the GPU agrees with the CPU to f32 rounding, the forced boundary cells do
/// move the flow (against an unforced twin), and clearing the list clears their slots.
#[test]
fn local_forces_at_boundary_cells_agree_with_the_cpu() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (40, 20);
    let channel = Channel {
        walls: Boundaries::ChannelWalls,
        inlet: None,
        outlet: Outlet::Pressure,
        obstacles: vec![Shape::Circle {
            center: [20.0, 10.0],
            radius: 4.0,
        }],
        sponge: None,
        wall_rule: WallRule::Bouzidi,
    };
    let op = Operator::Trt {
        tau: 0.6,
        magic: 0.25,
    };
    let mut cpu = Lbm::<f32>::channel(nx, ny, op, channel.clone(), [0.0; 2]).expect("cpu");
    let mut cpu64 = Lbm::<f64>::channel(nx, ny, op, channel.clone(), [0.0; 2]).expect("cpu64");
    let mut gpu = GpuLbm::channel(
        &ctx,
        nx,
        ny,
        op,
        channel.clone(),
        [0.0; 2],
        DeviceStorage::F32,
    )
    .expect("gpu");
    let mut twin =
        GpuLbm::channel(&ctx, nx, ny, op, channel, [0.0; 2], DeviceStorage::F32).expect("twin");
    let d = cpu64.domain().expect("channel");
    // around the cylinder (radius 4 about (20, 10)) and two bulk cells
    let forces: Vec<((usize, usize), [f64; 2])> =
        [(24, 9), (24, 10), (15, 10), (20, 14), (8, 8), (30, 12)]
            .iter()
            .enumerate()
            .map(|(k, &c)| (c, [2e-5 * (k as f64 - 2.5), 1e-5 * (k as f64 - 1.0)]))
            .collect();
    let at_boundary = forces
        .iter()
        .filter(|((x, y), _)| d.is_boundary_cell(*x, *y))
        .count();
    assert_eq!(
        at_boundary, 4,
        "the test forces four cells next to the cylinder"
    );
    for lattice in [&mut cpu as &mut dyn LatticeSolver, &mut cpu64, &mut gpu] {
        lattice.set_local_forces(&forces).expect("forces");
    }
    cpu.run(200);
    cpu64.run(200);
    gpu.run(200).expect("run");
    twin.run(200).expect("run");
    assert_within_rounding("boundary local forces", differences(&cpu, &cpu64, &mut gpu));
    let (a, b) = (
        gpu.macroscopic().expect("fields"),
        twin.macroscopic().expect("fields"),
    );
    let moved = a.uy[10 * nx + 24] - b.uy[10 * nx + 24];
    assert!(
        moved.abs() > 1e-6,
        "the forced boundary cell moved by {moved:e}"
    );
    // cleared: both go on unforced and stay together
    for lattice in [&mut cpu as &mut dyn LatticeSolver, &mut cpu64, &mut gpu] {
        lattice.set_local_forces(&[]).expect("clear");
    }
    cpu.run(50);
    cpu64.run(50);
    gpu.run(50).expect("run");
    assert_within_rounding(
        "boundary local forces cleared",
        differences(&cpu, &cpu64, &mut gpu),
    );
}
