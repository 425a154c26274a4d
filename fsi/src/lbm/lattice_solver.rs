//! One interface over the CPU lattice ([`Lbm`](super::Lbm), f32 or f64) and the GPU lattice
//! ([`GpuLbm`](super::gpu::GpuLbm)), so that a validation case, a channel run or a benchmark
//! is written once and runs on either backend (`--backend`).

use super::domain::Domain;
use super::lattice::Q;
use super::{Fields, LbmError, Operator};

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
    /// Sets the initial pre-collision populations
    /// ([`Lbm::init_populations`](super::Lbm::init_populations)).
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
    /// Local force densities at cells ([`Lbm::set_local_forces`](super::Lbm::set_local_forces)).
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
    /// The whole state (populations, boundary memory, step count, local forces) to return to
    /// with [`Self::restore`]: what a sub-iterated coupling repeats a time step from.
    ///
    /// # Errors
    /// [`LbmError::Device`] where the backend keeps no checkpoints (the GPU lattice: its
    /// coupled runs are staggered).
    fn checkpoint(&mut self) -> Result<Checkpoint, LbmError> {
        Err(LbmError::Device(format!(
            "{} keeps no checkpoints: a sub-iterated coupling runs on the CPU lattice",
            self.describe()
        )))
    }
    /// Overwrites `checkpoint` (taken earlier by [`Self::checkpoint`] of this lattice) with
    /// the state now, in the memory it already holds: what a coupled run saves every step.
    ///
    /// # Errors
    /// As [`Self::restore`].
    fn save_into(&mut self, checkpoint: &mut Checkpoint) -> Result<(), LbmError> {
        *checkpoint = self.checkpoint()?;
        Ok(())
    }
    /// Returns to `checkpoint` (taken by [`Self::checkpoint`] of this lattice).
    ///
    /// # Errors
    /// A checkpoint of another lattice (type or size), or [`LbmError::Device`] where the
    /// backend keeps none.
    fn restore(&mut self, checkpoint: &Checkpoint) -> Result<(), LbmError> {
        let _ = checkpoint;
        Err(LbmError::Device(format!(
            "{} keeps no checkpoints: a sub-iterated coupling runs on the CPU lattice",
            self.describe()
        )))
    }
}

/// A lattice's saved state ([`LatticeSolver::checkpoint`]), opaque to everyone but the
/// lattice that took it.
pub struct Checkpoint(pub(crate) Box<dyn std::any::Any + Send>);

impl std::fmt::Debug for Checkpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Checkpoint(..)")
    }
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
