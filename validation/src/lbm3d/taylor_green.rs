//! The decaying three-dimensional Taylor-Green vortex of the Stokes limit:
//! `u = (A cos kx sin ky sin kz, B sin kx cos ky sin kz, C sin kx sin ky cos kz)` with
//! `A + B + C = 0` (divergence-free) on a periodic `n`³ lattice, `k = 2 pi / n`. Each component
//! is an eigenfunction of the Laplacian (eigenvalue `-3 k^2`) with zero pressure, so in the
//! Stokes limit the field decays as `exp(-3 nu k^2 t)` and its kinetic energy as
//! `exp(-6 nu k^2 t)` (Taylor & Green, Proc. R. Soc. Lond. A 158, 499-521, 1937, generalised;
//! the advection term is O(Re) and is kept negligible by the amplitude). Here
//! `(A, B, C) = u0 (1, -1/2, -1/2)`: all three components move, unlike the 2D-in-3D form.

use std::f64::consts::PI;

use flowtank_fsi::lbm3d::reference::chapman_enskog_populations;
use flowtank_fsi::lbm3d::{Lbm3, Lbm3Error, Operator3, Walls3};

use super::{SUITE, gci_case, label, list, order_cases, path};
use crate::{Case, CaseBuilder, SuiteOptions};

/// Velocity amplitude: `Re = u0 / (nu k) <= 1e-2` at the coarsest grid (nu = 0.1), so the
/// advection's effect on the rate, O(Re^2), stays below 1e-4 of the finest discretisation error.
pub const TG_AMPLITUDE: f64 = 1e-4;

/// The amplitudes `(A, B, C) / u0`.
pub const TG_SHAPE: [f64; 3] = [1.0, -0.5, -0.5];

/// Resolutions: 16/32/64 quick, 32/64/128 full.
#[must_use]
pub const fn tg_resolutions(options: SuiteOptions) -> [usize; 3] {
    if options.quick {
        [16, 32, 64]
    } else {
        [32, 64, 128]
    }
}

/// The operators: BGK, TRT (Lambda = 3/16) and the recursive-regularised BGK, all at tau 0.8.
pub const TG_OPERATORS: [Operator3; 3] = [
    Operator3::Bgk { tau: 0.8 },
    Operator3::trt(0.8),
    Operator3::RegularizedBgk { tau: 0.8 },
];

/// The field at cell `r` of the `n`³ lattice: `(u, grad u)` with `grad[a][b] = d u_a / d x_b`.
#[must_use]
pub fn tg_field(n: usize, u0: f64, r: [usize; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let k = 2.0 * PI / n as f64;
    let [a, b, c] = TG_SHAPE.map(|s| s * u0);
    let [sx, sy, sz] = r.map(|v| (k * v as f64).sin());
    let [cx, cy, cz] = r.map(|v| (k * v as f64).cos());
    let u = [a * cx * sy * sz, b * sx * cy * sz, c * sx * sy * cz];
    let g = [
        [
            -a * k * sx * sy * sz,
            a * k * cx * cy * sz,
            a * k * cx * sy * cz,
        ],
        [
            b * k * cx * cy * sz,
            -b * k * sx * sy * sz,
            b * k * sx * cy * cz,
        ],
        [
            c * k * cx * sy * cz,
            c * k * sx * cy * cz,
            -c * k * sx * sy * sz,
        ],
    ];
    (u, g)
}

/// What one Taylor-Green run measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TgRun {
    /// Measured kinetic-energy decay rate over the analytic `6 nu k^2`.
    pub rate_ratio: f64,
    /// `|M(T) - M(0)| / M(0)`.
    pub mass_drift: f64,
    /// Steps run.
    pub steps: u64,
}

fn kinetic_energy(lbm: &Lbm3<f64>) -> f64 {
    let f = lbm.macroscopic();
    (0..f.cells())
        .map(|c| {
            let u = f.velocity(c);
            0.5 * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
        })
        .sum()
}

/// Kinetic-energy decay rate of the vortex on the `n`³ lattice under `operator`, measured
/// over `6 nu k^2 t = 1` (diffusive scaling: tau fixed, `t ~ n^2`), from Chapman-Enskog
/// initial populations (equilibrium plus the first-order non-equilibrium part, which avoids
/// the initial layer that otherwise spoils the order).
///
/// # Errors
/// The lattice's refusal of the operator.
pub fn tg_run(n: usize, operator: Operator3) -> Result<TgRun, Lbm3Error> {
    let nu = operator.viscosity();
    let k = 2.0 * PI / n as f64;
    let rate = 6.0 * nu * k * k;
    let mut lbm = Lbm3::<f64>::new(n, n, n, operator, Walls3::PERIODIC, [0.0; 3])?;
    lbm.init_populations(|r| {
        let (u, g) = tg_field(n, TG_AMPLITUDE, r);
        chapman_enskog_populations(1.0, u, g, operator.tau())
    });
    let (e0, m0) = (kinetic_energy(&lbm), lbm.total_mass());
    let steps = (1.0 / rate).round() as u64;
    lbm.run(steps);
    let (e1, m1) = (kinetic_energy(&lbm), lbm.total_mass());
    Ok(TgRun {
        rate_ratio: -(e1 / e0).ln() / steps as f64 / rate,
        mass_drift: (m1 - m0).abs() / m0,
        steps,
    })
}

/// Bound on the relative mass change of a run of `steps` steps in f64: each step changes a
/// cell's mass by at most about one rounding of each of its 19 populations (the collision
/// conserves mass exactly in exact arithmetic, the pull map is a bijection), so even errors of
/// one sign add up to at most `19 eps steps`.
#[must_use]
pub fn mass_bound(steps: u64) -> f64 {
    19.0 * f64::EPSILON * steps as f64
}

/// The `taylor-green-3d` quantities of each operator: observed orders of the decay-rate
/// error, its finest value against the GCI, the mass change at the finest grid.
pub(super) fn cases(options: SuiteOptions) -> Vec<Case> {
    const CASE: &str = "taylor-green-3d";
    let ns = tg_resolutions(options);
    let source = format!(
        "{}: 3D Taylor-Green vortex (A, B, C) = u0 (1, -1/2, -1/2), u0 = {TG_AMPLITUDE:e}, Stokes limit: kinetic \
         energy decays as exp(-6 nu k^2 t) (Taylor & Green 1937); rate measured over 6 nu k^2 t = 1, diffusive \
         scaling, n = {}; observed order >= 1.8, finest error <= fine-grid GCI (Celik et al. 2008); mass change \
         <= 19 eps steps (f64 round-off)",
        path(options),
        list(&ns)
    );
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: &source,
    };
    let mut out = Vec::new();
    for operator in TG_OPERATORS {
        let name = label(operator);
        let runs: Result<Vec<TgRun>, Lbm3Error> = ns.iter().map(|&n| tg_run(n, operator)).collect();
        match runs {
            Ok(runs) => {
                let errors: Vec<f64> = runs.iter().map(|r| (r.rate_ratio - 1.0).abs()).collect();
                out.extend(order_cases(
                    &b,
                    &ns,
                    &errors,
                    &format!("decay rate, {name}"),
                ));
                let ratios: Vec<f64> = runs.iter().map(|r| r.rate_ratio).collect();
                out.push(gci_case(
                    &b,
                    &ns,
                    &ratios,
                    1.0,
                    &format!("decay rate, {name}"),
                ));
                let last = runs[runs.len() - 1];
                out.push(b.at_most(
                    &format!("|dM|/M0 n={}, {name}", ns[2]),
                    mass_bound(last.steps),
                    last.mass_drift,
                    "-",
                ));
            }
            Err(e) => out.push(Case::failed(
                SUITE,
                CASE,
                &format!("order, {name}"),
                super::MIN_ORDER,
                "-",
                &e.to_string(),
            )),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_is_divergence_free_and_its_gradient_is_the_derivative() {
        let n = 4096;
        let r = [700, 1300, 2100];
        let (_, g) = tg_field(n, 1.0, r);
        assert!((g[0][0] + g[1][1] + g[2][2]).abs() < 1e-15);
        for b in 0..3 {
            let (mut p, mut m) = (r, r);
            p[b] += 1;
            m[b] -= 1;
            let (up, um) = (tg_field(n, 1.0, p).0, tg_field(n, 1.0, m).0);
            for a in 0..3 {
                let fd = 0.5 * (up[a] - um[a]);
                assert!((fd - g[a][b]).abs() < 1e-8, "({a}, {b})");
            }
        }
    }

    #[test]
    fn each_component_is_a_laplacian_eigenfunction_of_minus_3_k2() {
        // second differences on a fine lattice: lap u_a / u_a -> -3 k^2
        let n = 2048;
        let k = 2.0 * PI / n as f64;
        let r = [300, 500, 700];
        let u = |r: [usize; 3]| tg_field(n, 1.0, r).0;
        for a in 0..3 {
            let mut lap = 0.0;
            for b in 0..3 {
                let (mut p, mut m) = (r, r);
                p[b] += 1;
                m[b] -= 1;
                lap += u(p)[a] - 2.0 * u(r)[a] + u(m)[a];
            }
            let ratio = lap / u(r)[a] / (-3.0 * k * k);
            assert!((ratio - 1.0).abs() < 1e-5, "{a}: {ratio}");
        }
    }
}
