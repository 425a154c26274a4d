//! Coupling of bodies to the lattice-Boltzmann flow.
//!
//! - [`immersed`]: one lattice step with an immersed boundary of prescribed marker velocities
//!   (multi-direct forcing of [`crate::ibm`], spread as the lattice's local force densities);
//! - [`immersed3`]: the same step on the D3Q19 lattice with an immersed surface ([`crate::ibm3d`]);
//! - [`rod`]: a rod's nodes as markers (midline or section contour), the force per length
//!   back to the nodes under the strip assumption, sub-cycled lattice steps per body step;
//! - [`rod3d`]: a rod as an immersed surface in the D3Q19 tank (sheets and hulls along the
//!   deforming midline with the elements' frames), force and couple back to each element;
//! - [`tank`]: the fish in the lattice-Boltzmann tank as a [`crate::FlowModel`];
//! - [`tank3d`]: the fish in the 3D tank as a [`crate::FlowModel`].

pub mod immersed;
pub mod immersed3;
pub mod rod;
pub mod rod3d;
pub mod tank;
pub mod tank3d;

pub use immersed::{
    CouplingError, ImmersedBody, ImmersedScratch, ImmersedStep, step_with_body, step_with_body_in,
};
pub use rod::{
    AddedMassCorrection, CouplingReport, ImmersedParams, ImmersedRod, KernelChoice, LatticeFrame,
    SchemeChoice, Section, strip_added_mass_kg_m,
};
pub use rod3d::{
    Coupling3Report, DEFAULT_EDGE_INSET_CELLS, ElementSection, Immersed3Params, ImmersedRod3,
    LatticeFrame3,
};
pub use tank::{LbmTank, TankParams};
pub use tank3d::{LbmTank3, Tank3Params, TankBody3};
