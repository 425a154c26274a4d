//! The GPU kernel benchmark: MLUPS of the periodic D2Q9 step on the device, and in the same run
//! a device-to-device buffer copy, the roofline it is judged against.
//!
//! Conventions as the CPU benchmark ([`crate::lbm::bench`]): bytes per update are the model's
//! `2 x (bytes per cell and lattice)`, 72 B for f32 (9 reads + 9 writes) and 40 B for the packed
//! f16 storage; the copy counts its two buffers (STREAM convention), so
//! `roofline_fraction = effective_gb_s / copy_gb_s`. Timing is wall clock around whole
//! batches after a warm-up, waiting for the device at both ends (the submission overhead is
//! amortised over [`super::solver::BATCH`] steps per command buffer).

use super::context::{AdapterSummary, GpuContext, GpuError};
use super::shaders::DeviceStorage;
use super::solver::GpuLbm;
use crate::lbm::{Boundaries, Operator};
use std::sync::Arc;
use std::time::Instant;

/// Bytes per buffer of the copy benchmark (256 MiB, far beyond any GPU cache).
pub const COPY_BUFFER_BYTES: u64 = 256 << 20;

/// Copies per timed submission.
pub const COPY_REPS: u32 = 20;

/// One timed kernel case.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GpuBenchCase {
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Operator name.
    pub operator: &'static str,
    /// Population storage (`f32`, `f16`).
    pub storage: &'static str,
    /// Timed steps.
    pub steps: u64,
    /// Wall time of the timed steps (s).
    pub seconds: f64,
    /// Million lattice updates per second.
    pub mlups: f64,
    /// Bytes moved per update by the model.
    pub bytes_per_update: usize,
    /// `mlups * bytes_per_update / 1000` (GB/s).
    pub effective_gb_s: f64,
    /// `effective_gb_s / copy_gb_s` of the run.
    pub roofline_fraction: f64,
}

/// What [`bench_gpu`] measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GpuBench {
    /// The adapter.
    pub adapter: AdapterSummary,
    /// Device-to-device copy bandwidth, STREAM convention (GB/s).
    pub copy_gb_s: f64,
    /// Every case.
    pub cases: Vec<GpuBenchCase>,
}

/// Device-to-device copy bandwidth: `COPY_REPS` copies of [`COPY_BUFFER_BYTES`] (or the
/// largest buffer the adapter allows) in one submission, best of three, two buffers counted.
///
/// # Errors
/// Device errors.
pub fn copy_bandwidth_gb_s(ctx: &GpuContext) -> Result<f64, GpuError> {
    // a multiple of the copy alignment (4 bytes)
    let bytes = COPY_BUFFER_BYTES.min(ctx.limits().max_buffer_size) / 4 * 4;
    let mk = |label| {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes,
            usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    };
    let (a, b) = (mk("copy a"), mk("copy b"));
    let run = |reps: u32| -> Result<f64, GpuError> {
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        for k in 0..reps {
            if k % 2 == 0 {
                enc.copy_buffer_to_buffer(&a, 0, &b, 0, bytes);
            } else {
                enc.copy_buffer_to_buffer(&b, 0, &a, 0, bytes);
            }
        }
        let t = Instant::now();
        ctx.queue.submit([enc.finish()]);
        ctx.wait()?;
        Ok(t.elapsed().as_secs_f64())
    };
    run(2)?;
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        best = best.min(run(COPY_REPS)?);
    }
    Ok(2.0 * bytes as f64 * f64::from(COPY_REPS) / best / 1e9)
}

/// Times `steps` steps (quadrupled until they last 0.2 s, at most 64 x; after a warm-up of
/// `steps`, at most one batch) of a periodic lattice.
///
/// # Errors
/// The lattice's checks and limits, device errors.
pub fn time_case(
    ctx: &Arc<GpuContext>,
    nx: usize,
    ny: usize,
    operator: Operator,
    storage: DeviceStorage,
    steps: u64,
    copy_gb_s: f64,
) -> Result<GpuBenchCase, GpuError> {
    let mut lbm = GpuLbm::new(
        ctx,
        nx,
        ny,
        operator,
        Boundaries::Periodic,
        [0.0; 2],
        storage,
    )?;
    let n = nx as f64;
    lbm.init_equilibrium(|x, y| {
        let k = 2.0 * core::f64::consts::PI / n;
        (
            1.0,
            0.02 * (k * y as f64).sin(),
            0.02 * (k * x as f64).sin(),
        )
    })?;
    lbm.run(steps.clamp(1, super::solver::BATCH as u64))?;
    lbm.finish()?;
    let mut timed = steps.max(1);
    let (seconds, done) = loop {
        let t = Instant::now();
        lbm.run(timed)?;
        lbm.finish()?;
        let s = t.elapsed().as_secs_f64();
        if s >= 0.2 || timed >= 64 * steps.max(1) {
            break (s, timed);
        }
        timed *= 4;
    };
    if !lbm.is_finite()? {
        return Err(GpuError::Device(format!(
            "the {} benchmark lattice diverged",
            operator.name()
        )));
    }
    let mlups = (nx * ny) as f64 * done as f64 / seconds / 1e6;
    let bytes = lbm.bytes_per_update();
    let effective = mlups * bytes as f64 / 1000.0;
    Ok(GpuBenchCase {
        nx,
        ny,
        operator: operator.name(),
        storage: storage.name(),
        steps: done,
        seconds,
        mlups,
        bytes_per_update: bytes,
        effective_gb_s: effective,
        roofline_fraction: effective / copy_gb_s,
    })
}

/// The benchmark: the copy, then every operator in `operators` at each size in `sizes`, in
/// each storage of `storages`.
///
/// # Errors
/// Device errors; a lattice beyond the adapter's limits.
pub fn bench_gpu(
    ctx: &Arc<GpuContext>,
    sizes: &[(usize, usize)],
    operators: &[Operator],
    storages: &[DeviceStorage],
    steps: u64,
) -> Result<GpuBench, GpuError> {
    let copy_gb_s = copy_bandwidth_gb_s(ctx)?;
    let mut cases = Vec::new();
    for &(nx, ny) in sizes {
        for &storage in storages {
            for &op in operators {
                cases.push(time_case(ctx, nx, ny, op, storage, steps, copy_gb_s)?);
            }
        }
    }
    Ok(GpuBench {
        adapter: ctx.adapter().clone(),
        copy_gb_s,
        cases,
    })
}
