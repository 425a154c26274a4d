//! Multi-direct forcing on a surface in 3D: the force density that makes the fluid move with
//! the markers, the 2D module's scheme ([`crate::ibm::forcing`], Wang, Fan & Luo, J. Comput.
//! Phys. 227, 2008) with forces per unit area.
//!
//! With Guo's forcing a step's velocity under a force density `f` is `u = u* + f / (2 rho)`.
//! The iteration `F += omega 2 rho (U_body - I u)`, `u += S(dF) / (2 rho)` reduces the no-slip
//! error by `1 - omega M`; for a sheet of markers about a cell apart, whose area weights tile
//! it, a uniform slip is an eigenvector of `M` with eigenvalue `C`, the kernel's sum of
//! squares across the sheet (the in-plane sums are the kernel's partition of unity), so the
//! plain scheme (omega = 1) removes 3/8 of it per iteration with the 4-point kernel, as along
//! a 2D midline, and it is stable for `0 < omega < 2 / C`.

use super::Transfer3;
use crate::ibm::IbmError;
use crate::ibm::forcing::check_forcing;

/// What the forcing found.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectForcing3 {
    /// Force density on the fluid at each touched cell, in the order of
    /// [`Transfer3::cells`] (lattice units): what Guo's forcing adds to the step.
    pub fluid_force_density: Vec<[f64; 3]>,
    /// Hydrodynamic force per unit area on the body at each marker: minus the marker force
    /// spread onto the fluid, so that `sum_x f = -sum_k body_force_per_area_k dA_k`.
    pub body_force_per_area: Vec<[f64; 3]>,
    /// Largest no-slip error `|U_body - I u*|` before any forcing.
    pub initial_no_slip_error: f64,
    /// Largest no-slip error after each iteration.
    pub no_slip_error: Vec<f64>,
}

/// The immersed-boundary force of one lattice step by multi-direct forcing.
///
/// `moments`: `[rho, ux, uy, uz]` before any immersed-boundary force at each of
/// `transfer.cells()` (what [`crate::lbm3d::Lbm3::moments_at`] gives); `body_velocity`: the
/// velocity each marker must have; `relaxation`: `omega` (1: Wang et al.'s scheme).
///
/// # Errors
/// [`IbmError::LengthMismatch`] for slices of the wrong length; [`IbmError::InvalidParameter`]
/// for a density that is not positive and finite, a non-finite body velocity, a relaxation
/// outside `(0, 2 / C)` or more than [`crate::ibm::MAX_ITERATIONS`] iterations.
pub fn multi_direct_forcing3(
    transfer: &Transfer3,
    moments: &[[f64; 4]],
    body_velocity: &[[f64; 3]],
    iterations: usize,
    relaxation: f64,
) -> Result<DirectForcing3, IbmError> {
    let cells = transfer.cells().len();
    for (what, expected, actual) in [
        ("moments", cells, moments.len()),
        ("body velocity", transfer.len(), body_velocity.len()),
    ] {
        if expected != actual {
            return Err(IbmError::LengthMismatch {
                what,
                expected,
                actual,
            });
        }
    }
    check_forcing(
        body_velocity,
        iterations,
        transfer.kernel(),
        Some(relaxation),
    )?;
    if let Some(m) = moments.iter().find(|m| !(m[0].is_finite() && m[0] > 0.0)) {
        return Err(IbmError::InvalidParameter {
            name: "rho",
            value: m[0],
            expected: "positive and finite at every cell the markers touch",
        });
    }
    let rho: Vec<f64> = moments.iter().map(|m| m[0]).collect();
    let mut velocity: Vec<[f64; 3]> = moments.iter().map(|m| [m[1], m[2], m[3]]).collect();
    let mut force_density = vec![[0.0; 3]; cells];
    let mut marker_force = vec![[0.0; 3]; transfer.len()];
    // 2 rho at each marker, normalised by the weight it keeps (a marker near a closed face
    // sees the local density)
    let two_rho: Vec<f64> = (0..transfer.len())
        .map(|k| {
            let kept = transfer.kept_weight(k);
            let r = transfer.interpolate_scalar_local(&rho, k);
            if kept > 0.0 { 2.0 * r / kept } else { 2.0 }
        })
        .collect();
    let residual = |velocity: &[[f64; 3]]| -> Vec<[f64; 3]> {
        (0..transfer.len())
            .map(|k| {
                let u = transfer.interpolate_local(velocity, k);
                core::array::from_fn(|a| body_velocity[k][a] - u[a])
            })
            .collect()
    };
    let max_norm = |r: &[[f64; 3]]| {
        r.iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .fold(0.0, f64::max)
    };
    let mut r = residual(&velocity);
    let initial_no_slip_error = max_norm(&r);
    let mut errors = Vec::with_capacity(iterations);
    let mut spread = vec![[0.0; 3]; cells];
    for _ in 0..iterations {
        let delta: Vec<[f64; 3]> = r
            .iter()
            .zip(&two_rho)
            .map(|(rk, t)| rk.map(|v| relaxation * t * v))
            .collect();
        for (f, d) in marker_force.iter_mut().zip(&delta) {
            for a in 0..3 {
                f[a] += d[a];
            }
        }
        spread.fill([0.0; 3]);
        transfer.spread_local(&delta, &mut spread);
        for ((f, u), (s, &rc)) in force_density
            .iter_mut()
            .zip(&mut velocity)
            .zip(spread.iter().zip(&rho))
        {
            for a in 0..3 {
                f[a] += s[a];
                u[a] += s[a] * (0.5 / rc);
            }
        }
        r = residual(&velocity);
        errors.push(max_norm(&r));
    }
    Ok(DirectForcing3 {
        fluid_force_density: force_density,
        body_force_per_area: marker_force.iter().map(|f| f.map(|v| -v)).collect(),
        initial_no_slip_error,
        no_slip_error: errors,
    })
}
