//! Local force densities (the immersed boundary's entry point) on the GPU against the CPU: in
//! the bulk, and at cells next to an obstacle, which the boundary kernel collides under their
//! total force. The agreement bound is the one of `fsi/tests/common/mod.rs` (to f32 rounding).
//!
//! These run on whatever adapter wgpu finds: lavapipe in CI (`.ci/run` installs it and sets
//! `FLOWTANK_REQUIRE_GPU=1`, so a missing adapter fails there); on a machine without a driver
//! they skip with a message.

#![cfg(feature = "gpu")]

mod common;

use common::{assert_within_rounding, device, differences};
use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm::gpu::{DeviceStorage, GpuLbm};
use flowtank_fsi::lbm::{Boundaries, Channel, LatticeSolver, Lbm, Operator, Outlet, Shape};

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
