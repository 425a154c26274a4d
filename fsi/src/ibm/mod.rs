//! The immersed-boundary core (issue 7): Lagrangian markers along the body's midline talk to
//! the lattice through a regularised delta function, and multi-direct forcing finds the force
//! density that makes the fluid follow them.
//!
//! Lattice units throughout (dx = dt = 1), 2D; cell `(x, y)` has its centre at
//! `(x + 1/2, y + 1/2)` and is stored at `y * nx + x`, as in [`crate::lbm`].
//!
//! - [`kernel`]: the 3- and 4-point delta functions and their moment conditions;
//! - [`markers`]: markers resampled along a polyline, with their arc-length weights;
//! - [`grid`]: the grid's shape and its periodic or closed edges;
//! - [`transfer`]: interpolation and spreading (adjoint, conservative);
//! - [`forcing`]: multi-direct forcing with Guo's half-force velocity.
//!
//! Their coupling to the lattice step and to a rod is [`crate::coupling`].

pub mod error;
pub mod forcing;
pub mod grid;
pub mod kernel;
pub mod markers;
pub(crate) mod stencils;
pub mod transfer;

pub use error::IbmError;
pub use forcing::{Density, DirectForcing, ForcingScheme, MAX_ITERATIONS, multi_direct_forcing};
pub use grid::{Grid, GridEdge};
pub use kernel::DeltaKernel;
pub use markers::{MAX_MARKERS, Markers};
pub use transfer::Transfer;
