//! Steady Poiseuille flow in a square duct driven by a uniform body force: the D3Q19 lattice
//! (TRT, Lambda = 3/16, half-way bounce-back walls normal to y and z, periodic along x)
//! against the analytic series solution at three resolutions.
//!
//! Geometry: cell centres at `y, z = 0 .. n - 1`, walls at `-1/2` and `n - 1/2`, so the duct
//! is `n` cells wide, half-width `a = n / 2`, centred on cell `(n - 1) / 2` (odd `n`: the
//! centreline is a cell centre, no interpolation).

use std::f64::consts::PI;

use flowtank_fsi::lbm3d::{AxisBoundary, Lbm3, Lbm3Error, Operator3, Walls3};

use super::{SUITE, gci_case, label, list, order_cases, path};
use crate::convergence::GCI_SAFETY_FACTOR;
use crate::{Case, CaseBuilder, SuiteOptions};

/// The duct's operator: TRT with the magic parameter 3/16, with which half-way bounce-back
/// puts the wall exactly half a cell out for a parabolic profile (Ginzburg & d'Humières, PRE
/// 68, 066614, 2003). tau = 1.5 (nu = 1/3) keeps the run short: at fixed Lambda the steady
/// TRT solution in units of `g/nu` does not depend on tau (Ginzburg, Verhaeghe & d'Humières,
/// Commun. Comput. Phys. 3, 427-478, 2008).
pub const DUCT_OPERATOR: Operator3 = Operator3::Trt {
    tau: 1.5,
    magic: flowtank_fsi::lbm3d::collision::MAGIC_EXACT_WALL,
};

/// Resolutions (cells across, odd): 11/21/41 quick, 21/41/81 full.
#[must_use]
pub const fn duct_resolutions(options: SuiteOptions) -> [usize; 3] {
    if options.quick {
        [11, 21, 41]
    } else {
        [21, 41, 81]
    }
}

/// Steady velocity in a rectangular duct `|y| <= a`, `|z| <= b` per unit `g / nu` (the body
/// force density over the kinematic viscosity; `-dp/dx / mu` in White's notation): White,
/// Viscous Fluid Flow (McGraw-Hill), eq. 3-48,
/// `u = 16 a^2 / pi^3 sum_{i odd} (-1)^((i-1)/2) [1 - cosh(i pi z / 2a) / cosh(i pi b / 2a)]
/// cos(i pi y / 2a) / i^3`.
/// The series of the `1` alone sums to the plane profile `(a^2 - y^2) / 2` (the Dirichlet beta
/// function's Fourier series), which is used in closed form; what remains converges like
/// `exp(-i pi (b - |z|) / 2a) / i^3` and is summed until a term's bound falls below 1e-18 of
/// the leading `a^2` (the geometric tail then stays below 1e-15 of it for any cell centre).
#[must_use]
pub fn duct_velocity(y: f64, z: f64, a: f64, b: f64) -> f64 {
    let (y, z) = (y.abs(), z.abs());
    let mut sum = 0.0;
    for k in 0..10_000_000_u64 {
        let i = (2 * k + 1) as f64;
        let beta = i * PI / (2.0 * a);
        // cosh(beta z) / cosh(beta b) without overflow
        let ratio = (beta * (z - b)).exp() * (1.0 + (-2.0 * beta * z).exp())
            / (1.0 + (-2.0 * beta * b).exp());
        let bound = ratio / (i * i * i);
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        sum += sign * bound * (beta * y).cos();
        if bound < 1e-18 {
            break;
        }
    }
    0.5 * (a * a - y * y) - 16.0 * a * a / PI.powi(3) * sum
}

/// Flow rate through the duct per unit `g / nu`: White, eq. 3-48 integrated over the section,
/// `Q = 4 b a^3 / 3 [1 - 192 a / (pi^5 b) sum_{i odd} tanh(i pi b / 2a) / i^5]`; summed from
/// the smallest term up (the tail beyond `i = 2e5` is below 1e-22).
#[must_use]
pub fn duct_flow_rate(a: f64, b: f64) -> f64 {
    let sum: f64 = (0..100_000_u64)
        .rev()
        .map(|k| {
            let i = (2 * k + 1) as f64;
            (i * PI * b / (2.0 * a)).tanh() / i.powi(5)
        })
        .sum();
    4.0 * b * a.powi(3) / 3.0 * (1.0 - 192.0 * a / (PI.powi(5) * b) * sum)
}

/// What one duct run measured, each relative to the series solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DuctRun {
    /// Cells across.
    pub n: usize,
    /// Centreline velocity over `g n^2 / (8 nu)` (the plane channel's peak).
    pub centre: f64,
    /// Flow rate (sum of the cell velocities of a cross-section) over `g n^4 / nu`.
    pub flow_rate: f64,
    /// `|u_c - u_c,ref| / u_c,ref`.
    pub centre_error: f64,
    /// `|Q - Q_ref| / Q_ref`.
    pub flow_rate_error: f64,
    /// `sqrt(sum (u - u_ref)^2 / sum u_ref^2)` over the cross-section.
    pub l2_error: f64,
    /// Largest transverse speed over the centreline velocity (zero for the exact solution).
    pub transverse: f64,
}

/// Steady flow in the `n`-cell square duct under `operator`, compared with the series whose
/// walls are `wall_shift` cells inside the lattice's (0 for the half-way walls; 1/2 puts them on
/// the outer cell centres, a deliberately wrong reference).
///
/// # Errors
/// The lattice's refusal of the operator or of the size.
pub fn duct_run(n: usize, operator: Operator3, wall_shift: f64) -> Result<DuctRun, Lbm3Error> {
    const NX: usize = 3; // periodic along the flow: the solution does not depend on x
    let nu = operator.viscosity();
    let h = n as f64;
    // g such that the plane channel of width n would peak at 0.01: the duct flow is
    // unidirectional, so its advection and the lattice's u^2 terms have no divergence and the
    // amplitude only sets the round-off
    let g = 0.01 * 8.0 * nu / (h * h);
    let walls = Walls3 {
        x: AxisBoundary::Periodic,
        y: AxisBoundary::NO_SLIP,
        z: AxisBoundary::NO_SLIP,
    };
    let mut lbm = Lbm3::<f64>::new(NX, n, n, operator, walls, [g, 0.0, 0.0])?;
    // from rest, the slowest transient decays as exp(-nu 2 pi^2 t / n^2) (the duct's first
    // Laplacian eigenvalue): 30 e-folding times leave 1e-13 of the steady state, far below the
    // finest errors (~1e-5)
    let steps = (30.0 * h * h / (2.0 * PI * PI * nu)).ceil() as u64;
    lbm.run(steps);
    let f = lbm.macroscopic();
    let a = 0.5 * h - wall_shift;
    let centre_cell = (n - 1) / 2;
    let unit = g / nu;
    let (mut q, mut num, mut den, mut transverse) = (0.0, 0.0, 0.0, 0.0_f64);
    let mut centre = 0.0;
    for z in 0..n {
        for y in 0..n {
            let (yc, zc) = (y as f64 - 0.5 * (h - 1.0), z as f64 - 0.5 * (h - 1.0));
            let exact = unit * duct_velocity(yc, zc, a, a);
            for x in 0..NX {
                let c = f.index(x, y, z);
                let u = f.ux[c];
                q += u / NX as f64;
                num += (u - exact) * (u - exact);
                den += exact * exact;
                transverse = transverse.max(f.uy[c].abs().max(f.uz[c].abs()));
                if y == centre_cell && z == centre_cell {
                    centre += u / NX as f64;
                }
            }
        }
    }
    let centre_ref = unit * duct_velocity(0.0, 0.0, a, a);
    let q_ref = unit * duct_flow_rate(a, a);
    Ok(DuctRun {
        n,
        centre: centre / (g * h * h / (8.0 * nu)),
        flow_rate: q / (unit * h.powi(4)),
        centre_error: (centre - centre_ref).abs() / centre_ref,
        flow_rate_error: (q - q_ref).abs() / q_ref,
        l2_error: (num / den).sqrt(),
        transverse: transverse / centre_ref,
    })
}

/// The `square-duct` quantities at the three resolutions of `options`: observed orders of the
/// centreline velocity, the flow rate and the profile's L2 error; the finest L2 error against
/// its second-order prediction; the finest errors of the first two against their GCI.
pub(super) fn cases(options: SuiteOptions) -> Vec<Case> {
    duct_cases(options, DUCT_OPERATOR, 0.0)
}

/// [`cases`] for any operator and reference wall shift (see [`duct_run`]).
#[must_use]
pub fn duct_cases(options: SuiteOptions, operator: Operator3, wall_shift: f64) -> Vec<Case> {
    const CASE: &str = "square-duct";
    let ns = duct_resolutions(options);
    let source = format!(
        "{}: steady square-duct flow, Guo force along x, half-way bounce-back walls on y and z, periodic x, \
         n = {} cells across; reference White, Viscous Fluid Flow, eq. 3-48 (cosh series, truncation < 1e-15) \
         and its flow rate{}; observed order ln(e_i/e_i+1)/ln(n_i+1/n_i) >= 1.8 (second order), finest error \
         <= fine-grid GCI of the three grids (Celik et al., J. Fluids Eng. 130, 078001, 2008)",
        path(options),
        list(&ns),
        if wall_shift == 0.0 {
            String::new()
        } else {
            format!(" with the walls moved {wall_shift} cells inwards (deliberately wrong)")
        }
    );
    let b = CaseBuilder {
        suite: SUITE,
        case: CASE,
        source: &source,
    };
    let runs: Result<Vec<DuctRun>, Lbm3Error> = ns
        .iter()
        .map(|&n| duct_run(n, operator, wall_shift))
        .collect();
    let name = label(operator);
    let runs = match runs {
        Ok(r) => r,
        Err(e) => {
            return vec![Case::failed(
                SUITE,
                CASE,
                &format!("order, {name}"),
                super::MIN_ORDER,
                "-",
                &e.to_string(),
            )];
        }
    };
    let column = |f: fn(&DuctRun) -> f64| runs.iter().map(f).collect::<Vec<f64>>();
    let h_ref = ns[2] as f64;
    let a = 0.5 * h_ref - wall_shift;
    let mut out = Vec::new();
    out.extend(order_cases(
        &b,
        &ns,
        &column(|r| r.centre_error),
        &format!("centreline u, {name}"),
    ));
    out.extend(order_cases(
        &b,
        &ns,
        &column(|r| r.flow_rate_error),
        &format!("flow rate, {name}"),
    ));
    out.extend(order_cases(
        &b,
        &ns,
        &column(|r| r.l2_error),
        &format!("profile L2, {name}"),
    ));
    // the profile's finest L2 error against the Richardson prediction from the next coarser
    // grid at the formal order 2, with the GCI's safety factor 1.25 (Roache 1997)
    let l2 = column(|r| r.l2_error);
    let ratio = ns[1] as f64 / ns[2] as f64;
    out.push(b.at_most(
        &format!(
            "profile L2 n={} <= 1.25 e(n={}) ({}/{})^2, {name}",
            ns[2], ns[1], ns[1], ns[2]
        ),
        GCI_SAFETY_FACTOR * l2[1] * ratio * ratio,
        l2[2],
        "-",
    ));
    // the normalised references at the finest grid (the walls' shift scales with it)
    let centre_ref = duct_velocity(0.0, 0.0, a, a) / (h_ref * h_ref / 8.0);
    let q_ref = duct_flow_rate(a, a) / h_ref.powi(4);
    out.push(gci_case(
        &b,
        &ns,
        &column(|r| r.centre),
        centre_ref,
        &format!("centreline u, {name}"),
    ));
    out.push(gci_case(
        &b,
        &ns,
        &column(|r| r.flow_rate),
        q_ref,
        &format!("flow rate, {name}"),
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_series_has_the_published_square_duct_figures() {
        // Shah & London, Laminar Flow Forced Convection in Ducts (1978): square duct, Darcy
        // f Re_Dh = 56.91 and u_max / u_mean = 2.0962. With a = b = 1, D_h = 2, the mean
        // velocity is Q / 4 and f Re = 8 / u_mean (per unit g / nu).
        let q = duct_flow_rate(1.0, 1.0);
        let mean = q / 4.0;
        assert!((8.0 / mean - 56.91).abs() < 0.01, "f Re = {}", 8.0 / mean);
        let ratio = duct_velocity(0.0, 0.0, 1.0, 1.0) / mean;
        assert!((ratio - 2.0962).abs() < 1e-4, "u_max / u_mean = {ratio}");
    }

    #[test]
    fn the_series_solves_the_poisson_problem_with_zero_walls() {
        // -(u_yy + u_zz) = 1 inside (fourth-order differences), u = 0 on the walls
        let (a, b, d) = (1.0, 1.0, 1e-2);
        let u = |y: f64, z: f64| duct_velocity(y, z, a, b);
        for (y, z) in [(0.0, 0.0), (0.3, -0.5), (0.8, 0.1), (-0.6, 0.7)] {
            let second = |f: &dyn Fn(f64) -> f64| {
                (-f(2.0 * d) + 16.0 * f(d) - 30.0 * f(0.0) + 16.0 * f(-d) - f(-2.0 * d))
                    / (12.0 * d * d)
            };
            let lap = second(&|s| u(y + s, z)) + second(&|s| u(y, z + s));
            assert!((lap + 1.0).abs() < 1e-6, "({y}, {z}): {lap}");
        }
        for s in [-0.9, -0.2, 0.0, 0.5] {
            assert!(u(a, s).abs() < 1e-15);
            assert!(u(s, 0.999_999 * b).abs() < 1e-6);
        }
    }

    #[test]
    fn the_flow_rate_is_the_integral_of_the_velocity() {
        // midpoint rule on 400 x 400 cells of the section: error ~ (h^2 / 24) |u''| ~ 1e-6
        let m = 400;
        let h = 2.0 / m as f64;
        let mut q = 0.0;
        for j in 0..m {
            for k in 0..m {
                let (y, z) = (-1.0 + (j as f64 + 0.5) * h, -1.0 + (k as f64 + 0.5) * h);
                q += duct_velocity(y, z, 1.0, 1.0) * h * h;
            }
        }
        let exact = duct_flow_rate(1.0, 1.0);
        assert!((q - exact).abs() < 1e-5 * exact, "{q} vs {exact}");
    }
}
