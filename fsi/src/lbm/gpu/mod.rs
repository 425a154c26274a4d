//! The GPU path of the lattice-Boltzmann solver: WGSL compute kernels (`shaders/`) driven through
//! wgpu, with the populations resident on the device between steps.
//!
//! - [`shaders`]: the WGSL sources and their composition per operator, forcing, walls, storage;
//! - [`context`]: the headless adapter and device (limits requested from the adapter), and the
//!   `auto | cpu | gpu` backend choice;
//! - [`solver`]: [`GpuLbm`], the device twin of [`super::Lbm`] (same operators, boundaries,
//!   forcing, obstacles and forces; the set-up, the rule tables and the snapshot moments come
//!   from the CPU code, so both paths share one geometry), and its written step order; its
//!   parts: `setup.rs` (limit checks, the set-up stages), `bindings.rs` (parameters, buffers,
//!   bind groups, pipelines), `planes.rs` (f32/f16 shifted storage encoding), `stepping.rs`
//!   (batched command buffers, forcing, the force ring), `moments.rs` (downloads, moments,
//!   the gather at a list of cells), `lattice_solver.rs` (the `LatticeSolver` impl);
//! - [`tables`]: the CPU's boundary rules, obstacles and absorbing layers flattened into the
//!   device's tables;
//! - [`bench`](mod@bench): MLUPS against a device-to-device copy measured in the same run.

pub mod bench;
mod bindings;
pub mod context;
mod lattice_solver;
mod moments;
mod planes;
mod setup;
pub mod shaders;
pub mod solver;
mod stepping;
pub mod tables;

pub use context::{AdapterSummary, GpuContext, GpuError, Selected, select_backend};
pub use shaders::DeviceStorage;
pub use solver::GpuLbm;
