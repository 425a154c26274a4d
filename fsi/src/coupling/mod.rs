//! Coupling of bodies to the lattice-Boltzmann flow (issue 7).
//!
//! - [`immersed`]: one lattice step with an immersed boundary of prescribed marker velocities
//!   (multi-direct forcing of [`crate::ibm`], spread as the lattice's local force densities).
//!   The rod's markers, the force per length back to the rod and the sub-cycling follow.

pub mod immersed;

pub use immersed::{CouplingError, ImmersedBody, ImmersedStep, step_with_body};
