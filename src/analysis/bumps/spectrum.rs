//! The residual's one-sided power spectral density by Welch's method (Welch 1967): Hann
//! segments overlapping by half, each segment's mean removed, periodograms averaged.
//!
//! Normalisation: S_k = c_k / (f_s sum_t w_t^2) * mean_j |X_j(k)|^2, c_k = 2 for interior bins
//! and 1 at 0 and Nyquist, X_j the DFT of segment j times the window. Then Parseval gives
//! sum_k S_k df = mean_j sum_t w_t^2 x_jt^2 / sum_t w_t^2, the window-weighted mean square: the
//! PSD's integral (the rectangle rule over the bins) is the variance of a zero-mean record.

use std::ops::RangeInclusive;

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use serde::Serialize;

use super::BumpsError;
use super::input::{check_finite, check_positive};

/// Default bin spacing f_s / L [Hz]: the segment spans 1 / 0.05 Hz = 20 s, so lines 0.05 Hz
/// apart fall in different bins (0.27 Hz against 0.25 Hz, the calibration's question).
pub const DEFAULT_RESOLUTION_HZ: f64 = 0.05;

/// Half-width of the Hann window's main lobe [bins]: its transform's first zeros lie at +-2
/// bins, and the bins within hold 99.9 % of a line's power (1.4985 of the 1.5 bins of
/// equivalent noise bandwidth for a line 0.4 bins off a bin).
pub const MAIN_LOBE_HALF_WIDTH: usize = 2;

/// Welch's parameters: the segment length follows from the resolution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WelchOptions {
    /// The largest bin spacing accepted [Hz]: L = ceil(f_s / resolution).
    pub resolution_hz: f64,
}

impl Default for WelchOptions {
    fn default() -> Self {
        WelchOptions {
            resolution_hz: DEFAULT_RESOLUTION_HZ,
        }
    }
}

/// A one-sided PSD and how it was averaged.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Psd {
    pub sample_rate_hz: f64,
    /// Bin spacing f_s / L [Hz]; bin k is at k df.
    pub df_hz: f64,
    /// L, samples per segment.
    pub segment_len: usize,
    /// Hop between segment starts, floor(L / 2) (50 % overlap).
    pub hop: usize,
    /// Segments averaged (samples after the last whole segment are not used).
    pub segments: usize,
    /// Equivalent degrees of freedom of each interior bin for white noise (Percival & Walden
    /// 1993, eq. 292b): 2 N_B / (1 + 2 sum_m (1 - m/N_B) rho_m^2), rho_m the window's
    /// overlap correlation at lag m hops (1/6 for Hann at 50 %, so nu -> 1.89 N_B).
    pub dof_white: f64,
    /// S_k [signal^2 / Hz], k = 0..=L/2.
    pub density: Vec<f64>,
}

impl Psd {
    pub fn frequency_hz(&self, k: usize) -> f64 {
        k as f64 * self.df_hz
    }

    /// The PSD's integral, sum_k S_k df.
    pub fn integral(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.df_hz
    }

    /// The bins at frequencies within [lo, hi] Hz (to 1e-9 of a bin); `Err` if none.
    pub fn bins_in(&self, lo_hz: f64, hi_hz: f64) -> Result<RangeInclusive<usize>, BumpsError> {
        let last = self.density.len().saturating_sub(1);
        let first = (lo_hz / self.df_hz - 1e-9).ceil().max(0.0);
        let end = (hi_hz / self.df_hz + 1e-9).floor().min(last as f64);
        if !(lo_hz.is_finite() && hi_hz.is_finite()) || first > end {
            return Err(BumpsError::NoBins {
                lo_hz,
                hi_hz,
                df_hz: self.df_hz,
                nyquist_hz: self.frequency_hz(last),
            });
        }
        Ok(first as usize..=end as usize)
    }
}

/// The periodic Hann window w_t = sin^2(pi t / L) (the DFT-even form, which makes its
/// transform vanish at +-2 bins and beyond).
pub fn hann(len: usize) -> Vec<f64> {
    (0..len)
        .map(|t| (std::f64::consts::PI * t as f64 / len as f64).sin().powi(2))
        .collect()
}

/// Percival & Walden's equivalent degrees of freedom (eq. 292b) of `segments` averaged
/// periodograms of `window`, segment starts `hop` apart.
pub fn welch_dof(window: &[f64], hop: usize, segments: usize) -> f64 {
    let energy: f64 = window.iter().map(|w| w * w).sum();
    let nb = segments as f64;
    let mut sum = 0.0;
    for m in 1..segments {
        let shift = m * hop;
        if shift >= window.len() {
            break;
        }
        let rho: f64 = window[shift..]
            .iter()
            .zip(window)
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / energy;
        sum += (1.0 - m as f64 / nb) * rho * rho;
    }
    2.0 * nb / (1.0 + 2.0 * sum)
}

/// Welch's PSD of a uniformly sampled record (`Err` on non-finite samples, bad parameters, or
/// a record shorter than one segment).
pub fn welch_psd(
    x: &[f64],
    sample_rate_hz: f64,
    options: &WelchOptions,
) -> Result<Psd, BumpsError> {
    check_positive("sample rate [Hz]", sample_rate_hz)?;
    check_positive("Welch resolution [Hz]", options.resolution_hz)?;
    check_finite("record", x)?;
    let len = (sample_rate_hz / options.resolution_hz - 1e-9)
        .ceil()
        .max(2.0) as usize;
    if x.len() < len {
        return Err(BumpsError::TooShort {
            what: "record for one Welch segment",
            have: x.len(),
            need: len,
        });
    }
    let hop = (len / 2).max(1);
    let segments = (x.len() - len) / hop + 1;
    let window = hann(len);
    let energy: f64 = window.iter().map(|w| w * w).sum();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(len);
    let half = len / 2;
    let mut acc = vec![0.0; half + 1];
    let mut buf = vec![Complex::new(0.0, 0.0); len];
    for j in 0..segments {
        let seg = &x[j * hop..j * hop + len];
        let mean = seg.iter().sum::<f64>() / len as f64;
        for ((b, v), w) in buf.iter_mut().zip(seg).zip(&window) {
            *b = Complex::new((v - mean) * w, 0.0);
        }
        fft.process(&mut buf);
        for (a, b) in acc.iter_mut().zip(&buf) {
            *a += b.norm_sqr();
        }
    }
    let density = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || (len.is_multiple_of(2) && k == half) {
                1.0
            } else {
                2.0
            };
            one_sided * a / (segments as f64 * sample_rate_hz * energy)
        })
        .collect();
    Ok(Psd {
        sample_rate_hz,
        df_hz: sample_rate_hz / len as f64,
        segment_len: len,
        hop,
        segments,
        dof_white: welch_dof(&window, hop, segments),
        density,
    })
}

/// The power in a band and where it peaks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BandSummary {
    pub lo_hz: f64,
    pub hi_hz: f64,
    /// sum of S_k df over the bins in [lo, hi] [signal^2].
    pub power: f64,
    /// Frequency of the highest bin in the band [Hz].
    pub peak_bin_hz: f64,
    /// The power-weighted mean frequency of that bin's main lobe (+-2 bins, those in the band)
    /// [Hz], so always in [lo, hi]: for a line
    /// well above the noise, its frequency to a small fraction of a bin (the sampled Hann
    /// lobe's centroid lies within 1e-3 bins of the line).
    pub dominant_hz: f64,
}

/// Band power and dominant frequency in [lo, hi] Hz.
pub fn band_summary(psd: &Psd, lo_hz: f64, hi_hz: f64) -> Result<BandSummary, BumpsError> {
    let bins = psd.bins_in(lo_hz, hi_hz)?;
    let peak = bins
        .clone()
        .max_by(|&a, &b| psd.density[a].total_cmp(&psd.density[b]))
        .unwrap_or(*bins.start());
    let power = psd.density[bins.clone()].iter().sum::<f64>() * psd.df_hz;
    // the lobe's bins inside the band only: a peak at the band's edge is the band's, and its
    // centroid must not wander out of it
    let inside = |k: usize| {
        if bins.contains(&k) {
            psd.density[k]
        } else {
            0.0
        }
    };
    Ok(BandSummary {
        lo_hz,
        hi_hz,
        power,
        peak_bin_hz: psd.frequency_hz(peak),
        dominant_hz: lobe_centroid(psd, peak, inside),
    })
}

/// The window [f (1 - fraction), f (1 + fraction)] around the flapping frequency.
pub fn flapping_window(f_flap_hz: f64, half_width_fraction: f64) -> (f64, f64) {
    (
        f_flap_hz * (1.0 - half_width_fraction),
        f_flap_hz * (1.0 + half_width_fraction),
    )
}

/// The mean frequency of the main lobe around bin `peak`, weighted by `weight(k)` (clamped at
/// zero); the peak bin's frequency if every weight is zero.
pub fn lobe_centroid(psd: &Psd, peak: usize, weight: impl Fn(usize) -> f64) -> f64 {
    let lo = peak.saturating_sub(MAIN_LOBE_HALF_WIDTH);
    let hi = (peak + MAIN_LOBE_HALF_WIDTH).min(psd.density.len().saturating_sub(1));
    let (mut sw, mut swf) = (0.0, 0.0);
    for k in lo..=hi {
        let w = weight(k).max(0.0);
        sw += w;
        swf += w * psd.frequency_hz(k);
    }
    if sw > 0.0 {
        swf / sw
    } else {
        psd.frequency_hz(peak)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::TAU;

    fn sine(t: f64, a: f64, f: f64, phase: f64) -> f64 {
        a * (TAU * f * t + phase).sin()
    }

    fn gaussian(rng: &mut ChaCha8Rng, sigma: f64) -> f64 {
        let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        sigma * (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
    }

    /// Each segment's window-weighted mean square (after its mean is removed), averaged.
    fn weighted_mean_square(x: &[f64], psd: &Psd) -> f64 {
        let w = hann(psd.segment_len);
        let e: f64 = w.iter().map(|w| w * w).sum();
        (0..psd.segments)
            .map(|j| {
                let seg = &x[j * psd.hop..j * psd.hop + psd.segment_len];
                let m = seg.iter().sum::<f64>() / seg.len() as f64;
                seg.iter()
                    .zip(&w)
                    .map(|(v, w)| (w * (v - m)).powi(2))
                    .sum::<f64>()
                    / e
            })
            .sum::<f64>()
            / psd.segments as f64
    }

    #[test]
    fn the_psd_of_white_noise_integrates_to_its_variance() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let x: Vec<f64> = (0..30_000).map(|_| gaussian(&mut rng, 0.005)).collect();
        let psd = welch_psd(&x, 100.0, &WelchOptions::default()).unwrap();
        // Parseval, exactly: the integral is the weighted mean square.
        let wms = weighted_mean_square(&x, &psd);
        assert!((psd.integral() / wms - 1.0).abs() < 1e-12);
        // And that estimates sigma^2 = 2.5e-5 with a relative sd of about
        // sqrt(2 (35/18) / L / N_B) (1 + overlap) = 0.009 here: 4 % is over 4 sd.
        assert!(
            (psd.integral() / 2.5e-5 - 1.0).abs() < 0.04,
            "{}",
            psd.integral()
        );
        // Flat at 2 sigma^2 / f_s = 5e-7 /Hz.
        let band = band_summary(&psd, 5.0, 45.0).unwrap();
        // 801 bins of relative sd sqrt(2 / 55), adjacent ones correlated 4/9: 0.9 % sd.
        assert!(
            (band.power / (801.0 * 0.05 * 5e-7) - 1.0).abs() < 0.04,
            "{}",
            band.power
        );
    }

    #[test]
    fn the_psd_of_a_sine_integrates_to_its_power_and_peaks_at_its_frequency() {
        let x: Vec<f64> = (0..30_000)
            .map(|i| sine(i as f64 / 100.0, 0.01, 0.27, 0.4))
            .collect();
        let psd = welch_psd(&x, 100.0, &WelchOptions::default()).unwrap();
        assert_eq!(psd.segment_len, 2000);
        assert!((psd.df_hz - 0.05).abs() < 1e-12);
        assert!((psd.integral() / weighted_mean_square(&x, &psd) - 1.0).abs() < 1e-12);
        // A^2 / 2 plus the squared plain mean of each segment, which the detrend moves to bins
        // 0 and 1: 5.4 cycles per segment leave a mean of up to 2 sin(0.4 pi) A / (2 pi 5.4),
        // 0.6 % of A^2 / 2 at most, 0.3 % on average over phases. The band holds A^2 / 2.
        assert!(
            (psd.integral() / 5e-5 - 1.0).abs() < 1e-2,
            "{}",
            psd.integral()
        );
        let band = band_summary(&psd, 0.1, 0.6).unwrap();
        assert!((band.peak_bin_hz - 0.25).abs() < 1e-12);
        assert!(
            (band.dominant_hz - 0.27).abs() < 2e-3,
            "{}",
            band.dominant_hz
        );
        assert!((band.power / 5e-5 - 1.0).abs() < 3e-3, "{}", band.power);
    }

    #[test]
    fn welch_dof_follows_percival_and_walden_for_hann_at_half_overlap() {
        let w = hann(2000);
        // rho_1 = 1/6 for Hann at 50 %: nu = 2 N_B / (1 + 2 (1 - 1/N_B) / 36).
        for nb in [1usize, 2, 29] {
            let n = nb as f64;
            let expected = 2.0 * n / (1.0 + 2.0 * (1.0 - 1.0 / n) / 36.0);
            assert!((welch_dof(&w, 1000, nb) - expected).abs() < 1e-6, "{nb}");
        }
    }

    #[test]
    fn a_peak_at_the_band_edge_keeps_the_dominant_frequency_in_the_band() {
        // a spectrum falling from a line at 0.05 Hz, below the band: the band's highest bin is
        // its lower edge, and the lobe around it reaches down to the line
        let psd = Psd {
            sample_rate_hz: 100.0,
            df_hz: 0.05,
            segment_len: 2000,
            hop: 1000,
            segments: 1,
            dof_white: 2.0,
            density: (0..=1000)
                .map(|k| {
                    if k == 1 {
                        1.0
                    } else {
                        1.0 / (k as f64 + 1.0).powi(4)
                    }
                })
                .collect(),
        };
        let b = band_summary(&psd, 0.1, 0.6).unwrap();
        assert!((b.peak_bin_hz - 0.1).abs() < 1e-12, "{b:?}");
        assert!(b.dominant_hz >= 0.1 && b.dominant_hz <= 0.6, "{b:?}");
    }

    #[test]
    fn short_records_bad_parameters_and_empty_bands_are_refused() {
        let x = vec![0.0; 1999];
        let short = welch_psd(&x, 100.0, &WelchOptions::default());
        assert!(matches!(
            short,
            Err(BumpsError::TooShort {
                have: 1999,
                need: 2000,
                ..
            })
        ));
        let bad = welch_psd(
            &x,
            100.0,
            &WelchOptions {
                resolution_hz: -1.0,
            },
        );
        assert!(matches!(bad, Err(BumpsError::InvalidParameter { .. })));
        let mut nan = vec![0.0; 3000];
        nan[5] = f64::NAN;
        assert!(matches!(
            welch_psd(&nan, 100.0, &WelchOptions::default()),
            Err(BumpsError::NotFinite { index: 5, .. })
        ));
        let psd = welch_psd(&vec![1.0; 3000], 100.0, &WelchOptions::default()).unwrap();
        assert!(matches!(
            psd.bins_in(0.31, 0.34),
            Err(BumpsError::NoBins { .. })
        ));
        assert!(matches!(
            psd.bins_in(60.0, 70.0),
            Err(BumpsError::NoBins { .. })
        ));
        assert_eq!(psd.bins_in(0.1, 0.6).unwrap(), 2..=12);
    }
}
