//! The GPU's boundary pass against the CPU's: the Schäfer-Turek 2D-1 channel at coarse
//! resolution (parabolic inlet, pressure outlet, Bouzidi cylinder; obstacle forces reduced on
//! the device) and the tank channel (turbulent inlet, convective and pressure outlets,
//! absorbing layers, plate, Smagorinsky). The agreement bound is the one of
//! `fsi/tests/common/mod.rs` (to f32 rounding).
//!
//! These run on whatever adapter wgpu finds: lavapipe in CI (`.ci/run` installs it and sets
//! `FLOWTANK_REQUIRE_GPU=1`, so a missing adapter fails there); on a machine without a driver
//! they skip with a message.

#![cfg(feature = "gpu")]

mod common;

use common::{assert_within_rounding, device, differences, schafer_turek_channel};
use flowtank_fsi::lbm::domain::{Sponge, WallRule};
use flowtank_fsi::lbm::gpu::{DeviceStorage, GpuLbm};
use flowtank_fsi::lbm::{
    Boundaries, Channel, Inlet, Lbm, Operator, Outlet, Profile, Shape, Turbulence,
};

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
