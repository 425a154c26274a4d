//! The null model of the detection rule ([`super::detect`]): the residual's PSD expected
//! under white Gaussian noise, bin by bin.
//!
//! Under white Gaussian noise of variance s2 passed through the harmonic fit,
//! a Welch bin is a quadratic form (1/N_B) |C^T x|^2 in the record x: C holds the real and
//! imaginary parts of each segment's windowed, detrended DFT vector, and x has covariance
//! s2 (I - P), P the fit's projector. So the bin's mean is s2 tr V and its variance
//! 2 s2^2 tr V^2 with V = C^T C - (A^T C)^T (A^T A)^-1 (A^T C), and the Satterthwaite
//! match S_k ~ S g_k chi2(nu_k) / nu_k gives nu_k = (tr V)^2 / tr V^2 and g_k, the fraction
//! of the white level the fit leaves. Without a fit V = C^T C and nu_k is Percival &
//! Walden's (1993) eq. 292b (2 N_B / (1 + 2 sum (1 - m/N_B) rho_m^2), 1.89 N_B for Hann at
//! 50 %). The fit matters in short records: it removes 2K+1 degrees of freedom, each a
//! 1/T-wide slice at a harmonic; at 30 s with f_ref = 0.1 Hz, g_k = 0.56 at the harmonics
//! and nu_k = 3.2 against 3.9. A white null would read those notches as a low floor: in
//! simulation they lifted a rule's false-alarm rate from 0.05 to 0.13.

use std::ops::RangeInclusive;

use rustfft::num_complex::Complex;
use serde::Serialize;

use super::BumpsError;
use super::residual::HarmonicBasis;
use super::spectrum::{MAIN_LOBE_HALF_WIDTH, Psd, hann};

/// Bins whose null keeps less than this of the white level are not tested (a bin the fit
/// removed entirely: no noise, no signal left there).
pub const MIN_GAIN: f64 = 1e-9;

/// The PSD's expected shape and degrees of freedom under the null, per bin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NullModel {
    /// The bins tested (the band).
    pub tested: RangeInclusive<usize>,
    /// The first bin of `gain` and `dof`: the band widened by a main lobe each side.
    pub first: usize,
    /// g_k: the null's mean as a fraction of the white level 2 s2 / f_s.
    pub gain: Vec<f64>,
    /// nu_k: the null's equivalent degrees of freedom.
    pub dof: Vec<f64>,
}

impl NullModel {
    /// The null for white noise with no fit removed (g = 1 away from 0 and Nyquist).
    pub fn white(psd: &Psd, lo_hz: f64, hi_hz: f64) -> Result<Self, BumpsError> {
        null_model(psd, None, lo_hz, hi_hz)
    }

    /// The null for white noise after the harmonic fit `basis` was removed from the record
    /// whose PSD is `psd`.
    pub fn after_fit(
        psd: &Psd,
        basis: &HarmonicBasis,
        lo_hz: f64,
        hi_hz: f64,
    ) -> Result<Self, BumpsError> {
        null_model(psd, Some(basis), lo_hz, hi_hz)
    }

    /// g_k (1 outside the computed bins).
    pub fn gain_at(&self, k: usize) -> f64 {
        k.checked_sub(self.first)
            .and_then(|i| self.gain.get(i))
            .copied()
            .unwrap_or(1.0)
    }

    /// nu_k (2 outside the computed bins).
    pub fn dof_at(&self, k: usize) -> f64 {
        k.checked_sub(self.first)
            .and_then(|i| self.dof.get(i))
            .copied()
            .unwrap_or(2.0)
    }
}

fn null_model(
    psd: &Psd,
    basis: Option<&HarmonicBasis>,
    lo_hz: f64,
    hi_hz: f64,
) -> Result<NullModel, BumpsError> {
    let tested = psd.bins_in(lo_hz, hi_hz)?;
    let (l, hop, nb) = (psd.segment_len, psd.hop, psd.segments);
    if nb == 0 || l < 2 || psd.density.len() != l / 2 + 1 {
        return Err(BumpsError::TooShort {
            what: "PSD segments (or bins) for a null model",
            have: nb.min(psd.density.len()),
            need: 1,
        });
    }
    if let Some(b) = basis {
        let covered = (nb - 1) * hop + l;
        if b.len() < covered {
            return Err(BumpsError::LengthMismatch {
                what: "harmonic design and the PSD's segments",
                left: b.len(),
                right: covered,
            });
        }
        if ((b.dt_s() * psd.sample_rate_hz) - 1.0).abs() > 1e-9 {
            return Err(BumpsError::InvalidParameter {
                what: "harmonic design's sample interval against the PSD's sample rate",
                expected: "dt = 1 / f_s",
                value: b.dt_s(),
            });
        }
    }
    let first = tested.start().saturating_sub(MAIN_LOBE_HALF_WIDTH);
    let last = (tested.end() + MAIN_LOBE_HALF_WIDTH).min(l / 2);
    let window = hann(l);
    let energy: f64 = window.iter().map(|w| w * w).sum();
    let (mut gain, mut dof) = (Vec::new(), Vec::new());
    for k in first..=last {
        let one_sided = if k == 0 || (l.is_multiple_of(2) && k == l / 2) {
            1.0
        } else {
            2.0
        };
        let v = bin_covariance(&window, k, hop, nb, basis);
        let d = 2 * nb;
        let trace: f64 = (0..d).map(|a| v[a * d + a]).sum();
        let frob: f64 = v.iter().map(|x| x * x).sum();
        gain.push((one_sided * trace / (2.0 * nb as f64 * energy)).max(0.0));
        dof.push(if frob > 0.0 {
            trace * trace / frob
        } else {
            2.0
        });
    }
    Ok(NullModel {
        tested,
        first,
        gain,
        dof,
    })
}

/// V (2 N_B square, row-major) for bin k: the covariance of the segments' real and imaginary
/// DFT parts under unit white noise, less what the fit's projector takes.
fn bin_covariance(
    window: &[f64],
    k: usize,
    hop: usize,
    nb: usize,
    basis: Option<&HarmonicBasis>,
) -> Vec<f64> {
    let l = window.len();
    let step = -std::f64::consts::TAU * k as f64 / l as f64;
    let mut c: Vec<Complex<f64>> = window
        .iter()
        .enumerate()
        .map(|(t, w)| Complex::from_polar(*w, step * t as f64))
        .collect();
    // The segment's mean is removed before the window: c_t - mean(c) is the linear form.
    let mean = c.iter().sum::<Complex<f64>>() / l as f64;
    c.iter_mut().for_each(|z| *z -= mean);
    let d = 2 * nb;
    let mut v = vec![0.0; d * d];
    // C^T C: only segments that overlap (shift m hop < L) meet; the blocks repeat along j.
    for m in 0..nb {
        let shift = m * hop;
        if shift >= l {
            break;
        }
        let mut block = [[0.0; 2]; 2];
        for (late, early) in c[shift..].iter().zip(&c) {
            let (la, ea) = ([late.re, late.im], [early.re, early.im]);
            for (row, l) in block.iter_mut().zip(la) {
                for (cell, e) in row.iter_mut().zip(ea) {
                    *cell += l * e;
                }
            }
        }
        for j in 0..nb - m {
            for (a, row) in block.iter().enumerate() {
                for (b, cell) in row.iter().enumerate() {
                    // segment j's part a against segment j + m's part b
                    let (r, s) = (2 * j + a, 2 * (j + m) + b);
                    v[r * d + s] = *cell;
                    v[s * d + r] = *cell;
                }
            }
        }
    }
    let Some(basis) = basis else {
        return v;
    };
    let p = basis.columns();
    let kh = basis.harmonics();
    let dt = basis.dt_s();
    // D+-_h = sum_t c_t e^{+-i w_h t dt}; the constant column's sum_t c_t is zero.
    let mut plus = vec![Complex::new(0.0, 0.0); kh];
    let mut minus = vec![Complex::new(0.0, 0.0); kh];
    for (t, z) in c.iter().enumerate() {
        let e1 = Complex::from_polar(1.0, basis.omega(1) * t as f64 * dt);
        let mut e = Complex::new(1.0, 0.0);
        for h in 0..kh {
            e *= e1;
            plus[h] += z * e;
            minus[h] += z * e.conj();
        }
    }
    let constant = c.iter().sum::<Complex<f64>>();
    // Y = L^-1 A^T C, one column per segment part, then V -= Y^T Y.
    let mut y = vec![0.0; p * d];
    let mut col = vec![0.0; p];
    for j in 0..nb {
        let start = (j * hop) as f64 * dt;
        let mut z = vec![constant; p];
        for h in 0..kh {
            let e = Complex::from_polar(1.0, basis.omega(h + 1) * start);
            let (a, b) = (e * plus[h], e.conj() * minus[h]);
            z[1 + 2 * h] = (a + b) * 0.5;
            z[2 + 2 * h] = (a - b) * Complex::new(0.0, -0.5);
        }
        for part in 0..2 {
            for (x, zc) in col.iter_mut().zip(&z) {
                *x = if part == 0 { zc.re } else { zc.im };
            }
            basis.whiten(&mut col);
            for (i, x) in col.iter().enumerate() {
                y[i * d + 2 * j + part] = *x;
            }
        }
    }
    for r in 0..d {
        for s in r..d {
            let yy: f64 = (0..p).map(|i| y[i * d + r] * y[i * d + s]).sum();
            v[r * d + s] -= yy;
            if s != r {
                v[s * d + r] -= yy;
            }
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::bumps::spectrum::{WelchOptions, welch_psd};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::TAU;

    fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
        let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
    }

    #[test]
    fn the_white_null_is_flat_with_welchs_degrees_of_freedom() {
        let psd = welch_psd(&vec![0.0; 30_000], 100.0, &WelchOptions::default()).unwrap();
        let null = NullModel::white(&psd, 0.1, 0.6).unwrap();
        for k in null.tested.clone() {
            let (g, nu) = (null.gain[k - null.first], null.dof[k - null.first]);
            assert!((g - 1.0).abs() < 1e-12, "{g}");
            assert!(
                (nu / psd.dof_white - 1.0).abs() < 1e-9,
                "{nu} {}",
                psd.dof_white
            );
        }
    }

    /// The fit's null, computed, against 8000 records of unit noise with the fit removed. The
    /// simulated mean of S_k / (2 / f_s) has a relative sd of sqrt(2 / nu / R), and nu from
    /// the simulated variance about sqrt((12 / nu + 2) / R + 8 / nu / R) (chi2(nu)/nu has
    /// excess kurtosis 12 / nu): each is checked to 4.5 sd.
    #[test]
    fn the_null_after_the_fit_matches_simulated_noise() {
        let (fs, n) = (100.0, 3000);
        let basis = HarmonicBasis::new(0.1, 10, 0.01, n).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let reps = 8000;
        let mut sum = [0.0; 13];
        let mut sq = [0.0; 13];
        let mut shape = None;
        for _ in 0..reps {
            let x: Vec<f64> = (0..n).map(|_| gaussian(&mut rng)).collect();
            let psd = welch_psd(&basis.remove_fit(&x), fs, &WelchOptions::default()).unwrap();
            for k in 2..=12 {
                let r = psd.density[k] / (2.0 / fs);
                sum[k] += r;
                sq[k] += r * r;
            }
            shape.get_or_insert(psd);
        }
        let psd = shape.unwrap();
        let null = NullModel::after_fit(&psd, &basis, 0.1, 0.6).unwrap();
        assert_eq!(null.first, 0);
        for k in 2..=12 {
            let mean = sum[k] / reps as f64;
            let var = sq[k] / reps as f64 - mean * mean;
            let (g, nu) = (null.gain[k], null.dof[k]);
            let r = reps as f64;
            let sd_mean = (2.0 / nu / r).sqrt();
            let sd_nu = ((12.0 / nu + 2.0) / r + 8.0 / nu / r).sqrt();
            assert!(
                (mean / g - 1.0).abs() < 4.5 * sd_mean,
                "bin {k}: {mean} against {g}"
            );
            let nu_sim = 2.0 * mean * mean / var;
            assert!(
                (nu_sim / nu - 1.0).abs() < 4.5 * sd_nu,
                "bin {k}: {nu_sim} against {nu}"
            );
        }
        // The harmonics (even bins at 0.05 Hz spacing) lose about 1 / (1.5 T df) = 44 % at 30 s
        // (two degrees of freedom over a 1/T slice, seen through 1.5 bins of noise bandwidth).
        assert!((null.gain[4] - 0.556).abs() < 0.01, "{}", null.gain[4]);
        assert!(null.dof[4] < 0.9 * psd.dof_white);
    }
}
