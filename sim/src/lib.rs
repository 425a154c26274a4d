//! The soft robotic fish as a physical model: a 3D Cosserat rod body (backbone foil, chambers,
//! cuffs, caudal fin), pneumatic actuation, the bend sensor and the rigid parts on the mast.
//! Hydrodynamic loads arrive as a [`flowtank_seam::Loads`] in the rod
//! ([`rod::Rod::loads_mut`]), filled each step by whichever flow model the co-simulation loop
//! (`flowtank-cosim`) plugs in: this crate knows nothing of flow solvers.

pub mod error;
pub mod fin_planform;
pub mod fish;
pub mod fish_sections;
pub mod plant;
pub mod pneumatics;
pub mod rigid;
pub mod rod;
pub mod sensor;

pub use error::SimError;
