//! [`Placement`]: where a lattice runs (the CPU in a precision, or a GPU device with a storage),
//! and the one constructor of a [`LatticeSolver`] on it.

use super::domain::Channel;
use super::lattice_solver::LatticeSolver;
use super::storage::Precision;
use super::{Boundaries, Lbm, LbmError, Operator};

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
