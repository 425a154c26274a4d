//! A 3D discrete Cosserat rod for the fish body (Gazzola, Dudte, McCormick & Mahadevan 2018,
//! "Forward and inverse problems in the mechanics of soft filaments", R. Soc. open sci.
//! 5:171628), integrated implicitly so that the stiff backbone foil (E = 1.24 GPa) can be
//! stepped at 0.1–1 ms instead of the ~1 µs an explicit scheme needs (docs/rod.md §2).
//!
//! * [`state`]: node positions/velocities, element quaternions/angular velocities.
//! * [`math`]: vectors, 3x3 matrices, quaternions, SO(3) exp/log and Jacobians.
//! * [`strains`]: shear/stretch and bend/twist strains.
//! * [`section`], [`params`]: cross-sections, segments, environment and solver settings.
//! * [`forces`]: internal forces/couples (elastic + Kelvin–Voigt) and their tangent.
//! * [`blocktri`]: the block-tridiagonal (block Thomas) linear solve.
//! * [`integrator`]: implicit midpoint family time step and static Newton solve.
//! * [`queries`]: what sensors read (tangent, bending angle, curvature integral, clamp wrench).
//! * [`modal`]: linearised stiffness/mass eigenproblem (natural frequencies).
//!
//! Node 0 is clamped at [`params::Clamp`]; the clamp frame acts as a ghost element joined to
//! element 0 by a half-length Voronoi spring, so the clamp sits exactly at s = 0.

pub mod blocktri;
pub mod forces;
pub mod integrator;
pub mod math;
pub mod modal;
pub mod model;
pub mod params;
pub mod queries;
pub mod section;
pub mod state;
pub mod strains;

pub use integrator::StaticReport;
pub use math::{Quat, Vec3};
pub use modal::Mode;
pub use model::{Rod, Wrench};
pub use params::{Clamp, RodLayout, RodParams, RodSegment};
pub use section::{Material, SectionProperties};
pub use state::RodState;
