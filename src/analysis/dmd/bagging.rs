//! Bagging optimized DMD (BOP-DMD: Sashidhar & Kutz 2022, "Bagging, optimization and the
//! dynamic mode decomposition: robust, stable forecasting with spatial and temporal
//! uncertainty quantification", Phil. Trans. R. Soc. A 380:20210199).
//!
//! The full-data optimized DMD is the reference. Each of K trials fits optimized DMD to p of
//! the M projected frames (drawn without replacement, kept in time order) from the
//! reference's eigenvalues; a trial's eigenvalues are matched one-to-one to the reference's by
//! the Hungarian method (minimum total |α_trial - α_ref|), and each reference eigenvalue gets
//! the mean and spread of its matches.
//!
//! The spread of the trials is the paper's uncertainty. It is not the standard error of the
//! full-data estimate: a fit to p of M frames varies about the full fit by the delete-d
//! jackknife's factor, Var(θ_p - θ_M) ≈ (M/p - 1) Var(θ_M) (Shao & Wu 1989, Ann. Stat.
//! 17:1176, d = M - p), so the standard error is also reported, std · sqrt(p / (M - p)).
//!
//! Determinism: trial i draws from its own splitmix64 stream, seeded by the i-th output of a
//! splitmix64 on the seed; trials run in parallel but are reduced in trial order, so the
//! result depends on the seed only, not on the thread count.

use super::optimized::{OptimizedDmd, OptimizedDmdError, OptimizedDmdOptions, fit_stack, varpro};
use faer::{Mat, c64};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::TAU;

/// Default number of trials.
pub const BOP_DMD_TRIALS: usize = 100;
/// Default fraction of the frames per trial: PyDMD `BOPDMD`'s `trial_size` default.
pub const BOP_DMD_FRACTION: f64 = 0.6;
pub const BOP_DMD_SEED: u64 = 17;

/// Options of [`bop_dmd`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BopDmdOptions {
    /// The reference fit and every trial's (its rank, tolerance and iteration cap).
    pub optimized: OptimizedDmdOptions,
    /// K, at least 2.
    pub trials: usize,
    /// p = floor(fraction · M) frames per trial; in (0, 1).
    pub fraction: f64,
    pub seed: u64,
}

impl Default for BopDmdOptions {
    fn default() -> Self {
        Self {
            optimized: OptimizedDmdOptions::default(),
            trials: BOP_DMD_TRIALS,
            fraction: BOP_DMD_FRACTION,
            seed: BOP_DMD_SEED,
        }
    }
}

/// The trials' statistics of one reference eigenvalue (sample mean and standard deviation,
/// n - 1 in the denominator, over the fitted trials).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BaggedEigenvalue {
    pub frequency_hz_mean: f64,
    pub frequency_hz_std: f64,
    /// Standard error of the full-data frequency: std · sqrt(p / (M - p)) (module doc).
    pub frequency_hz_se: f64,
    pub growth_rate_1_s_mean: f64,
    pub growth_rate_1_s_std: f64,
    /// Standard error of the full-data growth rate: std · sqrt(p / (M - p)).
    pub growth_rate_1_s_se: f64,
    /// Of ||B_j|| (the weight in the first frame of the whole record).
    pub amplitude_mean: f64,
    pub amplitude_std: f64,
}

/// The bagged decomposition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BopDmd {
    /// The full-data optimized DMD; its modes order `eigenvalues`.
    pub reference: OptimizedDmd,
    pub trials: usize,
    /// p.
    pub subset_frames: usize,
    pub seed: u64,
    /// Trials whose fit could start (the rest are left out of the statistics).
    pub fitted_trials: usize,
    /// Fitted trials that also met the stopping tolerance (the others still count, as in
    /// PyDMD's default `remove_bad_bags=False`: they stopped at the iteration cap or where no
    /// damping helped, near the reference).
    pub converged_trials: usize,
    /// One per entry of `reference.modes`.
    pub eigenvalues: Vec<BaggedEigenvalue>,
}

/// BOP-DMD of `frames` taken at `times_s`.
pub fn bop_dmd<T: Copy + Into<f64> + Sync>(
    frames: &[&[T]],
    times_s: &[f64],
    options: &BopDmdOptions,
) -> Result<BopDmd, OptimizedDmdError> {
    if options.trials < 2 {
        return Err(OptimizedDmdError::TooFewTrials(options.trials));
    }
    if !(options.fraction > 0.0 && options.fraction < 1.0) {
        return Err(OptimizedDmdError::InvalidFraction(options.fraction));
    }
    let (reference, projected, alpha_ref) = fit_stack(frames, times_s, &options.optimized)?;
    let (m, r) = (projected.t.len(), alpha_ref.len());
    let p = (options.fraction * m as f64).floor() as usize;
    if p < r + 2 || p >= m {
        return Err(OptimizedDmdError::SubsetSize {
            subset: p,
            frames: m,
            rank: r,
            needed: r + 2,
        });
    }
    let mut master = SplitMix64(options.seed);
    let seeds: Vec<u64> = (0..options.trials).map(|_| master.next()).collect();
    let (tolerance, max_iterations) = (
        options.optimized.tolerance,
        options.optimized.max_iterations,
    );
    let trials: Vec<Option<Trial>> = seeds
        .par_iter()
        .map(|&seed| {
            let rows = subset(&mut SplitMix64(seed), m, p);
            let y = Mat::<c64>::from_fn(p, r, |k, j| projected.y[(rows[k], j)]);
            let t: Vec<f64> = rows.iter().map(|&k| projected.t[k]).collect();
            let fit = varpro(&y, &t, &alpha_ref, tolerance, max_iterations).ok()?;
            let cost: Vec<Vec<f64>> = alpha_ref
                .iter()
                .map(|a| fit.alpha.iter().map(|b| (a - b).norm()).collect())
                .collect();
            let assignment = hungarian(&cost)?;
            let amplitude = |j: usize| (0..r).map(|c| fit.b[(j, c)].norm_sqr()).sum::<f64>().sqrt();
            Some(Trial {
                alpha: assignment.iter().map(|&j| fit.alpha[j]).collect(),
                amplitude: assignment.iter().map(|&j| amplitude(j)).collect(),
                converged: fit.converged,
            })
        })
        .collect();
    let fitted: Vec<&Trial> = trials.iter().flatten().collect();
    if fitted.len() < 2 {
        return Err(OptimizedDmdError::TrialsFailed {
            fitted: fitted.len(),
            trials: options.trials,
        });
    }
    let se_factor = (p as f64 / (m - p) as f64).sqrt();
    let eigenvalues = (0..r)
        .map(|j| {
            let (f_mean, f_std) = mean_std(fitted.iter().map(|t| t.alpha[j].im / TAU));
            let (g_mean, g_std) = mean_std(fitted.iter().map(|t| t.alpha[j].re));
            let (a_mean, a_std) = mean_std(fitted.iter().map(|t| t.amplitude[j]));
            BaggedEigenvalue {
                frequency_hz_mean: f_mean,
                frequency_hz_std: f_std,
                frequency_hz_se: f_std * se_factor,
                growth_rate_1_s_mean: g_mean,
                growth_rate_1_s_std: g_std,
                growth_rate_1_s_se: g_std * se_factor,
                amplitude_mean: a_mean,
                amplitude_std: a_std,
            }
        })
        .collect();
    Ok(BopDmd {
        reference,
        trials: options.trials,
        subset_frames: p,
        seed: options.seed,
        fitted_trials: fitted.len(),
        converged_trials: fitted.iter().filter(|t| t.converged).count(),
        eigenvalues,
    })
}

/// One trial's eigenvalues and amplitudes, in the reference's order.
struct Trial {
    alpha: Vec<c64>,
    amplitude: Vec<f64>,
    converged: bool,
}

/// Sample mean and standard deviation (n - 1), summed in the iterator's order.
fn mean_std(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = values.clone().count() as f64;
    let mean = values.clone().sum::<f64>() / n;
    let var = values.map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// splitmix64 (Steele, Lea & Flood 2014): a 64-bit state, enough for drawing subsets.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in 0..n by multiply-shift (Lemire 2019); its bias, below n / 2^64, is nil here.
    fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next()) * n as u128) >> 64) as usize
    }
}

/// p of 0..m without replacement (partial Fisher–Yates), ascending.
fn subset(rng: &mut SplitMix64, m: usize, p: usize) -> Vec<usize> {
    let mut index: Vec<usize> = (0..m).collect();
    for k in 0..p {
        let j = k + rng.below(m - k);
        index.swap(k, j);
    }
    index.truncate(p);
    index.sort_unstable();
    index
}

/// Minimum-cost perfect matching of a square cost matrix (Kuhn–Munkres with potentials,
/// O(n³)): `assignment[row] = column`. None if a cost is not finite.
fn hungarian(cost: &[Vec<f64>]) -> Option<Vec<usize>> {
    let n = cost.len();
    if cost
        .iter()
        .any(|row| row.len() != n || row.iter().any(|c| !c.is_finite()))
    {
        return None;
    }
    // 1-based potentials u (rows), v (columns); owner[j] = the row matched to column j
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    let (mut owner, mut way) = (vec![0usize; n + 1], vec![0usize; n + 1]);
    for i in 1..=n {
        owner[0] = i;
        let mut j0 = 0;
        let mut min_slack = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = owner[j0];
            let (mut delta, mut j1) = (f64::INFINITY, 0);
            for j in 1..=n {
                if !used[j] {
                    let slack = cost[i0 - 1][j - 1] - u[i0] - v[j];
                    if slack < min_slack[j] {
                        min_slack[j] = slack;
                        way[j] = j0;
                    }
                    if min_slack[j] < delta {
                        delta = min_slack[j];
                        j1 = j;
                    }
                }
            }
            if j1 == 0 {
                return None;
            }
            for j in 0..=n {
                if used[j] {
                    u[owner[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_slack[j] -= delta;
                }
            }
            j0 = j1;
            if owner[j0] == 0 {
                break;
            }
        }
        while j0 != 0 {
            let j1 = way[j0];
            owner[j0] = owner[j1];
            j0 = j1;
        }
    }
    let mut assignment = vec![0; n];
    for j in 1..=n {
        assignment[owner[j] - 1] = j - 1;
    }
    Some(assignment)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests may panic on what they check
    use super::*;

    fn permutations(n: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return vec![vec![]];
        }
        let mut out = Vec::new();
        for p in permutations(n - 1) {
            for k in 0..n {
                let mut q = p.clone();
                q.insert(k, n - 1);
                out.push(q);
            }
        }
        out
    }

    #[test]
    fn the_hungarian_matching_has_the_brute_force_minimum_cost() {
        let mut rng = SplitMix64(5);
        for n in 1..=6 {
            for _ in 0..20 {
                let cost: Vec<Vec<f64>> = (0..n)
                    .map(|_| {
                        (0..n)
                            .map(|_| (rng.next() >> 11) as f64 / 2f64.powi(53))
                            .collect()
                    })
                    .collect();
                let total = |a: &[usize]| a.iter().enumerate().map(|(i, &j)| cost[i][j]).sum();
                let best: f64 = permutations(n)
                    .iter()
                    .map(|p| total(p))
                    .fold(f64::INFINITY, f64::min);
                let found = hungarian(&cost).unwrap();
                let mut sorted = found.clone();
                sorted.sort_unstable();
                assert_eq!(sorted, (0..n).collect::<Vec<_>>());
                assert!((total(&found) - best).abs() < 1e-12, "{found:?}");
            }
        }
        assert!(hungarian(&[vec![f64::NAN]]).is_none());
    }

    #[test]
    fn subsets_are_sorted_distinct_and_fixed_by_the_seed() {
        let a = subset(&mut SplitMix64(9), 50, 30);
        assert_eq!(a, subset(&mut SplitMix64(9), 50, 30));
        assert_ne!(a, subset(&mut SplitMix64(10), 50, 30));
        assert_eq!(a.len(), 30);
        assert!(a.windows(2).all(|w| w[0] < w[1]) && a[29] < 50);
    }
}
