//! What the D3Q19 operators share, in the storage type `T`: the constants converted once
//! ([`Consts3`]), the Guo force density ([`GuoForce3`]), and the moments of a cell from the
//! sums and differences of its nine opposite pairs ([`PairSums`]).

use crate::lbm::storage::Real;
use crate::lbm3d::lattice::{PAIRS, Q, W_AXIS, W_DIAGONAL, W0};

/// Constants shared by the operators, converted to `T` once.
#[derive(Debug, Clone, Copy)]
pub(super) struct Consts3<T> {
    pub(super) w0: T,
    pub(super) w_axis: T,
    pub(super) w_diagonal: T,
    pub(super) eighth: T,
    pub(super) twelfth: T,
    pub(super) sixth: T,
    pub(super) quarter: T,
    pub(super) half: T,
    pub(super) third: T,
    pub(super) two: T,
    pub(super) three: T,
    pub(super) four_half: T,
    pub(super) one_half: T,
    pub(super) nine: T,
}

impl<T: Real> Consts3<T> {
    pub(super) fn new() -> Self {
        Self {
            w0: T::from_f64(W0),
            w_axis: T::from_f64(W_AXIS),
            w_diagonal: T::from_f64(W_DIAGONAL),
            eighth: T::from_f64(0.125),
            twelfth: T::from_f64(1.0 / 12.0),
            sixth: T::from_f64(1.0 / 6.0),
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

    /// The weight of pair `k` of [`PAIRS`] (the first three are axis directions).
    #[inline(always)]
    pub(super) fn pair_weight(&self, k: usize) -> T {
        if k < 3 { self.w_axis } else { self.w_diagonal }
    }
}

/// The uniform Guo force density in `T` (Guo, Zheng & Shi, PRE 65, 046308, 2002), with its
/// half (the velocity is `u = (sum_i c_i f_i + F/2) / rho`).
#[derive(Debug, Clone, Copy)]
pub(super) struct GuoForce3<T> {
    pub(super) f: [T; 3],
    pub(super) half: [T; 3],
}

impl<T: Real> GuoForce3<T> {
    pub(super) fn new(force: [f64; 3]) -> Self {
        Self {
            f: force.map(T::from_f64),
            half: force.map(|v| T::from_f64(0.5 * v)),
        }
    }
}

/// `c . v` for the representatives of the nine pairs of [`PAIRS`]: `x`, `y`, `z`, `x + y`,
/// `x - y`, `x + z`, `x - z`, `y + z`, `y - z`.
#[inline(always)]
pub(super) fn pair_dots<T: Real>(v: [T; 3]) -> [T; 9] {
    let [x, y, z] = v;
    [x, y, z, x + y, x - y, x + z, x - z, y + z, y - z]
}

/// Sums `f_i + f_opp(i)` and differences `f_i - f_opp(i)` of the nine pairs, and the moments
/// up to second order built from them.
#[derive(Clone, Copy)]
pub(super) struct PairSums<T> {
    pub(super) s: [T; 9],
    pub(super) rho: T,
    pub(super) j: [T; 3],
}

#[inline(always)]
pub(super) fn pair_sums<T: Real>(f: &[T; Q]) -> PairSums<T> {
    let s: [T; 9] = core::array::from_fn(|k| f[PAIRS[k].0] + f[PAIRS[k].1]);
    let d: [T; 9] = core::array::from_fn(|k| f[PAIRS[k].0] - f[PAIRS[k].1]);
    let rho = f[0] + (((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + (s[7] + s[8]))));
    // representatives: (1,0,0) (0,1,0) (0,0,1) (1,1,0) (1,-1,0) (1,0,1) (1,0,-1) (0,1,1) (0,1,-1)
    let j = [
        d[0] + (d[3] + d[4]) + (d[5] + d[6]),
        d[1] + (d[3] - d[4]) + (d[7] + d[8]),
        d[2] + (d[5] - d[6]) + (d[7] - d[8]),
    ];
    PairSums { s, rho, j }
}

impl<T: Real> PairSums<T> {
    /// The second moment `Pi = sum_i c_i c_i f_i` as (xx, yy, zz, xy, xz, yz).
    #[inline(always)]
    pub(super) fn second_moment(&self) -> [T; 6] {
        let s = &self.s;
        [
            s[0] + (s[3] + s[4]) + (s[5] + s[6]),
            s[1] + (s[3] + s[4]) + (s[7] + s[8]),
            s[2] + (s[5] + s[6]) + (s[7] + s[8]),
            s[3] - s[4],
            s[5] - s[6],
            s[7] - s[8],
        ]
    }
}

/// Density and the (Guo-shifted when `FORCED`) velocity of a cell.
#[inline(always)]
pub(super) fn density_velocity<T: Real, const FORCED: bool>(
    f: &[T; Q],
    g: &GuoForce3<T>,
) -> (T, [T; 3]) {
    let p = pair_sums(f);
    let inv = T::ONE / p.rho;
    let u = if FORCED {
        core::array::from_fn(|a| (p.j[a] + g.half[a]) * inv)
    } else {
        p.j.map(|v| v * inv)
    };
    (p.rho, u)
}
