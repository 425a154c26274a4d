//! [`GpuLbm`]: the lattice-Boltzmann flow on a wgpu device.
//!
//! Set-up goes through the CPU [`Lbm`] (the same parameter checks, obstacle rasterisation and
//! boundary rules, [`DeviceTables::of`]); that lattice stays as the host mirror into which
//! the populations are downloaded for snapshots and references, so the moments of a snapshot are
//! computed by the one CPU implementation. Per step the device runs, in the CPU's order: the bulk
//! stream-collide, the boundary pass, the per-obstacle force reduction, the absorbing layers and
//! the solid reset (`shaders/`). The device holds the shifted populations `g_i = f_i - w_i`
//! (see `shaders/lbm_collision.wgsl`); the host mirror holds `f_i`. Steps are recorded in batches of [`BATCH`] into one command
//! buffer; the per-step data (the inflow of every row, the parameters slot) are uploaded with
//! it. Nothing is read back per step: the forces stay in a device ring of [`FORCE_RING`] steps
//! and are read when asked for. The immersed boundary's per-step read of the moments under its
//! markers ([`GpuLbm::macroscopic_at`]) is computed on the device at those cells only
//! (`shaders/lbm_gather.wgsl`) and reads back three floats per cell.

use super::context::{GpuContext, GpuError};
use super::shaders::{DeviceStorage, GATHER, KERNELS, Specialization, compose};
use super::tables::DeviceTables;
use crate::lbm::boundaries::Boundaries;
use crate::lbm::domain::{Channel, Domain};
use crate::lbm::inlet::InletState;
use crate::lbm::lattice::{Q, W};
use crate::lbm::moments::{MomentRule, fields_of};
use crate::lbm::{Fields, Lbm, LbmError, Operator};
use bytemuck::{Pod, Zeroable};
use std::sync::Arc;

/// Steps recorded per command buffer.
pub const BATCH: usize = 64;
/// Steps of obstacle forces kept on the device.
pub const FORCE_RING: usize = 2 * BATCH;
/// Bytes per parameter slot (the uniform dynamic-offset alignment wgpu guarantees).
const PARAM_SLOT: u64 = 256;

/// `Params` of `shaders/lbm_d2q9.wgsl`.
#[derive(Debug, Clone, Copy, Default, Pod, Zeroable)]
#[repr(C)]
struct Params {
    nx: u32,
    ny: u32,
    slot: u32,
    ring_slot: u32,
    n_boundary: u32,
    n_sponge: u32,
    n_solid: u32,
    n_obstacles: u32,
    n_local: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
    omega_plus: f32,
    omega_minus: f32,
    factor_plus: f32,
    factor_minus: f32,
    fx: f32,
    fy: f32,
    tau: f32,
    tau_sq: f32,
    eddy: f32,
    outlet_lambda: f32,
    outlet: u32,
    incompressible: u32,
}

#[derive(Debug)]
struct Pipelines {
    stream_collide: wgpu::ComputePipeline,
    boundary: wgpu::ComputePipeline,
    reduce_forces: wgpu::ComputePipeline,
    sponge: wgpu::ComputePipeline,
    reset_solid: wgpu::ComputePipeline,
    check_finite: wgpu::ComputePipeline,
    /// Always with Guo forcing (the local force).
    local_force: wgpu::ComputePipeline,
}

impl Pipelines {
    fn build(device: &wgpu::Device, layout: &wgpu::PipelineLayout, spec: Specialization) -> Self {
        let pipeline_with = |k: usize, spec: Specialization| {
            let kernel = &KERNELS[k];
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(kernel.file),
                source: wgpu::ShaderSource::Wgsl(compose(kernel, spec).into()),
            });
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(kernel.entry),
                layout: Some(layout),
                module: &module,
                entry_point: Some(kernel.entry),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                cache: None,
            })
        };
        let pipeline = |k: usize| pipeline_with(k, spec);
        Self {
            stream_collide: pipeline(0),
            // with Guo forcing too: a boundary cell may carry a local force (with a zero force
            // the Guo terms add exact zeros)
            boundary: pipeline_with(
                1,
                Specialization {
                    forced: true,
                    ..spec
                },
            ),
            reduce_forces: pipeline(2),
            sponge: pipeline(3),
            reset_solid: pipeline(4),
            check_finite: pipeline(5),
            local_force: pipeline_with(
                6,
                Specialization {
                    forced: true,
                    ..spec
                },
            ),
        }
    }
}

#[derive(Debug)]
struct Aux {
    /// Every auxiliary buffer in binding order (the bind group is rebuilt when the local-force
    /// buffer grows).
    buffers: Vec<wgpu::Buffer>,
    layout: wgpu::BindGroupLayout,
    bind: wgpu::BindGroup,
}

/// Binding of each auxiliary buffer (`@group(2)` in `shaders/lbm_d2q9.wgsl`).
const AUX_INFLOW: usize = 2;
const AUX_OUTLET_MEMORY: usize = 4;
const AUX_FORCES: usize = 5;
const AUX_FLAGS: usize = 8;
const AUX_LOCAL_FORCES: usize = 9;

impl Aux {
    fn buffer(&self, binding: usize) -> &wgpu::Buffer {
        &self.buffers[binding]
    }

    fn bind_group(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        buffers: &[wgpu::Buffer],
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("aux"),
            layout,
            entries: &buffers
                .iter()
                .enumerate()
                .map(|(b, buf)| wgpu::BindGroupEntry {
                    binding: b as u32,
                    resource: buf.as_entire_binding(),
                })
                .collect::<Vec<_>>(),
        })
    }
}

/// The moments read-out at a list of cells (`shaders/lbm_gather.wgsl`, `@group(3)`): built on
/// the first [`GpuLbm::macroscopic_at`], its buffers kept and grown for longer lists.
#[derive(Debug)]
struct Gather {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    /// Entries the buffers hold.
    capacity: usize,
    /// `GatherList`: the count, a pad word, then `(cell, rule)` per entry.
    list: wgpu::Buffer,
    /// `(d, ux, uy)` per entry.
    out: wgpu::Buffer,
    /// The host-mappable copy of `out`.
    staging: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

/// Rule words of `lbm_gather.wgsl` (otherwise the boundary-cell index).
const GATHER_BULK: u32 = u32::MAX;
const GATHER_SOLID: u32 = u32::MAX - 1;
/// Bytes of one read-out entry (`(d, ux, uy)` in f32).
const GATHER_OUT_BYTES: u64 = 12;

/// A D2Q9 lattice-Boltzmann flow on the GPU (f32 arithmetic; f32 or f16 storage).
#[derive(Debug)]
pub struct GpuLbm {
    ctx: Arc<GpuContext>,
    host: Lbm<f32>,
    storage: DeviceStorage,
    base: Params,
    lattices: [Vec<wgpu::Buffer>; 2],
    /// `bind[k]`: lattice k is the source, the other the destination.
    bind: [wgpu::BindGroup; 2],
    params: wgpu::Buffer,
    params_bind: wgpu::BindGroup,
    aux: Aux,
    pipelines: Pipelines,
    layout: wgpu::PipelineLayout,
    /// The layouts of `@group(0)` and `@group(1)` (the read-out's pipeline adds a fourth group).
    pop_layout: wgpu::BindGroupLayout,
    params_layout: wgpu::BindGroupLayout,
    /// `(cell, boundary-cell index, has an inlet rule)` of every boundary cell, sorted by cell.
    boundary_lookup: Vec<(u32, u32, bool)>,
    /// The moments read-out at a list of cells, once used.
    gather: Option<Gather>,
    spec: Specialization,
    /// The lattice holding the current state.
    current: usize,
    /// Steps the device has been given (recorded or submitted).
    steps: u64,
    /// Inflow rows of the steps recorded but not yet submitted.
    pending: Vec<(Params, Vec<[f32; 2]>)>,
    /// The inflow (the CPU's [`InletState`], evaluated per step on the host).
    inlet: Option<InletState>,
    rest_momentum: Vec<[f64; 2]>,
    /// The host mirror's populations are those of the device at this step.
    host_synced: Option<u64>,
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

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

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

    fn from_host(
        ctx: &Arc<GpuContext>,
        host: Lbm<f32>,
        storage: DeviceStorage,
    ) -> Result<Self, GpuError> {
        let (nx, ny) = (host.nx(), host.ny());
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
        )?;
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
        let tables = host
            .domain()
            .map_or_else(DeviceTables::default, DeviceTables::of);
        let force = host.force();
        let n_obstacles = tables.rest_momentum.len();
        let base = Params {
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
        };
        let spec = Specialization {
            operator: operator_code(op),
            forced: force != [0.0, 0.0],
            walls: walls_code(host.boundaries()),
            storage,
        };
        let device = &ctx.device;
        let mk = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16).next_multiple_of(4),
                usage,
                mapped_at_creation: false,
            })
        };
        let pop_usage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        let lattices: [Vec<wgpu::Buffer>; 2] = core::array::from_fn(|k| {
            (0..storage.bindings())
                .map(|b| mk(&format!("lattice {k} plane {b}"), plane_bytes, pop_usage))
                .collect()
        });
        let pop_layout_entries: Vec<wgpu::BindGroupLayoutEntry> = (0..storage.bindings())
            .map(|b| storage_entry(b as u32, true))
            .chain((0..storage.bindings()).map(|b| storage_entry(9 + b as u32, false)))
            .collect();
        let pop_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("populations"),
            entries: &pop_layout_entries,
        });
        let bind: [wgpu::BindGroup; 2] = core::array::from_fn(|k| {
            let (src, dst) = (&lattices[k], &lattices[1 - k]);
            let entries: Vec<wgpu::BindGroupEntry> = src
                .iter()
                .enumerate()
                .map(|(b, buf)| wgpu::BindGroupEntry {
                    binding: b as u32,
                    resource: buf.as_entire_binding(),
                })
                .chain(dst.iter().enumerate().map(|(b, buf)| wgpu::BindGroupEntry {
                    binding: 9 + b as u32,
                    resource: buf.as_entire_binding(),
                }))
                .collect();
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("populations"),
                layout: &pop_layout,
                entries: &entries,
            })
        });
        let params = mk(
            "params",
            BATCH as u64 * PARAM_SLOT,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let params_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("params"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(size_of::<Params>() as u64),
                },
                count: None,
            }],
        });
        let params_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("params"),
            layout: &params_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &params,
                    offset: 0,
                    size: wgpu::BufferSize::new(size_of::<Params>() as u64),
                }),
            }],
        });
        let ro = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let rw = ro | wgpu::BufferUsages::COPY_SRC;
        let upload = |label: &str, bytes: &[u8], usage| {
            let b = mk(label, bytes.len() as u64, usage);
            if !bytes.is_empty() {
                ctx.queue.write_buffer(&b, 0, bytes);
            }
            b
        };
        let rules_bytes: Vec<u8> = tables
            .rules
            .iter()
            .flat_map(|r| {
                [
                    r.kind,
                    r.plane,
                    r.cell,
                    r.obstacle,
                    r.a.to_bits(),
                    r.b.to_bits(),
                    r.c.to_bits(),
                    r.pad,
                ]
            })
            .flat_map(u32::to_le_bytes)
            .collect();
        let cells_buf = upload("boundary cells", bytemuck::cast_slice(&tables.cells), ro);
        // at least one `Rule` (32 bytes): the read-out's pipeline binds the table even for a
        // lattice without boundary cells
        let rules_buf = if rules_bytes.is_empty() {
            mk("rules", 32, ro)
        } else {
            upload("rules", &rules_bytes, ro)
        };
        let inflow = mk("inflow", (BATCH * (2 * ny + 1) * 8) as u64, ro);
        let link_force = mk("link force", (tables.cells.len() * Q * 8) as u64, rw);
        let outlet_memory = mk("outlet memory", (ny * 3 * 4) as u64, rw);
        let forces = mk("forces", (FORCE_RING * n_obstacles.max(1) * 8) as u64, rw);
        let sponge_buf = upload("sponge", bytemuck::cast_slice(&tables.sponge), ro);
        let solid_buf = upload("solid", bytemuck::cast_slice(&tables.solid_cells), ro);
        let flags = mk("flags", 16, rw);
        // the boundary cells' dense slots, then the list (lbm_d2q9.wgsl)
        let local_forces = mk("local forces", 16 * (tables.cells.len() as u64 + 64), ro);
        let aux_entries: Vec<wgpu::BindGroupLayoutEntry> = [
            true, true, true, false, false, false, true, true, false, false,
        ]
        .iter()
        .enumerate()
        .map(|(b, &ro)| storage_entry(b as u32, ro))
        .collect();
        let aux_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("aux"),
            entries: &aux_entries,
        });
        let aux_buffers = vec![
            cells_buf,
            rules_buf,
            inflow,
            link_force,
            outlet_memory,
            forces,
            sponge_buf,
            solid_buf,
            flags,
            local_forces,
        ];
        let aux_bind = Aux::bind_group(device, &aux_layout, &aux_buffers);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lbm"),
            bind_group_layouts: &[Some(&pop_layout), Some(&params_layout), Some(&aux_layout)],
            immediate_size: 0,
        });
        let pipelines = Pipelines::build(device, &layout, spec);
        ctx.take_error()?;
        let mut boundary_lookup: Vec<(u32, u32, bool)> = tables
            .cells
            .iter()
            .enumerate()
            .map(|(k, &c)| {
                let inlet = tables.rules[k * Q..(k + 1) * Q].iter().any(|r| r.kind == 2);
                (c, k as u32, inlet)
            })
            .collect();
        boundary_lookup.sort_unstable_by_key(|e| e.0);
        let inlet = host
            .domain()
            .and_then(|d| d.channel().inlet)
            .map(|i| InletState::new(i, ny as f64))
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
            aux: Aux {
                buffers: aux_buffers,
                layout: aux_layout,
                bind: aux_bind,
            },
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
    fn upload_host(&mut self) -> Result<(), GpuError> {
        let pops = self.host.populations();
        let planes = pops.planes();
        let n = self.nx() * self.ny();
        let words = encode_planes(self.storage, &planes, n);
        for (buf, w) in self.lattices[self.current].iter().zip(&words) {
            self.ctx.queue.write_buffer(buf, 0, bytemuck::cast_slice(w));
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
            self.ctx.queue.write_buffer(
                self.aux.buffer(AUX_OUTLET_MEMORY),
                0,
                bytemuck::cast_slice(&mem),
            );
        }
        let zero = vec![0_u8; FORCE_RING * self.rest_momentum.len().max(1) * 8];
        self.ctx
            .queue
            .write_buffer(self.aux.buffer(AUX_FORCES), 0, &zero);
        self.ctx
            .queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&self.base));
        self.host_synced = Some(self.steps);
        self.ctx.wait()
    }

    /// The uniform body-force density (lattice units).
    #[must_use]
    pub fn force(&self) -> [f64; 2] {
        [f64::from(self.base.fx), f64::from(self.base.fy)]
    }

    /// Changes the uniform body-force density from the next step (see [`Lbm::set_force`]).
    /// The first non-zero force rebuilds the kernels with Guo forcing (which with a zero
    /// force gives the unforced result exactly: every source term is `+ 0`).
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`](crate::lbm::LbmError) for a non-finite component;
    /// device errors.
    pub fn set_force(&mut self, force: [f64; 2]) -> Result<(), GpuError> {
        self.host.set_force(force)?;
        if force != [0.0, 0.0] && !self.spec.forced {
            self.flush()?;
            self.spec.forced = true;
            self.pipelines = Pipelines::build(&self.ctx.device, &self.layout, self.spec);
            self.ctx.take_error()?;
        }
        self.base.fx = force[0] as f32;
        self.base.fy = force[1] as f32;
        Ok(())
    }

    /// Local force densities at cells, as [`Lbm::set_local_forces`] (the same checks; the
    /// list is uploaded once and applied from the next step on, after the steps already
    /// recorded).
    ///
    /// # Errors
    /// The CPU's refusals; device errors.
    pub fn set_local_forces(
        &mut self,
        forces: &[((usize, usize), [f64; 2])],
    ) -> Result<(), GpuError> {
        self.flush()?;
        self.host.set_local_forces(forces)?;
        let list: Vec<[f32; 4]> = self
            .host
            .local_forces()
            .iter()
            .map(|&(c, f)| {
                // a boundary cell's force goes to its dense slot (the boundary kernel's)
                let boundary = self
                    .boundary_lookup
                    .binary_search_by_key(&(c as u32), |e| e.0)
                    .map_or(u32::MAX, |j| self.boundary_lookup[j].1);
                [
                    f32::from_bits(c as u32),
                    f[0] as f32,
                    f[1] as f32,
                    f32::from_bits(boundary),
                ]
            })
            .collect();
        let dense = u64::from(self.base.n_boundary) * 16;
        let bytes = dense + (list.len() * 16) as u64;
        if bytes > self.aux.buffer(AUX_LOCAL_FORCES).size() {
            let grown = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("local forces"),
                size: bytes.next_power_of_two(),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.aux.buffers[AUX_LOCAL_FORCES] = grown;
            self.aux.bind = Aux::bind_group(&self.ctx.device, &self.aux.layout, &self.aux.buffers);
        }
        if !list.is_empty() {
            self.ctx.queue.write_buffer(
                self.aux.buffer(AUX_LOCAL_FORCES),
                dense,
                bytemuck::cast_slice(&list),
            );
        }
        self.base.n_local = list.len() as u32;
        self.ctx.take_error()
    }

    /// One step (recorded; submitted with the batch).
    ///
    /// # Errors
    /// Device errors of a submitted batch.
    pub fn step(&mut self) -> Result<(), GpuError> {
        let s = self.steps;
        let mut p = self.base;
        p.slot = self.pending.len() as u32;
        p.ring_slot = (s % FORCE_RING as u64) as u32;
        let inflow = self.inflow_block(s);
        self.pending.push((p, inflow));
        self.steps += 1;
        if self.pending.len() == BATCH {
            self.flush()?;
        }
        Ok(())
    }

    /// The inflow of step `s` at every row centre (as `Domain::inflow`) and row edge (where
    /// diagonal links cross the inlet plane), from the same inlet state as the CPU: one block
    /// of `inflow` (empty without an inlet).
    fn inflow_block(&self, s: u64) -> Vec<[f32; 2]> {
        match &self.inlet {
            Some(state) => {
                let ny = self.ny();
                let at = |y: f64| {
                    let (ux, uy) = state.velocity(y, s);
                    [ux as f32, uy as f32]
                };
                (0..ny)
                    .map(|y| at(y as f64 + 0.5))
                    .chain((0..=ny).map(|e| at(e as f64)))
                    .collect()
            }
            None => Vec::new(),
        }
    }

    /// `n` steps.
    ///
    /// # Errors
    /// Device errors.
    pub fn run(&mut self, n: u64) -> Result<(), GpuError> {
        for _ in 0..n {
            self.step()?;
        }
        self.flush()
    }

    /// Submits the recorded steps.
    ///
    /// # Errors
    /// Device errors.
    pub fn flush(&mut self) -> Result<(), GpuError> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let q = &self.ctx.queue;
        let mut slots = vec![0_u8; self.pending.len() * PARAM_SLOT as usize];
        for (k, (p, _)) in self.pending.iter().enumerate() {
            let o = k * PARAM_SLOT as usize;
            slots[o..o + size_of::<Params>()].copy_from_slice(bytemuck::bytes_of(p));
        }
        q.write_buffer(&self.params, 0, &slots);
        if self.inlet.is_some() {
            let rows: Vec<[f32; 2]> = self
                .pending
                .iter()
                .flat_map(|(_, r)| r.iter().copied())
                .collect();
            q.write_buffer(self.aux.buffer(AUX_INFLOW), 0, bytemuck::cast_slice(&rows));
        }
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("lbm steps"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("lbm steps"),
                timestamp_writes: None,
            });
            let (nx, ny) = (self.nx() as u32, self.ny() as u32);
            let b = &self.base;
            let max = self.ctx.limits().max_compute_workgroups_per_dimension;
            pass.set_bind_group(2, &self.aux.bind, &[]);
            for k in 0..self.pending.len() {
                pass.set_bind_group(0, &self.bind[self.current], &[]);
                pass.set_bind_group(1, &self.params_bind, &[(k as u64 * PARAM_SLOT) as u32]);
                pass.set_pipeline(&self.pipelines.stream_collide);
                pass.dispatch_workgroups(nx.div_ceil(64), ny, 1);
                if b.n_local > 0 {
                    pass.set_pipeline(&self.pipelines.local_force);
                    let (gx, gy) = linear_groups(b.n_local, max);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
                if b.n_boundary > 0 {
                    pass.set_pipeline(&self.pipelines.boundary);
                    let (gx, gy) = linear_groups(b.n_boundary, max);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
                if b.n_obstacles > 0 {
                    pass.set_pipeline(&self.pipelines.reduce_forces);
                    pass.dispatch_workgroups(b.n_obstacles, 1, 1);
                }
                if b.n_sponge > 0 {
                    pass.set_pipeline(&self.pipelines.sponge);
                    let (gx, gy) = linear_groups(b.n_sponge, max);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
                if b.n_solid > 0 {
                    pass.set_pipeline(&self.pipelines.reset_solid);
                    let (gx, gy) = linear_groups(b.n_solid, max);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
                self.current = 1 - self.current;
            }
        }
        q.submit([enc.finish()]);
        self.pending.clear();
        self.ctx.take_error()
    }

    /// Blocks until every submitted step has run.
    ///
    /// # Errors
    /// Device errors.
    pub fn finish(&mut self) -> Result<(), GpuError> {
        self.flush()?;
        self.ctx.wait()
    }

    /// Per obstacle, the force during each of the last `n` steps (oldest first; `n` at most
    /// [`FORCE_RING`] and the steps taken), lattice units, reduced on the device.
    ///
    /// # Errors
    /// Device errors.
    pub fn force_history(&mut self, n: usize) -> Result<Vec<Vec<[f64; 2]>>, GpuError> {
        self.flush()?;
        let k = self.rest_momentum.len();
        let n = n.min(FORCE_RING).min(self.steps as usize);
        if k == 0 || n == 0 {
            return Ok(vec![Vec::new(); n]);
        }
        let bytes = self
            .ctx
            .read(self.aux.buffer(AUX_FORCES), 0, (FORCE_RING * k * 8) as u64)?;
        let ring: &[[f32; 2]] = bytemuck::cast_slice(&bytes);
        Ok((0..n)
            .map(|j| {
                let step = self.steps - n as u64 + j as u64;
                let slot = (step % FORCE_RING as u64) as usize;
                (0..k)
                    .map(|o| {
                        let v = ring[slot * k + o];
                        [
                            f64::from(v[0]) + self.rest_momentum[o][0],
                            f64::from(v[1]) + self.rest_momentum[o][1],
                        ]
                    })
                    .collect()
            })
            .collect())
    }

    /// The force on each obstacle during the last step (lattice units).
    ///
    /// # Errors
    /// Device errors.
    pub fn obstacle_forces(&mut self) -> Result<Vec<[f64; 2]>, GpuError> {
        Ok(self.force_history(1)?.pop().unwrap_or_default())
    }

    /// The mean of the last two steps' forces (see [`Domain::mean_forces`]).
    ///
    /// # Errors
    /// Device errors.
    pub fn mean_obstacle_forces(&mut self) -> Result<Vec<[f64; 2]>, GpuError> {
        let h = self.force_history(2)?;
        let k = self.rest_momentum.len();
        Ok(match h.as_slice() {
            [a, b] => (0..k)
                .map(|o| [0.5 * (a[o][0] + b[o][0]), 0.5 * (a[o][1] + b[o][1])])
                .collect(),
            // one step taken: the step before was at rest
            [a] => a.iter().map(|f| [0.5 * f[0], 0.5 * f[1]]).collect(),
            _ => vec![[0.0; 2]; k],
        })
    }

    /// Whether every population is finite (checked on the device; one flag read back).
    ///
    /// # Errors
    /// Device errors.
    pub fn is_finite(&mut self) -> Result<bool, GpuError> {
        self.flush()?;
        let q = &self.ctx.queue;
        q.write_buffer(self.aux.buffer(AUX_FLAGS), 0, &[0_u8; 16]);
        q.write_buffer(&self.params, 0, bytemuck::bytes_of(&self.base));
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("finite"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, &self.bind[self.current], &[]);
            pass.set_bind_group(1, &self.params_bind, &[0]);
            pass.set_bind_group(2, &self.aux.bind, &[]);
            pass.set_pipeline(&self.pipelines.check_finite);
            pass.dispatch_workgroups((self.nx() as u32).div_ceil(64), self.ny() as u32, 1);
        }
        q.submit([enc.finish()]);
        let bytes = self.ctx.read(self.aux.buffer(AUX_FLAGS), 0, 16)?;
        Ok(bytes[..4] == [0, 0, 0, 0])
    }

    /// Downloads the device state into the host mirror (populations, step count, outlet
    /// memory, last two forces) and returns it.
    ///
    /// # Errors
    /// Device errors.
    pub fn download(&mut self) -> Result<&Lbm<f32>, GpuError> {
        self.flush()?;
        if self.host_synced != Some(self.steps) {
            let words = self.download_words()?;
            self.sync_host(&words)?;
        }
        Ok(&self.host)
    }

    /// Copies downloaded words, the outlet memory and the last two forces into the host mirror.
    fn sync_host(&mut self, words: &[Vec<u32>]) -> Result<(), GpuError> {
        let forces = self.force_history(2)?;
        let memory = if self.host.domain().is_some() {
            let bytes = self.ctx.read(
                self.aux.buffer(AUX_OUTLET_MEMORY),
                0,
                (self.ny() * 12) as u64,
            )?;
            let v: &[f32] = bytemuck::cast_slice(&bytes);
            v.chunks_exact(3)
                .map(|c| {
                    [
                        f64::from(c[0]) + W[3],
                        f64::from(c[1]) + W[6],
                        f64::from(c[2]) + W[7],
                    ]
                })
                .collect()
        } else {
            Vec::new()
        };
        let (n, storage, steps) = (self.nx() * self.ny(), self.storage, self.steps);
        {
            let (pops, host_steps) = self.host.state_mut();
            let mut planes = pops.planes_mut();
            decode_planes(storage, words, &mut planes, n);
            *host_steps = steps;
        }
        if let Some(d) = self.host.domain_mut() {
            let k = d.forces().len();
            let zero = vec![[0.0; 2]; k];
            let (prev, last) = match forces.as_slice() {
                [a, b] => (a.clone(), b.clone()),
                [b] => (zero, b.clone()),
                _ => (zero.clone(), zero),
            };
            d.set_device_state(&memory, &last, &prev);
        }
        self.host_synced = Some(self.steps);
        Ok(())
    }

    /// The raw device words of the current lattice.
    fn download_words(&self) -> Result<Vec<Vec<u32>>, GpuError> {
        let n = self.nx() * self.ny();
        self.lattices[self.current]
            .iter()
            .map(|b| {
                self.ctx
                    .read(b, 0, (n * 4) as u64)
                    .map(|v| bytemuck::cast_slice::<u8, u32>(&v).to_vec())
            })
            .collect()
    }

    /// Density and velocity now (downloaded; the CPU's [`Lbm::macroscopic`]).
    ///
    /// # Errors
    /// Device errors.
    pub fn macroscopic(&mut self) -> Result<Fields, GpuError> {
        // one download: the host mirror's state (outlet memory, step) for the channel's rules,
        // and the moments from the device's g in f64 (f = g + w is exact in f64, where the f32
        // mirror would round f ~ 0.1 to 7e-9, a velocity read-out error of ~1e-8)
        self.flush()?;
        let words = self.download_words()?;
        if self.host_synced != Some(self.steps) {
            self.sync_host(&words)?;
        }
        let (nx, ny) = (self.nx(), self.ny());
        let mut exact = crate::lbm::Populations::<f64>::new(nx, ny);
        {
            let mut planes = exact.planes_mut();
            decode_planes_f64(self.storage, &words, &mut planes, nx * ny);
        }
        let rule = MomentRule {
            steps: self.steps,
            ..self.host.moment_rule()
        };
        let mut fields = fields_of(&exact, rule);
        self.host.add_local_half_force(&mut fields);
        Ok(fields)
    }

    /// `[rho, ux, uy]` at each of `cells` (row-major `y * nx + x`), as [`Self::macroscopic`]
    /// gives them there, without downloading the lattice: the moments are computed on the
    /// device at those cells only (`shaders/lbm_gather.wgsl`: the bulk pull, the channel's
    /// rules at boundary cells, rest inside obstacles; f32, from the shifted populations) and
    /// `3 * cells.len()` floats are read back; the density is `1 + d` and the local forces'
    /// half is added in f64 on the host. Agrees with [`Self::macroscopic`] to f32 rounding
    /// (see `fsi/tests/lbm_gpu.rs`). The list and read-out buffers are kept between calls.
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`](crate::lbm::LbmError) for a cell outside the lattice
    /// (before the device is touched), [`GpuError::Limit`] where the adapter cannot bind the
    /// read-out's buffers, device errors.
    pub fn macroscopic_at(&mut self, cells: &[usize]) -> Result<Vec<[f64; 3]>, GpuError> {
        crate::lbm::lattice_solver::check_cells(cells, self.nx() * self.ny())?;
        if cells.is_empty() {
            return Ok(Vec::new());
        }
        self.flush()?;
        let n = cells.len();
        let mut words = Vec::with_capacity(2 + 2 * n);
        words.extend([n as u32, 0]);
        let mut needs_inflow = false;
        let (domain, nx) = (self.host.domain(), self.host.nx());
        for &c in cells {
            let rule = match domain {
                Some(d) if d.is_solid(c % nx, c / nx) => GATHER_SOLID,
                Some(_) => match self
                    .boundary_lookup
                    .binary_search_by_key(&(c as u32), |e| e.0)
                {
                    Ok(j) => {
                        let (_, k, inlet) = self.boundary_lookup[j];
                        needs_inflow |= inlet;
                        k
                    }
                    Err(_) => GATHER_BULK,
                },
                None => GATHER_BULK,
            };
            words.extend([c as u32, rule]);
        }
        self.ensure_gather(n)?;
        let q = &self.ctx.queue;
        if needs_inflow {
            // the inlet rules read the inflow of the step about to be taken, slot 0
            let block = self.inflow_block(self.steps);
            q.write_buffer(self.aux.buffer(AUX_INFLOW), 0, bytemuck::cast_slice(&block));
        }
        q.write_buffer(&self.params, 0, bytemuck::bytes_of(&self.base));
        let Some(g) = self.gather.as_ref() else {
            return Err(GpuError::Device("the read-out was not built".into()));
        };
        q.write_buffer(&g.list, 0, bytemuck::cast_slice(&words));
        let bytes = n as u64 * GATHER_OUT_BYTES;
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("gather"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("gather"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, &self.bind[self.current], &[]);
            pass.set_bind_group(1, &self.params_bind, &[0]);
            pass.set_bind_group(2, &self.aux.bind, &[]);
            pass.set_bind_group(3, &g.bind, &[]);
            pass.set_pipeline(&g.pipeline);
            let max = self.ctx.limits().max_compute_workgroups_per_dimension;
            let (gx, gy) = linear_groups(n as u32, max);
            pass.dispatch_workgroups(gx, gy, 1);
        }
        enc.copy_buffer_to_buffer(&g.out, 0, &g.staging, 0, bytes);
        q.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        g.staging
            .map_async(wgpu::MapMode::Read, 0..bytes, move |r| {
                let _ = tx.send(r);
            });
        self.ctx.wait()?;
        rx.recv()
            .map_err(|e| GpuError::Device(e.to_string()))?
            .map_err(|e| GpuError::Device(e.to_string()))?;
        let mut out: Vec<[f64; 3]> = {
            let view = g
                .staging
                .get_mapped_range(0..bytes)
                .map_err(|e| GpuError::Device(e.to_string()))?;
            bytemuck::cast_slice::<u8, [f32; 3]>(&view)
                .iter()
                .map(|m| [1.0 + f64::from(m[0]), f64::from(m[1]), f64::from(m[2])])
                .collect()
        };
        g.staging.unmap();
        self.host.add_local_half_force_at(cells, &mut out);
        Ok(out)
    }

    /// Builds the read-out's pipeline (first use) and grows its buffers to `n` entries.
    fn ensure_gather(&mut self, n: usize) -> Result<(), GpuError> {
        if self.gather.as_ref().is_some_and(|g| g.capacity >= n) {
            return Ok(());
        }
        let device = &self.ctx.device;
        let (pipeline, layout) = match self.gather.take() {
            Some(g) => (g.pipeline, g.layout),
            None => {
                let limits = self.ctx.limits();
                let adapter = &self.ctx.adapter().name;
                let needed = [
                    (
                        "max_storage_buffers_per_shader_stage",
                        (2 * self.storage.bindings() + 12) as u64,
                        u64::from(limits.max_storage_buffers_per_shader_stage),
                    ),
                    ("max_bind_groups", 4, u64::from(limits.max_bind_groups)),
                ];
                for (limit, needed, allowed) in needed {
                    if needed > allowed {
                        return Err(GpuError::Limit {
                            limit,
                            needed,
                            allowed,
                            adapter: adapter.clone(),
                        });
                    }
                }
                let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("gather"),
                    entries: &[storage_entry(0, true), storage_entry(1, false)],
                });
                let pipeline_layout =
                    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("gather"),
                        bind_group_layouts: &[
                            Some(&self.pop_layout),
                            Some(&self.params_layout),
                            Some(&self.aux.layout),
                            Some(&layout),
                        ],
                        immediate_size: 0,
                    });
                let kernel = &KERNELS[GATHER];
                let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(kernel.file),
                    source: wgpu::ShaderSource::Wgsl(compose(kernel, self.spec).into()),
                });
                let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(kernel.entry),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some(kernel.entry),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    cache: None,
                });
                (pipeline, layout)
            }
        };
        let capacity = n.next_power_of_two().max(256);
        let mk = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let out_bytes = capacity as u64 * GATHER_OUT_BYTES;
        let list = mk(
            "gather list",
            8 + capacity as u64 * 8,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        );
        let out = mk(
            "gather out",
            out_bytes,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        );
        let staging = mk(
            "gather read-back",
            out_bytes,
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        );
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gather"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: list.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: out.as_entire_binding(),
                },
            ],
        });
        self.gather = Some(Gather {
            pipeline,
            layout,
            capacity,
            list,
            out,
            staging,
            bind,
        });
        self.ctx.take_error()
    }

    /// Total mass (downloaded; [`Lbm::total_mass`]).
    ///
    /// # Errors
    /// Device errors.
    pub fn total_mass(&mut self) -> Result<f64, GpuError> {
        Ok(self.download()?.total_mass())
    }
}

/// A 1D range of `n` invocations as a grid of 64-wide workgroups within the per-dimension limit.
fn linear_groups(n: u32, max: u32) -> (u32, u32) {
    let groups = n.div_ceil(64);
    let gx = groups.min(max);
    (gx, groups.div_ceil(gx))
}

/// The storage's pairing of populations into f16 words: word `k` holds `(lo, hi)`
/// (`lbm_storage_f16.wgsl`; `hi = None`: the unused half).
const F16_PAIRS: [(usize, Option<usize>); 5] = [
    (1, Some(3)),
    (2, Some(4)),
    (5, Some(7)),
    (6, Some(8)),
    (0, None),
];

/// `f_i - w_i`, the shifted population the device stores (difference taken in f64).
fn shifted(f: f32, i: usize) -> f32 {
    (f64::from(f) - W[i]) as f32
}

/// `g_i + w_i` back in the host's f32.
fn unshifted(g: f32, i: usize) -> f32 {
    (f64::from(g) + W[i]) as f32
}

/// Host planes (`f`) to device words (`g = f - w`).
fn encode_planes(storage: DeviceStorage, planes: &[&[f32]; Q], n: usize) -> Vec<Vec<u32>> {
    match storage {
        DeviceStorage::F32 => planes
            .iter()
            .enumerate()
            .map(|(i, p)| p[..n].iter().map(|&v| shifted(v, i).to_bits()).collect())
            .collect(),
        DeviceStorage::F16 => F16_PAIRS
            .iter()
            .map(|&(lo, hi)| {
                (0..n)
                    .map(|c| {
                        let a = half::f16::from_f32(shifted(planes[lo][c], lo)).to_bits();
                        let b = hi.map_or(0, |h| {
                            half::f16::from_f32(shifted(planes[h][c], h)).to_bits()
                        });
                        u32::from(a) | (u32::from(b) << 16)
                    })
                    .collect()
            })
            .collect(),
    }
}

/// Device words (`g`) to f64 planes (`f = g + w`, exact).
fn decode_planes_f64(
    storage: DeviceStorage,
    words: &[Vec<u32>],
    planes: &mut [&mut [f64]; Q],
    n: usize,
) {
    match storage {
        DeviceStorage::F32 => {
            for (i, (p, w)) in planes.iter_mut().zip(words).enumerate() {
                for c in 0..n {
                    p[c] = f64::from(f32::from_bits(w[c])) + W[i];
                }
            }
        }
        DeviceStorage::F16 => {
            for (&(lo, hi), w) in F16_PAIRS.iter().zip(words) {
                for c in 0..n {
                    let a = half::f16::from_bits((w[c] & 0xffff) as u16).to_f32();
                    planes[lo][c] = f64::from(a) + W[lo];
                    if let Some(h) = hi {
                        let b = half::f16::from_bits((w[c] >> 16) as u16).to_f32();
                        planes[h][c] = f64::from(b) + W[h];
                    }
                }
            }
        }
    }
}

/// Device words (`g`) to host planes (`f = g + w`).
fn decode_planes(
    storage: DeviceStorage,
    words: &[Vec<u32>],
    planes: &mut [&mut [f32]; Q],
    n: usize,
) {
    match storage {
        DeviceStorage::F32 => {
            for (i, (p, w)) in planes.iter_mut().zip(words).enumerate() {
                for c in 0..n {
                    p[c] = unshifted(f32::from_bits(w[c]), i);
                }
            }
        }
        DeviceStorage::F16 => {
            for (&(lo, hi), w) in F16_PAIRS.iter().zip(words) {
                for c in 0..n {
                    let a = half::f16::from_bits((w[c] & 0xffff) as u16).to_f32();
                    planes[lo][c] = unshifted(a, lo);
                    if let Some(h) = hi {
                        let b = half::f16::from_bits((w[c] >> 16) as u16).to_f32();
                        planes[h][c] = unshifted(b, h);
                    }
                }
            }
        }
    }
}

impl From<GpuError> for LbmError {
    fn from(e: GpuError) -> Self {
        match e {
            GpuError::Lbm(inner) => inner,
            other => Self::Device(other.to_string()),
        }
    }
}

impl crate::lbm::LatticeSolver for GpuLbm {
    fn nx(&self) -> usize {
        Self::nx(self)
    }
    fn ny(&self) -> usize {
        Self::ny(self)
    }
    fn steps(&self) -> u64 {
        Self::steps(self)
    }
    fn operator(&self) -> Operator {
        Self::operator(self)
    }
    fn domain(&self) -> Option<&Domain> {
        Self::domain(self)
    }
    fn describe(&self) -> String {
        format!("gpu ({}) on {}", self.storage.name(), self.ctx.adapter())
    }
    fn init_populations(
        &mut self,
        init: &dyn Fn(usize, usize) -> [f64; Q],
    ) -> Result<(), LbmError> {
        Ok(Self::init_populations(self, init)?)
    }
    fn step(&mut self) -> Result<(), LbmError> {
        Ok(Self::step(self)?)
    }
    fn set_local_forces(&mut self, forces: &[((usize, usize), [f64; 2])]) -> Result<(), LbmError> {
        Ok(Self::set_local_forces(self, forces)?)
    }
    fn run(&mut self, n: u64) -> Result<(), LbmError> {
        Self::run(self, n)?;
        Ok(self.finish()?)
    }
    fn set_force(&mut self, force: [f64; 2]) -> Result<(), LbmError> {
        Ok(Self::set_force(self, force)?)
    }
    fn macroscopic(&mut self) -> Result<Fields, LbmError> {
        Ok(Self::macroscopic(self)?)
    }
    fn macroscopic_at(&mut self, cells: &[usize]) -> Result<Vec<[f64; 3]>, LbmError> {
        Ok(Self::macroscopic_at(self, cells)?)
    }
    fn obstacle_forces(&mut self) -> Result<Vec<[f64; 2]>, LbmError> {
        Ok(Self::obstacle_forces(self)?)
    }
    fn mean_obstacle_forces(&mut self) -> Result<Vec<[f64; 2]>, LbmError> {
        Ok(Self::mean_obstacle_forces(self)?)
    }
    fn run_recording_forces(&mut self, n: u64) -> Result<Vec<Vec<[f64; 2]>>, LbmError> {
        let mut out = Vec::with_capacity(n as usize);
        let mut left = n;
        while left > 0 {
            // the ring keeps FORCE_RING steps: a block and the step before it
            let block = left.min(FORCE_RING as u64 - 1);
            for _ in 0..block {
                Self::step(self)?;
            }
            let h = self.force_history(block as usize + 1)?;
            let k = self.rest_momentum.len();
            let start = if h.len() as u64 > block { 1 } else { 0 };
            for j in start..h.len() {
                out.push(if j == 0 {
                    // the very first step: the step before was at rest
                    h[0].iter().map(|f| [0.5 * f[0], 0.5 * f[1]]).collect()
                } else {
                    (0..k)
                        .map(|o| {
                            [
                                0.5 * (h[j][o][0] + h[j - 1][o][0]),
                                0.5 * (h[j][o][1] + h[j - 1][o][1]),
                            ]
                        })
                        .collect()
                });
            }
            left -= block;
        }
        Ok(out)
    }
    fn is_finite(&mut self) -> Result<bool, LbmError> {
        Ok(Self::is_finite(self)?)
    }
    fn total_mass(&mut self) -> Result<f64, LbmError> {
        Ok(Self::total_mass(self)?)
    }
}
