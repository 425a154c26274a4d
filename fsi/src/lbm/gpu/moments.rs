//! Reading the device state: the full download into the host mirror (populations, step count,
//! outlet memory, last two forces), the moments of every cell (computed by the CPU's moment code
//! from the downloaded state in f64), the moments at a list of cells computed on the device
//! (`shaders/lbm_gather.wgsl`, [`Gather`]), the total mass and the divergence check.

use super::bindings::linear_groups;
use super::bindings::{AUX_FLAGS, AUX_INFLOW, AUX_OUTLET_MEMORY, storage_entry};
use super::context::{GpuError, upload};
use super::planes::{decode_planes, decode_planes_f64};
use super::shaders::{GATHER, KERNELS, compose};
use super::solver::GpuLbm;
use crate::lbm::lattice::W;
use crate::lbm::moments::{MomentRule, fields_of};
use crate::lbm::{Fields, Lbm, Populations};

/// The moments read-out at a list of cells (`shaders/lbm_gather.wgsl`, `@group(3)`): built on
/// the first [`GpuLbm::macroscopic_at`], its buffers kept and grown for longer lists.
#[derive(Debug)]
pub(super) struct Gather {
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

impl GpuLbm {
    /// Whether every population is finite (checked on the device; one flag read back).
    ///
    /// # Errors
    /// Device errors.
    pub fn is_finite(&mut self) -> Result<bool, GpuError> {
        self.flush()?;
        let q = &self.ctx.queue;
        upload(q, self.aux.buffer(AUX_FLAGS), 0, &[0_u8; 16]);
        upload(q, &self.params, 0, bytemuck::bytes_of(&self.base));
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
        let mut exact = Populations::<f64>::new(nx, ny);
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
    /// (see `fsi/tests/lbm_gpu_read_out.rs`). The list and read-out buffers are kept between
    /// calls.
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
            upload(
                q,
                self.aux.buffer(AUX_INFLOW),
                0,
                bytemuck::cast_slice(&block),
            );
        }
        upload(q, &self.params, 0, bytemuck::bytes_of(&self.base));
        let Some(g) = self.gather.as_ref() else {
            return Err(GpuError::Device("the read-out was not built".into()));
        };
        upload(q, &g.list, 0, bytemuck::cast_slice(&words));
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
        crate::profile::count_transfer(crate::profile::Transfer::DeviceToHost, bytes);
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
