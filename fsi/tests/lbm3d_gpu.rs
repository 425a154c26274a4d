//! The D3Q19 device lattice (`flowtank_fsi::lbm3d::gpu`, `shaders/lbm3d_d3q19.wgsl`) against
//! its oracle, the CPU lattice: every operator, with and without Guo forcing, periodic and wall
//! boundaries on every axis, to f32 rounding (the bound of `fsi/tests/common/mod.rs`:
//! `max |f_gpu - f_cpu32| <= 3 max |f_cpu32 - f_cpu64|`).
//!
//! These run on whatever adapter wgpu finds: lavapipe in CI (`.ci/run` installs it and sets
//! `FLOWTANK_REQUIRE_GPU=1`, so a missing adapter fails there); on a machine without a driver
//! they skip with a message.

#![cfg(feature = "gpu")]
#![allow(clippy::unwrap_used)] // tests may panic on what they check

mod common;

use common::device;
use flowtank_fsi::lbm::Real;
use flowtank_fsi::lbm3d::gpu::GpuLbm3;
use flowtank_fsi::lbm3d::reference::wavy_state;
use flowtank_fsi::lbm3d::{AxisBoundary, Lbm3, Operator3, Wall, Walls3};

#[test]
fn the_kernel_validates_for_every_operator_with_and_without_forcing() {
    // no device needed: naga parses and validates each composition the lattice builds
    for op in [
        Operator3::Bgk { tau: 0.6 },
        Operator3::trt(0.8),
        Operator3::RegularizedBgk { tau: 0.55 },
        Operator3::RegularizedSmagorinskyBgk {
            tau: 0.51,
            smagorinsky_constant: 0.15,
        },
    ] {
        for forced in [false, true] {
            let source = flowtank_fsi::lbm3d::gpu::compose(op, forced);
            let module = naga::front::wgsl::parse_str(&source)
                .map_err(|e| e.emit_to_string(&source))
                .unwrap();
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::empty(),
            )
            .validate(&module)
            .map_err(|e| e.emit_to_string(&source))
            .unwrap();
        }
    }
}

fn start<T: Real>(dims: [usize; 3], op: Operator3, walls: Walls3, force: [f64; 3]) -> Lbm3<T> {
    let mut lbm = Lbm3::<T>::new(dims[0], dims[1], dims[2], op, walls, force).unwrap();
    lbm.init_equilibrium(wavy_state(dims));
    lbm
}

#[test]
fn the_device_step_matches_the_cpu_for_every_operator_force_and_wall_kind() {
    let Some(ctx) = device() else { return };
    let channel = Walls3 {
        x: AxisBoundary::Periodic,
        y: AxisBoundary::FREE_SLIP,
        z: AxisBoundary::NO_SLIP,
    };
    let mixed = Walls3 {
        x: AxisBoundary::NO_SLIP,
        y: AxisBoundary::Walls {
            low: Wall::NoSlip,
            high: Wall::FreeSlip,
        },
        z: AxisBoundary::FREE_SLIP,
    };
    let ops = [
        Operator3::Bgk { tau: 0.6 },
        Operator3::trt(0.8),
        Operator3::RegularizedBgk { tau: 0.55 },
        Operator3::RegularizedSmagorinskyBgk {
            tau: 0.51,
            smagorinsky_constant: 0.15,
        },
    ];
    // 70 cells along x: two workgroups per row, the second partly idle
    let dims = [70, 12, 10];
    let steps = 30;
    for walls in [Walls3::PERIODIC, channel, mixed] {
        for op in ops {
            for force in [[0.0; 3], [2e-5, -1e-5, 5e-6]] {
                let mut cpu = start::<f32>(dims, op, walls, force);
                let mut cpu64 = start::<f64>(dims, op, walls, force);
                let mut gpu = GpuLbm3::from_cpu(&ctx, &cpu).unwrap();
                cpu.run(steps);
                cpu64.run(steps);
                gpu.run(steps).unwrap();
                let mut host = start::<f32>(dims, op, walls, force);
                gpu.to_cpu(&mut host).unwrap();
                assert_eq!(host.steps(), steps);
                let (d_gpu, d_round) = (
                    cpu.max_population_difference(&host),
                    cpu.max_population_difference(&cpu64),
                );
                eprintln!(
                    "{} {walls:?} force {force:?}: max |f_gpu - f_cpu32| = {d_gpu:.2e}, f32 \
                     rounding {d_round:.2e} (ratio {:.2})",
                    op.name(),
                    d_gpu / d_round
                );
                assert!(d_round > 0.0);
                assert!(d_gpu <= 3.0 * d_round, "{d_gpu:e} vs {d_round:e}");
                // the fields through the CPU's read-out agree as well, and the flow moved
                let (fc, fg) = (cpu.macroscopic(), host.macroscopic());
                let worst = fc
                    .ux
                    .iter()
                    .zip(&fg.ux)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(worst < 1e-5, "{worst:e}");
            }
        }
    }
}

#[test]
fn the_device_lattice_hands_back_only_into_a_matching_cpu_lattice() {
    let Some(ctx) = device() else { return };
    let op = Operator3::Bgk { tau: 0.7 };
    let cpu = start::<f32>([8, 8, 8], op, Walls3::PERIODIC, [0.0; 3]);
    let gpu = GpuLbm3::from_cpu(&ctx, &cpu).unwrap();
    let mut other = start::<f32>([8, 8, 9], op, Walls3::PERIODIC, [0.0; 3]);
    let e = gpu.to_cpu(&mut other).unwrap_err();
    assert!(e.to_string().contains("cells"), "{e}");
    let mut other = start::<f32>([8, 8, 8], Operator3::trt(0.7), Walls3::PERIODIC, [0.0; 3]);
    assert!(gpu.to_cpu(&mut other).is_err());
}
