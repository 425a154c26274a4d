//! The immersed boundary in three dimensions (issue 19): markers on a surface, each standing
//! for a patch of area, talk to the D3Q19 lattice ([`crate::lbm3d`]) through the tensor
//! product of the 2D module's regularised delta functions, `delta_h(r) = phi(rx) phi(ry)
//! phi(rz)` ([`crate::ibm::DeltaKernel`]: its moment conditions hold per direction, so
//! spreading conserves force and torque and interpolation is exact for linear fields in 3D
//! too), and multi-direct forcing finds the force density that makes the fluid follow them.
//!
//! Lattice units throughout (dx = dt = 1); cell `(x, y, z)` has its centre at
//! `(x + 1/2, y + 1/2, z + 1/2)` and the linear index `(z ny + y) nx + x`, as in
//! [`crate::lbm3d`].
//!
//! - [`grid`]: the box's shape and its periodic or closed faces;
//! - [`surface`]: markers with their area weights (a rectangle, a quadrilateral such as a fin
//!   lobe, a disk, any list of patches);
//! - [`swept`]: a body's surface swept by elliptic cross-sections along its midline;
//! - [`transfer`]: interpolation and spreading (adjoint, conservative);
//! - [`forcing`]: multi-direct forcing with Guo's half-force velocity.
//!
//! Its coupling to the lattice step is [`crate::coupling::immersed3`].

pub mod forcing;
pub mod grid;
pub mod surface;
pub mod swept;
pub mod transfer;

pub use forcing::{DirectForcing3, multi_direct_forcing3};
pub use grid::Grid3;
pub use surface::Surface;
pub use swept::BodySection;
pub use transfer::Transfer3;
