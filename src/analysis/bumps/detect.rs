//! The detection rule: a peak of the residual's PSD in the band is a mode when it exceeds the
//! noise floor by a chi-square threshold, Bonferroni-corrected over the band's bins, so that
//! in Gaussian noise the family-wise false-alarm rate is at most alpha.
//!
//! - Null model: [`super::null`] (the PSD's mean g_k and degrees of freedom nu_k per bin
//!   under white noise, the harmonic fit included).
//! - Noise floor. S = median_k(S_k / g_k) / (m_nu / nu), the median over the band's bins of
//!   the PSD relative to its null shape, divided by the median of chi2(nu)/nu so that it is
//!   unbiased under the null. The median stays on the floor while fewer than half of the
//!   band's bins hold modes or their lobes, where a mean would rise with them; the band
//!   (0.1-0.6 Hz) is narrow enough that the closed loop's noise is taken as flat across it.
//! - Threshold. Bin k is above the floor when S_k > S g_k q_k, with q_k from the chi-square
//!   law of the bin and the order-statistic law of the median floor ([`super::threshold`]),
//!   Bonferroni-corrected over the M bins of the band: in noise P(any bin) <= alpha. A
//!   detected mode is such a bin that is a local maximum of S_k / g_k; peaks within a lobe
//!   (+-2 bins) of a stronger one are that one's lobe. Measured, the family-wise rate is
//!   0.5-0.95 alpha for 30-300 s records through the fit (the tests check it).
//! - Amplitude. The mode's power is its main lobe's excess over the null, P = df sum_{|i-k|<=2}
//!   (S_i - S g_i), and its amplitude sqrt(2 P) (a sinusoid A sin carries A^2/2); its frequency
//!   the lobe's excess-weighted mean frequency.

use super::BumpsError;
use super::null::{MIN_GAIN, NullModel};
use super::spectrum::{MAIN_LOBE_HALF_WIDTH, Psd, lobe_centroid};
use super::threshold::{FloorLaw, chi_square_upper_quantile};
use crate::analysis::descriptive::quantile_sorted;
use serde::Serialize;

/// Default family-wise false-alarm rate in pure Gaussian noise.
pub const DEFAULT_ALPHA: f64 = 0.01;

/// One detected mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DetectedMode {
    /// The main lobe's excess-weighted mean frequency [Hz].
    pub frequency_hz: f64,
    /// sqrt(2 P) [signal units].
    pub amplitude: f64,
    /// P, the main lobe's power above the null [signal^2].
    pub power: f64,
    /// The peak bin's frequency [Hz].
    pub peak_bin_hz: f64,
    /// S_k at the peak and the threshold it passed [signal^2 / Hz].
    pub peak_psd: f64,
    pub threshold_psd: f64,
    /// Bonferroni-adjusted p-value of the peak bin, M P_k(S_k / (S g_k)) capped at 1, the
    /// floor's sampling error included: below alpha exactly when the bin passed.
    pub p_value: f64,
}

/// What the rule found in a band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Detection {
    /// The estimated white level S [signal^2 / Hz].
    pub noise_floor: f64,
    /// Mean nu_k over the band.
    pub dof: f64,
    /// M, the bins tested.
    pub bins_tested: usize,
    pub alpha: f64,
    /// Modes, strongest first.
    pub modes: Vec<DetectedMode>,
}

/// Applies the rule to `psd` in the band of `null` at family-wise false-alarm rate `alpha`.
pub fn detect_modes(psd: &Psd, null: &NullModel, alpha: f64) -> Result<Detection, BumpsError> {
    if alpha.is_nan() || alpha <= 0.0 || alpha >= 1.0 {
        return Err(BumpsError::InvalidParameter {
            what: "false-alarm rate alpha",
            expected: "in (0, 1)",
            value: alpha,
        });
    }
    let s = &psd.density;
    let tested: Vec<usize> = null
        .tested
        .clone()
        .filter(|&k| null.gain_at(k) > MIN_GAIN && k < s.len())
        .collect();
    if tested.len() < 3 {
        return Err(BumpsError::TooShort {
            what: "frequency bins in the band for a median noise floor",
            have: tested.len(),
            need: 3,
        });
    }
    let m = tested.len() as f64;
    let dof = tested.iter().map(|&k| null.dof_at(k)).sum::<f64>() / m;
    let mut relative: Vec<f64> = tested.iter().map(|&k| s[k] / null.gain_at(k)).collect();
    relative.sort_by(f64::total_cmp);
    let median = quantile_sorted(&relative, 0.5).unwrap_or(0.0);
    let median_ratio = chi_square_upper_quantile(dof, 0.5)? / dof;
    let floor = median / median_ratio;
    let law = FloorLaw::new(dof, tested.len())?;
    // q_k depends on the bin only through nu_k, which takes few values across a band.
    let mut q_of_nu: Vec<(f64, f64)> = Vec::new();
    let mut candidates = Vec::new();
    for &k in &tested {
        let nu = null.dof_at(k);
        let q = match q_of_nu.iter().find(|(n, _)| *n == nu) {
            Some(&(_, q)) => q,
            None => {
                let q = law.threshold(nu, alpha)?;
                q_of_nu.push((nu, q));
                q
            }
        };
        let threshold = floor * null.gain_at(k) * q;
        // A peak of the PSD relative to its null shape: at 30 s the fit leaves the harmonics'
        // bins 0.56 of their neighbours' level, and on S itself they could hardly be peaks.
        let white = |i: usize| s[i] / null.gain_at(i).max(MIN_GAIN);
        let left_ok = k == 0 || white(k) > white(k - 1);
        let right_ok = k + 1 >= s.len() || white(k) >= white(k + 1);
        if s[k] > threshold && left_ok && right_ok {
            candidates.push((k, threshold));
        }
    }
    candidates.sort_by(|a, b| (s[b.0] / b.1).total_cmp(&(s[a.0] / a.1)));
    let mut modes: Vec<DetectedMode> = Vec::new();
    let mut kept: Vec<usize> = Vec::new();
    for (k, threshold) in candidates {
        if kept.iter().any(|&q| q.abs_diff(k) <= MAIN_LOBE_HALF_WIDTH) {
            continue;
        }
        kept.push(k);
        let excess = |i: usize| s[i] - floor * null.gain_at(i);
        let lo = k.saturating_sub(MAIN_LOBE_HALF_WIDTH);
        let hi = (k + MAIN_LOBE_HALF_WIDTH).min(s.len() - 1);
        let power = ((lo..=hi).map(excess).sum::<f64>() * psd.df_hz).max(0.0);
        let ratio = s[k] / (floor * null.gain_at(k));
        modes.push(DetectedMode {
            frequency_hz: lobe_centroid(psd, k, excess),
            amplitude: (2.0 * power).sqrt(),
            power,
            peak_bin_hz: psd.frequency_hz(k),
            peak_psd: s[k],
            threshold_psd: threshold,
            p_value: law.adjusted_exceedance(null.dof_at(k), ratio),
        });
    }
    Ok(Detection {
        noise_floor: floor,
        dof,
        bins_tested: tested.len(),
        alpha,
        modes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::bumps::spectrum::{WelchOptions, welch_psd};
    use std::f64::consts::TAU;

    fn white(seconds: f64, seed: u64, line: f64) -> Vec<f64> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..(seconds * 100.0) as usize)
            .map(|i| {
                let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
                let t = i as f64 / 100.0;
                (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos() + line * (TAU * 0.41 * t).sin()
            })
            .collect()
    }

    #[test]
    fn a_line_in_white_noise_is_a_mode_with_its_amplitude_and_a_tiny_p_value() {
        // sigma 1 at 100 Hz: 0.02 /Hz; a 0.2 line carries 0.02, its lobe peaks 10x the floor.
        let psd = welch_psd(&white(300.0, 4, 0.2), 100.0, &WelchOptions::default()).unwrap();
        let null = NullModel::white(&psd, 0.1, 0.6).unwrap();
        let d = detect_modes(&psd, &null, DEFAULT_ALPHA).unwrap();
        assert_eq!(d.bins_tested, 11);
        assert!((d.noise_floor / 0.02 - 1.0).abs() < 0.15, "{d:?}");
        assert_eq!(d.modes.len(), 1, "{d:?}");
        let m = d.modes[0];
        assert!(
            (m.frequency_hz - 0.41).abs() < psd.df_hz && m.peak_bin_hz == 0.4,
            "{m:?}"
        );
        // sd(A)/A = sqrt(4 s2 (35/18) / (L P) 1.165 / 29) / 2 = 3 %: 15 % is 5 sd.
        assert!((m.amplitude / 0.2 - 1.0).abs() < 0.15, "{m:?}");
        assert!(m.p_value < 1e-6 && m.peak_psd > m.threshold_psd, "{m:?}");
        assert!(detect_modes(&psd, &null, 0.0).is_err());
    }

    /// Without a fit, the rule's rate in white noise: 1000 records of 30 s (nu = 3.9, the
    /// floor's spread largest) at alpha = 0.01. Bonferroni and the neighbours' pull on the
    /// median make it at most alpha (measured 0.7-0.8 alpha): the count must not exceed
    /// Binomial(1000, 0.01)'s 99.9 % interval, nor fall below Binomial(1000, 0.005)'s.
    #[test]
    fn white_noise_alarms_at_most_at_the_stated_rate() {
        use rayon::prelude::*;
        let (_, hi) = crate::analysis::bumps::tests::binomial_interval(1000, 0.01);
        let (lo, _) = crate::analysis::bumps::tests::binomial_interval(1000, 0.005);
        let alarms: usize = (0..1000u64)
            .into_par_iter()
            .map(|s| {
                let psd = welch_psd(&white(30.0, 100 + s, 0.0), 100.0, &WelchOptions::default());
                let psd = psd.unwrap();
                let null = NullModel::white(&psd, 0.1, 0.6).unwrap();
                usize::from(!detect_modes(&psd, &null, 0.01).unwrap().modes.is_empty())
            })
            .sum();
        assert!(
            (lo..=hi).contains(&alarms),
            "{alarms} of 1000, bounds [{lo}, {hi}]"
        );
    }
}
