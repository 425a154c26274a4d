//! The device's storage and limits: f16 storage's accuracy cost, a lattice larger than one
//! storage binding (each plane its own binding), and the refusal of a lattice beyond the
//! adapter's limits, named.
//!
//! These run on whatever adapter wgpu finds: lavapipe in CI (`.ci/run` installs it and sets
//! `FLOWTANK_REQUIRE_GPU=1`, so a missing adapter fails there); on a machine without a driver
//! they skip with a message.

#![cfg(feature = "gpu")]

mod common;

use common::{assert_within_rounding, device, differences, shear_wave};
use flowtank_fsi::lbm::gpu::{DeviceStorage, GpuError, GpuLbm};
use flowtank_fsi::lbm::{Boundaries, Lbm, Operator};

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
