//! Multi-direct forcing: the force density that makes the fluid move with the markers.
//!
//! With Guo's forcing the lattice velocity of a step with force density `f` is
//! `u = (sum_i f_i c_i + f dt / 2) / rho` (Guo, Zheng & Shi, PRE 65, 2002; the `Fields`
//! velocity of [`crate::lbm`]), so adding `f` to a step changes the velocity by
//! `f / (2 rho)` (dt = 1). Given the velocity `u*` of the step before any immersed-boundary
//! force, direct forcing seeks marker forces `F` (per unit length, on the fluid) with
//!
//! ```text
//! I[u* + S F / (2 rho)] = U_body        (no slip at every marker)
//! ```
//!
//! Multi-direct forcing (Wang, Fan & Luo, J. Comput. Phys. 227, 2008; Kang & Hassan,
//! Int. J. Numer. Meth. Fluids 66, 2011) iterates
//! `F += omega 2 rho (U_body - I u)`, `u += S(dF) / (2 rho)`: the error at the markers obeys
//! `e <- (1 - omega M) e` with `M = I (1/(2 rho)) S (2 rho)`. For markers about a cell apart
//! on a curve whose parts lie farther apart than the kernel's width, the largest eigenvalue of
//! `M` is that of a uniform slip, the kernel's sum of squares `C` (3/8 for the 4-point kernel,
//! exactly for a straight line one cell apart): with the plain scheme (omega = 1) a uniform slip
//! falls by `1 - C` = 5/8 per iteration (0.095 after 5), and the iteration is stable for
//! `0 < omega < 2 / C` (a curve folded onto itself within the kernel's width can need less).
//! The slip near a finite body's tips decays more slowly (smaller eigenvalues of `M`).
//! [`ForcingScheme::ConjugateResidual`] solves the same system by conjugate residuals at the
//! same cost per iteration (one spreading and one interpolation); it minimises the
//! quadrature-weighted 2-norm of the no-slip error over the Krylov space, so that norm never
//! grows, and it removes a uniform slip in one iteration.

use super::{IbmError, Transfer};

/// The most forcing iterations one call may ask for.
pub const MAX_ITERATIONS: usize = 10_000;

/// The fluid density the velocity correction `f / (2 rho)` uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Density<'a> {
    /// One density everywhere (lattice units; 1 for the incompressible limit).
    Uniform(f64),
    /// The lattice's density field (`nx * ny`, row-major).
    Field(&'a [f64]),
}

/// How the forcing iterations update the marker forces.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ForcingScheme {
    /// Wang, Fan & Luo's multi-direct forcing with over-relaxation `relaxation` (1: the
    /// published scheme; stable for `0 < relaxation < 2 / C`, `C` the kernel's
    /// [`super::DeltaKernel::sum_of_squares`], for markers about a cell apart).
    MultiDirect { relaxation: f64 },
    /// The same linear system by conjugate residuals.
    ConjugateResidual,
}

impl Default for ForcingScheme {
    fn default() -> Self {
        Self::MultiDirect { relaxation: 1.0 }
    }
}

/// What the forcing found.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectForcing {
    /// Force density on the fluid at each cell the markers touch, in the order of
    /// [`Transfer::cells`] (lattice units; zero elsewhere): what Guo's forcing adds to the
    /// step. Sparse, because a full-grid field would be written and zeroed every lattice step
    /// for the few hundred cells under the body.
    pub fluid_force_density: Vec<[f64; 2]>,
    /// Hydrodynamic force per unit length on the body at each marker (lattice units): minus
    /// the marker force spread onto the fluid, so that the fluid's total force
    /// `sum_x f` is `-sum_k body_force_per_length_k ds` (Newton's third law).
    pub body_force_per_length: Vec<[f64; 2]>,
    /// Largest no-slip error `|U_body - I u*|` over the markers before any forcing.
    pub initial_no_slip_error: f64,
    /// Largest no-slip error `|U_body - I u|` over the markers after each iteration.
    pub no_slip_error: Vec<f64>,
    /// Root mean square (over the markers) no-slip error after each iteration.
    pub no_slip_error_rms: Vec<f64>,
}

/// The immersed-boundary force of one lattice step by direct forcing.
///
/// `ux`, `uy`: the velocity before any immersed-boundary force (row-major, `nx * ny`);
/// `body_velocity`: the velocity each marker must have; `iterations`: forcing iterations (0
/// gives no force and reports the initial error).
///
/// # Errors
/// [`IbmError::LengthMismatch`] for slices of the wrong length; [`IbmError::InvalidParameter`]
/// for a density that is not positive and finite at a touched cell, a non-finite body
/// velocity, a relaxation outside `(0, 2 / C)` or more than [`MAX_ITERATIONS`] iterations.
pub fn multi_direct_forcing(
    transfer: &Transfer,
    ux: &[f64],
    uy: &[f64],
    density: Density<'_>,
    body_velocity: &[[f64; 2]],
    iterations: usize,
    scheme: ForcingScheme,
) -> Result<DirectForcing, IbmError> {
    transfer.check_field("ux", ux.len())?;
    transfer.check_field("uy", uy.len())?;
    if body_velocity.len() != transfer.len() {
        return Err(IbmError::LengthMismatch {
            what: "body velocity",
            expected: transfer.len(),
            actual: body_velocity.len(),
        });
    }
    let relaxation = match scheme {
        ForcingScheme::MultiDirect { relaxation } => Some(relaxation),
        ForcingScheme::ConjugateResidual => None,
    };
    check_forcing(body_velocity, iterations, transfer.kernel(), relaxation)?;
    if let Density::Field(field) = density {
        transfer.check_field("density", field.len())?;
    }
    let cells = transfer.cells();
    // 1 / (2 rho) on the touched cells
    let mut half_inv_rho = Vec::with_capacity(cells.len());
    for &c in cells {
        let rho = match density {
            Density::Uniform(rho) => rho,
            Density::Field(field) => field[c],
        };
        if !(rho.is_finite() && rho > 0.0) {
            return Err(IbmError::InvalidParameter {
                name: "rho",
                value: rho,
                expected: "positive and finite at every cell the markers touch",
            });
        }
        half_inv_rho.push(0.5 / rho);
    }
    let mut state = State {
        transfer,
        half_inv_rho,
        velocity: cells.iter().map(|&c| [ux[c], uy[c]]).collect(),
        force_density: vec![[0.0; 2]; cells.len()],
        marker_force: vec![[0.0; 2]; transfer.len()],
        body_velocity,
        scratch: vec![[0.0; 2]; cells.len()],
    };
    let (initial_no_slip_error, _) = state.no_slip_error();
    let (mut max_errors, mut rms_errors) = (Vec::new(), Vec::new());
    match scheme {
        ForcingScheme::MultiDirect { relaxation } => {
            state.multi_direct(relaxation, iterations, &mut max_errors, &mut rms_errors);
        }
        ForcingScheme::ConjugateResidual => {
            state.conjugate_residual(iterations, &mut max_errors, &mut rms_errors);
        }
    }
    Ok(DirectForcing {
        fluid_force_density: state.force_density,
        body_force_per_length: state.marker_force.iter().map(|f| [-f[0], -f[1]]).collect(),
        initial_no_slip_error,
        no_slip_error: max_errors,
        no_slip_error_rms: rms_errors,
    })
}

/// The checks the 2D and the 3D forcing share, in this order: finite body velocities, at
/// most [`MAX_ITERATIONS`] iterations, and a multi-direct relaxation (where the scheme has one)
/// inside its stable range `(0, 2 / C)`.
pub(crate) fn check_forcing<const D: usize>(
    body_velocity: &[[f64; D]],
    iterations: usize,
    kernel: super::DeltaKernel,
    relaxation: Option<f64>,
) -> Result<(), IbmError> {
    if let Some(bad) = body_velocity.iter().flatten().find(|v| !v.is_finite()) {
        return Err(IbmError::InvalidParameter {
            name: "body velocity",
            value: *bad,
            expected: "finite (lattice units)",
        });
    }
    if iterations > MAX_ITERATIONS {
        return Err(IbmError::InvalidParameter {
            name: "iterations",
            value: iterations as f64,
            expected: "at most MAX_ITERATIONS (a few suffice)",
        });
    }
    let stable = 2.0 / kernel.sum_of_squares();
    if let Some(relaxation) = relaxation
        && !(relaxation > 0.0 && relaxation < stable)
    {
        return Err(IbmError::InvalidParameter {
            name: "relaxation",
            value: relaxation,
            expected: "in (0, 2 / C) (C: the kernel's sum of squares; 1 is Wang et al.'s)",
        });
    }
    Ok(())
}

/// The forcing's working set, on the touched cells only.
struct State<'a> {
    transfer: &'a Transfer,
    half_inv_rho: Vec<f64>,
    /// Velocity with the force so far, `u* + f / (2 rho)`.
    velocity: Vec<[f64; 2]>,
    /// Force density on the fluid so far.
    force_density: Vec<[f64; 2]>,
    /// Marker force per unit length on the fluid so far.
    marker_force: Vec<[f64; 2]>,
    body_velocity: &'a [[f64; 2]],
    scratch: Vec<[f64; 2]>,
}

impl State<'_> {
    fn interpolate(&self, field: &[[f64; 2]], k: usize) -> [f64; 2] {
        self.transfer.stencil(k).fold([0.0; 2], |[a, b], &(c, w)| {
            let v = field[c as usize];
            [a + w * v[0], b + w * v[1]]
        })
    }

    /// The no-slip error `U_body - I u` at every marker.
    fn residual(&self) -> Vec<[f64; 2]> {
        (0..self.transfer.len())
            .map(|k| {
                let u = self.interpolate(&self.velocity, k);
                [
                    self.body_velocity[k][0] - u[0],
                    self.body_velocity[k][1] - u[1],
                ]
            })
            .collect()
    }

    /// (max, rms) of the no-slip error over the markers.
    fn no_slip_error(&self) -> (f64, f64) {
        let r = self.residual();
        norms(&r)
    }

    /// Spreads `dF` into `scratch` (force density on the touched cells).
    fn spread_scratch(&mut self, marker_force: &[[f64; 2]]) {
        self.scratch.fill([0.0; 2]);
        self.transfer.spread_local(marker_force, &mut self.scratch);
    }

    /// Adds `scale` times `density` to the force and its velocity change `/(2 rho)`.
    fn add_force_density(&mut self, density: &[[f64; 2]], scale: f64) {
        for ((f, u), (d, h)) in self
            .force_density
            .iter_mut()
            .zip(&mut self.velocity)
            .zip(density.iter().zip(&self.half_inv_rho))
        {
            for a in 0..2 {
                f[a] += scale * d[a];
                u[a] += scale * d[a] * h;
            }
        }
    }

    /// Wang, Fan & Luo 2008 (over-relaxed): `dF = omega 2 rho (U - I u)`, the factor 2 from
    /// Guo's half-force velocity.
    fn multi_direct(
        &mut self,
        relaxation: f64,
        iterations: usize,
        max_errors: &mut Vec<f64>,
        rms_errors: &mut Vec<f64>,
    ) {
        // 2 rho at each marker: the density interpolated and normalised by the weight the
        // marker keeps (so that a marker near a closed edge sees the local density)
        let rho_cells: Vec<f64> = self.half_inv_rho.iter().map(|h| 0.5 / h).collect();
        let two_rho: Vec<f64> = (0..self.transfer.len())
            .map(|k| {
                let kept = self.transfer.kept_weight(k);
                let rho = self.transfer.interpolate_local(&rho_cells, k);
                if kept > 0.0 { 2.0 * rho / kept } else { 2.0 }
            })
            .collect();
        let mut residual = self.residual();
        for _ in 0..iterations {
            let delta: Vec<[f64; 2]> = residual
                .iter()
                .zip(&two_rho)
                .map(|(r, t)| [relaxation * t * r[0], relaxation * t * r[1]])
                .collect();
            for (f, d) in self.marker_force.iter_mut().zip(&delta) {
                f[0] += d[0];
                f[1] += d[1];
            }
            self.spread_scratch(&delta);
            let spread = std::mem::take(&mut self.scratch);
            self.add_force_density(&spread, 1.0);
            self.scratch = spread;
            residual = self.residual();
            let (max, rms) = norms(&residual);
            max_errors.push(max);
            rms_errors.push(rms);
        }
    }

    /// `M p = I(S p / (2 rho))` (velocity change at the markers of marker forces `p`),
    /// returned with `S p` on the touched cells.
    fn apply(&mut self, p: &[[f64; 2]]) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        self.spread_scratch(p);
        let sp = self.scratch.clone();
        let du: Vec<[f64; 2]> = sp
            .iter()
            .zip(&self.half_inv_rho)
            .map(|(f, h)| [f[0] * h, f[1] * h])
            .collect();
        let mp = (0..self.transfer.len())
            .map(|k| self.interpolate(&du, k))
            .collect();
        (mp, sp)
    }

    /// Conjugate residuals on `M F = U_body - I u*` (Saad, Iterative Methods for Sparse Linear
    /// Systems, 2nd ed., 2003, sec. 6.8). `M` is self-adjoint and positive semi-definite in
    /// the marker inner product `sum_k ds a_k . b_k` (spreading is interpolation's adjoint);
    /// ds is uniform, so the plain dot product serves.
    fn conjugate_residual(
        &mut self,
        iterations: usize,
        max_errors: &mut Vec<f64>,
        rms_errors: &mut Vec<f64>,
    ) {
        let mut r = self.residual();
        let (mut mr, mut sr) = self.apply(&r);
        let (mut p, mut mp, mut sp) = (r.clone(), mr.clone(), sr.clone());
        let mut r_mr = dot(&r, &mr);
        let mut converged = false;
        for _ in 0..iterations {
            let mp_mp = dot(&mp, &mp);
            // a zero residual (or one in M's null space) cannot be reduced further
            if !converged && r_mr > 0.0 && mp_mp > 0.0 {
                let alpha = r_mr / mp_mp;
                for ((f, pk), (rk, mpk)) in self
                    .marker_force
                    .iter_mut()
                    .zip(&p)
                    .zip(r.iter_mut().zip(&mp))
                {
                    for a in 0..2 {
                        f[a] += alpha * pk[a];
                        rk[a] -= alpha * mpk[a];
                    }
                }
                self.add_force_density(&sp, alpha);
                (mr, sr) = self.apply(&r);
                let r_mr_next = dot(&r, &mr);
                let beta = if r_mr > 0.0 { r_mr_next / r_mr } else { 0.0 };
                for ((pk, mpk), (rk, mrk)) in p.iter_mut().zip(&mut mp).zip(r.iter().zip(&mr)) {
                    for a in 0..2 {
                        pk[a] = rk[a] + beta * pk[a];
                        mpk[a] = mrk[a] + beta * mpk[a];
                    }
                }
                for (spk, srk) in sp.iter_mut().zip(&sr) {
                    for a in 0..2 {
                        spk[a] = srk[a] + beta * spk[a];
                    }
                }
                r_mr = r_mr_next;
            } else {
                converged = true;
            }
            // report the true error of the accumulated force, not the recursive residual
            let (max, rms) = self.no_slip_error();
            max_errors.push(max);
            rms_errors.push(rms);
        }
    }
}

fn dot(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| x[0] * y[0] + x[1] * y[1])
        .sum()
}

fn norms(r: &[[f64; 2]]) -> (f64, f64) {
    let max = r.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
    let rms = if r.is_empty() {
        0.0
    } else {
        (dot(r, r) / r.len() as f64).sqrt()
    };
    (max, rms)
}
