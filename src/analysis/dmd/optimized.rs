//! Optimized DMD by variable projection (Askham & Kutz 2018, "Variable projection methods for
//! an optimized dynamic mode decomposition", SIAM J. Appl. Dyn. Syst. 17:380; "A&K" below).
//!
//! The frames x(t_k), k < M, at any strictly increasing times, are fitted by a sum of r
//! exponentials: X^T ≈ Φ(α) B with Φ(α)_kj = exp(α_j (t_k - t_0)), α_j = growth + i 2π f the
//! continuous-time eigenvalues. B is eliminated, B = Φ(α)^+ X^T, and the
//! projected residual ρ(α) = (I - Φ Φ^+) X^T is minimised over α alone by Levenberg–Marquardt
//! with the Golub–Pereyra Jacobian (A&K Algorithm 1 and their `varpro2`, which PyDMD's `BOPDMD`
//! follows step for step).
//!
//! Big fields are fitted in the span of their r leading POD modes, as BOP-DMD does: with the
//! frame Gram matrix K = X^T X = V Σ² V^T of the method of snapshots (one pass over the data,
//! shared with the exact DMD), U_r^T X = Σ_r V_r^T, so the fitted data are the M × r matrix
//! Y = V_r Σ_r and the full data are not read again. The modes are U_r w_j = X V_r Σ_r^-1 w_j,
//! formed only on request ([`OptimizedDmd::modes`]).
//!
//! The start is exact DMD's eigenvalues ln λ / Δt (Tu et al. 2014, from the same K) when the
//! times step uniformly, and the trapezoidal-rule estimate (PyDMD's `_initialize_alpha`) when
//! they do not; or eigenvalues the caller gives.

use super::{DmdError, DmdOptions, RankChoice, RankSelection};
use faer::linalg::solvers::SolveLstsq;
use faer::{Mat, Side, c64};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::TAU;

/// Default stop: an accepted step changed ||ρ|| by less than this relative amount. Near the
/// optimum the change is quadratic in the distance to it, so 1e-10 leaves α within about
/// sqrt(2e-10) ||ρ|| / ||∂ρ/∂α|| of the optimum (measured: 5e-10 relative from PyDMD's fit
/// stopped at 1e-12, tests/dmd_optimized.rs).
pub const OPTIMIZED_DMD_TOLERANCE: f64 = 1e-10;
/// Default cap on accepted Levenberg–Marquardt steps (`varpro2` uses 30; the fits of
/// tests/dmd_optimized.rs take 1 to 5).
pub const OPTIMIZED_DMD_MAX_ITERATIONS: usize = 100;
/// `varpro2`'s damping rule: start at λ = 1; a rejected step doubles λ, at most 52 times
/// (λ then exceeds 4e15, a step far below round-off).
const INITIAL_DAMPING: f64 = 1.0;
const DAMPING_RAISE: f64 = 2.0;
const MAX_DAMPING_RAISES: usize = 52;
/// Levenberg–Marquardt column scales clamp ||J_i|| into [1e-6, 1] (`varpro2`).
const SCALE_MIN: f64 = 1e-6;
/// A change of ||ρ|| below `ROUND_OFF_FACTOR · ε · ||Y||` cannot be resolved by evaluating
/// ρ = Y - Φ B in f64: the fit is exact to round-off.
const ROUND_OFF_FACTOR: f64 = 64.0;
/// |Im α| below this fraction of the largest |α| is round-off (see [`fit_stack`]): a
/// frequency that small is round-off of the fit, not resolved by any record.
const REAL_EIGENVALUE: f64 = 1e-10;
/// Times step uniformly (exact DMD applies) when every step is within this fraction of the
/// mean step: recorded times carry float round-off, not jitter of this size.
const UNIFORM_STEP: f64 = 1e-6;

/// Options of [`optimized_dmd`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimizedDmdOptions {
    /// Remove each point's temporal mean first (see [`DmdOptions::subtract_mean`]: kept, the
    /// mean is the mode at α = 0).
    pub subtract_mean: bool,
    /// The number of exponentials r, which is also the POD rank the data are projected on.
    pub rank: RankChoice,
    /// Stop when an accepted step changes ||ρ|| by less than this fraction, or the
    /// Gauss–Newton model promises less ([`OPTIMIZED_DMD_TOLERANCE`]).
    pub tolerance: f64,
    /// At most this many accepted steps ([`OPTIMIZED_DMD_MAX_ITERATIONS`]).
    pub max_iterations: usize,
    /// Start from these α [1/s] (r of them) instead of exact DMD's.
    #[serde(skip)]
    pub initial_alpha: Option<Vec<c64>>,
}

impl Default for OptimizedDmdOptions {
    fn default() -> Self {
        let exact = DmdOptions::default();
        Self {
            subtract_mean: exact.subtract_mean,
            rank: exact.rank,
            tolerance: OPTIMIZED_DMD_TOLERANCE,
            max_iterations: OPTIMIZED_DMD_MAX_ITERATIONS,
            initial_alpha: None,
        }
    }
}

/// Where the iteration started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Initialisation {
    /// ln λ / Δt of exact DMD at the same rank (uniform times).
    ExactDmd,
    /// Eigenvalues of the projected trapezoidal-rule operator (non-uniform times, or exact DMD
    /// unusable: a zero eigenvalue or too low a rank without the last frame).
    TrapezoidalRule,
    /// [`OptimizedDmdOptions::initial_alpha`].
    Given,
}

/// Why the iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum StopReason {
    /// The relative change of ||ρ||, made or promised, fell below the tolerance (converged).
    ResidualChange,
    /// The change the Gauss–Newton model promises is below the round-off of ||ρ|| (converged;
    /// noise-free data end here).
    RoundOff,
    /// No damping reduced ||ρ|| although the model promised a reduction (not converged).
    NoDescent,
    /// The iteration cap (not converged).
    MaxIterations,
}

/// A continuous-time eigenvalue α = growth + i 2π f.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Eigenvalue {
    pub frequency_hz: f64,
    pub growth_rate_1_s: f64,
}

impl Eigenvalue {
    pub fn from_alpha(alpha: c64) -> Self {
        Self {
            frequency_hz: alpha.im / TAU,
            growth_rate_1_s: alpha.re,
        }
    }

    pub fn alpha(&self) -> c64 {
        c64::new(self.growth_rate_1_s, TAU * self.frequency_hz)
    }
}

/// One optimized-DMD mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OptimizedDmdMode {
    /// Im α / 2π.
    pub frequency_hz: f64,
    /// Re α (negative: decaying).
    pub growth_rate_1_s: f64,
    /// ||B_j||: the mode's weight in the first frame (field units × sqrt(points)), like
    /// [`super::DmdMode::amplitude`]; the mode's phase is in its shape.
    pub amplitude: f64,
    /// amplitude / sqrt(points).
    pub amplitude_rms: f64,
    /// 1-based rank of the mode's group (a real mode or a conjugate pair) by the energy over
    /// the record, ||B_j||² Σ_k exp(2 Re α_j (t_k - t_0)).
    pub energy_rank: usize,
    /// Index of the complex-conjugate partner in [`OptimizedDmd::modes`] (adjacent), if any.
    pub conjugate: Option<usize>,
}

/// The fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimizedDmd {
    pub frames: usize,
    pub points: usize,
    pub subtract_mean: bool,
    /// t_0: amplitudes refer to this time.
    pub start_s: f64,
    /// The step when the times are uniform.
    pub uniform_dt_s: Option<f64>,
    /// Singular values of the whole stack X (all M frames), descending.
    pub singular_values: Vec<f64>,
    pub rank: RankSelection,
    pub initialisation: Initialisation,
    /// The starting eigenvalue of each entry of `modes`.
    pub initial: Vec<Eigenvalue>,
    /// Sorted as [`super::Dmd::modes`]: groups by amplitude descending, conjugate pairs
    /// adjacent (positive frequency first).
    pub modes: Vec<OptimizedDmdMode>,
    /// Accepted Levenberg–Marquardt steps.
    pub iterations: usize,
    pub converged: bool,
    pub stop: StopReason,
    /// ||Y - Φ B||_F / ||Y||_F: the objective, in the POD subspace.
    pub residual: f64,
    /// ||X - X_fit||_F / ||X||_F over the full data: the subspace's residual plus the
    /// discarded POD energy, sqrt((||ρ||² + Σ_{k≥r} σ_k²) / Σ σ_k²).
    pub reconstruction_error: f64,
    /// Φ_j = Σ_k x_k C[k, j]: column j at `j * frames..`.
    #[serde(skip)]
    coefficients: Vec<c64>,
}

/// Why an optimized DMD (or BOP-DMD) could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimizedDmdError {
    #[error(transparent)]
    Dmd(#[from] DmdError),
    #[error("optimized DMD: {frames} frames but {times} times")]
    TimesMismatch { frames: usize, times: usize },
    #[error("optimized DMD: time {index} is not finite ({value} s)")]
    TimeNotFinite { index: usize, value: f64 },
    #[error("optimized DMD: the times must increase; t[{index}] = {value} s follows {previous} s")]
    TimesNotIncreasing {
        index: usize,
        previous: f64,
        value: f64,
    },
    #[error("optimized DMD: rank {rank} needs at least {needed} frames (rank + 2), got {frames}")]
    TooFewFramesForRank {
        rank: usize,
        frames: usize,
        needed: usize,
    },
    #[error("optimized DMD: the tolerance must lie in [0, 1), got {0}")]
    InvalidTolerance(f64),
    #[error("optimized DMD: {given} initial eigenvalues for rank {rank}")]
    InitialCount { given: usize, rank: usize },
    #[error("optimized DMD: initial eigenvalue {index} is not finite ({value})")]
    InitialNotFinite { index: usize, value: c64 },
    #[error(
        "optimized DMD: the exponentials at the initial eigenvalues cannot be fitted \
         (they overflow, or the data are zero)"
    )]
    Start,
    #[error("optimized DMD: the {what} failed: {detail}")]
    LinearAlgebra { what: &'static str, detail: String },
    #[error("BOP-DMD: at least 2 trials are needed, got {0}")]
    TooFewTrials(usize),
    #[error("BOP-DMD: the fraction of frames per trial must lie in (0, 1), got {0}")]
    InvalidFraction(f64),
    #[error(
        "BOP-DMD: {subset} of {frames} frames per trial: rank {rank} needs {needed} and a \
         trial fewer than all"
    )]
    SubsetSize {
        subset: usize,
        frames: usize,
        rank: usize,
        needed: usize,
    },
    #[error("BOP-DMD: only {fitted} of {trials} trials could be fitted")]
    TrialsFailed { fitted: usize, trials: usize },
}

/// The problem in the POD subspace, shared with bagging.
pub(super) struct Projected {
    /// Y = V_r Σ_r (M × r).
    pub y: Mat<c64>,
    /// t_k - t_0.
    pub t: Vec<f64>,
}

/// The result of [`varpro`]: α, B (r × columns of Y) in the solver's order.
pub(super) struct Fit {
    pub alpha: Vec<c64>,
    pub b: Mat<c64>,
    pub iterations: usize,
    pub residual: f64,
    pub residual_sq: f64,
    pub converged: bool,
    pub stop: StopReason,
}

/// Optimized DMD of `frames` (each a snapshot of equal length) taken at `times_s`.
pub fn optimized_dmd<T: Copy + Into<f64> + Sync>(
    frames: &[&[T]],
    times_s: &[f64],
    options: &OptimizedDmdOptions,
) -> Result<OptimizedDmd, OptimizedDmdError> {
    fit_stack(frames, times_s, options).map(|(dmd, _, _)| dmd)
}

/// [`optimized_dmd`], also returning the projected problem and the fitted α in the order of
/// the returned modes (the reference of the bagging trials).
pub(super) fn fit_stack<T: Copy + Into<f64> + Sync>(
    frames: &[&[T]],
    times_s: &[f64],
    options: &OptimizedDmdOptions,
) -> Result<(OptimizedDmd, Projected, Vec<c64>), OptimizedDmdError> {
    let exact_options = DmdOptions {
        subtract_mean: options.subtract_mean,
        rank: options.rank,
        hankel_delays: 1,
    };
    // frame count, shapes and the rank rule, as exact DMD checks them (dt is checked below)
    let shape = super::validate(frames, 1.0, &exact_options)?;
    let m = shape.frames;
    check_times(times_s, m)?;
    if !(0.0..1.0).contains(&options.tolerance) {
        return Err(OptimizedDmdError::InvalidTolerance(options.tolerance));
    }
    let mean = super::scan(frames, options.subtract_mean)?;
    let k = super::frame_gram(frames, mean.as_deref());
    let trace: f64 = (0..m).map(|i| k[i * m + i]).sum();
    if !trace.is_finite() {
        return Err(DmdError::GramOverflow.into());
    }
    if trace <= 0.0 {
        return Err(DmdError::DegenerateStack { detail: "" }.into());
    }

    // K = V Σ² V^T (faer sorts ascending; we want descending)
    let evd = Mat::<f64>::from_fn(m, m, |i, j| k[i * m + j])
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| linalg("Gram matrix's eigen-decomposition", e))?;
    let count = shape.rows.min(m);
    let sigma_sq: Vec<f64> = (0..count).map(|i| evd.S()[m - 1 - i].max(0.0)).collect();
    let tol = sigma_sq[0] * m as f64 * super::ROUND_OFF_FACTOR * f64::EPSILON;
    let numerical_rank = sigma_sq.iter().take_while(|&&s| s > tol).count();
    let sigma: Vec<f64> = sigma_sq.iter().map(|s| s.sqrt()).collect();
    let rank = super::select_rank(&sigma, numerical_rank, shape.rows, m, options.rank)?;
    let r = rank.rank;
    // with M = r + 1 frames the r² amplitudes and r eigenvalues fit the M r values exactly:
    // one more frame leaves a residual to minimise
    if m < r + 2 {
        return Err(OptimizedDmdError::TooFewFramesForRank {
            rank: r,
            frames: m,
            needed: r + 2,
        });
    }
    let v = |i: usize, j: usize| evd.U()[(i, m - 1 - j)];
    let projected = Projected {
        y: Mat::<c64>::from_fn(m, r, |i, j| c64::new(v(i, j) * sigma[j], 0.0)),
        t: times_s.iter().map(|t| t - times_s[0]).collect(),
    };

    let uniform_dt_s = uniform_step(times_s);
    let (initialisation, alpha0) = match &options.initial_alpha {
        Some(given) => {
            if given.len() != r {
                return Err(OptimizedDmdError::InitialCount {
                    given: given.len(),
                    rank: r,
                });
            }
            (Initialisation::Given, given.clone())
        }
        None => match uniform_dt_s.and_then(|dt| exact_dmd_alpha(&k, m, r, dt)) {
            Some(alpha) => (Initialisation::ExactDmd, alpha),
            None => (
                Initialisation::TrapezoidalRule,
                trapezoid_alpha(&projected)?,
            ),
        },
    };
    drop(k);
    if let Some((index, &value)) = alpha0
        .iter()
        .enumerate()
        .find(|(_, a)| !a.re.is_finite() || !a.im.is_finite())
    {
        return Err(OptimizedDmdError::InitialNotFinite { index, value });
    }

    let fit = varpro(
        &projected.y,
        &projected.t,
        &alpha0,
        options.tolerance,
        options.max_iterations,
    )?;

    // the complex iteration leaves a real α of real data with an imaginary part of
    // round-off; one below REAL_EIGENVALUE of the largest rate (or of 1 / span) is made real
    // so that it is not paired with a conjugate
    let scale = fit
        .alpha
        .iter()
        .map(|a| a.norm())
        .fold(1.0 / projected.t[m - 1], f64::max);
    let fitted_alpha: Vec<c64> = fit
        .alpha
        .iter()
        .map(|&a| {
            if a.im.abs() <= REAL_EIGENVALUE * scale {
                c64::new(a.re, 0.0)
            } else {
                a
            }
        })
        .collect();

    // b_j = ||B_j||, w_j = B_j^T / b_j, so that x_k ≈ Σ_j (U_r w_j) b_j exp(α_j t_k)
    let b: Vec<f64> = (0..r)
        .map(|j| (0..r).map(|c| fit.b[(j, c)].norm_sqr()).sum::<f64>().sqrt())
        .collect();
    let groups = super::pair_and_sort(
        &fitted_alpha,
        &b.iter().map(|&x| c64::new(x, 0.0)).collect::<Vec<_>>(),
    );
    let energy = |j: usize| {
        let growth = fitted_alpha[j].re;
        b[j] * b[j]
            * projected
                .t
                .iter()
                .map(|t| (2.0 * growth * t).exp())
                .sum::<f64>()
    };
    let group_rank = rank_groups(&groups, energy);
    let sqrt_points = (shape.points as f64).sqrt();
    let (mut order, mut modes) = (Vec::with_capacity(r), Vec::with_capacity(r));
    for (g, members) in groups.iter().enumerate() {
        for (within, &j) in members.iter().enumerate() {
            let slot = order.len();
            let e = Eigenvalue::from_alpha(fitted_alpha[j]);
            modes.push(OptimizedDmdMode {
                frequency_hz: e.frequency_hz,
                growth_rate_1_s: e.growth_rate_1_s,
                amplitude: b[j],
                amplitude_rms: b[j] / sqrt_points,
                energy_rank: group_rank[g],
                conjugate: (members.len() == 2).then_some(if within == 0 {
                    slot + 1
                } else {
                    slot - 1
                }),
            });
            order.push(j);
        }
    }

    // U_r w = X V_r Σ_r^-1 w: C[k, j] = Σ_l V[k, l] w_l / σ_l
    let mut coefficients = vec![c64::new(0.0, 0.0); m * r];
    for (column, &j) in coefficients.chunks_exact_mut(m).zip(&order) {
        if b[j] > 0.0 {
            for (kk, c) in column.iter_mut().enumerate() {
                *c = (0..r)
                    .map(|l| fit.b[(j, l)] * (v(kk, l) / (sigma[l] * b[j])))
                    .sum();
            }
        }
    }

    let captured: f64 = sigma_sq[..r].iter().sum();
    let reconstruction_error = ((fit.residual_sq + (trace - captured).max(0.0)) / trace).sqrt();
    let alpha: Vec<c64> = order.iter().map(|&j| fitted_alpha[j]).collect();
    let dmd = OptimizedDmd {
        frames: m,
        points: shape.points,
        subtract_mean: options.subtract_mean,
        start_s: times_s[0],
        uniform_dt_s,
        singular_values: sigma,
        rank,
        initialisation,
        initial: order
            .iter()
            .map(|&j| Eigenvalue::from_alpha(alpha0[j]))
            .collect(),
        modes,
        iterations: fit.iterations,
        converged: fit.converged,
        stop: fit.stop,
        residual: fit.residual,
        reconstruction_error,
        coefficients,
    };
    Ok((dmd, projected, alpha))
}

impl OptimizedDmd {
    /// The modes U_r w_j (unit 2-norm, `points` complex values each) of the modes at
    /// `indices` into [`OptimizedDmd::modes`]; `frames` must be the analysed stack.
    pub fn modes<T: Copy + Into<f64> + Sync>(
        &self,
        frames: &[&[T]],
        indices: &[usize],
    ) -> Result<Vec<Vec<c64>>, OptimizedDmdError> {
        super::check_mode_request(
            frames,
            indices,
            [self.frames, self.points],
            self.modes.len(),
        )?;
        let mean = super::scan(frames, self.subtract_mean)?;
        let m = self.frames;
        Ok(indices
            .par_iter()
            .map(|&j| {
                let c = &self.coefficients[j * m..(j + 1) * m];
                let mut phi = vec![c64::new(0.0, 0.0); self.points];
                for (frame, &ck) in frames.iter().zip(c) {
                    for (p, (out, &x)) in phi.iter_mut().zip(frame.iter()).enumerate() {
                        let x: f64 = x.into();
                        *out += ck * (x - mean.as_ref().map_or(0.0, |mu| mu[p]));
                    }
                }
                phi
            })
            .collect())
    }
}

fn linalg(what: &'static str, e: impl std::fmt::Debug) -> OptimizedDmdError {
    OptimizedDmdError::LinearAlgebra {
        what,
        detail: format!("{e:?}"),
    }
}

fn check_times(times_s: &[f64], frames: usize) -> Result<(), OptimizedDmdError> {
    if times_s.len() != frames {
        return Err(OptimizedDmdError::TimesMismatch {
            frames,
            times: times_s.len(),
        });
    }
    if let Some((index, &value)) = times_s.iter().enumerate().find(|(_, t)| !t.is_finite()) {
        return Err(OptimizedDmdError::TimeNotFinite { index, value });
    }
    match times_s.windows(2).position(|w| w[1] <= w[0]) {
        Some(i) => Err(OptimizedDmdError::TimesNotIncreasing {
            index: i + 1,
            previous: times_s[i],
            value: times_s[i + 1],
        }),
        None => Ok(()),
    }
}

/// The mean step if every step is within [`UNIFORM_STEP`] of it.
fn uniform_step(times_s: &[f64]) -> Option<f64> {
    let m = times_s.len();
    let dt = (times_s[m - 1] - times_s[0]) / (m - 1) as f64;
    times_s
        .windows(2)
        .all(|w| ((w[1] - w[0]) - dt).abs() <= UNIFORM_STEP * dt)
        .then_some(dt)
}

/// 1-based rank of each group by its summed energy, descending.
pub(super) fn rank_groups(groups: &[Vec<usize>], energy: impl Fn(usize) -> f64) -> Vec<usize> {
    let group_energy: Vec<f64> = groups
        .iter()
        .map(|g| g.iter().map(|&j| energy(j)).sum())
        .collect();
    let mut by_energy: Vec<usize> = (0..groups.len()).collect();
    by_energy.sort_by(|&a, &c| group_energy[c].total_cmp(&group_energy[a]));
    let mut rank = vec![0; groups.len()];
    for (position, &g) in by_energy.iter().enumerate() {
        rank[g] = position + 1;
    }
    rank
}

/// Exact DMD's α = ln λ / dt at rank r from the frame Gram matrix K (the computation of
/// [`super::dmd`] without delays: G = X1^T X1 = V Σ² V^T, Ã = Σ^-1 V^T H V Σ^-1 with
/// H = X1^T X2, Tu Algorithm 2); None if X1 has rank below r or an eigenvalue is 0.
fn exact_dmd_alpha(k: &[f64], m: usize, r: usize, dt: f64) -> Option<Vec<c64>> {
    let c1 = m - 1;
    let evd = Mat::<f64>::from_fn(c1, c1, |i, j| k[i * m + j])
        .self_adjoint_eigen(Side::Lower)
        .ok()?;
    let top = evd.S()[c1 - 1];
    let tol = top * c1 as f64 * super::ROUND_OFF_FACTOR * f64::EPSILON;
    if top.is_nan() || top <= 0.0 || evd.S()[c1 - r] <= tol {
        return None;
    }
    let sigma: Vec<f64> = (0..r).map(|j| evd.S()[c1 - 1 - j].sqrt()).collect();
    let psi = Mat::<f64>::from_fn(c1, r, |i, j| evd.U()[(i, c1 - 1 - j)] / sigma[j]);
    let h_psi = Mat::<f64>::from_fn(c1, r, |i, j| {
        (0..c1).map(|l| k[i * m + l + 1] * psi[(l, j)]).sum()
    });
    let a_tilde = Mat::<f64>::from_fn(r, r, |i, j| {
        (0..c1).map(|l| psi[(l, i)] * h_psi[(l, j)]).sum()
    });
    let lambda = a_tilde.eigenvalues().ok()?;
    let alpha: Vec<c64> = lambda.iter().map(|l| l.ln() / dt).collect();
    alpha
        .iter()
        .all(|a| a.re.is_finite() && a.im.is_finite())
        .then_some(alpha)
}

/// The trapezoidal rule on the projected data, (y_{k+1} - y_k) / Δt_k ≈ A (y_k + y_{k+1}) / 2,
/// solved for A by least squares; its eigenvalues approximate α to O((|α| Δt)²) (PyDMD's
/// `_initialize_alpha`).
fn trapezoid_alpha(p: &Projected) -> Result<Vec<c64>, OptimizedDmdError> {
    let (m, r) = (p.y.nrows(), p.y.ncols());
    let mid = Mat::<f64>::from_fn(m - 1, r, |k, j| 0.5 * (p.y[(k, j)].re + p.y[(k + 1, j)].re));
    let slope = Mat::<f64>::from_fn(m - 1, r, |k, j| {
        (p.y[(k + 1, j)].re - p.y[(k, j)].re) / (p.t[k + 1] - p.t[k])
    });
    // mid A^T = slope
    let a_t = mid.qr().solve_lstsq(&slope);
    let a = Mat::<f64>::from_fn(r, r, |i, j| a_t[(j, i)]);
    a.eigenvalues()
        .map_err(|e| linalg("trapezoidal operator's eigen-decomposition", e))
}

/// Φ(α), its rank-truncated SVD, B = Φ^+ Y and ρ = Y - Φ B at one α.
struct Point {
    alpha: Vec<c64>,
    phi: Mat<c64>,
    /// U_q, Σ_q^-1, V_q of Φ = U Σ V^H, singular values above M ε σ_1 (PyDMD's `tolrank`).
    u: Mat<c64>,
    s_inv: Vec<f64>,
    v: Mat<c64>,
    b: Mat<c64>,
    res: Mat<c64>,
    res_sq: f64,
}

fn evaluate(y: &Mat<c64>, t: &[f64], alpha: Vec<c64>) -> Option<Point> {
    let (m, n) = (t.len(), alpha.len());
    let phi = Mat::<c64>::from_fn(m, n, |k, j| (alpha[j] * t[k]).exp());
    let finite = |z: &c64| z.re.is_finite() && z.im.is_finite();
    if !(0..n).all(|j| phi.col(j).iter().all(finite)) {
        return None;
    }
    let svd = phi.thin_svd().ok()?;
    let s1 = svd.S()[0].re;
    if !(s1 > 0.0 && s1.is_finite()) {
        return None;
    }
    let q = (0..n)
        .take_while(|&i| svd.S()[i].re > m as f64 * f64::EPSILON * s1)
        .count();
    let u = svd.U().get(.., ..q).to_owned();
    let v = svd.V().get(.., ..q).to_owned();
    let s_inv: Vec<f64> = (0..q).map(|i| 1.0 / svd.S()[i].re).collect();
    let mut uh_y = u.adjoint() * y;
    for (i, s) in s_inv.iter().enumerate() {
        for c in 0..uh_y.ncols() {
            uh_y[(i, c)] *= *s;
        }
    }
    let b = &v * &uh_y;
    let res = y - &phi * &b;
    let res_sq = frobenius_sq(&res);
    res_sq.is_finite().then_some(Point {
        alpha,
        phi,
        u,
        s_inv,
        v,
        b,
        res,
        res_sq,
    })
}

fn frobenius_sq(a: &Mat<c64>) -> f64 {
    (0..a.ncols())
        .map(|c| a.col(c).iter().map(|z| z.norm_sqr()).sum::<f64>())
        .sum()
}

/// The Jacobian J of vec ρ, ρ(α + δ) ≈ ρ - J δ (Golub & Pereyra 1973, SIAM J. Numer. Anal.
/// 10:413), in `varpro2`'s complex form: J_i = vec(P⊥ D_i B + (Φ^+)^H D_i^H ρ), P⊥ = I - Φ Φ^+,
/// D_i = ∂Φ/∂α_i, whose only nonzero column i is t ∘ exp(α_i t). The second term, which
/// Kaufman's (1975) approximation drops, vanishes at a zero residual and leaves the gradient
/// J^H vec ρ unchanged (Φ^+ ρ = 0): it shapes only the curvature, not where the fit stops.
fn jacobian(p: &Point, t: &[f64]) -> Mat<c64> {
    let (m, n, s) = (t.len(), p.alpha.len(), p.b.ncols());
    let q = p.s_inv.len();
    let mut jac = Mat::<c64>::zeros(m * s, n);
    for i in 0..n {
        let d = Mat::<c64>::from_fn(m, 1, |k, _| p.phi[(k, i)] * t[k]);
        // P⊥ d = d - U (U^H d)
        let proj = &d - &p.u * (p.u.adjoint() * &d);
        // (Φ^+)^H e_i = U Σ^-1 conj(V[i, ..])^T
        let pinv_col: Vec<c64> = (0..m)
            .map(|k| {
                (0..q)
                    .map(|l| p.u[(k, l)] * (p.v[(i, l)].conj() * p.s_inv[l]))
                    .sum()
            })
            .collect();
        // d^H ρ
        let g: Vec<c64> = (0..s)
            .map(|c| (0..m).map(|k| d[(k, 0)].conj() * p.res[(k, c)]).sum())
            .collect();
        for c in 0..s {
            let bic = p.b[(i, c)];
            for k in 0..m {
                jac[(k + m * c, i)] = proj[(k, 0)] * bic + pinv_col[k] * g[c];
            }
        }
    }
    jac
}

/// Levenberg–Marquardt on α for min ||Y - Φ(α) Φ(α)^+ Y||_F (A&K Algorithm 1, `varpro2`):
/// each iteration factors [J | vec ρ] = Q [R c] once, then tries damped steps
/// δ = argmin ||[R; λ D] δ - [c; 0]|| (D = diag of clamped column norms); a step that lowers
/// ||ρ|| is taken and λ scaled by max(1/3, 1 - (2 g - 1)³), g the ratio of actual to predicted
/// decrease (Nielsen's rule, as `varpro2`); one that does not doubles λ.
pub(super) fn varpro(
    y: &Mat<c64>,
    t: &[f64],
    alpha0: &[c64],
    tolerance: f64,
    max_iterations: usize,
) -> Result<Fit, OptimizedDmdError> {
    let n = alpha0.len();
    let y_norm = frobenius_sq(y).sqrt();
    if y_norm.is_nan() || y_norm <= 0.0 {
        return Err(OptimizedDmdError::Start);
    }
    let mut point = evaluate(y, t, alpha0.to_vec()).ok_or(OptimizedDmdError::Start)?;
    let round_off = ROUND_OFF_FACTOR * f64::EPSILON * y_norm;
    let mut damping = INITIAL_DAMPING;
    let mut iterations = 0;
    let stop = loop {
        let res_norm = point.res_sq.sqrt();
        if res_norm <= round_off {
            break StopReason::RoundOff;
        }
        let jac = jacobian(&point, t);
        let scales: Vec<f64> = (0..n)
            .map(|i| {
                let norm = jac.col(i).iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
                norm.clamp(SCALE_MIN, 1.0)
            })
            .collect();
        let rows = jac.nrows();
        let s = point.res.ncols();
        let augmented = Mat::<c64>::from_fn(rows, n + 1, |row, col| {
            if col < n {
                jac[(row, col)]
            } else {
                point.res[(row % t.len(), row / t.len())]
            }
        });
        debug_assert_eq!(rows, t.len() * s);
        drop(jac);
        let qr = augmented.qr();
        let r_full = qr.thin_R();
        let r11 = r_full.get(..n, ..n).to_owned();
        let c = r_full.get(..n, n..n + 1).to_owned();
        // the most the linear model can remove from ||ρ||, ||ρ|| - sqrt(||ρ||² - ||c||²),
        // written without the cancellation
        let c_sq = frobenius_sq(&c);
        let promised = c_sq / (res_norm + (point.res_sq - c_sq).max(0.0).sqrt());
        if promised <= round_off {
            break StopReason::RoundOff;
        }
        if promised < tolerance * res_norm {
            break StopReason::ResidualChange;
        }
        if iterations == max_iterations {
            break StopReason::MaxIterations;
        }

        let step =
            |damping: f64| -> Option<(Vec<c64>, f64)> {
                let lhs = Mat::<c64>::from_fn(2 * n, n, |i, j| {
                    if i < n {
                        r11[(i, j)]
                    } else if i - n == j {
                        c64::new(damping * scales[j], 0.0)
                    } else {
                        c64::new(0.0, 0.0)
                    }
                });
                let rhs = Mat::<c64>::from_fn(2 * n, 1, |i, _| {
                    if i < n { c[(i, 0)] } else { c64::new(0.0, 0.0) }
                });
                let delta = lhs.qr().solve_lstsq(&rhs);
                // predicted decrease of ½||ρ||² as `varpro2` takes it, ½ Re(δ^H J^H vec ρ)
                // = ½ Re((R δ)^H c) = ½ (||J δ||² + λ² ||D δ||²) for the damped step
                let r_delta = &r11 * &delta;
                let predicted = 0.5
                    * (0..n)
                        .map(|i| (r_delta[(i, 0)].conj() * c[(i, 0)]).re)
                        .sum::<f64>();
                let delta: Vec<c64> = (0..n).map(|i| delta[(i, 0)]).collect();
                delta
                    .iter()
                    .all(|z| z.re.is_finite() && z.im.is_finite())
                    .then_some((delta, predicted))
            };
        let mut accepted = None;
        for attempt in 0..=MAX_DAMPING_RAISES {
            if attempt > 0 {
                damping *= DAMPING_RAISE;
            }
            let Some((delta, predicted)) = step(damping) else {
                continue;
            };
            let alpha: Vec<c64> = point.alpha.iter().zip(&delta).map(|(a, d)| a + d).collect();
            if let Some(candidate) = evaluate(y, t, alpha)
                && candidate.res_sq < point.res_sq
            {
                if attempt == 0 {
                    let gain = 0.5 * (point.res_sq - candidate.res_sq) / predicted;
                    let gain = if gain.is_finite() { gain } else { 0.0 };
                    damping *= (1.0 - (2.0 * gain - 1.0).powi(3)).max(1.0 / 3.0);
                }
                accepted = Some(candidate);
                break;
            }
        }
        let Some(candidate) = accepted else {
            break StopReason::NoDescent;
        };
        let change = res_norm - candidate.res_sq.sqrt();
        point = candidate;
        iterations += 1;
        if change < tolerance * res_norm {
            break StopReason::ResidualChange;
        }
    };
    Ok(Fit {
        residual: point.res_sq.sqrt() / y_norm,
        residual_sq: point.res_sq,
        converged: matches!(stop, StopReason::ResidualChange | StopReason::RoundOff),
        stop,
        iterations,
        alpha: point.alpha,
        b: point.b,
    })
}
