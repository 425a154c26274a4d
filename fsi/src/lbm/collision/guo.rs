//! Guo forcing (Guo, Zheng & Shi, PRE 65, 046308, 2002): the velocity is
//! `u = (sum_i f_i c_i + F/2) / rho` and the source
//! `S_i = w_i [3 (c_i - u).F + 9 (c_i.u)(c_i.F)]` is added with the factor `(1 - omega/2)`;
//! for TRT the even part of `S_i` relaxes with `omega+`, the odd part (`3 w_i c_i.F`) with
//! `omega-`. The regularised operators apply the same source in its equivalent Hermite form (see
//! [`Operator::RegularizedBgk`](super::Operator::RegularizedBgk)). Each operator takes the
//! forcing as a const generic `FORCED`, so that the unforced kernel carries no forcing
//! arithmetic; this file holds the force density in `T` they share ([`GuoForce`]).

use crate::lbm::storage::Real;

/// The uniform Guo force density in `T`, with its half.
#[derive(Debug, Clone, Copy)]
pub(super) struct GuoForce<T> {
    pub(super) fx: T,
    pub(super) fy: T,
    pub(super) half_fx: T,
    pub(super) half_fy: T,
}

impl<T: Real> GuoForce<T> {
    pub(super) fn new(force: [f64; 2]) -> Self {
        Self {
            fx: T::from_f64(force[0]),
            fy: T::from_f64(force[1]),
            half_fx: T::from_f64(0.5 * force[0]),
            half_fy: T::from_f64(0.5 * force[1]),
        }
    }
}
