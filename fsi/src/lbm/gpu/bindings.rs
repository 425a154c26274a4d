//! What the kernels bind (`shaders/lbm_d2q9.wgsl`): the per-step parameters ([`Params`], one
//! uniform slot per recorded step, `@group(1)`), the two lattices of population planes
//! (`@group(0)`: source and destination), the auxiliary buffers of the channel's tables,
//! inflow, forces and flags (`@group(2)`, [`Aux`]), and the step's pipelines built from the
//! composed shaders ([`Pipelines`]).

use super::context::{GpuContext, upload};
use super::shaders::{DeviceStorage, KERNELS, Specialization, compose};
use super::tables::DeviceTables;
use crate::lbm::lattice::Q;
use bytemuck::{Pod, Zeroable};

/// Steps recorded per command buffer.
pub const BATCH: usize = 64;

/// Steps of obstacle forces kept on the device.
pub const FORCE_RING: usize = 2 * BATCH;

/// Bytes per parameter slot (the uniform dynamic-offset alignment wgpu guarantees).
pub(super) const PARAM_SLOT: u64 = 256;

/// `Params` of `shaders/lbm_d2q9.wgsl`.
#[derive(Debug, Clone, Copy, Default, Pod, Zeroable)]
#[repr(C)]
pub(super) struct Params {
    pub(super) nx: u32,
    pub(super) ny: u32,
    pub(super) slot: u32,
    pub(super) ring_slot: u32,
    pub(super) n_boundary: u32,
    pub(super) n_sponge: u32,
    pub(super) n_solid: u32,
    pub(super) n_obstacles: u32,
    pub(super) n_local: u32,
    pub(super) pad0: u32,
    pub(super) pad1: u32,
    pub(super) pad2: u32,
    pub(super) omega_plus: f32,
    pub(super) omega_minus: f32,
    pub(super) factor_plus: f32,
    pub(super) factor_minus: f32,
    pub(super) fx: f32,
    pub(super) fy: f32,
    pub(super) tau: f32,
    pub(super) tau_sq: f32,
    pub(super) eddy: f32,
    pub(super) outlet_lambda: f32,
    pub(super) outlet: u32,
    pub(super) incompressible: u32,
}

#[derive(Debug)]
pub(super) struct Pipelines {
    pub(super) stream_collide: wgpu::ComputePipeline,
    pub(super) boundary: wgpu::ComputePipeline,
    pub(super) reduce_forces: wgpu::ComputePipeline,
    pub(super) sponge: wgpu::ComputePipeline,
    pub(super) reset_solid: wgpu::ComputePipeline,
    pub(super) check_finite: wgpu::ComputePipeline,
    /// Always with Guo forcing (the local force).
    pub(super) local_force: wgpu::ComputePipeline,
}

impl Pipelines {
    pub(super) fn build(
        device: &wgpu::Device,
        layout: &wgpu::PipelineLayout,
        spec: Specialization,
    ) -> Self {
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
pub(super) struct Aux {
    /// Every auxiliary buffer in binding order (the bind group is rebuilt when the local-force
    /// buffer grows).
    pub(super) buffers: Vec<wgpu::Buffer>,
    pub(super) layout: wgpu::BindGroupLayout,
    pub(super) bind: wgpu::BindGroup,
}

/// Binding of each auxiliary buffer (`@group(2)` in `shaders/lbm_d2q9.wgsl`).
pub(super) const AUX_INFLOW: usize = 2;
pub(super) const AUX_OUTLET_MEMORY: usize = 4;
pub(super) const AUX_FORCES: usize = 5;
pub(super) const AUX_FLAGS: usize = 8;
pub(super) const AUX_LOCAL_FORCES: usize = 9;

impl Aux {
    /// The auxiliary buffers in binding order, filled from `tables` (the boundary cells and
    /// their rules, the absorbing-layer and solid cells) and sized for an `ny`-row channel (the
    /// inflow of a batch, the outlet memory) and the force ring; with their layout and bind
    /// group.
    pub(super) fn new(ctx: &GpuContext, tables: &DeviceTables, ny: usize) -> Self {
        let device = &ctx.device;
        let ro = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let rw = ro | wgpu::BufferUsages::COPY_SRC;
        let upload = |label: &str, bytes: &[u8], usage| {
            let b = buffer(device, label, bytes.len() as u64, usage);
            if !bytes.is_empty() {
                upload(&ctx.queue, &b, 0, bytes);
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
        let n_obstacles = tables.rest_momentum.len();
        let cells_buf = upload("boundary cells", bytemuck::cast_slice(&tables.cells), ro);
        // at least one `Rule` (32 bytes): the read-out's pipeline binds the table even for a
        // lattice without boundary cells
        let rules_buf = if rules_bytes.is_empty() {
            buffer(device, "rules", 32, ro)
        } else {
            upload("rules", &rules_bytes, ro)
        };
        let inflow = buffer(device, "inflow", (BATCH * (2 * ny + 1) * 8) as u64, ro);
        let link_force = buffer(
            device,
            "link force",
            (tables.cells.len() * Q * 8) as u64,
            rw,
        );
        let outlet_memory = buffer(device, "outlet memory", (ny * 3 * 4) as u64, rw);
        let forces = buffer(
            device,
            "forces",
            (FORCE_RING * n_obstacles.max(1) * 8) as u64,
            rw,
        );
        let sponge_buf = upload("sponge", bytemuck::cast_slice(&tables.sponge), ro);
        let solid_buf = upload("solid", bytemuck::cast_slice(&tables.solid_cells), ro);
        let flags = buffer(device, "flags", 16, rw);
        // the boundary cells' dense slots, then the list (lbm_d2q9.wgsl)
        let local_forces = buffer(
            device,
            "local forces",
            16 * (tables.cells.len() as u64 + 64),
            ro,
        );
        let aux_entries: Vec<wgpu::BindGroupLayoutEntry> = [
            true, true, true, false, false, false, true, true, false, false,
        ]
        .iter()
        .enumerate()
        .map(|(b, &ro)| storage_entry(b as u32, ro))
        .collect();
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("aux"),
            entries: &aux_entries,
        });
        let buffers = vec![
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
        let bind = Self::bind_group(device, &layout, &buffers);
        Self {
            buffers,
            layout,
            bind,
        }
    }

    pub(super) fn buffer(&self, binding: usize) -> &wgpu::Buffer {
        &self.buffers[binding]
    }

    pub(super) fn bind_group(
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

/// A device buffer of at least 16 bytes, rounded up to a multiple of 4.
pub(super) fn buffer(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(16).next_multiple_of(4),
        usage,
        mapped_at_creation: false,
    })
}

/// The two lattices of `cells` cells (one buffer per storage binding each), the `@group(0)`
/// layout (source planes at bindings `0..`, destination planes at `9..`) and its two bind
/// groups (`[k]`: lattice k the source, the other the destination).
pub(super) fn population_buffers(
    device: &wgpu::Device,
    storage: DeviceStorage,
    cells: usize,
) -> (
    [Vec<wgpu::Buffer>; 2],
    wgpu::BindGroupLayout,
    [wgpu::BindGroup; 2],
) {
    let plane_bytes = cells as u64 * 4;
    let pop_usage =
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC;
    let lattices: [Vec<wgpu::Buffer>; 2] = core::array::from_fn(|k| {
        (0..storage.bindings())
            .map(|b| {
                buffer(
                    device,
                    &format!("lattice {k} plane {b}"),
                    plane_bytes,
                    pop_usage,
                )
            })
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
    (lattices, pop_layout, bind)
}

/// The parameters buffer ([`BATCH`] slots of [`PARAM_SLOT`] bytes), its `@group(1)` layout and
/// bind group (one [`Params`], at a dynamic offset per step).
pub(super) fn params_binding(
    device: &wgpu::Device,
) -> (wgpu::Buffer, wgpu::BindGroupLayout, wgpu::BindGroup) {
    let params = buffer(
        device,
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
    (params, params_layout, params_bind)
}

/// The step kernels' pipeline layout: populations, parameters, auxiliary buffers.
pub(super) fn pipeline_layout(
    device: &wgpu::Device,
    pop_layout: &wgpu::BindGroupLayout,
    params_layout: &wgpu::BindGroupLayout,
    aux_layout: &wgpu::BindGroupLayout,
) -> wgpu::PipelineLayout {
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("lbm"),
        bind_group_layouts: &[Some(pop_layout), Some(params_layout), Some(aux_layout)],
        immediate_size: 0,
    })
}

pub(super) fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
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

/// A 1D range of `n` invocations as a grid of 64-wide workgroups within the per-dimension limit.
pub(super) fn linear_groups(n: u32, max: u32) -> (u32, u32) {
    let groups = n.div_ceil(64);
    let gx = groups.min(max);
    (gx, groups.div_ceil(gx))
}
