//! The GPU kernels against the CPU path on the bulk: a periodic decay (every operator, with and
//! without Guo forcing), mass conservation, Poiseuille between walls with Guo forcing (no-slip
//! and free-slip), and the divergence check. The agreement bound is the one of
//! `fsi/tests/common/mod.rs` (to f32 rounding).
//!
//! These run on whatever adapter wgpu finds: lavapipe in CI (`.ci/run` installs it and sets
//! `FLOWTANK_REQUIRE_GPU=1`, so a missing adapter fails there); on a machine without a driver
//! they skip with a message.

#![cfg(feature = "gpu")]

mod common;

use common::{assert_within_rounding, device, differences, shear_wave};
use flowtank_fsi::lbm::gpu::{DeviceStorage, GpuLbm};
use flowtank_fsi::lbm::{Boundaries, Lbm, Operator};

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
