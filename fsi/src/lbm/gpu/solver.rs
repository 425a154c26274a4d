//! [`GpuLbm`]: the lattice-Boltzmann flow on a wgpu device.
//!
//! Set-up goes through the CPU [`Lbm`] (the same parameter checks, obstacle rasterisation and
//! boundary rules, [`DeviceTables::of`](super::tables::DeviceTables::of)); that lattice stays
//! as the host mirror into which the populations are downloaded for snapshots and references,
//! so the moments of a snapshot are computed by the one CPU implementation. The device holds
//! the shifted populations `g_i = f_i - w_i` (see `shaders/lbm_collision.wgsl`); the host
//! mirror holds `f_i`.
//!
//! Per step the device runs, in the CPU's order ([`GpuLbm::flush`]; each pass only where it has
//! cells):
//!
//! 1. the bulk stream-collide (`shaders/lbm_stream_collide.wgsl`);
//! 2. the local-force pass (`shaders/lbm_local_force.wgsl`): each bulk cell with a local force
//!    recomputed from the same pulled populations under its total force; a boundary cell's
//!    local force is left in its dense slot for the boundary pass instead;
//! 3. the boundary pass (`shaders/lbm_boundary.wgsl`): the channel's boundary cells through
//!    their rules, collided under their total force, and the momentum exchanged on each cut
//!    link;
//! 4. the per-obstacle force reduction into this step's slot of the force ring
//!    (`shaders/lbm_force_reduce.wgsl`);
//! 5. the absorbing layers (`shaders/lbm_sponge.wgsl`);
//! 6. the solid reset (`shaders/lbm_solid.wgsl`).
//!
//! Steps are recorded in batches of [`BATCH`] into one command buffer; the per-step data (the
//! inflow of every row, the parameters slot) are uploaded with it. Nothing is read back per
//! step: the forces stay in a device ring of [`FORCE_RING`] steps and are read when asked for.
//! The immersed boundary's per-step read of the moments under its markers
//! ([`GpuLbm::macroscopic_at`]) is computed on the device at those cells only
//! (`shaders/lbm_gather.wgsl`) and reads back three floats per cell.
//!
//! The parts, one file each under `lbm/gpu/`: this file (the type, its sizes and accessors);
//! `setup.rs` (the limit checks and the set-up stages, the initial state); `bindings.rs` (the
//! parameters, buffers, bind groups and pipelines the kernels bind); `planes.rs` (the f32/f16
//! shifted storage encoding); `stepping.rs` (batched command buffers, forcing changes, the
//! force ring); `moments.rs` (the downloads, the moments and the gather at a list of cells);
//! `lattice_solver.rs` (the [`LatticeSolver`](crate::lbm::LatticeSolver) impl).

use super::bindings::{Aux, Params, Pipelines};
pub use super::bindings::{BATCH, FORCE_RING};
use super::context::GpuContext;
use super::moments::Gather;
use super::shaders::{DeviceStorage, Specialization};
use crate::lbm::domain::Domain;
use crate::lbm::inlet::InletState;
use crate::lbm::{Lbm, Operator};
use std::sync::Arc;

/// A D2Q9 lattice-Boltzmann flow on the GPU (f32 arithmetic; f32 or f16 storage).
#[derive(Debug)]
pub struct GpuLbm {
    pub(super) ctx: Arc<GpuContext>,
    pub(super) host: Lbm<f32>,
    pub(super) storage: DeviceStorage,
    pub(super) base: Params,
    pub(super) lattices: [Vec<wgpu::Buffer>; 2],
    /// `bind[k]`: lattice k is the source, the other the destination.
    pub(super) bind: [wgpu::BindGroup; 2],
    pub(super) params: wgpu::Buffer,
    pub(super) params_bind: wgpu::BindGroup,
    pub(super) aux: Aux,
    pub(super) pipelines: Pipelines,
    pub(super) layout: wgpu::PipelineLayout,
    /// The layouts of `@group(0)` and `@group(1)` (the read-out's pipeline adds a fourth group).
    pub(super) pop_layout: wgpu::BindGroupLayout,
    pub(super) params_layout: wgpu::BindGroupLayout,
    /// `(cell, boundary-cell index, has an inlet rule)` of every boundary cell, sorted by cell.
    pub(super) boundary_lookup: Vec<(u32, u32, bool)>,
    /// The moments read-out at a list of cells, once used.
    pub(super) gather: Option<Gather>,
    pub(super) spec: Specialization,
    /// The lattice holding the current state.
    pub(super) current: usize,
    /// Steps the device has been given (recorded or submitted).
    pub(super) steps: u64,
    /// Inflow rows of the steps recorded but not yet submitted.
    pub(super) pending: Vec<(Params, Vec<[f32; 2]>)>,
    /// The inflow (the CPU's [`InletState`], evaluated per step on the host).
    pub(super) inlet: Option<InletState>,
    pub(super) rest_momentum: Vec<[f64; 2]>,
    /// The host mirror's populations are those of the device at this step.
    pub(super) host_synced: Option<u64>,
}

impl GpuLbm {
    /// The device and adapter.
    #[must_use]
    pub fn context(&self) -> &Arc<GpuContext> {
        &self.ctx
    }

    /// Population storage on the device.
    #[must_use]
    pub const fn storage(&self) -> DeviceStorage {
        self.storage
    }

    /// Cells along x.
    #[must_use]
    pub const fn nx(&self) -> usize {
        self.host.nx()
    }

    /// Cells along y.
    #[must_use]
    pub const fn ny(&self) -> usize {
        self.host.ny()
    }

    /// Steps taken.
    #[must_use]
    pub const fn steps(&self) -> u64 {
        self.steps
    }

    /// The collision operator.
    #[must_use]
    pub const fn operator(&self) -> Operator {
        self.host.operator()
    }

    /// The channel (`None` for a plain box).
    #[must_use]
    pub fn domain(&self) -> Option<&Domain> {
        self.host.domain()
    }

    /// Device bytes moved per cell update by the bulk kernel (read + write of the populations).
    #[must_use]
    pub const fn bytes_per_update(&self) -> usize {
        2 * self.storage.bytes_per_cell()
    }

    /// The uniform body-force density (lattice units).
    #[must_use]
    pub fn force(&self) -> [f64; 2] {
        [f64::from(self.base.fx), f64::from(self.base.fy)]
    }
}
