//! Flow models of flowtank. Every model implements [`flow::FlowModel`]: the body's midline
//! (node positions, velocities and local heights) goes in, a hydrodynamic force per node comes
//! out, so the body never knows which model is plugged in.
//!
//! - [`rom`]: the reduced-order model (Lighthill's large-amplitude elongated-body theory,
//!   resistive drag and friction, free stream, seeded inflow turbulence): the fast default for
//!   sweeps, gain checks and CI.

/// Bodies coupled to the lattice-Boltzmann flow (immersed boundary).
pub mod coupling;
pub mod flow;
pub mod fluid;
/// The immersed-boundary core: markers, delta kernels, interpolation/spreading, multi-direct forcing.
pub mod ibm;
pub mod lbm;
pub mod rom;

pub use flow::{BodyView, FlowError, FlowModel, NoFlow, Vec3};
pub use fluid::Water;
