//! The D2Q9 velocity set: directions, weights, opposites.
//!
//! Ordering: 0 rest; 1..=4 the axis directions E, N, W, S; 5..=8 the diagonals NE, NW, SW, SE.
//! `x` is the row (fastest) index, `y` the row number.

/// Number of discrete velocities.
pub const Q: usize = 9;

/// x components of the lattice velocities.
pub const CX: [i32; Q] = [0, 1, 0, -1, 0, 1, -1, -1, 1];

/// y components of the lattice velocities.
pub const CY: [i32; Q] = [0, 0, 1, 0, -1, 1, 1, -1, -1];

/// Quadrature weights (sum to one).
pub const W: [f64; Q] = [
    4.0 / 9.0,
    1.0 / 9.0,
    1.0 / 9.0,
    1.0 / 9.0,
    1.0 / 9.0,
    1.0 / 36.0,
    1.0 / 36.0,
    1.0 / 36.0,
    1.0 / 36.0,
];

/// Index of the opposite direction: `c[OPP[i]] = -c[i]`.
pub const OPP: [usize; Q] = [0, 3, 4, 1, 2, 7, 8, 5, 6];

/// Squared lattice speed of sound, `c_s^2 = 1/3`.
pub const CS2: f64 = 1.0 / 3.0;

/// Second-order equilibrium `f_i^eq(rho, u)` in f64 (initialisation and references).
#[must_use]
pub fn equilibrium(rho: f64, ux: f64, uy: f64) -> [f64; Q] {
    let usq = 1.5 * (ux * ux + uy * uy);
    core::array::from_fn(|i| {
        let cu = 3.0 * (f64::from(CX[i]) * ux + f64::from(CY[i]) * uy);
        W[i] * rho * (1.0 + cu + 0.5 * cu * cu - usq)
    })
}
