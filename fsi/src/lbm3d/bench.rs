//! The D3Q19 kernel benchmark: MLUPS on a periodic lattice, and the same-call STREAM-style
//! copy bandwidth it is judged against, counted exactly as the 2D benchmark counts them
//! ([`crate::lbm::bench`]).
//!
//! Bytes per lattice update of the two-lattice pull kernel: 19 reads + 19 writes of one
//! population, `2 * 19 * sizeof(real)` = 152 B (f32) or 304 B (f64). Real DRAM traffic is 1.5x
//! that (write-allocate), exactly as for STREAM Copy (which counts 2 arrays and moves 3), so the
//! copy bandwidth in the STREAM convention ([`copy_bandwidth_gb_s`]) is the like-for-like
//! roofline: `roofline_fraction = effective_gb_s / copy_gb_s`. In place
//! ([`Streaming::InPlace`]) an update reads and writes the same 152 B and nothing else (each
//! line is read before it is written: no write-allocate), counted the same way, so the same
//! fraction may exceed what the two-lattice kernel can reach.

use super::lattice::Q;
use super::{Lbm3, Lbm3Error, Operator3, Streaming, Walls3};
use crate::lbm::bench::{COPY_ARRAY_BYTES, COPY_REPS, copy_bandwidth_gb_s};
use crate::lbm::storage::{Precision, Real};
use std::time::Instant;

/// What [`bench_lbm3`] measured (the field names of the 2D [`LbmBench`](crate::lbm::bench::LbmBench)
/// where they mean the same, plus `nz`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Lbm3Bench {
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Cells along z.
    pub nz: usize,
    /// Worker threads (kernel and copy).
    pub threads: usize,
    /// Operator name.
    pub operator: &'static str,
    /// Storage precision.
    pub precision: Precision,
    /// Two lattices or one in place.
    pub streaming: Streaming,
    /// Bytes allocated per cell for the populations (the lattice's [`Lbm3::bytes_per_cell`]).
    pub bytes_per_cell: f64,
    /// Timed steps (after one untimed warm-up step).
    pub steps: u64,
    /// Wall time of the timed steps (s).
    pub seconds: f64,
    /// Million lattice updates per second over all timed steps.
    pub mlups: f64,
    /// The same from the fastest single step.
    pub mlups_best_step: f64,
    /// The same from the median single step (robust on a shared host).
    pub mlups_median_step: f64,
    /// Bytes moved per update by the model: `2 * 19 * sizeof(real)`.
    pub bytes_per_update: usize,
    /// `mlups * bytes_per_update / 1000` (GB/s).
    pub effective_gb_s: f64,
    /// STREAM-convention copy bandwidth (2 x 256 MiB arrays, best of [`COPY_REPS`]) (GB/s).
    pub copy_gb_s: f64,
    /// `effective_gb_s / copy_gb_s`.
    pub roofline_fraction: f64,
    /// The same from the median single step.
    pub roofline_fraction_median_step: f64,
    /// `copy_gb_s * 1000 / bytes_per_update`: the MLUPS a perfectly bandwidth-bound kernel gets.
    pub roofline_mlups: f64,
}

/// Benchmarks the kernel on a periodic `nx` x `ny` x `nz` lattice with `threads` workers, then
/// the copy bandwidth with the same workers. Everything is checked before anything runs.
///
/// # Errors
/// [`Lbm3Error::InvalidParameter`] for zero threads or steps or f16 storage; the lattice's own
/// checks ([`Lbm3::with_memory_limit`] under `memory_limit_bytes`: size, operator);
/// [`Lbm3Error::InvalidParameter`] (`threads`) when the pool cannot start.
pub fn bench_lbm3(
    dims: [usize; 3],
    threads: usize,
    operator: Operator3,
    precision: Precision,
    streaming: Streaming,
    steps: u64,
    memory_limit_bytes: u64,
) -> Result<Lbm3Bench, Lbm3Error> {
    for (name, v) in [("threads", threads as u64), ("steps", steps)] {
        if v == 0 {
            return Err(Lbm3Error::InvalidParameter {
                name,
                value: 0.0,
                expected: "at least 1",
            });
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|_| Lbm3Error::InvalidParameter {
            name: "threads",
            value: threads as f64,
            expected: "a thread count the system can start",
        })?;
    pool.install(|| {
        let limit = memory_limit_bytes;
        let timing = match precision {
            Precision::F32 => time_kernel::<f32>(dims, operator, streaming, steps, limit)?,
            Precision::F64 => time_kernel::<f64>(dims, operator, streaming, steps, limit)?,
            Precision::F16 => {
                return Err(Lbm3Error::InvalidParameter {
                    name: "precision",
                    value: 16.0,
                    expected: "f32 or f64 (the 3D lattice has no f16 storage)",
                });
            }
        };
        let Timing {
            seconds,
            best,
            median,
            bytes_per_cell,
        } = timing;
        let copy_gb_s = copy_bandwidth_gb_s(COPY_ARRAY_BYTES, COPY_REPS);
        let cells = (dims[0] * dims[1] * dims[2]) as f64;
        let mlups = cells * steps as f64 / seconds / 1e6;
        let bytes_per_update = 2 * Q * precision.bytes();
        let effective_gb_s = mlups * bytes_per_update as f64 / 1e3;
        let mlups_median_step = cells / median / 1e6;
        Ok(Lbm3Bench {
            nx: dims[0],
            ny: dims[1],
            nz: dims[2],
            threads,
            operator: operator.name(),
            precision,
            streaming,
            bytes_per_cell,
            steps,
            seconds,
            mlups,
            mlups_best_step: cells / best / 1e6,
            mlups_median_step,
            bytes_per_update,
            effective_gb_s,
            copy_gb_s,
            roofline_fraction: effective_gb_s / copy_gb_s,
            roofline_fraction_median_step: mlups_median_step * bytes_per_update as f64
                / 1e3
                / copy_gb_s,
            roofline_mlups: copy_gb_s * 1e3 / bytes_per_update as f64,
        })
    })
}

/// What [`time_kernel`] measured.
struct Timing {
    /// Total seconds of the timed steps.
    seconds: f64,
    /// The fastest single step (s).
    best: f64,
    /// The median single step (s).
    median: f64,
    /// The lattice's allocated bytes per cell.
    bytes_per_cell: f64,
}

fn time_kernel<T: Real>(
    dims: [usize; 3],
    operator: Operator3,
    streaming: Streaming,
    steps: u64,
    limit: u64,
) -> Result<Timing, Lbm3Error> {
    let mut lbm =
        Lbm3::<T>::with_streaming(dims, operator, Walls3::PERIODIC, [0.0; 3], streaming, limit)?;
    let nx = dims[0];
    let k = core::f64::consts::TAU / nx as f64;
    // a gentle non-uniform flow, so that no branch of the collision is idle
    lbm.init_equilibrium(|[x, y, z]| {
        (
            1.0,
            [
                0.02 * (k * y as f64).sin(),
                0.02 * (k * z as f64).cos(),
                0.02 * (k * x as f64).sin(),
            ],
        )
    });
    lbm.step(); // warm-up: pages touched, pool awake
    let mut times = Vec::with_capacity(usize::try_from(steps).unwrap_or(0));
    let start = Instant::now();
    for _ in 0..steps {
        let t = Instant::now();
        lbm.step();
        times.push(t.elapsed().as_secs_f64());
    }
    let total = start.elapsed().as_secs_f64();
    times.sort_by(f64::total_cmp);
    Ok(Timing {
        seconds: total,
        best: times[0],
        median: times[times.len() / 2],
        bytes_per_cell: lbm.bytes_per_cell(),
    })
}
