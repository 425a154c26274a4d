//! The make-up of a tracking error (or of any uniformly sampled signal): its mean, the
//! harmonics of the reference period, the band around the flapping frequency, a
//! low-frequency band (the envelope's slow oscillations, the paper's "bumps") and the rest.
//!
//! Method, in this order:
//! 1. the mean and the first `harmonics` harmonics of `1 / reference_period_s` are fitted by
//!    least squares (the window need not hold whole periods, so the regressors are solved
//!    together rather than projected one by one);
//! 2. the residual's discrete Fourier transform splits it by frequency: the band
//!    `flapping_hz ± flapping_half_width_hz`, the band `low_band_hz`, and the rest; each
//!    part's RMS follows from Parseval's theorem, so the squares of the parts add up to the
//!    residual's mean square (the bands do not overlap);
//! 3. the strongest oscillation in the low band is located on a Hann-windowed, zero-padded
//!    spectrum of the residual (frequency and amplitude of the equivalent sine).

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use serde::Serialize;

/// How the signal is split.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bands {
    /// Period of the reference whose harmonics are fitted [s] (30 s in the paper).
    pub reference_period_s: f64,
    /// Harmonics of the reference fitted (3: the table).
    pub harmonics: usize,
    /// Flapping frequency [Hz] (1.2 Hz).
    pub flapping_hz: f64,
    /// Half-width of the flapping band [Hz].
    pub flapping_half_width_hz: f64,
    /// The low-frequency band [Hz] (0.1-0.6 Hz: the envelope's slow oscillations).
    pub low_band_hz: [f64; 2],
}

impl Bands {
    /// The paper's protocol: a 30 s reference, three harmonics, flapping at 1.2 Hz (± 0.3 Hz),
    /// the 0.1-0.6 Hz band.
    #[must_use]
    pub const fn paper() -> Self {
        Self {
            reference_period_s: 30.0,
            harmonics: 3,
            flapping_hz: 1.2,
            flapping_half_width_hz: 0.3,
            low_band_hz: [0.1, 0.6],
        }
    }
}

/// One fitted harmonic `amplitude sin(2 pi k t / T + phase)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Harmonic {
    /// Its order k.
    pub order: usize,
    pub amplitude: f64,
    /// Phase at t = 0 of the time axis given [rad].
    pub phase_rad: f64,
}

/// The strongest sinusoid in a band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpectralPeak {
    pub frequency_hz: f64,
    /// Amplitude of the equivalent sine.
    pub amplitude: f64,
}

/// The parts of a signal (in its unit).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decomposition {
    pub bands: Bands,
    pub samples: usize,
    pub duration_s: f64,
    /// RMS of the whole signal.
    pub total_rms: f64,
    pub mean: f64,
    pub harmonics: Vec<Harmonic>,
    /// RMS of the residual in the flapping band.
    pub flapping_band_rms: f64,
    /// RMS of the residual in the low band.
    pub low_band_rms: f64,
    /// RMS of what is left (neither mean, harmonics, nor the two bands).
    pub rest_rms: f64,
    /// The strongest oscillation in the low band.
    pub low_band_peak: SpectralPeak,
}

/// Why a signal cannot be decomposed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecompositionError {
    #[error("{0} samples: at least {1} are needed for {2} harmonics")]
    TooShort(usize, usize, usize),
    #[error("time and values differ in length ({0} and {1})")]
    Lengths(usize, usize),
    #[error("sample {index} at t = {time_s} s is off the uniform clock of step {dt_s} s")]
    NotUniform {
        index: usize,
        time_s: f64,
        dt_s: f64,
    },
    #[error("sample {index} is not finite ({value})")]
    NotFinite { index: usize, value: f64 },
    #[error("the bands are not valid: {0}")]
    Bands(&'static str),
    #[error("the harmonics' least-squares system is singular: the window is too short")]
    Singular,
}

/// Decomposes `values` sampled at `time_s` (uniform) as [`Bands`] says.
///
/// # Errors
/// [`DecompositionError`]: too few samples, a non-uniform clock, non-finite values, bands that
/// overlap or lie beyond the Nyquist frequency.
pub fn decompose(
    time_s: &[f64],
    values: &[f64],
    bands: Bands,
) -> Result<Decomposition, DecompositionError> {
    let dt = checked_dt(time_s, values, &bands)?;
    let n = values.len();
    let (mean, harmonics, residual) = fit_harmonics(time_s, values, &bands)?;
    let spectrum = power_spectrum(&residual);
    let df = 1.0 / (n as f64 * dt);
    let band_rms = |lo: f64, hi: f64| {
        let mut p = 0.0;
        for (k, &pk) in spectrum.iter().enumerate() {
            let f = k as f64 * df;
            if f >= lo && f < hi {
                p += pk;
            }
        }
        p.sqrt()
    };
    let residual_ms = residual.iter().map(|r| r * r).sum::<f64>() / n as f64;
    let flapping = band_rms(
        bands.flapping_hz - bands.flapping_half_width_hz,
        bands.flapping_hz + bands.flapping_half_width_hz,
    );
    let low = band_rms(bands.low_band_hz[0], bands.low_band_hz[1]);
    let rest = (residual_ms - flapping * flapping - low * low)
        .max(0.0)
        .sqrt();
    let total_rms = (values.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    Ok(Decomposition {
        bands,
        samples: n,
        duration_s: n as f64 * dt,
        total_rms,
        mean,
        harmonics,
        flapping_band_rms: flapping,
        low_band_rms: low,
        rest_rms: rest,
        low_band_peak: peak_in_band(&residual, dt, bands.low_band_hz),
    })
}

/// The checks of [`decompose`] (lengths, enough samples, finite values, a uniform clock, valid
/// bands), and the clock's step [s].
fn checked_dt(time_s: &[f64], values: &[f64], bands: &Bands) -> Result<f64, DecompositionError> {
    let n = values.len();
    if time_s.len() != n {
        return Err(DecompositionError::Lengths(time_s.len(), n));
    }
    let unknowns = 2 * bands.harmonics + 1;
    if n < 4 * unknowns || n < 16 {
        return Err(DecompositionError::TooShort(
            n,
            (4 * unknowns).max(16),
            bands.harmonics,
        ));
    }
    if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(DecompositionError::NotFinite { index, value });
    }
    let dt = (time_s[n - 1] - time_s[0]) / (n - 1) as f64;
    for (index, &t) in time_s.iter().enumerate() {
        if !(dt > 0.0 && (t - time_s[0] - index as f64 * dt).abs() <= 0.01 * dt) {
            return Err(DecompositionError::NotUniform {
                index,
                time_s: t,
                dt_s: dt,
            });
        }
    }
    check_bands(bands, dt)?;
    Ok(dt)
}

fn check_bands(b: &Bands, dt: f64) -> Result<(), DecompositionError> {
    let nyquist = 0.5 / dt;
    let [lo, hi] = b.low_band_hz;
    let (f_lo, f_hi) = (
        b.flapping_hz - b.flapping_half_width_hz,
        b.flapping_hz + b.flapping_half_width_hz,
    );
    if !(b.reference_period_s.is_finite() && b.reference_period_s > 0.0) {
        return Err(DecompositionError::Bands(
            "the reference period must be > 0",
        ));
    }
    if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi && hi <= nyquist) {
        return Err(DecompositionError::Bands(
            "the low band must be 0 <= lo < hi <= the Nyquist frequency",
        ));
    }
    if !(f_lo.is_finite() && f_hi.is_finite() && 0.0 < f_lo && f_lo < f_hi && f_hi <= nyquist) {
        return Err(DecompositionError::Bands(
            "the flapping band must lie within (0, the Nyquist frequency]",
        ));
    }
    if f_lo < hi && lo < f_hi {
        return Err(DecompositionError::Bands(
            "the flapping band and the low band overlap",
        ));
    }
    Ok(())
}

/// Least squares on [1, cos(k w t), sin(k w t)], k = 1..K: the mean, the harmonics and the
/// residual. The time axis is taken from its first sample for conditioning and the phases
/// are moved back to t = 0.
fn fit_harmonics(
    time_s: &[f64],
    values: &[f64],
    bands: &Bands,
) -> Result<(f64, Vec<Harmonic>, Vec<f64>), DecompositionError> {
    let m = 2 * bands.harmonics + 1;
    let w = std::f64::consts::TAU / bands.reference_period_s;
    let t0 = time_s[0];
    let row = |t: f64, out: &mut Vec<f64>| {
        out.clear();
        out.push(1.0);
        for k in 1..=bands.harmonics {
            let a = k as f64 * w * (t - t0);
            out.push(a.cos());
            out.push(a.sin());
        }
    };
    let mut ata = vec![0.0; m * m];
    let mut atb = vec![0.0; m];
    let mut r = Vec::with_capacity(m);
    for (&t, &v) in time_s.iter().zip(values) {
        row(t, &mut r);
        for i in 0..m {
            atb[i] += r[i] * v;
            for j in 0..m {
                ata[i * m + j] += r[i] * r[j];
            }
        }
    }
    let c = solve(&mut ata, &mut atb, m).ok_or(DecompositionError::Singular)?;
    let mut residual = Vec::with_capacity(values.len());
    for (&t, &v) in time_s.iter().zip(values) {
        row(t, &mut r);
        residual.push(v - r.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>());
    }
    let harmonics = (1..=bands.harmonics)
        .map(|k| {
            // a cos(x) + b sin(x) = A sin(x + phi), A = hypot(a, b), phi = atan2(a, b);
            // x = k w (t - t0), so the phase at t = 0 is phi - k w t0
            let (a, b) = (c[2 * k - 1], c[2 * k]);
            let phase = (a.atan2(b) - k as f64 * w * t0).rem_euclid(std::f64::consts::TAU);
            Harmonic {
                order: k,
                amplitude: a.hypot(b),
                phase_rad: phase,
            }
        })
        .collect();
    Ok((c[0], harmonics, residual))
}

/// Gaussian elimination with partial pivoting on the `m x m` system (row-major).
fn solve(a: &mut [f64], b: &mut [f64], m: usize) -> Option<Vec<f64>> {
    let scale = a.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
    for col in 0..m {
        let pivot =
            (col..m).max_by(|&i, &j| a[i * m + col].abs().total_cmp(&a[j * m + col].abs()))?;
        if a[pivot * m + col].abs() <= 1e-12 * scale {
            return None;
        }
        if pivot != col {
            for j in 0..m {
                a.swap(pivot * m + j, col * m + j);
            }
            b.swap(pivot, col);
        }
        for i in col + 1..m {
            let f = a[i * m + col] / a[col * m + col];
            for j in col..m {
                a[i * m + j] -= f * a[col * m + j];
            }
            b[i] -= f * b[col];
        }
    }
    let mut x = vec![0.0; m];
    for i in (0..m).rev() {
        let s: f64 = (i + 1..m).map(|j| a[i * m + j] * x[j]).sum();
        x[i] = (b[i] - s) / a[i * m + i];
    }
    Some(x)
}

/// The one-sided power spectrum of `x` (no window): bin k holds the part of the mean square
/// at frequency k / (N dt), so that the bins sum to mean(x^2) (Parseval).
fn power_spectrum(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut buf: Vec<Complex<f64>> = x.iter().map(|&v| Complex::new(v, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let norm = 1.0 / (n as f64 * n as f64);
    (0..=n / 2)
        .map(|k| {
            let p = buf[k].norm_sqr() * norm;
            // every bin but DC and (for even n) Nyquist has its mirror image
            if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
                p
            } else {
                2.0 * p
            }
        })
        .collect()
}

/// The low band of a signal's spectrum after its mean and the reference's harmonics are
/// removed (step 3 of the method): (frequency [Hz], amplitude of the equivalent sine) on the
/// zero-padded grid, which depends only on the number of samples and the sample time.
///
/// # Errors
/// As [`decompose`].
pub fn low_band_spectrum(
    time_s: &[f64],
    values: &[f64],
    bands: Bands,
) -> Result<Vec<(f64, f64)>, DecompositionError> {
    let dt = checked_dt(time_s, values, &bands)?;
    let (_, _, residual) = fit_harmonics(time_s, values, &bands)?;
    Ok(band_spectrum(&residual, dt, bands.low_band_hz))
}

/// The strongest line of the mean power of several spectra on one grid (each from
/// [`low_band_spectrum`] of a realisation of equal length): the expected spectrum's peak,
/// which a single realisation's peak scatters around.
#[must_use]
pub fn strongest_mean_line(spectra: &[Vec<(f64, f64)>]) -> SpectralPeak {
    let mut best = SpectralPeak {
        frequency_hz: f64::NAN,
        amplitude: 0.0,
    };
    let Some(first) = spectra.first() else {
        return best;
    };
    let k = spectra.len() as f64;
    for (i, &(f, _)) in first.iter().enumerate() {
        let power: f64 = spectra
            .iter()
            .map(|s| s.get(i).map_or(0.0, |&(_, a)| a * a))
            .sum::<f64>()
            / k;
        let a = power.sqrt();
        if a > best.amplitude {
            best = SpectralPeak {
                frequency_hz: f,
                amplitude: a,
            };
        }
    }
    best
}

/// The strongest sinusoid of `x` in `band` on a Hann-windowed spectrum zero-padded eight
/// times (a sine of amplitude A gives |X| = A sum(w) / 2 at its frequency).
fn peak_in_band(x: &[f64], dt: f64, band: [f64; 2]) -> SpectralPeak {
    strongest_mean_line(&[band_spectrum(x, dt, band)])
}

/// The Hann-windowed, eight times zero-padded amplitude spectrum of `x` within `band`.
fn band_spectrum(x: &[f64], dt: f64, band: [f64; 2]) -> Vec<(f64, f64)> {
    let n = x.len();
    let padded = (8 * n).next_power_of_two();
    let mut buf = vec![Complex::new(0.0, 0.0); padded];
    let mut window_sum = 0.0;
    for (i, &v) in x.iter().enumerate() {
        let w = 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / (n - 1) as f64).cos();
        window_sum += w;
        buf[i] = Complex::new(v * w, 0.0);
    }
    FftPlanner::new().plan_fft_forward(padded).process(&mut buf);
    let df = 1.0 / (padded as f64 * dt);
    buf.iter()
        .enumerate()
        .take(padded / 2 + 1)
        .map(|(k, c)| (k as f64 * df, 2.0 * c.norm() / window_sum))
        .filter(|&(f, _)| f >= band[0] && f < band[1])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// 60 s at 1 kHz: every component below completes whole cycles, so the parts are
    /// orthogonal and only the noise blurs them.
    fn clock() -> Vec<f64> {
        (0..60_000).map(|i| i as f64 * 1e-3).collect()
    }

    fn sine(t: f64, a: f64, f: f64, phase: f64) -> f64 {
        a * (std::f64::consts::TAU * f * t + phase).sin()
    }

    #[test]
    fn known_parts_are_recovered_to_the_noise_level() {
        let t = clock();
        let sigma = 0.005;
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        // uniform noise of standard deviation sigma (variance of U(-a, a) is a^2 / 3)
        let a_noise = sigma * 3f64.sqrt();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| {
                0.022
                    + sine(t, 0.017, 1.0 / 30.0, 0.3)
                    + sine(t, 0.015, 2.0 / 30.0, -1.0)
                    + sine(t, 0.011, 3.0 / 30.0, 2.0)
                    + sine(t, 0.010, 1.2, 0.0)
                    + sine(t, 0.012, 0.25, 1.0)
                    + rng.random_range(-a_noise..a_noise)
            })
            .collect();
        let d = decompose(&t, &x, Bands::paper()).unwrap();
        // a least-squares coefficient's noise is sigma sqrt(2 / N) = 2.9e-5: 5 of them
        let tol = 5.0 * sigma * (2.0 / 60_000.0_f64).sqrt();
        assert!((d.mean - 0.022).abs() < tol, "{}", d.mean);
        for (h, (a, phase)) in d
            .harmonics
            .iter()
            .zip([(0.017, 0.3), (0.015, -1.0), (0.011, 2.0)])
        {
            assert!((h.amplitude - a).abs() < tol, "{h:?}");
            let dphi = (h.phase_rad - phase).rem_euclid(std::f64::consts::TAU);
            assert!(dphi.min(std::f64::consts::TAU - dphi) < tol / a, "{h:?}");
        }
        // a sine of amplitude A has RMS A / sqrt 2; the noise adds sigma^2 times the band's
        // share of the spectrum (0.6 / 500 and 0.5 / 500 Hz): under 2 % of these bands' power
        let band_tol = |rms: f64, a: f64| ((rms * rms) / (a * a / 2.0) - 1.0).abs() < 0.03;
        assert!(
            band_tol(d.flapping_band_rms, 0.010),
            "{}",
            d.flapping_band_rms
        );
        assert!(band_tol(d.low_band_rms, 0.012), "{}", d.low_band_rms);
        // what is left is the noise (its RMS known to 1/sqrt(2N) relative, 5 of them)
        assert!(((d.rest_rms / sigma) - 1.0).abs() < 5.0 / (2.0 * 60_000.0_f64).sqrt() + 0.002);
        // the bumps' frequency within a tenth of the spectral resolution 1/60 Hz
        assert!((d.low_band_peak.frequency_hz - 0.25).abs() < 1.0 / 600.0);
        assert!((d.low_band_peak.amplitude - 0.012).abs() < 0.001);
    }

    #[test]
    fn the_parts_of_a_residual_add_up_to_its_mean_square() {
        let t: Vec<f64> = (0..37_123).map(|i| 3.7 + i as f64 * 1e-3).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let x: Vec<f64> = t
            .iter()
            .map(|&t| {
                sine(t, 0.05, 0.37, 0.2) + sine(t, 0.02, 1.1, 0.0) + rng.random_range(-0.01..0.01)
            })
            .collect();
        let d = decompose(&t, &x, Bands::paper()).unwrap();
        let fitted_ms: f64 = d.mean * d.mean
            + d.harmonics
                .iter()
                .map(|h| h.amplitude * h.amplitude / 2.0)
                .sum::<f64>();
        let parts = d.flapping_band_rms.powi(2) + d.low_band_rms.powi(2) + d.rest_rms.powi(2);
        // the fit and the residual are orthogonal; the harmonics' own cross terms over a
        // window of 1.24 periods are what keeps this from being exact
        let total = d.total_rms.powi(2);
        assert!(
            ((fitted_ms + parts) / total - 1.0).abs() < 0.05,
            "{fitted_ms} {parts} {total}"
        );
        assert!(d.low_band_peak.frequency_hz > 0.35 && d.low_band_peak.frequency_hz < 0.39);
    }

    #[test]
    fn bad_input_is_refused_with_the_cause() {
        let t = clock();
        let mut x = vec![0.0; t.len()];
        x[17] = f64::NAN;
        assert!(matches!(
            decompose(&t, &x, Bands::paper()),
            Err(DecompositionError::NotFinite { index: 17, .. })
        ));
        let mut jittered = t.clone();
        jittered[500] += 0.5e-3;
        assert!(matches!(
            decompose(&jittered, &vec![0.0; t.len()], Bands::paper()),
            Err(DecompositionError::NotUniform { index: 500, .. })
        ));
        let overlapping = Bands {
            low_band_hz: [0.1, 1.0],
            ..Bands::paper()
        };
        assert!(matches!(
            decompose(&t, &vec![0.0; t.len()], overlapping),
            Err(DecompositionError::Bands(_))
        ));
        assert!(matches!(
            decompose(&t[..10], &x[..10], Bands::paper()),
            Err(DecompositionError::TooShort(10, ..))
        ));
    }
}
