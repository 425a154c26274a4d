//! Hartigan & Hartigan's dip test of unimodality (Ann. Statist. 13:70, 1985): the dip is the
//! largest distance between the empirical CDF and the closest unimodal CDF, computed by the
//! published algorithm (P. M. Hartigan, Appl. Statist. 34:320, 1985, AS 217, with Maechler's
//! 1994 termination fix and Lu's 2003 correction of the LCM distance): the greatest convex
//! minorant and least concave majorant are fitted over a shrinking modal interval [low, high]
//! until the largest distance between them no longer exceeds the dip found so far.
//!
//! Its p-value is by Monte Carlo under the uniform distribution, the least favourable
//! unimodal null (Hartigan & Hartigan 1985): p = (1 + #{dip_sim >= dip}) / (1 + n_sim), from
//! n_sim uniform samples of the same size, each from its own SplitMix64 stream of the seed
//! (the workspace's seed mixer), so p is reproducible whatever the thread count.
//!
//! The dip's floor is 1/(2n) (half an ECDF step), as in R's `diptest::dip` default.

use rayon::prelude::*;
use serde::Serialize;

use super::BumpsError;
use super::input::check_finite;
use crate::campaign::seeds::mix;

/// Monte Carlo samples for the p-value by default: its resolution 1/2001, and its standard
/// error at p = 0.05 is 0.005.
pub const DEFAULT_SIMULATIONS: usize = 2000;

/// The seed of the uniform samples by default.
pub const DEFAULT_SEED: u64 = 0x5EED_D1B5;

/// The dip test's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DipTest {
    pub samples: usize,
    /// The dip statistic, in [1/(2n), 1/4].
    pub dip: f64,
    pub p_value: f64,
    pub simulations: usize,
    pub seed: u64,
}

/// The dip of a sample (in any order). `Err` for an empty sample or a non-finite value.
pub fn dip_statistic(sample: &[f64]) -> Result<f64, BumpsError> {
    check_finite("sample for the dip", sample)?;
    if sample.is_empty() {
        return Err(BumpsError::TooShort {
            what: "sample for the dip",
            have: 0,
            need: 1,
        });
    }
    let mut x = sample.to_vec();
    x.sort_by(f64::total_cmp);
    Ok(dip_sorted(&x))
}

/// The dip and its Monte Carlo p-value from `simulations` uniform samples of the same size.
/// `Err` for fewer than 4 samples (the dip cannot exceed its floor), or no simulations.
pub fn dip_test(sample: &[f64], simulations: usize, seed: u64) -> Result<DipTest, BumpsError> {
    if sample.len() < 4 {
        return Err(BumpsError::TooShort {
            what: "sample for the dip test",
            have: sample.len(),
            need: 4,
        });
    }
    if simulations == 0 {
        return Err(BumpsError::InvalidParameter {
            what: "dip test simulations",
            expected: "at least 1",
            value: 0.0,
        });
    }
    let dip = dip_statistic(sample)?;
    let n = sample.len();
    let exceed = (0..simulations)
        .into_par_iter()
        .filter(|&s| uniform_dip(n, seed, s as u64) >= dip)
        .count();
    Ok(DipTest {
        samples: n,
        dip,
        p_value: (1 + exceed) as f64 / (1 + simulations) as f64,
        simulations,
        seed,
    })
}

/// The dip of simulation `s`: n uniforms from SplitMix64 (Steele, Lea & Flood 2014) started
/// at the mixed (seed, s); `mix(z)` is its output function applied to z + the golden gamma.
pub fn uniform_dip(n: usize, seed: u64, s: u64) -> f64 {
    const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;
    let state = mix(seed ^ mix(s));
    let mut x: Vec<f64> = (0..n as u64)
        .map(|i| {
            (mix(state.wrapping_add(i.wrapping_mul(GAMMA))) >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect();
    x.sort_by(f64::total_cmp);
    dip_sorted(&x)
}

/// AS 217 on sorted data. Indices are 1-based as in the paper (index 0 unused), and the
/// distances are kept in units of 1/(2n) until the end (Maechler's rescaling), so the floor
/// is 1. Index differences are taken in f64: with ties a difference of x can be zero, and
/// the resulting inf/NaN distance then never wins a comparison, as in the published code.
fn dip_sorted(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    let half_step = 0.5 / n.max(1) as f64;
    if n < 2 || sorted[n - 1] == sorted[0] {
        return half_step;
    }
    let x = |i: usize| sorted[i - 1];
    let d = |a: usize, b: usize| a as f64 - b as f64;
    // mn[j]: the GCM's previous vertex for the points 1..j; mj[k]: the LCM's next for k..n.
    let mut mn = vec![0usize; n + 1];
    let mut mj = vec![0usize; n + 1];
    mn[1] = 1;
    for j in 2..=n {
        mn[j] = j - 1;
        loop {
            let (a, b) = (mn[j], mn[mn[j]]);
            if a == 1 || (x(j) - x(a)) * d(a, b) < (x(a) - x(b)) * d(j, a) {
                break;
            }
            mn[j] = b;
        }
    }
    mj[n] = n;
    for k in (1..n).rev() {
        mj[k] = k + 1;
        loop {
            let (a, b) = (mj[k], mj[mj[k]]);
            if a == n || (x(k) - x(a)) * d(a, b) < (x(a) - x(b)) * d(k, a) {
                break;
            }
            mj[k] = b;
        }
    }
    let mut gcm = vec![0usize; n + 2];
    let mut lcm = vec![0usize; n + 2];
    let (mut low, mut high) = (1usize, n);
    let mut dip = 1.0_f64;
    // Each pass narrows [low, high] or stops: at most n passes.
    for _ in 0..n {
        if low >= high {
            break;
        }
        // The GCM's vertices from high down to low, the LCM's from low up to high.
        gcm[1] = high;
        let mut l_gcm = 1;
        while gcm[l_gcm] > low {
            gcm[l_gcm + 1] = mn[gcm[l_gcm]];
            l_gcm += 1;
        }
        lcm[1] = low;
        let mut l_lcm = 1;
        while lcm[l_lcm] < high {
            lcm[l_lcm + 1] = mj[lcm[l_lcm]];
            l_lcm += 1;
        }
        // The largest distance between GCM and LCM over [low, high], walking both vertex
        // lists towards each other; ig, ih record where it occurred.
        let (mut ig, mut ih) = (l_gcm, l_lcm);
        let (mut ix, mut iv) = (l_gcm - 1, 2usize);
        let mut dist = 0.0_f64;
        if l_gcm != 2 || l_lcm != 2 {
            loop {
                let (g, l) = (gcm[ix], lcm[iv]);
                if g > l {
                    // the LCM's vertex l against the GCM's chord (gcm[ix + 1], g)
                    let g1 = gcm[ix + 1];
                    let dx = (d(l, g1) + 1.0) - (x(l) - x(g1)) * d(g, g1) / (x(g) - x(g1));
                    iv += 1;
                    if dx >= dist {
                        dist = dx;
                        ig = ix + 1;
                        ih = iv - 1;
                    }
                } else {
                    // the GCM's vertex g against the LCM's chord (lcm[iv - 1], l)
                    let l1 = lcm[iv - 1];
                    let dx = (x(g) - x(l1)) * d(l, l1) / (x(l) - x(l1)) - (d(g, l1) - 1.0);
                    ix -= 1;
                    if dx >= dist {
                        dist = dx;
                        ig = ix + 1;
                        ih = iv;
                    }
                }
                ix = ix.max(1);
                iv = iv.min(l_lcm);
                if gcm[ix] == lcm[iv] {
                    break;
                }
            }
        } else {
            dist = 1.0;
        }
        if dist < dip {
            break;
        }
        // The dips of the ECDF from the GCM's chords left of the mode and the LCM's right.
        let mut dip_l = 0.0_f64;
        for j in ig..l_gcm {
            let (jb, je) = (gcm[j + 1], gcm[j]);
            let mut worst = 1.0_f64;
            if je - jb > 1 && x(je) != x(jb) {
                let c = d(je, jb) / (x(je) - x(jb));
                for jr in jb..=je {
                    let t = (d(jr, jb) + 1.0) - (x(jr) - x(jb)) * c;
                    if t > worst {
                        worst = t;
                    }
                }
            }
            dip_l = dip_l.max(worst);
        }
        let mut dip_u = 0.0_f64;
        for k in ih..l_lcm {
            let (kb, ke) = (lcm[k], lcm[k + 1]);
            let mut worst = 1.0_f64;
            if ke - kb > 1 && x(ke) != x(kb) {
                let c = d(ke, kb) / (x(ke) - x(kb));
                for kr in kb..=ke {
                    let t = (x(kr) - x(kb)) * c - (d(kr, kb) - 1.0);
                    if t > worst {
                        worst = t;
                    }
                }
            }
            dip_u = dip_u.max(worst);
        }
        dip = dip.max(dip_l).max(dip_u);
        if low == gcm[ig] && high == lcm[ih] {
            break;
        }
        low = gcm[ig];
        high = lcm[ih];
    }
    dip * half_step
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::TAU;

    fn normal(rng: &mut ChaCha8Rng, mean: f64) -> f64 {
        let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        mean + (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
    }

    #[test]
    fn an_evenly_spaced_sample_has_the_floor_dip_of_half_a_step() {
        for n in [4usize, 10, 101, 1000] {
            let x: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
            let dip = dip_statistic(&x).unwrap();
            assert!((dip - 0.5 / n as f64).abs() < 1e-15, "{n}: {dip}");
        }
    }

    #[test]
    fn two_equal_point_masses_have_the_largest_dip_a_quarter() {
        for m in [2usize, 50, 500] {
            let x: Vec<f64> = (0..2 * m).map(|i| if i < m { 0.0 } else { 1.0 }).collect();
            let dip = dip_statistic(&x).unwrap();
            assert!((dip - 0.25).abs() < 1e-12, "{m}: {dip}");
        }
    }

    #[test]
    fn the_dip_ignores_order_location_and_scale() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let x: Vec<f64> = (0..300)
            .map(|i| normal(&mut rng, if i % 2 == 0 { 0.0 } else { 2.5 }))
            .collect();
        let dip = dip_statistic(&x).unwrap();
        let moved: Vec<f64> = x.iter().rev().map(|v| 3.0 * v - 7.0).collect();
        assert!((dip_statistic(&moved).unwrap() - dip).abs() < 1e-12);
        assert!(dip > 0.5 / 300.0 && dip <= 0.25);
    }

    /// The simulated null against the critical values tabulated with R's diptest (qDiptab,
    /// also shipped by the Python package): n = 100, median 0.035462, 95 % point 0.051128.
    /// With 4000 samples the median's sd is 0.5 / sqrt(4000) / f, f = 50 the density there
    /// (0.4 of probability over the 0.3-0.7 points 0.0080 apart): 1.6e-4; the 95 % point's
    /// sqrt(0.0475 / 4000) / 9.2 = 3.7e-4 (f from the 0.90-0.98 points). Checked to 4 sd.
    #[test]
    fn the_simulated_null_matches_the_published_critical_values() {
        let mut dips: Vec<f64> = (0..4000u64)
            .into_par_iter()
            .map(|s| uniform_dip(100, 77, s))
            .collect();
        dips.sort_by(f64::total_cmp);
        let q = |p: f64| crate::analysis::descriptive::quantile_sorted(&dips, p).unwrap();
        assert!((q(0.5) - 0.035_462).abs() < 6.4e-4, "{}", q(0.5));
        assert!((q(0.95) - 0.051_128).abs() < 1.5e-3, "{}", q(0.95));
    }

    #[test]
    fn normal_samples_are_not_called_multimodal() {
        // Under the uniform null P(p <= 0.05) = 0.05; a normal has a smaller dip, so even
        // 3 of 20 is unlikely (0.08 for uniform, far less here).
        let mut accepted = 0;
        for seed in 0..20 {
            let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
            let x: Vec<f64> = (0..500).map(|_| normal(&mut rng, 0.0)).collect();
            let t = dip_test(&x, DEFAULT_SIMULATIONS, seed).unwrap();
            accepted += usize::from(t.p_value > 0.05);
        }
        assert!(accepted >= 18, "{accepted} of 20");
    }

    #[test]
    fn a_clearly_bimodal_mixture_is_called_multimodal() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let x: Vec<f64> = (0..500)
            .map(|i| normal(&mut rng, if i % 2 == 0 { -2.0 } else { 2.0 }))
            .collect();
        let t = dip_test(&x, DEFAULT_SIMULATIONS, DEFAULT_SEED).unwrap();
        assert!(t.p_value < 0.01, "{t:?}");
        assert!((t.p_value - 1.0 / 2001.0).abs() < 1e-15, "{t:?}");
    }

    #[test]
    fn the_p_value_is_reproducible_from_its_seed_and_bad_input_is_refused() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let x: Vec<f64> = (0..200).map(|_| normal(&mut rng, 0.0)).collect();
        let a = dip_test(&x, 500, 11).unwrap();
        assert_eq!(a, dip_test(&x, 500, 11).unwrap());
        assert!(a.p_value >= 1.0 / 501.0 && a.p_value <= 1.0);
        assert!(matches!(
            dip_test(&x[..3], 500, 1),
            Err(BumpsError::TooShort { .. })
        ));
        assert!(matches!(
            dip_test(&x, 0, 1),
            Err(BumpsError::InvalidParameter { .. })
        ));
        let mut nan = x.clone();
        nan[3] = f64::INFINITY;
        assert!(matches!(
            dip_test(&nan, 10, 1),
            Err(BumpsError::NotFinite { index: 3, .. })
        ));
    }
}
