//! Stepping on the device: steps recorded into batches of [`BATCH`] (one command buffer, the
//! per-step parameters and inflow uploaded with it; the written step order is in
//! [`super::solver`]), changes of the uniform and local forcing between steps, and the
//! obstacle forces read from the device's ring of [`FORCE_RING`] steps.

use super::bindings::{
    AUX_FORCES, AUX_INFLOW, AUX_LOCAL_FORCES, Aux, PARAM_SLOT, Params, Pipelines,
};
use super::bindings::{BATCH, FORCE_RING, linear_groups};
use super::context::{GpuError, upload};
use super::solver::GpuLbm;
use crate::profile::{self, Part};

impl GpuLbm {
    /// Changes the uniform body-force density from the next step (see
    /// [`Lbm::set_force`](crate::lbm::Lbm::set_force)). The first non-zero force rebuilds the
    /// kernels with Guo forcing (which with a zero force gives the unforced result exactly:
    /// every source term is `+ 0`).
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

    /// Local force densities at cells, as
    /// [`Lbm::set_local_forces`](crate::lbm::Lbm::set_local_forces) (the same checks; the list
    /// is uploaded once and applied from the next step on, after the steps already recorded).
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
            upload(
                &self.ctx.queue,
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
            let _t = profile::span(Part::StreamCollide);
            self.flush()?;
        }
        Ok(())
    }

    /// The inflow of step `s` at every row centre (as `Domain::inflow`) and row edge (where
    /// diagonal links cross the inlet plane), from the host's channel, the CPU's own basis
    /// and rule ([`Domain::inflow_block`](crate::lbm::Domain)): one block of `inflow` (empty
    /// without an inlet).
    pub(super) fn inflow_block(&self, s: u64) -> Vec<[f32; 2]> {
        if self.inlet.is_none() {
            return Vec::new();
        }
        let _t = profile::span(Part::InflowRefresh);
        self.host.domain().map_or_else(Vec::new, |d| {
            d.inflow_block(s)
                .iter()
                .map(|&(ux, uy)| [ux as f32, uy as f32])
                .collect()
        })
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
        upload(q, &self.params, 0, &slots);
        if self.inlet.is_some() {
            let rows: Vec<[f32; 2]> = self
                .pending
                .iter()
                .flat_map(|(_, r)| r.iter().copied())
                .collect();
            upload(
                q,
                self.aux.buffer(AUX_INFLOW),
                0,
                bytemuck::cast_slice(&rows),
            );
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

    /// The mean of the last two steps' forces (see
    /// [`Domain::mean_forces`](crate::lbm::Domain::mean_forces)).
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
}
