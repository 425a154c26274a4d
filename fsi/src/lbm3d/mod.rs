//! The three-dimensional lattice-Boltzmann core (D3Q19, issue 19): the lattice, padded
//! structure-of-arrays storage, BGK/TRT/recursive-regularised collisions with Guo forcing,
//! per-axis periodic/no-slip/free-slip walls, the fused two-lattice pull kernel, the CPU
//! solver, analytic references, derived fields and a VTK ImageData writer. It mirrors the 2D
//! core ([`crate::lbm`]) file for file and shares its [`Real`](crate::lbm::Real) precision
//! trait; docs/lbm3d.md gives the design, the measured footprint and what is validated.
//!
//! - [`lattice`]: D3Q19 constants; [`storage`]: [`Populations3`], nineteen padded planes;
//! - [`collision`]: [`Operator3`] and the [`Collide3`](collision::Collide3) kernels behind
//!   [`with_collider`](collision::with_collider);
//! - [`boundaries`]: [`Walls3`], the pull rules at the faces of the box; [`open`]: a velocity
//!   inlet and a pressure outlet at the x ends ([`OpenX`]); [`obstacle`]: fixed obstacles
//!   ([`Shape3`]) with interpolated bounce-back and momentum-exchange forces;
//! - [`kernel`]: the stream-collide sweep (rayon over z-slabs, bit-identical for any thread
//!   count); [`in_place`]: the same on one lattice (the AA pattern, [`Streaming`]); [`cpu`]: [`Lbm3`], the solver; [`moments`]: [`Fields3`], its read-out;
//! - [`reference`](mod@reference): Taylor-Green, shear wave, Poiseuille; [`fields`]:
//!   vorticity and Q-criterion; [`vti`]: `.vti` and `.pvd` writers;
//! - [`bench`]: MLUPS against the same-call copy bandwidth (`flowtank bench lbm3d`);
//! - `gpu` (feature `gpu`): `GpuLbm3`, the same step in WGSL on the device.
//!
//! [`Lbm3`]'s state after `n` steps holds the post-collision populations of step `n - 1`;
//! [`Lbm3::macroscopic`] streams them (without colliding) to report the fields at time `n`.

pub mod bench;
pub mod boundaries;
pub mod channel;
pub mod collision;
pub mod cpu;
pub mod fields;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod in_place;
pub mod kernel;
pub mod lattice;
mod local_force;
pub mod moments;
pub mod obstacle;
pub mod open;
pub mod reference;
pub mod sponge;
pub mod storage;
pub mod turbulence;
pub mod vti;

pub use boundaries::{AxisBoundary, Wall, Walls3};
pub use channel::{ChannelFlow3, FlowVolume, LatticeMut3, Obstacle3, PLANE_FIELDS, Plane3};
pub use collision::Operator3;
pub use cpu::{DEFAULT_MEMORY_LIMIT_BYTES, Lbm3, lattice_bytes};
pub use in_place::Streaming;
pub use moments::Fields3;
pub use obstacle::{ObstacleTables, Shape3};
pub use open::{InletProfile3, OpenX};
pub use storage::Populations3;

/// Bytes per GiB, for the messages.
const GIB: f64 = (1u64 << 30) as f64;

/// Why a 3D lattice-Boltzmann set-up, run or output was refused.
#[derive(Debug, thiserror::Error)]
pub enum Lbm3Error {
    /// A parameter outside its range.
    #[error(
        "lattice-Boltzmann parameter `{name}` = {value} is out of range: it must be {expected}"
    )]
    InvalidParameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// The relaxation time is outside the operator's accepted range.
    #[error(
        "{operator} relaxation time tau = {tau} is outside ({min}, {max}]: tau - 1/2 = 3 nu \
         must stay positive (raise the resolution or lower the lattice velocity when tau is too \
         small)"
    )]
    Tau {
        operator: &'static str,
        tau: f64,
        min: f64,
        max: f64,
    },
    /// Too few cells along an axis.
    #[error("resolution `{name}` = {cells} cells is too coarse: at least {min} are needed")]
    Resolution {
        name: &'static str,
        cells: usize,
        min: usize,
    },
    /// `nx * ny * nz * 19` overflows the address space.
    #[error(
        "a {nx} x {ny} x {nz} D3Q19 lattice cannot be addressed: nx * ny * nz * 19 populations \
         overflow the machine's address space"
    )]
    SizeOverflow { nx: usize, ny: usize, nz: usize },
    /// The lattice needs more memory than the caller allows.
    #[error(
        "a {nx} x {ny} x {nz} D3Q19 lattice needs {bytes} bytes ({gib:.2} GiB) for its \
         {lattices} population lattice(s), above the limit of {limit} bytes ({limit_gib:.2} \
         GiB): coarsen the grid, stream in place (one lattice) or raise the limit",
        gib = *bytes as f64 / GIB,
        limit_gib = *limit as f64 / GIB
    )]
    TooLarge {
        nx: usize,
        ny: usize,
        nz: usize,
        bytes: u128,
        lattices: u128,
        limit: u64,
    },
    /// The allocator refused the population buffer.
    #[error(
        "could not allocate {bytes} bytes ({gib:.2} GiB) for a {nx} x {ny} x {nz} D3Q19 \
         lattice: {cause}",
        gib = *bytes as f64 / GIB
    )]
    Allocation {
        nx: usize,
        ny: usize,
        nz: usize,
        bytes: u128,
        cause: String,
    },
    /// A field handed to the VTK writer has the wrong length.
    #[error("field `{field}` has {len} values per component where the image has {expected}")]
    FieldLength {
        field: String,
        len: usize,
        expected: usize,
    },
    /// The 2D channel's checks of the shared keys (units: Mach, tau, resolution).
    #[error(transparent)]
    Units(#[from] crate::lbm::LbmError),
    /// A population is no longer finite.
    #[error(
        "the 3D lattice diverged at t = {time_s} s (a population is not finite): raise the \
         resolution, lower the lattice velocity, or use regularized-smagorinsky-bgk"
    )]
    Diverged { time_s: f64 },
    /// Writing an output failed.
    #[error("writing the VTK output failed: {0}")]
    Io(#[from] std::io::Error),
}
