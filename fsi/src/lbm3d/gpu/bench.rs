//! The device D3Q19 benchmark: MLUPS of the periodic step on the device and, in the same run,
//! the device-to-device copy bandwidth it is judged against ([`copy_bandwidth_gb_s`], the 2D
//! GPU benchmark's), counted as the CPU benchmark counts them: 2 x 19 x 4 = 152 B per update
//! in f32 storage, 2 x 10 x 4 = 80 B in f16 ([`DeviceStorage3::bytes_per_cell`]),
//! `roofline_fraction = effective_gb_s / copy_gb_s`.

use super::{DeviceStorage3, GpuLbm3};
use crate::lbm::gpu::bench::copy_bandwidth_gb_s;
use crate::lbm::gpu::{AdapterSummary, GpuContext, GpuError};
use crate::lbm3d::{Lbm3, Lbm3Error, Operator3, Streaming, Walls3};
use std::sync::Arc;
use std::time::Instant;

/// Why the device benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum Gpu3BenchError {
    /// The device refused (limits, errors).
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// The host lattice was refused (size, memory, operator).
    #[error(transparent)]
    Lattice(#[from] Lbm3Error),
}

/// One timed case.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Gpu3BenchCase {
    /// Cells along x, y, z.
    pub dims: [usize; 3],
    /// Operator name.
    pub operator: &'static str,
    /// Population storage (`"f32"`, `"f16"`).
    pub storage: &'static str,
    /// Bytes per cell of the two device lattices (152 f32, 80 f16).
    pub bytes_per_cell: usize,
    /// Timed steps.
    pub steps: u64,
    /// Wall time of the timed steps (s).
    pub seconds: f64,
    /// Million lattice updates per second.
    pub mlups: f64,
    /// Bytes per update: read and written once per step, `bytes_per_cell` (2 x 19 x 4 in
    /// f32, 2 x 10 x 4 in f16).
    pub bytes_per_update: usize,
    /// `mlups * bytes_per_update / 1000` (GB/s).
    pub effective_gb_s: f64,
    /// `effective_gb_s / copy_gb_s`.
    pub roofline_fraction: f64,
}

/// What [`bench_gpu3`] measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Gpu3Bench {
    /// The adapter.
    pub adapter: AdapterSummary,
    /// Device-to-device copy bandwidth, both buffers counted (GB/s).
    pub copy_gb_s: f64,
    /// Every case.
    pub cases: Vec<Gpu3BenchCase>,
}

/// [`bench_gpu3_with_storage`] in f32 storage.
///
/// # Errors
/// As [`bench_gpu3_with_storage`].
pub fn bench_gpu3(
    ctx: &Arc<GpuContext>,
    dims: [usize; 3],
    operators: &[Operator3],
    steps: u64,
) -> Result<Gpu3Bench, Gpu3BenchError> {
    bench_gpu3_with_storage(ctx, dims, operators, steps, &[DeviceStorage3::F32])
}

/// Times each of `operators` in each of `storages` on a periodic lattice of `dims`: a warm-up
/// of one batch, then `steps` steps, quadrupled until they last 0.2 s (at most 64 x), waiting
/// for the device at both ends. The CPU initialises the lattice in place (one host lattice)
/// before upload. Cases in the order of `storages`, then `operators`.
///
/// # Errors
/// The lattice's checks ([`Gpu3BenchError::Lattice`]), the adapter's limits
/// ([`GpuError::Limit`]), device errors.
pub fn bench_gpu3_with_storage(
    ctx: &Arc<GpuContext>,
    dims: [usize; 3],
    operators: &[Operator3],
    steps: u64,
    storages: &[DeviceStorage3],
) -> Result<Gpu3Bench, Gpu3BenchError> {
    let copy_gb_s = copy_bandwidth_gb_s(ctx)?;
    let mut cases = Vec::new();
    let runs = storages
        .iter()
        .flat_map(|&s| operators.iter().map(move |&o| (s, o)));
    for (storage, operator) in runs {
        let mut cpu = Lbm3::<f32>::with_streaming(
            dims,
            operator,
            Walls3::PERIODIC,
            [0.0; 3],
            Streaming::InPlace,
            crate::lbm3d::DEFAULT_MEMORY_LIMIT_BYTES,
        )?;
        let k = core::f64::consts::TAU / dims[0] as f64;
        cpu.init_equilibrium(|[x, y, z]| {
            (
                1.0,
                [
                    0.02 * (k * y as f64).sin(),
                    0.02 * (k * z as f64).cos(),
                    0.02 * (k * x as f64).sin(),
                ],
            )
        });
        let mut gpu = GpuLbm3::from_cpu_with_storage(ctx, &cpu, storage)?;
        drop(cpu);
        gpu.run(super::BATCH)?;
        gpu.wait()?;
        let mut timed = steps.max(1);
        let (seconds, done) = loop {
            let t = Instant::now();
            gpu.run(timed)?;
            gpu.wait()?;
            let s = t.elapsed().as_secs_f64();
            if s >= 0.2 || timed >= 64 * steps.max(1) {
                break (s, timed);
            }
            timed *= 4;
        };
        let cells = (dims[0] * dims[1] * dims[2]) as f64;
        let mlups = cells * done as f64 / seconds / 1e6;
        let bytes_per_update = storage.bytes_per_cell();
        let effective_gb_s = mlups * bytes_per_update as f64 / 1e3;
        cases.push(Gpu3BenchCase {
            dims,
            operator: operator.name(),
            storage: storage.name(),
            bytes_per_cell: storage.bytes_per_cell(),
            steps: done,
            seconds,
            mlups,
            bytes_per_update,
            effective_gb_s,
            roofline_fraction: effective_gb_s / copy_gb_s,
        });
    }
    Ok(Gpu3Bench {
        adapter: ctx.adapter().clone(),
        copy_gb_s,
        cases,
    })
}
