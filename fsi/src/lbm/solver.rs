//! One interface over the CPU lattice ([`Lbm`], f32 or f64) and the GPU lattice
//! ([`GpuLbm`](super::gpu::GpuLbm)), so that a validation case, a channel run or a benchmark
//! is written once and runs on either backend (`--backend`).

use super::domain::{Channel, Domain};
use super::lattice::Q;
use super::storage::Precision;
use super::{Boundaries, Fields, Lbm, LbmError, Operator};

/// A D2Q9 lattice-Boltzmann flow on some backend. Reads (`macroscopic`, forces) may have to
/// wait for the device and download from it, hence `&mut self` and `Result`.
pub trait LatticeSolver: Send {
    /// Cells along x.
    fn nx(&self) -> usize;
    /// Cells along y.
    fn ny(&self) -> usize;
    /// Steps taken.
    fn steps(&self) -> u64;
    /// The collision operator.
    fn operator(&self) -> Operator;
    /// The channel (`None` for a plain box).
    fn domain(&self) -> Option<&Domain>;
    /// `"cpu (f32)"`, `"gpu (f16) on <adapter>"`, ...
    fn describe(&self) -> String;
    /// Sets the initial pre-collision populations ([`Lbm::init_populations`]).
    ///
    /// # Errors
    /// Device errors.
    fn init_populations(&mut self, init: &dyn Fn(usize, usize) -> [f64; Q])
    -> Result<(), LbmError>;
    /// One step (on a GPU: queued, submitted in batches).
    ///
    /// # Errors
    /// Device errors.
    fn step(&mut self) -> Result<(), LbmError>;
    /// `n` steps, waiting until they have run.
    ///
    /// # Errors
    /// Device errors.
    fn run(&mut self, n: u64) -> Result<(), LbmError>;
    /// Local force densities at cells ([`Lbm::set_local_forces`]).
    ///
    /// # Errors
    /// A cell outside the fluid interior, a non-finite force; device errors.
    fn set_local_forces(&mut self, forces: &[((usize, usize), [f64; 2])]) -> Result<(), LbmError>;
    /// Changes the uniform body-force density.
    ///
    /// # Errors
    /// A non-finite component; device errors.
    fn set_force(&mut self, force: [f64; 2]) -> Result<(), LbmError>;
    /// Density and velocity now.
    ///
    /// # Errors
    /// Device errors.
    fn macroscopic(&mut self) -> Result<Fields, LbmError>;
    /// `[rho, ux, uy]` at each of `cells` (row-major indices `y * nx + x`), as
    /// [`Self::macroscopic`] gives them: what the immersed boundary reads, so a GPU moves only
    /// the cells under the markers' kernels instead of the whole field.
    ///
    /// # Errors
    /// A cell index outside the lattice; device errors.
    fn macroscopic_at(&mut self, cells: &[usize]) -> Result<Vec<[f64; 3]>, LbmError> {
        check_cells(cells, self.nx() * self.ny())?;
        let fields = self.macroscopic()?;
        Ok(cells
            .iter()
            .map(|&c| [fields.rho[c], fields.ux[c], fields.uy[c]])
            .collect())
    }
    /// The force on each obstacle during the last step (lattice units).
    ///
    /// # Errors
    /// Device errors.
    fn obstacle_forces(&mut self) -> Result<Vec<[f64; 2]>, LbmError>;
    /// The mean of the last two steps' forces ([`Domain::mean_forces`]).
    ///
    /// # Errors
    /// Device errors.
    fn mean_obstacle_forces(&mut self) -> Result<Vec<[f64; 2]>, LbmError>;
    /// `n` steps, returning each step's two-step mean obstacle forces
    /// ([`Self::mean_obstacle_forces`] after every step; on a GPU read back in blocks from the
    /// device's force ring instead of once per step).
    ///
    /// # Errors
    /// Device errors.
    fn run_recording_forces(&mut self, n: u64) -> Result<Vec<Vec<[f64; 2]>>, LbmError> {
        let mut out = Vec::with_capacity(n as usize);
        for _ in 0..n {
            self.step()?;
            out.push(self.mean_obstacle_forces()?);
        }
        Ok(out)
    }
    /// Whether every population is finite.
    ///
    /// # Errors
    /// Device errors.
    fn is_finite(&mut self) -> Result<bool, LbmError>;
    /// Total mass.
    ///
    /// # Errors
    /// Device errors.
    fn total_mass(&mut self) -> Result<f64, LbmError>;
}

/// The refusal of [`LatticeSolver::macroscopic_at`] for a cell index outside an `n`-cell
/// lattice (every implementation checks with this before reading anything).
///
/// # Errors
/// [`LbmError::InvalidParameter`] naming the first index `>= n`.
pub(crate) fn check_cells(cells: &[usize], n: usize) -> Result<(), LbmError> {
    match cells.iter().find(|&&c| c >= n) {
        Some(&bad) => Err(LbmError::InvalidParameter {
            name: "cell index",
            value: bad as f64,
            expected: "inside the lattice (y * nx + x < nx * ny)",
        }),
        None => Ok(()),
    }
}

/// Where a lattice runs: the CPU in a precision, or a GPU device.
#[derive(Debug, Clone)]
pub enum Placement {
    /// The CPU path.
    Cpu(Precision),
    /// The GPU path on this device, with this storage.
    #[cfg(feature = "gpu")]
    Gpu(
        std::sync::Arc<super::gpu::GpuContext>,
        super::gpu::DeviceStorage,
    ),
}

impl Placement {
    /// A periodic or walled box ([`Lbm::new`]) on this placement.
    ///
    /// # Errors
    /// The set-up checks; device errors; f16 on the CPU.
    pub fn lattice(
        &self,
        nx: usize,
        ny: usize,
        operator: Operator,
        boundaries: Boundaries,
        force: [f64; 2],
    ) -> Result<Box<dyn LatticeSolver>, LbmError> {
        Ok(match self {
            Self::Cpu(Precision::F64) => {
                Box::new(Lbm::<f64>::new(nx, ny, operator, boundaries, force)?)
            }
            Self::Cpu(Precision::F32) => {
                Box::new(Lbm::<f32>::new(nx, ny, operator, boundaries, force)?)
            }
            Self::Cpu(Precision::F16) => return Err(cpu_f16()),
            #[cfg(feature = "gpu")]
            Self::Gpu(ctx, storage) => Box::new(super::gpu::GpuLbm::new(
                ctx, nx, ny, operator, boundaries, force, *storage,
            )?),
        })
    }

    /// A channel ([`Lbm::channel`]) on this placement.
    ///
    /// # Errors
    /// The set-up checks; device errors; f16 on the CPU.
    pub fn channel(
        &self,
        nx: usize,
        ny: usize,
        operator: Operator,
        channel: Channel,
        force: [f64; 2],
    ) -> Result<Box<dyn LatticeSolver>, LbmError> {
        Ok(match self {
            Self::Cpu(Precision::F64) => {
                Box::new(Lbm::<f64>::channel(nx, ny, operator, channel, force)?)
            }
            Self::Cpu(Precision::F32) => {
                Box::new(Lbm::<f32>::channel(nx, ny, operator, channel, force)?)
            }
            Self::Cpu(Precision::F16) => return Err(cpu_f16()),
            #[cfg(feature = "gpu")]
            Self::Gpu(ctx, storage) => Box::new(super::gpu::GpuLbm::channel(
                ctx, nx, ny, operator, channel, force, *storage,
            )?),
        })
    }

    /// `"cpu"` or `"gpu"`.
    #[must_use]
    pub const fn backend_name(&self) -> &'static str {
        match self {
            Self::Cpu(_) => "cpu",
            #[cfg(feature = "gpu")]
            Self::Gpu(..) => "gpu",
        }
    }
}

fn cpu_f16() -> LbmError {
    LbmError::InvalidParameter {
        name: "precision",
        value: 16.0,
        expected: "f32 or f64 on the CPU backend (f16 is a GPU storage format: `--backend gpu`)",
    }
}
