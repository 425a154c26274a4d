//! Exact dynamic mode decomposition (DMD) of a stack of snapshots (Tu, Rowley, Luchtenburg,
//! Brunton & Kutz 2014, "On dynamic mode decomposition: theory and applications", J. Comput.
//! Dyn. 1:391; "Tu" below).
//!
//! The snapshot columns x_0..x_{M-1} are the frames (or, with `hankel_delays = d > 1`, d
//! consecutive frames stacked into one column of d·n rows, row `l·n + p` = frame offset l,
//! point p), optionally minus each point's temporal mean. X1 = [x_0..x_{M-2}], X2 =
//! [x_1..x_{M-1}].
//!
//! Method of snapshots, so that memory stays near the data's size for big flow-field stacks:
//! the only pass over the data accumulates the frame Gram matrix K = F^T F (frames × frames,
//! f64); G = X1^T X1 and H = X1^T X2 are read off K (sums along its diagonals with delays).
//! G = V Σ² V^T (symmetric eigenproblem) gives the POD singular values, and with
//! U_r = X1 V_r Σ_r^-1 the reduced operator is Ã = U_r^T X2 V_r Σ_r^-1 = Σ_r^-1 V_r^T H V_r
//! Σ_r^-1 (Tu Algorithm 2). Ã w_j = λ_j w_j; ω_j = ln(λ_j) / dt.
//!
//! Normalisation: each w_j has unit 2-norm, and the exact modes are Φ_j = X2 V_r Σ_r^-1 w_j /
//! λ_j (Tu Algorithm 2; Theorem 1: eigenvectors of X2 X1^+), so that Φ_j = U_r w_j (unit
//! norm) whenever the data follow linear dynamics exactly. The amplitudes solve U_r^T x_0 =
//! Σ_r V_r^T e_1 = W b, so x_0 ≈ Σ_j Φ_j b_j and |b_j| is in the field's units times
//! sqrt(rows).
//!
//! Cost and memory: the Gram pass is O(frames² · points) flops; besides the caller's frames
//! it holds K (frames² f64), a block of 1024 points of every frame (frames × 1024 f64) and, with
//! mean subtraction, the mean (points f64). Exact modes (n × r complex) are computed only on
//! request, by [`Dmd::modes`], from the frames passed again. K grows as frames², so a long
//! record of few points (a scalar with delays: 10 000 frames need 800 MB) costs more than its
//! data; the method suits points >> frames.
//!
//! Determinism: every entry of K is a sum in a fixed order (point blocks in order, four fixed
//! lanes inside a block); threads own whole rows of K, so no float sum depends on scheduling.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side, c64};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::TAU;

/// Points per block of the Gram pass: a frames × 1024 f64 buffer (4 MB for 500 frames).
const BLOCK_POINTS: usize = 1024;
/// Eigenvalues of G below `(M - 1) · 64 · ε · λ_1` are taken as round-off: the f64 Gram
/// accumulation and the symmetric eigensolver both err by O((M - 1) ε λ_1), and 64 is margin.
/// The method of snapshots therefore resolves singular values down to about 2e-6 σ_1 only.
const ROUND_OFF_FACTOR: f64 = 64.0;
/// |λ| below this is a zero eigenvalue: its exact mode (divided by λ) is replaced by the
/// projected one, U_r w (Tu, remark after Theorem 1).
const ZERO_EIGENVALUE: f64 = 1e-13;

/// How many POD modes to keep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum RankChoice {
    /// Exactly this many.
    Fixed(usize),
    /// The smallest r whose sum of σ² reaches this fraction (0, 1] of the total.
    EnergyFraction(f64),
    /// Gavish & Donoho (2014, IEEE Trans. Inf. Theory 60:5040) for unknown noise: keep σ > τ =
    /// ω(β) · median(σ), ω(β) ≈ 0.56 β³ - 0.95 β² + 1.82 β + 1.43, β = min/max of X1's shape.
    OptimalHardThreshold,
}

/// Options of [`dmd`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DmdOptions {
    /// Remove each point's temporal mean (over all frames) first. Off by default: over a
    /// window that is not a whole number of every mode's periods the mean is not a mode, and
    /// removing it reduces DMD to a temporal DFT of the window (Chen, Tu & Rowley 2012,
    /// J. Nonlinear Sci. 22:887), biasing frequencies and growth rates; kept, the mean flow is
    /// the mode at lambda = 1.
    pub subtract_mean: bool,
    pub rank: RankChoice,
    /// Frames stacked per column (time-delay embedding); 1 = none. A standing oscillation
    /// or a scalar signal spans one spatial dimension, too few for a conjugate pair of
    /// eigenvalues, and needs d >= 2.
    pub hankel_delays: usize,
}

impl Default for DmdOptions {
    fn default() -> Self {
        Self {
            subtract_mean: false,
            rank: RankChoice::OptimalHardThreshold,
            hankel_delays: 1,
        }
    }
}

/// One DMD mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DmdMode {
    pub eigenvalue_re: f64,
    pub eigenvalue_im: f64,
    /// |λ|: the growth per time step.
    pub eigenvalue_abs: f64,
    /// Im(ln λ) / (2π dt), in (-1/(2 dt), 1/(2 dt)].
    pub frequency_hz: f64,
    /// Re(ln λ) / dt (negative: decaying; -inf for λ = 0).
    pub growth_rate_1_s: f64,
    /// |b|, the mode's weight in the first snapshot (field units × sqrt(rows)).
    pub amplitude: f64,
    /// |b| / sqrt(rows): the RMS over the rows of the mode's part of the first snapshot (a
    /// real oscillation of amplitude A splits into two conjugate modes of A/2 each).
    pub amplitude_rms: f64,
    /// arg b [rad].
    pub amplitude_phase_rad: f64,
    /// 1-based rank of the mode's group (a real mode, or a conjugate pair: both share it) by
    /// the energy over the window, Σ |b|² Σ_k |λ|^(2k).
    pub energy_rank: usize,
    /// Index of the complex-conjugate partner in [`Dmd::modes`] (adjacent), if any.
    pub conjugate: Option<usize>,
}

/// The rank chosen and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RankSelection {
    pub rank: usize,
    pub rule: RankChoice,
    /// Singular values above round-off (see the module doc); no rule goes beyond it.
    pub numerical_rank: usize,
    /// τ of the optimal hard threshold.
    pub threshold_sigma: Option<f64>,
    /// Σ_{k<r} σ_k² / Σ σ².
    pub energy_fraction: f64,
    pub reason: String,
}

/// The decomposition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Dmd {
    pub dt_s: f64,
    pub frames: usize,
    pub points: usize,
    pub hankel_delays: usize,
    pub subtract_mean: bool,
    /// Singular values of X1, descending (min(rows, M - 1) of them; those below the
    /// numerical rank are round-off).
    pub singular_values: Vec<f64>,
    pub rank: RankSelection,
    /// Sorted by amplitude |b| descending, conjugate pairs adjacent (positive frequency first).
    pub modes: Vec<DmdMode>,
    /// ||X - X_dmd||_F / ||X||_F over all M columns (mean removed if asked), x_k ≈ Σ_j Φ_j λ_j^k
    /// b_j. Computed without the data from the Gram matrix: with Φ = X C, ||X - X C D||² =
    /// tr K - 2 Re tr(K C D) + tr(D^* C^* K C D), D_jk = λ_j^k b_j; the cancellation limits it
    /// to about 1e-7.
    pub reconstruction_error: f64,
    /// Φ_j = Σ_k x_k C[k, j]: column j at `j * columns..`.
    #[serde(skip)]
    coefficients: Vec<c64>,
}

/// Why a decomposition could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DmdError {
    #[error("DMD needs at least {needed} frames (3 plus the delays beyond 1), got {frames}")]
    TooFewFrames { frames: usize, needed: usize },
    #[error("DMD: the frames are empty")]
    EmptyFrames,
    #[error("DMD: frame {frame} has {len} points, frame 0 has {expected}")]
    UnequalFrames {
        frame: usize,
        len: usize,
        expected: usize,
    },
    #[error("DMD: frame {frame}, point {point} is not finite ({value})")]
    NotFinite {
        frame: usize,
        point: usize,
        value: f64,
    },
    #[error("DMD: the time step must be finite and positive, got {dt_s} s")]
    InvalidTimeStep { dt_s: f64 },
    #[error("DMD: hankel_delays must be at least 1")]
    InvalidDelays,
    #[error("DMD: the energy fraction must lie in (0, 1], got {0}")]
    InvalidEnergyFraction(f64),
    #[error("DMD: the rank choice {rule} gives rank 0")]
    RankZero { rule: String },
    #[error("DMD: rank {requested} requested, only {available} singular values above round-off")]
    RankTooLarge { requested: usize, available: usize },
    #[error("DMD: the snapshot stack is all zero{detail}")]
    DegenerateStack { detail: &'static str },
    #[error("DMD: {what} overflows the address space")]
    TooLarge { what: &'static str },
    #[error("DMD: the values are too large to square in f64 (the Gram matrix overflows)")]
    GramOverflow,
    #[error("DMD: the {what} eigen-decomposition failed: {detail}")]
    Eigen { what: &'static str, detail: String },
    #[error("DMD: the reduced operator's eigenvectors are singular (defective operator)")]
    Defective,
    #[error("DMD: mode {index} requested, there are {modes}")]
    ModeIndex { index: usize, modes: usize },
    #[error(
        "DMD: modes need the analysed stack ({frames} × {points}), got {got_frames} × {got_points}"
    )]
    FramesMismatch {
        frames: usize,
        points: usize,
        got_frames: usize,
        got_points: usize,
    },
}

/// Sizes derived from the input.
#[derive(Debug, Clone, Copy)]
struct Shape {
    frames: usize,
    points: usize,
    delays: usize,
    /// M: snapshot columns.
    columns: usize,
    /// d · n.
    rows: usize,
}

/// Exact DMD of `frames` (each a snapshot of equal length) sampled every `dt_s`.
pub fn dmd<T: Copy + Into<f64> + Sync>(
    frames: &[&[T]],
    dt_s: f64,
    options: &DmdOptions,
) -> Result<Dmd, DmdError> {
    let shape = validate(frames, dt_s, options)?;
    let mean = scan(frames, options.subtract_mean)?;
    let k = frame_gram(frames, mean.as_deref());
    let (columns, c1) = (shape.columns, shape.columns - 1);
    let kh = hankel_gram(&k, shape.frames, shape.delays);
    drop(k);
    let trace: f64 = (0..columns).map(|i| kh[i * columns + i]).sum();
    if !trace.is_finite() {
        return Err(DmdError::GramOverflow);
    }
    if trace <= 0.0 {
        return Err(DmdError::DegenerateStack { detail: "" });
    }

    // G = X1^T X1 = V Σ² V^T; faer sorts ascending, we want descending
    let g = Mat::<f64>::from_fn(c1, c1, |i, j| kh[i * columns + j]);
    let evd = g
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| DmdError::Eigen {
            what: "Gram matrix's",
            detail: format!("{e:?}"),
        })?;
    let count = shape.rows.min(c1);
    let sigma_sq: Vec<f64> = (0..count).map(|i| evd.S()[c1 - 1 - i].max(0.0)).collect();
    if sigma_sq[0] <= 0.0 {
        return Err(DmdError::DegenerateStack {
            detail: " before the last frame",
        });
    }
    let tol = sigma_sq[0] * c1 as f64 * ROUND_OFF_FACTOR * f64::EPSILON;
    let numerical_rank = sigma_sq.iter().take_while(|&&s| s > tol).count();
    let sigma: Vec<f64> = sigma_sq.iter().map(|s| s.sqrt()).collect();
    let rank = select_rank(&sigma, numerical_rank, shape.rows, c1, options.rank)?;
    let r = rank.rank;

    // Ψ = V_r Σ_r^-1, Ã = Ψ^T H Ψ with H = X1^T X2 = K_h[i, j + 1]
    let psi = Mat::<f64>::from_fn(c1, r, |i, j| evd.U()[(i, c1 - 1 - j)] / sigma[j]);
    let h_psi = Mat::<f64>::from_fn(c1, r, |i, j| {
        (0..c1).map(|l| kh[i * columns + l + 1] * psi[(l, j)]).sum()
    });
    let a_tilde = Mat::<f64>::from_fn(r, r, |i, j| {
        (0..c1).map(|l| psi[(l, i)] * h_psi[(l, j)]).sum()
    });
    let eig = a_tilde.eigen().map_err(|e| DmdError::Eigen {
        what: "reduced operator's",
        detail: format!("{e:?}"),
    })?;
    let lambda: Vec<c64> = (0..r).map(|j| eig.S()[j]).collect();
    let w = Mat::<c64>::from_fn(r, r, |i, j| {
        let norm = (0..r)
            .map(|l| eig.U()[(l, j)].norm_sqr())
            .sum::<f64>()
            .sqrt();
        eig.U()[(i, j)] / norm
    });

    // W b = U_r^T x_0 = Σ_r V_r^T e_1: the projection of the first snapshot
    let y = Mat::<c64>::from_fn(r, 1, |j, _| {
        c64::new(sigma[j] * psi[(0, j)] * sigma[j], 0.0)
    });
    let b_mat = w.partial_piv_lu().solve(&y);
    let b: Vec<c64> = (0..r).map(|j| b_mat[(j, 0)]).collect();
    if b.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return Err(DmdError::Defective);
    }

    // groups (a real mode or a conjugate pair) ranked by window energy |b|² Σ_k |λ|^(2k)
    let groups = pair_and_sort(&lambda, &b);
    let energy = |j: usize| {
        let q = lambda[j].norm_sqr();
        let sum = if (q - 1.0).abs() < 1e-12 {
            columns as f64
        } else {
            (1.0 - q.powf(columns as f64)) / (1.0 - q)
        };
        b[j].norm_sqr() * sum
    };
    let group_energy: Vec<f64> = groups
        .iter()
        .map(|g| g.iter().map(|&j| energy(j)).sum())
        .collect();
    let mut by_energy: Vec<usize> = (0..groups.len()).collect();
    by_energy.sort_by(|&a, &c| group_energy[c].total_cmp(&group_energy[a]));
    let mut group_rank = vec![0; groups.len()];
    for (position, &g) in by_energy.iter().enumerate() {
        group_rank[g] = position + 1;
    }
    let sqrt_rows = (shape.rows as f64).sqrt();
    let (mut order, mut modes) = (Vec::with_capacity(r), Vec::with_capacity(r));
    for (g, members) in groups.iter().enumerate() {
        for (within, &j) in members.iter().enumerate() {
            let slot = order.len();
            let omega = lambda[j].ln() / dt_s;
            modes.push(DmdMode {
                eigenvalue_re: lambda[j].re,
                eigenvalue_im: lambda[j].im,
                eigenvalue_abs: lambda[j].norm(),
                frequency_hz: omega.im / TAU,
                growth_rate_1_s: omega.re,
                amplitude: b[j].norm(),
                amplitude_rms: b[j].norm() / sqrt_rows,
                amplitude_phase_rad: b[j].arg(),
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

    let mut coefficients = vec![c64::new(0.0, 0.0); columns * r];
    for (column, &j) in coefficients.chunks_exact_mut(columns).zip(&order) {
        let exact = lambda[j].norm() > ZERO_EIGENVALUE;
        for i in 0..c1 {
            let v: c64 = (0..r).map(|l| w[(l, j)] * psi[(i, l)]).sum();
            // exact: Φ = X2 Ψ w / λ (column i of X2 is x_(i+1)); projected: Φ = X1 Ψ w
            if exact {
                column[i + 1] = v / lambda[j];
            } else {
                column[i] = v;
            }
        }
    }
    let lambda: Vec<c64> = order.iter().map(|&j| lambda[j]).collect();
    let b: Vec<c64> = order.iter().map(|&j| b[j]).collect();
    let reconstruction_error = reconstruction_error(&kh, columns, &coefficients, &lambda, &b);
    Ok(Dmd {
        dt_s,
        frames: shape.frames,
        points: shape.points,
        hankel_delays: shape.delays,
        subtract_mean: options.subtract_mean,
        singular_values: sigma,
        rank,
        modes,
        reconstruction_error,
        coefficients,
    })
}

/// Refuses a request for modes unless `frames` is the analysed stack (`[frames, points]`) and
/// every index is below `modes` (exact and optimized DMD alike).
pub(crate) fn check_mode_request<T>(
    frames: &[&[T]],
    indices: &[usize],
    [expected_frames, points]: [usize; 2],
    modes: usize,
) -> Result<(), DmdError> {
    if frames.len() != expected_frames || frames.iter().any(|f| f.len() != points) {
        return Err(DmdError::FramesMismatch {
            frames: expected_frames,
            points,
            got_frames: frames.len(),
            got_points: frames.first().map_or(0, |f| f.len()),
        });
    }
    if let Some(&index) = indices.iter().find(|&&i| i >= modes) {
        return Err(DmdError::ModeIndex { index, modes });
    }
    Ok(())
}

impl Dmd {
    /// The exact modes Φ_j (d·n complex values each, row `l·n + p` = delay l, point p) of the
    /// modes at `indices` into [`Dmd::modes`]; `frames` must be the analysed stack.
    pub fn modes<T: Copy + Into<f64> + Sync>(
        &self,
        frames: &[&[T]],
        indices: &[usize],
    ) -> Result<Vec<Vec<c64>>, DmdError> {
        check_mode_request(
            frames,
            indices,
            [self.frames, self.points],
            self.modes.len(),
        )?;
        let mean = scan(frames, self.subtract_mean)?;
        let (n, d) = (self.points, self.hankel_delays);
        let columns = self.frames + 1 - d;
        Ok(indices
            .par_iter()
            .map(|&j| {
                let c = &self.coefficients[j * columns..(j + 1) * columns];
                let mut phi = vec![c64::new(0.0, 0.0); n * d];
                for (k, &ck) in c.iter().enumerate().filter(|(_, c)| c.norm_sqr() > 0.0) {
                    for (l, part) in phi.chunks_exact_mut(n).enumerate() {
                        for (p, (out, &x)) in part.iter_mut().zip(frames[k + l].iter()).enumerate()
                        {
                            let x: f64 = x.into();
                            *out += ck * (x - mean.as_ref().map_or(0.0, |mu| mu[p]));
                        }
                    }
                }
                phi
            })
            .collect())
    }
}

fn validate<T>(frames: &[&[T]], dt_s: f64, options: &DmdOptions) -> Result<Shape, DmdError> {
    let d = options.hankel_delays;
    if d == 0 {
        return Err(DmdError::InvalidDelays);
    }
    let needed = d.saturating_add(2);
    if frames.len() < needed {
        return Err(DmdError::TooFewFrames {
            frames: frames.len(),
            needed,
        });
    }
    let n = frames[0].len();
    if n == 0 {
        return Err(DmdError::EmptyFrames);
    }
    if let Some((frame, f)) = frames.iter().enumerate().find(|(_, f)| f.len() != n) {
        return Err(DmdError::UnequalFrames {
            frame,
            len: f.len(),
            expected: n,
        });
    }
    if !dt_s.is_finite() || dt_s <= 0.0 {
        return Err(DmdError::InvalidTimeStep { dt_s });
    }
    match options.rank {
        RankChoice::Fixed(0) => {
            return Err(DmdError::RankZero {
                rule: "Fixed(0)".into(),
            });
        }
        RankChoice::EnergyFraction(f) if !(f > 0.0 && f <= 1.0) => {
            return Err(DmdError::InvalidEnergyFraction(f));
        }
        _ => {}
    }
    let m = frames.len();
    n.checked_mul(m).ok_or(DmdError::TooLarge {
        what: "points × frames",
    })?;
    let rows = n.checked_mul(d).ok_or(DmdError::TooLarge {
        what: "points × delays",
    })?;
    m.checked_mul(m.max(BLOCK_POINTS))
        .ok_or(DmdError::TooLarge {
            what: "the Gram matrix",
        })?;
    Ok(Shape {
        frames: m,
        points: n,
        delays: d,
        columns: m - d + 1,
        rows,
    })
}

/// Checks every value and returns each point's temporal mean when asked.
fn scan<T: Copy + Into<f64>>(frames: &[&[T]], mean: bool) -> Result<Option<Vec<f64>>, DmdError> {
    let n = frames.first().map_or(0, |f| f.len());
    let mut sum = vec![0.0; if mean { n } else { 0 }];
    for (frame, values) in frames.iter().enumerate() {
        for (point, &x) in values.iter().enumerate() {
            let x: f64 = x.into();
            if !x.is_finite() {
                return Err(DmdError::NotFinite {
                    frame,
                    point,
                    value: x,
                });
            }
            if mean {
                sum[point] += x;
            }
        }
    }
    let m = frames.len() as f64;
    Ok(mean.then(|| sum.into_iter().map(|s| s / m).collect()))
}

/// K = F^T F over the (centred) frames, m × m row-major, in a fixed summation order.
fn frame_gram<T: Copy + Into<f64> + Sync>(frames: &[&[T]], mean: Option<&[f64]>) -> Vec<f64> {
    let m = frames.len();
    let n = frames[0].len();
    let block = BLOCK_POINTS.min(n);
    let mut k = vec![0.0; m * m];
    let mut buf = vec![0.0; m * block];
    let mut start = 0;
    while start < n {
        let len = block.min(n - start);
        buf.par_chunks_mut(block)
            .zip(frames.par_iter())
            .for_each(|(row, frame)| {
                let values = &frame[start..start + len];
                for (p, (v, &x)) in row.iter_mut().zip(values).enumerate() {
                    let x: f64 = x.into();
                    *v = x - mean.map_or(0.0, |mu| mu[start + p]);
                }
            });
        let buf = &buf;
        k.par_chunks_mut(m).enumerate().for_each(|(i, row)| {
            let bi = &buf[i * block..i * block + len];
            for (j, kij) in row.iter_mut().enumerate().skip(i) {
                *kij += dot(bi, &buf[j * block..j * block + len]);
            }
        });
        start += len;
    }
    for i in 0..m {
        for j in 0..i {
            k[i * m + j] = k[j * m + i];
        }
    }
    k
}

/// Fixed-order dot product (four lanes, then the tail).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Gram of the delay-embedded columns: K_h[i, j] = Σ_{l<d} K[i + l, j + l].
fn hankel_gram(k: &[f64], m: usize, d: usize) -> Vec<f64> {
    let columns = m + 1 - d;
    let mut kh = vec![0.0; columns * columns];
    for i in 0..columns {
        for j in 0..columns {
            kh[i * columns + j] = (0..d).map(|l| k[(i + l) * m + j + l]).sum();
        }
    }
    kh
}

fn select_rank(
    sigma: &[f64],
    numerical_rank: usize,
    rows: usize,
    c1: usize,
    rule: RankChoice,
) -> Result<RankSelection, DmdError> {
    let total: f64 = sigma.iter().map(|s| s * s).sum();
    let captured = |r: usize| sigma[..r].iter().map(|s| s * s).sum::<f64>() / total;
    let (wanted, threshold_sigma, mut reason) = match rule {
        RankChoice::Fixed(r) => {
            if r > numerical_rank {
                return Err(DmdError::RankTooLarge {
                    requested: r,
                    available: numerical_rank,
                });
            }
            (r, None, format!("fixed at {r}"))
        }
        RankChoice::EnergyFraction(f) => {
            let r = (1..=sigma.len())
                .find(|&r| captured(r) >= f)
                .unwrap_or(sigma.len());
            (
                r,
                None,
                format!("smallest rank whose σ² reach {f} of the total"),
            )
        }
        RankChoice::OptimalHardThreshold => {
            // Gavish & Donoho (2014): the polynomial approximation of ω(β), unknown noise
            let beta = rows.min(c1) as f64 / rows.max(c1) as f64;
            let omega = 0.56 * beta.powi(3) - 0.95 * beta.powi(2) + 1.82 * beta + 1.43;
            let mut sorted = sigma.to_vec();
            sorted.sort_by(f64::total_cmp);
            let half = sorted.len() / 2;
            let median = if sorted.len() % 2 == 1 {
                sorted[half]
            } else {
                0.5 * (sorted[half - 1] + sorted[half])
            };
            let tau = omega * median;
            let r = sigma.iter().filter(|&&s| s > tau).count();
            if r == 0 {
                return Err(DmdError::RankZero {
                    rule: format!("OptimalHardThreshold (τ = {tau:.4e})"),
                });
            }
            let reason = format!(
                "{r} singular values above the Gavish-Donoho threshold τ = ω(β) median(σ) = \
                 {omega:.4} × {median:.4e} = {tau:.4e} (β = {beta:.4})"
            );
            (r, Some(tau), reason)
        }
    };
    let rank = wanted.min(numerical_rank);
    if rank < wanted {
        reason.push_str(&format!(
            "; capped at the numerical rank {numerical_rank} (smaller σ are round-off)"
        ));
    }
    Ok(RankSelection {
        rank,
        rule,
        numerical_rank,
        threshold_sigma,
        energy_fraction: captured(rank),
        reason,
    })
}

/// The order of the modes: groups (a real eigenvalue, or a conjugate pair, positive
/// frequency first) sorted by their largest |b| descending; ties keep the solver's order.
fn pair_and_sort(lambda: &[c64], b: &[c64]) -> Vec<Vec<usize>> {
    let mut used = vec![false; lambda.len()];
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for i in 0..lambda.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let partner = (lambda[i].im != 0.0)
            .then(|| {
                (0..lambda.len())
                    .filter(|&j| !used[j] && lambda[j].im * lambda[i].im < 0.0)
                    .min_by(|&a, &c| {
                        let da = (lambda[a] - lambda[i].conj()).norm();
                        da.total_cmp(&(lambda[c] - lambda[i].conj()).norm())
                    })
            })
            .flatten();
        match partner {
            Some(j) => {
                used[j] = true;
                groups.push(if lambda[i].im > 0.0 {
                    vec![i, j]
                } else {
                    vec![j, i]
                });
            }
            None => groups.push(vec![i]),
        }
    }
    let key = |g: &Vec<usize>| g.iter().map(|&j| b[j].norm()).fold(0.0, f64::max);
    groups.sort_by(|a, c| key(c).total_cmp(&key(a)));
    groups
}

/// Relative Frobenius error of x_k ≈ Σ_j Φ_j λ_j^k b_j from the Gram matrix (see [`Dmd`]).
fn reconstruction_error(kh: &[f64], columns: usize, c: &[c64], lambda: &[c64], b: &[c64]) -> f64 {
    let r = lambda.len();
    let trace: f64 = (0..columns).map(|i| kh[i * columns + i]).sum();
    // P = K C (columns × r), Q = C^* P (r × r)
    let p: Vec<c64> = (0..columns * r)
        .map(|idx| {
            let (k, j) = (idx / r, idx % r);
            let column = &c[j * columns..(j + 1) * columns];
            (0..columns).map(|l| column[l] * kh[k * columns + l]).sum()
        })
        .collect();
    let q: Vec<c64> = (0..r * r)
        .map(|idx| {
            let (i, j) = (idx / r, idx % r);
            (0..columns)
                .map(|k| c[i * columns + k].conj() * p[k * r + j])
                .sum()
        })
        .collect();
    let mut d = b.to_vec();
    let (mut cross, mut energy) = (0.0, 0.0);
    for k in 0..columns {
        cross += (0..r).map(|j| p[k * r + j] * d[j]).sum::<c64>().re;
        for i in 0..r {
            let qd: c64 = (0..r).map(|j| q[i * r + j] * d[j]).sum();
            energy += (d[i].conj() * qd).re;
        }
        for (dj, lj) in d.iter_mut().zip(lambda) {
            *dj *= lj;
        }
    }
    ((trace - 2.0 * cross + energy).max(0.0) / trace).sqrt()
}

#[cfg(test)]
mod tests;

mod bagging;
mod optimized;
pub use bagging::{
    BOP_DMD_FRACTION, BOP_DMD_SEED, BOP_DMD_TRIALS, BaggedEigenvalue, BopDmd, BopDmdOptions,
    bop_dmd,
};
pub use optimized::{
    Eigenvalue, Initialisation, OPTIMIZED_DMD_MAX_ITERATIONS, OPTIMIZED_DMD_TOLERANCE,
    OptimizedDmd, OptimizedDmdError, OptimizedDmdMode, OptimizedDmdOptions, StopReason,
    optimized_dmd,
};
