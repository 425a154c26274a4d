//! [`GpuLbm3`]: the D3Q19 lattice on the device (WGSL, `shaders/lbm3d_d3q19.wgsl`), the GPU
//! twin of [`Lbm3`] with the CPU path as its oracle: the same operators (BGK, TRT,
//! recursive-regularised BGK, Guo forcing), the same per-axis walls, two lattices, one
//! dispatch per step, no host transfer between steps. Storage ([`DeviceStorage3`]): f32 in the
//! host's layout (nineteen padded planes), or packed f16 of the shifted populations (ten word
//! planes, `storage.rs`); the collision is f32 either way.
//!
//! A lattice starts from a CPU lattice's state ([`GpuLbm3::from_cpu`]: the CPU initialises,
//! so both paths start from the same populations) and hands its state back into one
//! ([`GpuLbm3::to_cpu`]), where the CPU's read-out gives the fields: the device computes only
//! the steps. `fsi/tests/lbm3d_gpu.rs` checks it against the CPU to f32 rounding, and f16
//! storage's cost against the analytic decay of a shear wave.
//!
//! - `shader.rs`: the WGSL composition (tables from [`super::lattice`], specialisation
//!   constants) and the parameter block;
//! - `storage.rs`: the storage choice and its host encoding (shift, f16 rounding, packing);
//! - [`bench`](mod@bench): MLUPS against a device copy measured in the same run
//!   (`flowtank bench lbm3d --backend gpu`).

pub mod bench;
mod shader;
mod storage;

pub use shader::{SHADER, STORAGE_F16, compose};
pub use storage::{DeviceStorage3, F16_PLANES, F16_SCALE};

use super::{Lbm3, Operator3, Walls3};
use crate::lbm::Real;
use crate::lbm::gpu::GpuContext;
use crate::lbm::gpu::GpuError;
use crate::lbm::gpu::context::upload;
use shader::{PARAMS_BYTES, params};
use std::sync::Arc;

/// Steps per command buffer (one compute pass each).
pub const BATCH: u64 = 64;

/// A D3Q19 lattice on the device.
#[derive(Debug)]
pub struct GpuLbm3 {
    ctx: Arc<GpuContext>,
    dims: [usize; 3],
    stride: usize,
    walls: Walls3,
    operator: Operator3,
    force: [f64; 3],
    storage: DeviceStorage3,
    buffers: [wgpu::Buffer; 2],
    groups: [wgpu::BindGroup; 2],
    pipeline: wgpu::ComputePipeline,
    /// The buffer holding the current state.
    current: usize,
    steps: u64,
}

impl GpuLbm3 {
    /// The device copy of `cpu`'s state (its operator, walls, force, populations and step
    /// count) in f32 storage: [`Self::from_cpu_with_storage`] with [`DeviceStorage3::F32`].
    ///
    /// # Errors
    /// As [`Self::from_cpu_with_storage`].
    pub fn from_cpu<T: Real>(ctx: &Arc<GpuContext>, cpu: &Lbm3<T>) -> Result<Self, GpuError> {
        Self::from_cpu_with_storage(ctx, cpu, DeviceStorage3::F32)
    }

    /// The device copy of `cpu`'s state (its operator, walls, force, populations and step
    /// count) in `storage`: f32 rounds the host's populations to f32, f16 stores
    /// `2^15 (f_i - w_i)` rounded once from the host's value. A lattice streaming in place must
    /// be in its natural layout (an even number of steps).
    ///
    /// # Errors
    /// [`GpuError::Limit`] when the lattice exceeds the adapter's buffer or dispatch limits;
    /// [`GpuError::Device`] for a device error (the shader's compilation included);
    /// [`GpuError::Lbm`] naming `steps` for an in-place lattice in its swapped layout.
    pub fn from_cpu_with_storage<T: Real>(
        ctx: &Arc<GpuContext>,
        cpu: &Lbm3<T>,
        storage: DeviceStorage3,
    ) -> Result<Self, GpuError> {
        if !cpu.natural_layout() {
            return Err(GpuError::Lbm(crate::lbm::LbmError::InvalidParameter {
                name: "steps",
                value: cpu.steps() as f64,
                expected: "even for a lattice streaming in place (its natural layout)",
            }));
        }
        if cpu.open_x().is_some() || cpu.obstacles().is_some() {
            return Err(GpuError::Lbm(crate::lbm::LbmError::InvalidParameter {
                name: "open_x / obstacles",
                value: 1.0,
                expected: "closed x ends and no obstacles on the device (CPU-only yet)",
            }));
        }
        let f = cpu.populations();
        let dims = cpu.dims();
        // an f32 host lattice's plane stride (its cells and pad, `Populations3`), whatever the
        // host's type: f32 storage keeps that layout, f16 the same stride per word plane
        let stride = f.cells() + crate::lbm3d::storage::PLANE_PAD_BYTES / 4;
        // one buffer per lattice holds every plane, and is bound whole
        let bytes = storage.planes() as u64 * stride as u64 * 4;
        let limits = ctx.limits();
        let adapter = ctx.adapter().name.clone();
        let checks = [
            (
                "max_storage_buffer_binding_size",
                bytes,
                limits.max_storage_buffer_binding_size,
            ),
            ("max_buffer_size", bytes, limits.max_buffer_size),
            (
                "max_compute_workgroups_per_dimension",
                dims[0].div_ceil(64).max(dims[1]).max(dims[2]) as u64,
                u64::from(limits.max_compute_workgroups_per_dimension),
            ),
        ];
        for (limit, needed, allowed) in checks {
            if needed > allowed {
                return Err(GpuError::Limit {
                    limit,
                    needed,
                    allowed,
                    adapter,
                });
            }
        }
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lbm3d_d3q19"),
            source: wgpu::ShaderSource::Wgsl(
                compose(cpu.operator(), cpu.force() != [0.0; 3], storage).into(),
            ),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("lbm3d stream_collide"),
            layout: None,
            module: &module,
            entry_point: Some("stream_collide"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            cache: None,
        });
        let lattice = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let buffers = [lattice("lbm3d lattice a"), lattice("lbm3d lattice b")];
        let params_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lbm3d params"),
            size: PARAMS_BYTES as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let p = params(dims, stride, cpu.operator(), cpu.walls(), cpu.force());
        upload(&ctx.queue, &params_buffer, 0, bytemuck::cast_slice(&p));
        let words = storage::encode(storage, f, stride);
        upload(&ctx.queue, &buffers[0], 0, bytemuck::cast_slice(&words));
        drop(words);
        let layout = pipeline.get_bind_group_layout(0);
        let group = |from: usize| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("lbm3d step"),
                layout: &layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: buffers[from].as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: buffers[1 - from].as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: params_buffer.as_entire_binding(),
                    },
                ],
            })
        };
        let groups = [group(0), group(1)];
        ctx.take_error()?;
        Ok(Self {
            ctx: Arc::clone(ctx),
            dims,
            stride,
            walls: cpu.walls(),
            operator: cpu.operator(),
            force: cpu.force(),
            storage,
            buffers,
            groups,
            pipeline,
            current: 0,
            steps: cpu.steps(),
        })
    }

    /// `[nx, ny, nz]`.
    #[must_use]
    pub const fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// How the populations are stored.
    #[must_use]
    pub const fn storage(&self) -> DeviceStorage3 {
        self.storage
    }

    /// Bytes per cell of the two device lattices (152 for f32, 80 for f16; the pads left
    /// out).
    #[must_use]
    pub const fn bytes_per_cell(&self) -> usize {
        self.storage.bytes_per_cell()
    }

    /// Steps taken (those of the CPU lattice it started from included).
    #[must_use]
    pub const fn steps(&self) -> u64 {
        self.steps
    }

    /// `n` steps, [`BATCH`] per command buffer, without waiting for the device.
    ///
    /// # Errors
    /// [`GpuError::Device`].
    pub fn run(&mut self, n: u64) -> Result<(), GpuError> {
        let [nx, ny, nz] = self.dims;
        let mut left = n;
        while left > 0 {
            let batch = left.min(BATCH);
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            for _ in 0..batch {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("lbm3d step"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &self.groups[self.current], &[]);
                pass.dispatch_workgroups(nx.div_ceil(64) as u32, ny as u32, nz as u32);
                drop(pass);
                self.current = 1 - self.current;
            }
            self.ctx.queue.submit([enc.finish()]);
            left -= batch;
            self.steps += batch;
        }
        self.ctx.take_error()
    }

    /// Waits until every submitted step has run.
    ///
    /// # Errors
    /// [`GpuError::Device`].
    pub fn wait(&self) -> Result<(), GpuError> {
        self.ctx.wait()
    }

    /// Writes the device state into `cpu` (a lattice of the same size, operator, walls and
    /// force, streaming with two lattices), which then reports the fields, mass and
    /// populations at this step. f16 storage is decoded exactly in f64 (`2^-15 h + w_i`) and
    /// rounded once to the host's type.
    ///
    /// # Errors
    /// [`GpuError::Lbm`] naming what differs; [`GpuError::Device`].
    pub fn to_cpu<T: Real>(&self, cpu: &mut Lbm3<T>) -> Result<(), GpuError> {
        let mismatch = |name, value: f64, expected| {
            Err(GpuError::Lbm(crate::lbm::LbmError::InvalidParameter {
                name,
                value,
                expected,
            }))
        };
        if cpu.dims() != self.dims {
            return mismatch("cells", cpu.cells() as f64, "the device lattice's size");
        }
        if cpu.operator() != self.operator || cpu.walls() != self.walls || cpu.force() != self.force
        {
            return mismatch(
                "operator",
                cpu.operator().tau(),
                "the device lattice's operator, walls and force",
            );
        }
        if cpu.streaming() != super::Streaming::TwoLattices {
            return mismatch("streaming", 1.0, "two lattices");
        }
        let size = (self.storage.planes() * self.stride * 4) as u64;
        let bytes = self.ctx.read(&self.buffers[self.current], 0, size)?;
        let words: Vec<u32> = bytes
            .chunks_exact(4)
            .map(|b| u32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        let (f, steps) = cpu.state_mut();
        storage::decode(self.storage, &words, self.stride, f);
        *steps = self.steps;
        Ok(())
    }
}
