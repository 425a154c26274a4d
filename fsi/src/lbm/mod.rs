//! The lattice-Boltzmann core (D2Q9): units, lattice, storage, collision operators,
//! boundaries, the fused stream-collide kernel, the CPU and GPU solvers and their benchmarks.
//!
//! - [`units`]: physical <-> lattice conversion with the Mach, tau and resolution checks;
//! - [`lattice`]: D2Q9 constants; [`storage`]: padded structure-of-arrays populations, `f32` or
//!   `f64`; [`collision`]: BGK, TRT, Smagorinsky LES-BGK, recursive-regularised BGK (with or
//!   without Smagorinsky), TRT towards He & Luo's incompressible equilibrium, with optional
//!   Guo forcing, and the one operator dispatch; [`boundaries`]:
//!   periodic, half-way bounce-back and free-slip walls of the bulk sweep; [`kernel`]: the
//!   two-lattice pull kernel (rayon over row blocks); [`domain`]: inlet, outlet, obstacles
//!   (interpolated bounce-back, momentum-exchange forces), absorbing layers; [`inlet`],
//!   [`obstacle`]: their geometry and inflow; [`moments`]: density and velocity of a state;
//!   [`channel_flow`]: the tank's mid-plane in physical units; [`reference`](mod@reference):
//!   analytic reference flows; [`bench`](mod@bench): MLUPS against a STREAM-copy roofline
//!   measured in the same call.
//! - [`cpu`]: [`Lbm`], the CPU lattice that ties them together (the oracle of every GPU
//!   kernel); `gpu` (feature `gpu`): its device twin; [`lattice_solver`]: [`LatticeSolver`],
//!   the one interface over both; [`placement`]: [`Placement`], where a lattice runs.
//!
//! [`Lbm`]'s state after `n` steps holds the post-collision populations of step `n - 1`;
//! [`Lbm::macroscopic`] streams them (without colliding) to report the fields at time `n`.

pub mod backend;
pub mod bench;
pub mod boundaries;
pub mod channel_flow;
pub mod collision;
pub mod cpu;
pub mod domain;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod in_place;
pub mod inlet;
pub mod kernel;
pub mod lattice;
pub mod lattice_solver;
pub mod moments;
pub mod obstacle;
pub mod placement;
pub mod reference;
pub mod storage;
pub mod units;

pub use backend::BackendChoice;
pub use bench::{LbmBench, bench_lbm, copy_bandwidth_gb_s};
pub use boundaries::Boundaries;
pub use channel_flow::{ChannelFlow, ChannelFlowParams, FlowSnapshot};
pub use collision::Operator;
pub use cpu::{Lbm, REDUCTION_CHUNK};
pub use domain::{Channel, Domain, Outlet};
pub use in_place::Streaming;
pub use inlet::{Inlet, Profile, Turbulence};
pub use lattice_solver::{Checkpoint, LatticeSolver};
pub use moments::Fields;
pub use obstacle::Shape;
pub use placement::Placement;
pub use storage::{Populations, Precision, Real};
pub use units::{LatticeUnits, PhysicalChannel};

/// Why a lattice-Boltzmann set-up or run was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LbmError {
    /// A parameter outside its range.
    #[error(
        "lattice-Boltzmann parameter `{name}` = {value} is out of range: it must be {expected}"
    )]
    InvalidParameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// The relaxation time is outside the operator's stable/accurate range.
    #[error(
        "{operator} relaxation time tau = {tau} is outside ({min}, {max}]: raise the resolution \
         or lower the lattice velocity (tau - 1/2 = 3 nu dt/dx^2) when tau is too small, lower \
         the resolution or raise the lattice velocity when it is too large"
    )]
    Tau {
        operator: &'static str,
        tau: f64,
        min: f64,
        max: f64,
    },
    /// The lattice Mach number is too high for the weakly compressible scheme.
    #[error(
        "lattice Mach number {mach:.3} (lattice velocity {u_lattice}) exceeds {limit}: lower \
         `lattice_velocity` (the time step shrinks with it)"
    )]
    Mach {
        mach: f64,
        u_lattice: f64,
        limit: f64,
    },
    /// Too few cells.
    #[error("resolution `{name}` = {cells} cells is too coarse: at least {min} are needed")]
    Resolution {
        name: &'static str,
        cells: usize,
        min: usize,
    },
    /// The flow diverged.
    #[error(
        "the lattice-Boltzmann flow diverged at t = {time_s:.4} s ({cause}): refine the grid \
         (`cells_across`), lower `lattice_velocity`, or use a stabilised operator \
         (`smagorinsky-bgk`)"
    )]
    Diverged { time_s: f64, cause: String },
    /// The GPU device failed (validation, memory, lost device) or lacks a limit.
    #[error("{0}")]
    Device(String),
    /// The thread pool could not be built.
    #[error("could not start {threads} worker threads: {cause}")]
    Threads { threads: usize, cause: String },
}
