//! Sweeps: a scenario with axes (`[sweep]`), planned into independent, hashed units that run
//! anywhere (worker processes here, a SLURM job array on a cluster) and are recognised by
//! their hash when their results come back.
//!
//! The stages: [`axes`] (the `[sweep]` table as written, checked, and the grid it spans) ->
//! [`resolve`] (a point as a scenario of its own) -> [`plan`] (every axis value checked as
//! `flowtank run` would, every unit hashed, the cost estimated; `plan.json`) -> [`units`]
//! (each unit's result folder, finished atomically, and the sweep's status).

pub mod axes;
pub mod gather;
pub mod plan;
pub mod resolve;
pub mod slurm;
pub mod units;

pub use axes::{Axes, Axis, AxisError};
pub use plan::{Plan, PlanAxis, PlanUnit};
pub use units::{SweepDir, UnitRecord, UnitState};
