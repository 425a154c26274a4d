//! The lobes of a distribution (a condition's per-sample tracking errors, the violin plot's
//! outline): a Gaussian kernel density estimate with Silverman's rule-of-thumb bandwidth
//! (Silverman 1986, eq. 3.31: h = 0.9 min(sd, IQR / 1.34) n^-1/5), its local maxima, and each
//! one's topographic prominence.

use serde::Serialize;

use super::BumpsError;
use super::input::check_finite;
use crate::analysis::descriptive::quantile_sorted;

/// Grid points of the density by default.
pub const DEFAULT_GRID_POINTS: usize = 512;

/// A lobe counts when its prominence is at least this fraction of the highest peak's height.
pub const DEFAULT_MIN_PROMINENCE_FRACTION: f64 = 0.05;

/// The grid spans the sample's range widened by this many bandwidths each side, where the
/// kernel has fallen to exp(-4.5) = 1 % of its peak.
const GRID_MARGIN_BANDWIDTHS: f64 = 3.0;

/// Kernels are summed out to this many bandwidths (exp(-32) = 1e-14 beyond).
const KERNEL_CUTOFF_BANDWIDTHS: f64 = 8.0;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KdeOptions {
    pub grid_points: usize,
    pub min_prominence_fraction: f64,
}

impl Default for KdeOptions {
    fn default() -> Self {
        KdeOptions {
            grid_points: DEFAULT_GRID_POINTS,
            min_prominence_fraction: DEFAULT_MIN_PROMINENCE_FRACTION,
        }
    }
}

/// A local maximum of the density.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Lobe {
    /// Where it peaks [sample units].
    pub position: f64,
    /// The density there [1 / sample units].
    pub height: f64,
    /// Its height above the higher of the two lowest points that separate it from higher
    /// ground (or from the grid's end where there is none) on either side.
    pub prominence: f64,
}

/// The density and its lobes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KdeLobes {
    pub bandwidth: f64,
    pub grid: Vec<f64>,
    pub density: Vec<f64>,
    /// Every local maximum, in order of position.
    pub peaks: Vec<Lobe>,
    /// The peaks whose prominence reaches the stated fraction of the highest peak.
    pub lobes: Vec<Lobe>,
}

/// Silverman's rule-of-thumb bandwidth; min(sd, IQR / 1.34) falls back to the sd where the
/// IQR is zero (more than half the sample on one value). `Err` for fewer than two samples or
/// a sample of one value.
pub fn silverman_bandwidth(sample: &[f64]) -> Result<f64, BumpsError> {
    check_finite("sample", sample)?;
    if sample.len() < 2 {
        return Err(BumpsError::TooShort {
            what: "sample for a density",
            have: sample.len(),
            need: 2,
        });
    }
    let n = sample.len() as f64;
    let mean = sample.iter().sum::<f64>() / n;
    let sd = (sample.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    if sd.is_nan() || sd <= 0.0 {
        return Err(BumpsError::Degenerate {
            what: "sample for a density",
            value: mean,
        });
    }
    let mut sorted = sample.to_vec();
    sorted.sort_by(f64::total_cmp);
    let iqr = quantile_sorted(&sorted, 0.75).unwrap_or(0.0)
        - quantile_sorted(&sorted, 0.25).unwrap_or(0.0);
    let spread = if iqr > 0.0 { sd.min(iqr / 1.34) } else { sd };
    Ok(0.9 * spread * n.powf(-0.2))
}

/// The Gaussian KDE of `sample` on a grid and its lobes.
pub fn kde_lobes(sample: &[f64], options: &KdeOptions) -> Result<KdeLobes, BumpsError> {
    let h = silverman_bandwidth(sample)?;
    if options.grid_points < 3 {
        return Err(BumpsError::InvalidParameter {
            what: "KDE grid points",
            expected: "at least 3",
            value: options.grid_points as f64,
        });
    }
    let f = options.min_prominence_fraction;
    if !(0.0..1.0).contains(&f) {
        return Err(BumpsError::InvalidParameter {
            what: "minimum prominence fraction",
            expected: "in [0, 1)",
            value: f,
        });
    }
    let mut sorted = sample.to_vec();
    sorted.sort_by(f64::total_cmp);
    let (lo, hi) = (
        sorted[0] - GRID_MARGIN_BANDWIDTHS * h,
        sorted[sorted.len() - 1] + GRID_MARGIN_BANDWIDTHS * h,
    );
    let step = (hi - lo) / (options.grid_points - 1) as f64;
    let grid: Vec<f64> = (0..options.grid_points)
        .map(|i| lo + i as f64 * step)
        .collect();
    let norm = 1.0 / (sorted.len() as f64 * h * (std::f64::consts::TAU).sqrt());
    let cut = KERNEL_CUTOFF_BANDWIDTHS * h;
    let density: Vec<f64> = grid
        .iter()
        .map(|&x| {
            let a = sorted.partition_point(|&s| s < x - cut);
            let b = sorted.partition_point(|&s| s <= x + cut);
            norm * sorted[a..b]
                .iter()
                .map(|s| (-0.5 * ((x - s) / h).powi(2)).exp())
                .sum::<f64>()
        })
        .collect();
    let peaks: Vec<Lobe> = peak_prominences(&density)
        .into_iter()
        .map(|(i, prominence)| Lobe {
            position: grid[i],
            height: density[i],
            prominence,
        })
        .collect();
    let top = peaks.iter().map(|p| p.height).fold(0.0, f64::max);
    let lobes = peaks
        .iter()
        .copied()
        .filter(|p| p.prominence >= f * top)
        .collect();
    Ok(KdeLobes {
        bandwidth: h,
        grid,
        density,
        peaks,
        lobes,
    })
}

/// The local maxima of `y` (a plateau counts once, at its first point) with their topographic
/// prominences: on each side, the lowest value between the peak and the first strictly higher
/// point (or the end); the prominence is the peak's height above the higher of the two.
pub fn peak_prominences(y: &[f64]) -> Vec<(usize, f64)> {
    let mut out = Vec::new();
    for i in 1..y.len().saturating_sub(1) {
        if y[i] <= y[i - 1] {
            continue;
        }
        // the plateau's end, and whether it comes down after it
        let mut j = i;
        while j + 1 < y.len() && y[j + 1] == y[i] {
            j += 1;
        }
        if j + 1 >= y.len() || y[j + 1] > y[i] {
            continue;
        }
        let mut left_min = y[i];
        for v in y[..i].iter().rev() {
            if *v > y[i] {
                break;
            }
            left_min = left_min.min(*v);
        }
        let mut right_min = y[i];
        for v in &y[j + 1..] {
            if *v > y[i] {
                break;
            }
            right_min = right_min.min(*v);
        }
        out.push((i, y[i] - left_min.max(right_min)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::TAU;

    fn normal(rng: &mut ChaCha8Rng, mean: f64, sd: f64) -> f64 {
        let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        mean + sd * (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
    }

    #[test]
    fn prominence_is_the_height_above_the_higher_saddle() {
        //          0    1    2    3    4    5    6    7    8
        let y = [0.0, 3.0, 1.0, 2.0, 0.5, 5.0, 5.0, 4.0, 4.5];
        let p = peak_prominences(&y);
        // 1: higher ground (5) lies right past the saddles 1 and 0.5, none left: the higher
        // of the lowest points each side is max(0, 0.5). 3: between 1 (left) and 0.5 (right).
        // 5 (a plateau): the highest, saddles 0 (left end) and 4 (right end's minimum).
        assert_eq!(p, vec![(1, 2.5), (3, 1.0), (5, 1.0)]);
    }

    #[test]
    fn the_bandwidth_follows_silvermans_rule_of_thumb() {
        let x: Vec<f64> = (0..100).map(|i| i as f64).collect();
        // sd = 29.01, IQR / 1.34 = 49.5 / 1.34 = 36.9: sd wins; n^-1/5 = 0.398
        let sd = (x.iter().map(|v| (v - 49.5f64).powi(2)).sum::<f64>() / 99.0).sqrt();
        let h = silverman_bandwidth(&x).unwrap();
        assert!((h - 0.9 * sd * 100f64.powf(-0.2)).abs() < 1e-12, "{h}");
        assert!(matches!(
            silverman_bandwidth(&[1.0; 10]),
            Err(BumpsError::Degenerate { .. })
        ));
        assert!(matches!(
            silverman_bandwidth(&[1.0]),
            Err(BumpsError::TooShort { .. })
        ));
        assert!(matches!(
            silverman_bandwidth(&[1.0, f64::NAN]),
            Err(BumpsError::NotFinite { .. })
        ));
    }

    #[test]
    fn a_single_normal_has_one_lobe_and_the_density_integrates_to_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let x: Vec<f64> = (0..2000).map(|_| normal(&mut rng, 0.02, 0.01)).collect();
        let k = kde_lobes(&x, &KdeOptions::default()).unwrap();
        assert_eq!(k.lobes.len(), 1, "{:?}", k.lobes);
        assert!((k.lobes[0].position - 0.02).abs() < 0.002, "{:?}", k.lobes);
        let dx = k.grid[1] - k.grid[0];
        let integral: f64 = k.density.iter().sum::<f64>() * dx;
        assert!((integral - 1.0).abs() < 0.01, "{integral}");
    }

    #[test]
    fn two_well_separated_normals_give_two_lobes() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let x: Vec<f64> = (0..2000)
            .map(|i| {
                if i % 3 == 0 {
                    normal(&mut rng, 0.05, 0.01)
                } else {
                    normal(&mut rng, -0.01, 0.01)
                }
            })
            .collect();
        let k = kde_lobes(&x, &KdeOptions::default()).unwrap();
        assert_eq!(k.lobes.len(), 2, "{:?}", k.lobes);
        assert!((k.lobes[0].position + 0.01).abs() < 0.003, "{:?}", k.lobes);
        assert!((k.lobes[1].position - 0.05).abs() < 0.003, "{:?}", k.lobes);
        // The smaller mode (a third of the mass) stands out by most of its height.
        assert!(
            k.lobes[1].prominence > 0.8 * k.lobes[1].height,
            "{:?}",
            k.lobes
        );
    }
}
