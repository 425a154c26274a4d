//! What the immersed boundary saves per step on the GPU path: `macroscopic_at` reads back the
//! moments of the cells it is asked for, not the lattice. Counted with `flowtank_fsi::profile`'s
//! transfer counters, whose totals are process-wide: this file holds this one test so that no
//! other test's transfers run beside it. (The time per call is a benchmark's figure, not a
//! test's: `flowtank bench fsi --backend gpu --profile` reports the transfers per body step.)
//!
//! Runs on whatever adapter wgpu finds: lavapipe in CI (`FLOWTANK_REQUIRE_GPU=1` there); on a
//! machine without a driver it skips with a message.

#![cfg(feature = "gpu")]

mod common;

use common::device;
use flowtank_fsi::lbm::gpu::{DeviceStorage, GpuLbm};
use flowtank_fsi::lbm::{Boundaries, Operator};
use flowtank_fsi::profile;

#[test]
fn macroscopic_at_reads_back_the_moments_of_its_cells_only_not_the_lattice() {
    let Some(ctx) = device() else { return };
    let (nx, ny) = (512, 256);
    let mut gpu = GpuLbm::new(
        &ctx,
        nx,
        ny,
        Operator::Bgk { tau: 0.6 },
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
    profile::enable(None);
    let at = gpu.macroscopic_at(&cells).expect("at");
    let (at_count, at_bytes) = profile::totals().downloads;
    profile::enable(None);
    let full = gpu.macroscopic().expect("full");
    let (full_count, full_bytes) = profile::totals().downloads;
    profile::disable();
    assert_eq!(at.len(), cells.len());
    assert_eq!(full.rho.len(), nx * ny);
    // one read-back of at most four f32 words per cell (density, two velocities, a pad)
    assert_eq!(at_count, 1, "{at_count} read-backs");
    let per_cell = 4 * std::mem::size_of::<f32>() as u64;
    assert!(
        at_bytes > 0 && at_bytes <= cells.len() as u64 * per_cell,
        "{at_bytes} bytes for {} cells",
        cells.len()
    );
    // the full read-out moves at least three moments of every cell
    assert!(full_count >= 1);
    assert!(
        full_bytes >= (nx * ny) as u64 * 3 * std::mem::size_of::<f32>() as u64,
        "{full_bytes} bytes for the whole lattice"
    );
}
