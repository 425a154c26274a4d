//! How a [`GpuLbm`] is built. The CPU lattice comes first (the same parameter checks, obstacle
//! rasterisation and boundary rules); then, as named stages of [`GpuLbm::from_host`]: the
//! adapter's limits, the device tables of the channel, the per-step parameters and the kernels'
//! specialisation, the buffers, bind groups and pipelines (`bindings.rs`), the boundary-cell
//! lookup and the inflow state; last the host's state is uploaded. Also the re-initialisation
//! of the populations.

use super::bindings::{
    AUX_FORCES, AUX_OUTLET_MEMORY, Aux, Params, Pipelines, params_binding, pipeline_layout,
    population_buffers,
};
use super::context::{GpuContext, GpuError, upload};
use super::planes::encode_planes;
use super::shaders::{DeviceStorage, Specialization};
use super::solver::{FORCE_RING, GpuLbm};
use super::tables::DeviceTables;
use crate::lbm::boundaries::Boundaries;
use crate::lbm::domain::Channel;
use crate::lbm::inlet::InletState;
use crate::lbm::lattice::{Q, W};
use crate::lbm::{Lbm, Operator};
use std::sync::Arc;

impl GpuLbm {
    /// A periodic box or walled channel without inlet or obstacles, at rest (as [`Lbm::new`]).
    ///
    /// # Errors
    /// The CPU set-up's checks, the adapter's limits, device errors.
    pub fn new(
        ctx: &Arc<GpuContext>,
        nx: usize,
        ny: usize,
        operator: Operator,
        boundaries: Boundaries,
        force: [f64; 2],
        storage: DeviceStorage,
    ) -> Result<Self, GpuError> {
        let host = Lbm::new(nx, ny, operator, boundaries, force)?;
        Self::from_host(ctx, host, storage)
    }

    /// A channel with inlet, outlet, obstacles and layers (as [`Lbm::channel`]), at rest.
    ///
    /// # Errors
    /// The CPU set-up's checks, the adapter's limits, device errors.
    pub fn channel(
        ctx: &Arc<GpuContext>,
        nx: usize,
        ny: usize,
        operator: Operator,
        channel: Channel,
        force: [f64; 2],
        storage: DeviceStorage,
    ) -> Result<Self, GpuError> {
        let host = Lbm::channel(nx, ny, operator, channel, force)?;
        Self::from_host(ctx, host, storage)
    }

    /// The device twin of `host` (which stays as the host mirror), with `host`'s state
    /// uploaded.
    fn from_host(
        ctx: &Arc<GpuContext>,
        host: Lbm<f32>,
        storage: DeviceStorage,
    ) -> Result<Self, GpuError> {
        check_limits(ctx, host.nx(), host.ny(), storage)?;
        let tables = host
            .domain()
            .map_or_else(DeviceTables::default, DeviceTables::of);
        let base = base_params(&host, &tables);
        let spec = specialization(&host, storage);
        let device = &ctx.device;
        let (lattices, pop_layout, bind) =
            population_buffers(device, storage, host.nx() * host.ny());
        let (params, params_layout, params_bind) = params_binding(device);
        let aux = Aux::new(ctx, &tables, host.ny());
        let layout = pipeline_layout(device, &pop_layout, &params_layout, &aux.layout);
        let pipelines = Pipelines::build(device, &layout, spec);
        ctx.take_error()?;
        let boundary_lookup = boundary_lookup(&tables);
        let inlet = host
            .domain()
            .and_then(|d| d.channel().inlet)
            .map(|i| InletState::new(i, host.ny() as f64))
            .transpose()?;
        let mut gpu = Self {
            ctx: Arc::clone(ctx),
            host,
            storage,
            base,
            lattices,
            bind,
            params,
            params_bind,
            aux,
            pipelines,
            layout,
            pop_layout,
            params_layout,
            boundary_lookup,
            gather: None,
            spec,
            current: 0,
            steps: 0,
            pending: Vec::new(),
            inlet,
            rest_momentum: tables.rest_momentum,
            host_synced: None,
        };
        gpu.upload_host()?;
        Ok(gpu)
    }

    /// Sets the initial pre-collision populations (see [`Lbm::init_populations`]) and uploads
    /// them.
    ///
    /// # Errors
    /// Device errors.
    pub fn init_populations(
        &mut self,
        init: impl Fn(usize, usize) -> [f64; Q],
    ) -> Result<(), GpuError> {
        self.pending.clear();
        self.host.init_populations(init);
        self.steps = 0;
        self.current = 0;
        self.upload_host()
    }

    /// Equilibrium initial state from `init(x, y) = (rho, ux, uy)` (see
    /// [`Lbm::init_equilibrium`]).
    ///
    /// # Errors
    /// Device errors.
    pub fn init_equilibrium(
        &mut self,
        init: impl Fn(usize, usize) -> (f64, f64, f64),
    ) -> Result<(), GpuError> {
        self.init_populations(|x, y| {
            let (rho, ux, uy) = init(x, y);
            crate::lbm::lattice::equilibrium(rho, ux, uy)
        })
    }

    /// Uploads the host mirror's populations and outlet memory to lattice `current`.
    pub(super) fn upload_host(&mut self) -> Result<(), GpuError> {
        let pops = self.host.populations();
        let planes = pops.planes();
        let n = self.nx() * self.ny();
        let words = encode_planes(self.storage, &planes, n);
        for (buf, w) in self.lattices[self.current].iter().zip(&words) {
            upload(&self.ctx.queue, buf, 0, bytemuck::cast_slice(w));
        }
        if let Some(d) = self.host.domain() {
            let mem: Vec<f32> = d
                .outlet_memory()
                .iter()
                .flat_map(|m| {
                    // the incoming directions 3, 6, 7, shifted by their weights
                    [
                        (m[0] - W[3]) as f32,
                        (m[1] - W[6]) as f32,
                        (m[2] - W[7]) as f32,
                    ]
                })
                .collect();
            upload(
                &self.ctx.queue,
                self.aux.buffer(AUX_OUTLET_MEMORY),
                0,
                bytemuck::cast_slice(&mem),
            );
        }
        let zero = vec![0_u8; FORCE_RING * self.rest_momentum.len().max(1) * 8];
        upload(&self.ctx.queue, self.aux.buffer(AUX_FORCES), 0, &zero);
        upload(
            &self.ctx.queue,
            &self.params,
            0,
            bytemuck::bytes_of(&self.base),
        );
        self.host_synced = Some(self.steps);
        self.ctx.wait()
    }
}

/// The adapter limits an `nx` x `ny` lattice in `storage` needs, checked before anything is
/// allocated: one plane per storage binding and buffer, the bulk grid of 64-wide workgroups,
/// the storage buffers per shader stage (both lattices' planes and the auxiliary buffers).
///
/// # Errors
/// [`GpuError::Limit`] naming the first limit exceeded.
fn check_limits(
    ctx: &GpuContext,
    nx: usize,
    ny: usize,
    storage: DeviceStorage,
) -> Result<(), GpuError> {
    let cells = (nx * ny) as u64;
    let limits = ctx.limits();
    let adapter = ctx.adapter().name.clone();
    let plane_bytes = cells * 4;
    let check = |limit: &'static str, needed: u64, allowed: u64| {
        if needed > allowed {
            Err(GpuError::Limit {
                limit,
                needed,
                allowed,
                adapter: adapter.clone(),
            })
        } else {
            Ok(())
        }
    };
    check(
        "max_storage_buffer_binding_size",
        plane_bytes,
        limits.max_storage_buffer_binding_size,
    )?;
    check("max_buffer_size", plane_bytes, limits.max_buffer_size)?;
    check(
        "max_compute_workgroups_per_dimension",
        (ny as u64).max((nx as u64).div_ceil(64)),
        u64::from(limits.max_compute_workgroups_per_dimension),
    )?;
    check(
        "max_storage_buffers_per_shader_stage",
        (2 * storage.bindings() + 10) as u64,
        u64::from(limits.max_storage_buffers_per_shader_stage),
    )
}

/// The parameters every step shares (`Params` of `shaders/lbm_d2q9.wgsl`): the sizes, the
/// tables' lengths, the operator's rates (Smagorinsky: the molecular `tau` and the eddy
/// coefficient `18 sqrt(2) C_s^2`), the uniform force and the outlet.
fn base_params(host: &Lbm<f32>, tables: &DeviceTables) -> Params {
    let (nx, ny) = (host.nx(), host.ny());
    let op = host.operator();
    let (omega_plus, omega_minus) = op.omegas();
    let (tau, eddy) = match op {
        Operator::SmagorinskyBgk {
            tau,
            smagorinsky_constant: c,
        }
        | Operator::RegularizedSmagorinskyBgk {
            tau,
            smagorinsky_constant: c,
        } => (tau, 18.0 * core::f64::consts::SQRT_2 * c * c),
        other => (other.tau(), 0.0),
    };
    let force = host.force();
    let n_obstacles = tables.rest_momentum.len();
    Params {
        nx: nx as u32,
        ny: ny as u32,
        slot: 0,
        ring_slot: 0,
        n_boundary: tables.cells.len() as u32,
        n_sponge: tables.sponge.len() as u32,
        n_solid: tables.solid_cells.len() as u32,
        n_obstacles: n_obstacles as u32,
        n_local: 0,
        pad0: 0,
        pad1: 0,
        pad2: 0,
        omega_plus: omega_plus as f32,
        omega_minus: omega_minus as f32,
        factor_plus: (1.0 - 0.5 * omega_plus) as f32,
        factor_minus: (1.0 - 0.5 * omega_minus) as f32,
        fx: force[0] as f32,
        fy: force[1] as f32,
        tau: tau as f32,
        tau_sq: (tau * tau) as f32,
        eddy: eddy as f32,
        outlet_lambda: tables.outlet_speed as f32,
        outlet: u32::from(tables.convective),
        incompressible: u32::from(op.is_incompressible()),
    }
}

/// The kernels' compile-time choices: the operator, Guo forcing (with a non-zero uniform force;
/// [`GpuLbm::set_force`] rebuilds them when one appears), the walls, the storage.
fn specialization(host: &Lbm<f32>, storage: DeviceStorage) -> Specialization {
    Specialization {
        operator: operator_code(host.operator()),
        forced: host.force() != [0.0, 0.0],
        walls: walls_code(host.boundaries()),
        storage,
    }
}

/// Operator code of `lbm_collision.wgsl`.
const fn operator_code(op: Operator) -> u32 {
    match op {
        Operator::Bgk { .. } => 0,
        Operator::Trt { .. } => 1,
        Operator::SmagorinskyBgk { .. } => 2,
        Operator::RegularizedBgk { .. } => 3,
        Operator::RegularizedSmagorinskyBgk { .. } => 4,
        Operator::IncompressibleTrt { .. } => 5,
    }
}

const fn walls_code(b: Boundaries) -> u32 {
    match b {
        Boundaries::Periodic => 0,
        Boundaries::ChannelWalls => 1,
        Boundaries::FreeSlipWalls => 2,
    }
}

/// `(cell, boundary-cell index, has an inlet rule)` of every boundary cell, sorted by cell (the
/// local forces' dense slots and the read-out's rules are found by binary search).
fn boundary_lookup(tables: &DeviceTables) -> Vec<(u32, u32, bool)> {
    let mut lookup: Vec<(u32, u32, bool)> = tables
        .cells
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let inlet = tables.rules[k * Q..(k + 1) * Q].iter().any(|r| r.kind == 2);
            (c, k as u32, inlet)
        })
        .collect();
    lookup.sort_unstable_by_key(|e| e.0);
    lookup
}
