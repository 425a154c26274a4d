//! [`GpuLbm`] behind the one [`LatticeSolver`] interface (device errors become
//! [`LbmError::Device`], the CPU set-up's refusals stay themselves), so a case written once runs
//! on either backend.

use super::context::GpuError;
use super::solver::{FORCE_RING, GpuLbm};
use crate::lbm::domain::Domain;
use crate::lbm::lattice::Q;
use crate::lbm::{Fields, LatticeSolver, LbmError, Operator};

impl From<GpuError> for LbmError {
    fn from(e: GpuError) -> Self {
        match e {
            GpuError::Lbm(inner) => inner,
            other => Self::Device(other.to_string()),
        }
    }
}

impl LatticeSolver for GpuLbm {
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
