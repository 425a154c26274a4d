//! The kernel benchmark: MLUPS, and the same-call STREAM-style copy bandwidth it is judged
//! against.
//!
//! Bytes per lattice update for the two-lattice D2Q9 pull kernel: 9 reads + 9 writes of one
//! population each, `18 * sizeof(real)` = 72 B (f32) or 144 B (f64). Real DRAM traffic is 1.5x
//! that (write-allocate), exactly as for STREAM Copy (counted 2 arrays, moves 3), so the copy
//! bandwidth in the STREAM convention is the like-for-like roofline:
//! `roofline_fraction = effective_gb_s / copy_gb_s`.
//!
//! Every collision operator moves the same bytes (the high-Re ones only add arithmetic: two
//! square roots and two divisions per cell for Smagorinsky-BGK, one division for the
//! recursive-regularised BGK), so their fractions below BGK's measure how far they are from
//! bandwidth-bound. On a shared host the kernel and the copy may see different loads: compare
//! fractions from quiet runs only.

use super::boundaries::Boundaries;
use super::collision::{Collide, Operator, WithCollider, with_collider};
use super::in_place::{self, Streaming};
use super::lattice::Q;
use super::storage::{Precision, Real};
use super::{Lbm, LbmError};
use rayon::prelude::*;
use std::time::Instant;

/// Bytes per array of the copy benchmark (far larger than any cache: 256 MiB).
pub const COPY_ARRAY_BYTES: usize = 256 << 20;

/// Copy repetitions (the best is kept, as STREAM does).
pub const COPY_REPS: usize = 8;

/// What [`bench_lbm`] measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LbmBench {
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Worker threads (kernel and copy).
    pub threads: usize,
    /// Operator name.
    pub operator: &'static str,
    /// Storage precision.
    pub precision: Precision,
    /// Two lattices or one in place ([`in_place`]).
    pub streaming: Streaming,
    /// Bytes of population storage per cell (the lattices held, pads included).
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
    /// Bytes moved per update by the model: `18 * sizeof(real)`.
    pub bytes_per_update: usize,
    /// `mlups * bytes_per_update / 1000` (GB/s).
    pub effective_gb_s: f64,
    /// STREAM-convention copy bandwidth (2 x 256 MiB arrays, best of [`COPY_REPS`]) (GB/s).
    pub copy_gb_s: f64,
    /// `effective_gb_s / copy_gb_s`.
    pub roofline_fraction: f64,
    /// The same from the median single step (`mlups_median_step`): less sensitive to load
    /// spikes from other work on a shared host than `roofline_fraction`, which is over all
    /// timed steps.
    pub roofline_fraction_median_step: f64,
    /// `copy_gb_s * 1000 / bytes_per_update`: the MLUPS a perfectly bandwidth-bound kernel gets.
    pub roofline_mlups: f64,
}

/// Benchmarks the kernel on a periodic `nx` x `ny` lattice with `threads` workers, then the
/// copy bandwidth with the same workers.
///
/// # Errors
/// The lattice's own checks ([`Lbm::new`]), [`LbmError::InvalidParameter`] for zero threads or
/// steps, [`LbmError::Threads`] when the pool cannot start.
pub fn bench_lbm(
    nx: usize,
    ny: usize,
    threads: usize,
    operator: Operator,
    precision: Precision,
    steps: u64,
) -> Result<LbmBench, LbmError> {
    bench_lbm_streaming(
        nx,
        ny,
        threads,
        operator,
        precision,
        Streaming::TwoLattices,
        steps,
    )
}

/// [`bench_lbm`] streaming as `streaming` (two lattices, or one in place: the same bytes per
/// update, 2 x 9 reads and writes, with no write-allocate in place).
///
/// # Errors
/// As [`bench_lbm`].
pub fn bench_lbm_streaming(
    nx: usize,
    ny: usize,
    threads: usize,
    operator: Operator,
    precision: Precision,
    streaming: Streaming,
    steps: u64,
) -> Result<LbmBench, LbmError> {
    if threads == 0 {
        return Err(LbmError::InvalidParameter {
            name: "threads",
            value: 0.0,
            expected: "at least 1",
        });
    }
    if steps == 0 {
        return Err(LbmError::InvalidParameter {
            name: "steps",
            value: 0.0,
            expected: "at least 1",
        });
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| LbmError::Threads {
            threads,
            cause: e.to_string(),
        })?;
    pool.install(|| {
        let (seconds, best, median) = match precision {
            Precision::F32 => time_kernel::<f32>(nx, ny, operator, streaming, steps)?,
            Precision::F64 => time_kernel::<f64>(nx, ny, operator, streaming, steps)?,
            Precision::F16 => {
                return Err(LbmError::InvalidParameter {
                    name: "precision",
                    value: 16.0,
                    expected: "f32 or f64 on the CPU (f16 storage is GPU-only: --backend gpu)",
                });
            }
        };
        let copy_gb_s = copy_bandwidth_gb_s(COPY_ARRAY_BYTES, COPY_REPS);
        let cells = (nx * ny) as f64;
        let mlups = cells * steps as f64 / seconds / 1e6;
        let bytes_per_update = 2 * Q * precision.bytes();
        let effective_gb_s = mlups * bytes_per_update as f64 / 1e3;
        let mlups_median_step = cells / median / 1e6;
        // the layout of `Populations`: planes of nx ny cells plus the pad
        let stride = nx * ny + super::storage::PLANE_PAD_BYTES / precision.bytes();
        let bytes_per_cell =
            (streaming.lattices() as usize * Q * stride * precision.bytes()) as f64 / cells;
        Ok(LbmBench {
            nx,
            ny,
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

/// (total seconds of `steps` steps, fastest single step, median single step).
fn time_kernel<T: Real>(
    nx: usize,
    ny: usize,
    operator: Operator,
    streaming: Streaming,
    steps: u64,
) -> Result<(f64, f64, f64), LbmError> {
    /// One in-place step of the benchmark's periodic lattice.
    struct InPlace<'a, T> {
        f: &'a mut super::Populations<T>,
        natural: bool,
    }
    impl<T: Real> WithCollider<T> for InPlace<'_, T> {
        type Output = ();
        fn apply<C: Collide<T>>(self, c: &C) {
            in_place::step(self.f, c, Boundaries::Periodic, self.natural);
        }
    }
    let mut lbm = Lbm::<T>::new(nx, ny, operator, Boundaries::Periodic, [0.0, 0.0])?;
    let k = core::f64::consts::TAU / nx as f64;
    lbm.init_equilibrium(|x, y| {
        (
            1.0,
            0.02 * (k * x as f64).sin(),
            0.02 * (k * y as f64).cos(),
        )
    });
    // the in-place steps work on the lattice's own populations (its second lattice idle)
    let mut n = 0_u64;
    let mut step = |lbm: &mut Lbm<T>| {
        match streaming {
            Streaming::TwoLattices => lbm.step(),
            Streaming::InPlace => {
                let natural = n.is_multiple_of(2);
                let (f, _) = lbm.state_mut();
                with_collider(operator, [0.0, 0.0], InPlace { f, natural });
            }
        }
        n += 1;
    };
    step(&mut lbm); // warm-up: pages touched, pool awake
    let mut times = Vec::with_capacity(steps as usize);
    let start = Instant::now();
    for _ in 0..steps {
        let t = Instant::now();
        step(&mut lbm);
        times.push(t.elapsed().as_secs_f64());
    }
    let total = start.elapsed().as_secs_f64();
    times.sort_by(f64::total_cmp);
    Ok((total, times[0], times[times.len() / 2]))
}

/// STREAM-style copy `b = a` on two f64 arrays of `bytes` each, parallel over fixed chunks in
/// the current rayon pool; best of `reps`; GB/s counting `2 * bytes` per copy (no
/// write-allocate), as STREAM does.
#[must_use]
pub fn copy_bandwidth_gb_s(bytes: usize, reps: usize) -> f64 {
    const CHUNK: usize = 1 << 17; // 1 MiB of f64
    let n = bytes / 8;
    let mut a = vec![0.0_f64; n];
    let mut b = vec![0.0_f64; n];
    // first touch in parallel, like the kernel's arrays
    a.par_chunks_mut(CHUNK).enumerate().for_each(|(i, c)| {
        c.fill(i as f64);
    });
    b.par_chunks_mut(CHUNK).for_each(|c| c.fill(1.0));
    let mut best = f64::INFINITY;
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        b.par_chunks_mut(CHUNK)
            .zip(a.par_chunks(CHUNK))
            .for_each(|(d, s)| d.copy_from_slice(s));
        best = best.min(t.elapsed().as_secs_f64());
    }
    std::hint::black_box(&b);
    2.0 * (n * 8) as f64 / best / 1e9
}
