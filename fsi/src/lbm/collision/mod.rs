//! Collision operators: BGK (single relaxation time), TRT (two relaxation times), the
//! Smagorinsky LES-BGK and the recursive-regularised BGK (plain or with the Smagorinsky eddy
//! viscosity), each with or without Guo body forcing (the forcing flag is a const generic so the
//! unforced kernel carries no forcing arithmetic).
//!
//! Every operator computes in the storage type `T` (f32 storage: f32 arithmetic and an f32
//! square root; f64 storage: f64 throughout) and treats the populations by opposite pairs
//! (`i`, `opp(i)`: one symmetric and one antisymmetric part per pair), so that the row kernel
//! vectorises with little arithmetic (docs/lbm.md §4: Smagorinsky-BGK is compute-bound
//! on this CPU when it is not).
//!
//! The parts: [`operator`] (the run-time choice, [`Operator`], and its checks); this file (the
//! [`Collide`] interface and the one dispatch from an [`Operator`] to its compiled kernel,
//! [`with_collider`]); one file per operator family ([`bgk`], [`trt`], [`smagorinsky`],
//! [`regularized`]); the pieces they share: Guo forcing (`guo.rs`), the per-cell moments
//! (`cell_moments.rs`), the constants and square root in `T` (`precision.rs`).

pub mod bgk;
mod cell_moments;
mod guo;
pub mod operator;
mod precision;
pub mod regularized;
pub mod smagorinsky;
pub mod trt;

pub use bgk::Bgk;
pub use operator::{
    BGK_TAU_MARGIN, DEFAULT_SMAGORINSKY_CONSTANT, MAGIC_EXACT_WALL, Operator, TAU_MAX,
    TRT_TAU_MARGIN,
};
pub use regularized::{RegularizedBgk, RegularizedSmagorinskyBgk};
pub use smagorinsky::SmagorinskyBgk;
pub use trt::Trt;

use crate::lbm::lattice::Q;
use crate::lbm::storage::Real;

/// A local collision: post-collision populations from pre-collision ones, in place.
pub trait Collide<T: Real>: Sync {
    /// Collides one cell.
    fn collide(&self, f: &mut [T; Q]);
}

/// Something to do with the concrete (monomorphised) collision of an [`Operator`]: the one
/// place where the run-time operator choice becomes a compile-time kernel.
pub trait WithCollider<T: Real> {
    /// What the work returns.
    type Output;
    /// Does the work with the collision `c`.
    fn apply<C: Collide<T>>(self, c: &C) -> Self::Output;
}

/// The work of colliding one cell's populations in place: a cell collided under a force of
/// its own (`with_collider(operator, total_force, CollideInPlace(&mut f))`).
pub struct CollideInPlace<'a, T>(pub &'a mut [T; Q]);

impl<T: Real> WithCollider<T> for CollideInPlace<'_, T> {
    type Output = ();
    fn apply<C: Collide<T>>(self, op: &C) {
        op.collide(self.0);
    }
}

/// Calls `work` with the collision of `operator` under the uniform force density `force`
/// (the unforced kernel when the force is zero).
pub fn with_collider<T: Real, V: WithCollider<T>>(
    operator: Operator,
    force: [f64; 2],
    work: V,
) -> V::Output {
    let forced = force != [0.0, 0.0];
    match (operator, forced) {
        (Operator::Bgk { tau }, false) => work.apply(&Bgk::<T, false>::new(tau, force)),
        (Operator::Bgk { tau }, true) => work.apply(&Bgk::<T, true>::new(tau, force)),
        (Operator::Trt { .. }, false) => {
            work.apply(&Trt::<T, false>::new(operator.omegas(), force))
        }
        (Operator::Trt { .. }, true) => work.apply(&Trt::<T, true>::new(operator.omegas(), force)),
        (
            Operator::SmagorinskyBgk {
                tau,
                smagorinsky_constant: c,
            },
            false,
        ) => work.apply(&SmagorinskyBgk::<T, false>::new(tau, c, force)),
        (
            Operator::SmagorinskyBgk {
                tau,
                smagorinsky_constant: c,
            },
            true,
        ) => work.apply(&SmagorinskyBgk::<T, true>::new(tau, c, force)),
        (Operator::RegularizedBgk { tau }, false) => {
            work.apply(&RegularizedBgk::<T, false>::new(tau, force))
        }
        (Operator::RegularizedBgk { tau }, true) => {
            work.apply(&RegularizedBgk::<T, true>::new(tau, force))
        }
        (
            Operator::RegularizedSmagorinskyBgk {
                tau,
                smagorinsky_constant: c,
            },
            false,
        ) => work.apply(&RegularizedSmagorinskyBgk::<T, false>::new(tau, c, force)),
        (
            Operator::RegularizedSmagorinskyBgk {
                tau,
                smagorinsky_constant: c,
            },
            true,
        ) => work.apply(&RegularizedSmagorinskyBgk::<T, true>::new(tau, c, force)),
        (Operator::IncompressibleTrt { .. }, false) => {
            work.apply(&Trt::<T, false, true>::new(operator.omegas(), force))
        }
        (Operator::IncompressibleTrt { .. }, true) => {
            work.apply(&Trt::<T, true, true>::new(operator.omegas(), force))
        }
    }
}
