//! The soft robotic fish as a physical model: a 3D Cosserat rod body (backbone foil, chambers,
//! cuffs, caudal fin), pneumatic actuation, the bend sensor and the rigid parts on the mast.
//! Hydrodynamic loads arrive through [`loads`], filled each step by whichever flow model is
//! plugged in.

pub mod bench;
pub mod cosim;
pub mod error;
pub mod fish;
pub mod loads;
pub mod plant;
pub mod pneumatics;
pub mod rigid;
pub mod rod;
pub mod sensor;

pub use error::SimError;
