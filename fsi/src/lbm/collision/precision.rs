//! The arithmetic every operator shares in the storage type `T`: the lattice constants
//! converted once ([`Consts`]) and the square root in the storage precision ([`sqrt_t`]).

use crate::lbm::lattice::{Q, W};
use crate::lbm::storage::{Precision, Real};

/// Constants shared by the operators, converted to `T` once.
#[derive(Debug, Clone, Copy)]
pub(super) struct Consts<T> {
    pub(super) w: [T; Q],
    pub(super) quarter: T,
    pub(super) half: T,
    pub(super) third: T,
    pub(super) two: T,
    pub(super) three: T,
    pub(super) four_half: T,
    pub(super) one_half: T,
    pub(super) nine: T,
}

impl<T: Real> Consts<T> {
    pub(super) fn new() -> Self {
        Self {
            w: core::array::from_fn(|i| T::from_f64(W[i])),
            quarter: T::from_f64(0.25),
            half: T::from_f64(0.5),
            third: T::from_f64(1.0 / 3.0),
            two: T::from_f64(2.0),
            three: T::from_f64(3.0),
            four_half: T::from_f64(4.5),
            one_half: T::from_f64(1.5),
            nine: T::from_f64(9.0),
        }
    }
}

/// The square root in the storage precision (f32 `sqrt` for f32 storage, f64 for f64: the
/// conversions through f64 fold away, so the row kernel keeps a packed single-precision
/// square root).
#[inline(always)]
pub(super) fn sqrt_t<T: Real>(x: T) -> T {
    match T::PRECISION {
        #[allow(clippy::cast_possible_truncation)]
        Precision::F32 | Precision::F16 => T::from_f64(f64::from((x.to_f64() as f32).sqrt())),
        Precision::F64 => T::from_f64(x.to_f64().sqrt()),
    }
}
