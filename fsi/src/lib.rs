//! Flow models of flowtank. Every model implements [`flow::FlowModel`]: the body's kinematics
//! (midline node positions, velocities and local heights, `flowtank-seam`'s [`BodyView`]) go in,
//! the hydrodynamic loads (a [`Loads`]: force per node, couple per element) come out, so the
//! body never knows which model is plugged in. The flow crate knows nothing of the body's
//! model or of the controller.
//!
//! - [`rom`]: the reduced-order model (Lighthill's large-amplitude elongated-body theory,
//!   resistive drag and friction, free stream, seeded inflow turbulence): the fast default for
//!   sweeps, gain checks and CI;
//! - [`lbm`]: the lattice-Boltzmann flow (D2Q9, CPU and wgpu GPU lattices behind one
//!   `LatticeSolver`, the tank's mid-plane channel with its inlet, outlet, walls and obstacles);
//! - [`lbm3d`]: the three-dimensional lattice (D3Q19 on the CPU, walls per axis, `.vti`
//!   output): the first step of the 3D tank;
//! - [`ibm`]: the immersed-boundary core (delta kernels, markers, interpolation and spreading,
//!   multi-direct forcing);
//! - [`coupling`]: bodies in the lattice (an immersed body per lattice step, a rod's midline
//!   or contour as markers with sub-cycling, and the fish tank as a flow model, `LbmTank`);
//! - [`fluid`]: the water's properties;
//! - [`profile`]: wall and CPU time per part of a coupled step (off unless enabled).

pub mod coupling;
pub mod flow;
pub mod fluid;
pub mod ibm;
pub mod ibm3d;
pub mod lbm;
pub mod lbm3d;
pub mod profile;
pub mod rom;

pub use flow::{BodyView, FieldFrame, FlowError, FlowModel, Loads, NoFlow, Vec3};
pub use fluid::Water;
