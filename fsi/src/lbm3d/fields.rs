//! Fields derived from the velocity for visualisation: the velocity gradient by central
//! differences, the vorticity `omega = curl u` and the Q-criterion `Q = (|Omega|^2 - |S|^2)/2`
//! (Hunt, Wray & Moin, CTR Summer Program 1988: vortex cores where rotation dominates strain).
//!
//! Derivatives are second-order central differences `(u_{x+1} - u_{x-1})/2` (lattice units,
//! spacing 1), wrapping on periodic axes; on the first and last layer of a walled axis the
//! one-sided second-order stencils `(-3 u_0 + 4 u_1 - u_2)/2` and `(3 u_n - 4 u_{n-1} +
//! u_{n-2})/2`, so the whole field is second-order accurate (the cell values, not the walls
//! half a cell outside, are differenced).

use super::boundaries::Walls3;
use super::moments::Fields3;
use rayon::prelude::*;

/// `d v / d axis` at cell `r` of the field `v` (`x` fastest) of `dims` cells.
fn derivative(v: &[f64], dims: [usize; 3], periodic: bool, axis: usize, r: [usize; 3]) -> f64 {
    let n = dims[axis];
    let at = |p: usize| {
        let mut q = r;
        q[axis] = p;
        v[(q[2] * dims[1] + q[1]) * dims[0] + q[0]]
    };
    let i = r[axis];
    if periodic {
        return 0.5 * (at((i + 1) % n) - at((i + n - 1) % n));
    }
    if i == 0 {
        0.5 * (-3.0 * at(0) + 4.0 * at(1) - at(2))
    } else if i == n - 1 {
        0.5 * (3.0 * at(n - 1) - 4.0 * at(n - 2) + at(n - 3))
    } else {
        0.5 * (at(i + 1) - at(i - 1))
    }
}

/// The velocity gradient `g[a][b] = d u_a / d x_b` at cell `c` (linear index).
fn gradient_at(fields: &Fields3, periodic: [bool; 3], c: usize) -> [[f64; 3]; 3] {
    let dims = fields.dims();
    let comps = [&fields.ux, &fields.uy, &fields.uz];
    let r = [
        c % dims[0],
        (c / dims[0]) % dims[1],
        c / (dims[0] * dims[1]),
    ];
    core::array::from_fn(|a| {
        core::array::from_fn(|b| derivative(comps[a], dims, periodic[b], b, r))
    })
}

fn periodic_axes(walls: Walls3) -> [bool; 3] {
    walls
        .axes()
        .map(super::boundaries::AxisBoundary::is_periodic)
}

/// `curl u` from the gradient.
fn curl(g: &[[f64; 3]; 3]) -> [f64; 3] {
    [g[2][1] - g[1][2], g[0][2] - g[2][0], g[1][0] - g[0][1]]
}

/// `(|Omega|^2 - |S|^2) / 2` from the gradient.
fn q_of(g: &[[f64; 3]; 3]) -> f64 {
    let q: f64 = (0..9)
        .map(|k| {
            let (a, b) = (k / 3, k % 3);
            let s = 0.5 * (g[a][b] + g[b][a]);
            let w = 0.5 * (g[a][b] - g[b][a]);
            w * w - s * s
        })
        .sum();
    0.5 * q
}

/// The velocity gradient `g[a][b] = d u_a / d x_b` of every cell (in parallel over cells,
/// each on its own: the same values for any thread count).
///
/// # Panics
/// If a walled axis has fewer than 3 cells (the lattice refuses those).
#[must_use]
pub fn velocity_gradient(fields: &Fields3, walls: Walls3) -> Vec<[[f64; 3]; 3]> {
    let periodic = periodic_axes(walls);
    (0..fields.cells())
        .into_par_iter()
        .map(|c| gradient_at(fields, periodic, c))
        .collect()
}

/// Vorticity `curl u` of every cell, as its three components.
#[must_use]
pub fn vorticity(fields: &Fields3, walls: Walls3) -> [Vec<f64>; 3] {
    vorticity_and_q(fields, walls).0
}

/// The Q-criterion of every cell: `Q = (|Omega|^2 - |S|^2) / 2` with `S`, `Omega` the
/// symmetric and antisymmetric parts of the velocity gradient (Frobenius norms).
#[must_use]
pub fn q_criterion(fields: &Fields3, walls: Walls3) -> Vec<f64> {
    vorticity_and_q(fields, walls).1
}

/// [`vorticity`] and [`q_criterion`] from one pass over the gradient (in parallel over cells,
/// without storing the gradient: what a snapshot needs).
#[must_use]
pub fn vorticity_and_q(fields: &Fields3, walls: Walls3) -> ([Vec<f64>; 3], Vec<f64>) {
    let periodic = periodic_axes(walls);
    let per_cell: Vec<([f64; 3], f64)> = (0..fields.cells())
        .into_par_iter()
        .map(|c| {
            let g = gradient_at(fields, periodic, c);
            (curl(&g), q_of(&g))
        })
        .collect();
    let omega = [0, 1, 2].map(|a| per_cell.iter().map(|(w, _)| w[a]).collect());
    let q = per_cell.iter().map(|(_, q)| *q).collect();
    (omega, q)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::needless_range_loop)] // tensor components read clearer by index
    use super::*;
    use crate::lbm3d::boundaries::AxisBoundary;
    use core::f64::consts::PI;

    fn field(n: usize, u: impl Fn([f64; 3]) -> [f64; 3]) -> Fields3 {
        let cells = n * n * n;
        let mut f = Fields3 {
            nx: n,
            ny: n,
            nz: n,
            rho: vec![1.0; cells],
            ux: vec![0.0; cells],
            uy: vec![0.0; cells],
            uz: vec![0.0; cells],
        };
        for c in 0..cells {
            let r = [c % n, (c / n) % n, c / (n * n)].map(|v| v as f64);
            let v = u(r);
            f.ux[c] = v[0];
            f.uy[c] = v[1];
            f.uz[c] = v[2];
        }
        f
    }

    /// Largest vorticity error of the Taylor-Green field `(sin x cos y cos z, -cos x sin y
    /// cos z, 0)` (wavenumber `k = 2 pi / n`) against its analytic curl, relative to `k`.
    fn taylor_green_vorticity_error(n: usize, walls: Walls3) -> f64 {
        let k = 2.0 * PI / n as f64;
        let f = field(n, |[x, y, z]| {
            [
                (k * x).sin() * (k * y).cos() * (k * z).cos(),
                -(k * x).cos() * (k * y).sin() * (k * z).cos(),
                0.0,
            ]
        });
        let w = vorticity(&f, walls);
        let mut worst = 0.0_f64;
        for c in 0..f.cells() {
            let [x, y, z] = [c % n, (c / n) % n, c / (n * n)].map(|v| v as f64);
            let (sx, cx) = (k * x).sin_cos();
            let (sy, cy) = (k * y).sin_cos();
            let (sz, cz) = (k * z).sin_cos();
            let exact = [-k * cx * sy * sz, -k * sx * cy * sz, 2.0 * k * sx * sy * cz];
            for a in 0..3 {
                worst = worst.max((w[a][c] - exact[a]).abs() / k);
            }
        }
        worst
    }

    #[test]
    fn vorticity_converges_at_second_order() {
        // central differences: error (k h)^2 / 6 relative; one-sided at walls: (k h)^2 / 3
        for walls in [
            Walls3::PERIODIC,
            Walls3 {
                x: AxisBoundary::NO_SLIP,
                y: AxisBoundary::Periodic,
                z: AxisBoundary::FREE_SLIP,
            },
        ] {
            let (e16, e32) = (
                taylor_green_vorticity_error(16, walls),
                taylor_green_vorticity_error(32, walls),
            );
            let order = (e16 / e32).log2();
            assert!((1.8..2.3).contains(&order), "{walls:?}: order {order}");
            if walls == Walls3::PERIODIC {
                let kh = 2.0 * PI / 32.0;
                // |curl| <= 2 k; each term's error is at most (k h)^2 / 6 of it
                assert!(e32 <= 2.0 * kh * kh / 6.0 * 1.01, "{e32}");
            }
        }
    }

    #[test]
    fn q_criterion_of_solid_rotation_and_pure_strain() {
        // solid rotation about z: Q = |Omega|^2 / 2 = omega^2 (> 0); pure strain: Q = -|S|^2/2
        let walls = Walls3 {
            x: AxisBoundary::NO_SLIP,
            y: AxisBoundary::NO_SLIP,
            z: AxisBoundary::NO_SLIP,
        };
        let omega = 0.01;
        let rot = field(8, |[x, y, _]| [-omega * (y - 3.5), omega * (x - 3.5), 0.0]);
        assert!(
            q_criterion(&rot, walls)
                .iter()
                .all(|q| (q - omega * omega).abs() < 1e-18)
        );
        let strain = field(8, |[x, y, _]| [omega * x, -omega * y, 0.0]);
        assert!(
            q_criterion(&strain, walls)
                .iter()
                .all(|q| (q + omega * omega).abs() < 1e-18)
        );
    }
}
