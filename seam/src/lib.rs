//! The small vocabulary shared by the body (`flowtank-sim`), the flow models (`flowtank-fsi`)
//! and the co-simulation loop above both (`flowtank-cosim`): what crosses the fluid-structure
//! seam, and nothing else.
//!
//! - [`BodyView`]: the body's kinematics, out of the body into a flow model (midline node
//!   positions, velocities, local heights, and the elements' frames where the body has them);
//! - [`Loads`]: the hydrodynamic loads, out of a flow model into the body (a force per node, a
//!   couple per element);
//! - [`ElementSection`]: an element's cross-section (sheets and a hull), for a flow model that
//!   resolves the body's surface;
//! - [`FieldFrame`]: a resolved flow field at one instant, for recording (a regular grid, its
//!   spacing and placement, named channels), whatever solver produced it.
//!
//! Frame: x downstream (the free stream flows along +x, from the head at the mast towards the
//! tail), y lateral (the bending plane is x-y), z up; the origin at the head clamp on the mast.
//! SI units throughout.

mod field;
mod kinematics;
mod loads;
mod shape;

pub use field::{FieldChannel, FieldFrame, FieldGrid};
pub use kinematics::{BodyView, ElementFrame};
pub use loads::{Loads, LoadsError};
pub use shape::ElementSection;

/// A vector in world components [x, y, z] (or material components, as a variable's name says).
pub type Vec3 = [f64; 3];
