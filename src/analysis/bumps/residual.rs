//! The envelope's residual: the envelope minus its least-squares fit on the reference's
//! harmonics, a constant plus cos/sin at k f_ref for k = 1..K.
//!
//! Why a fit rather than envelope - reference: the loop tracks each harmonic k f_ref of the
//! reference with its own gain and phase error (its frequency response there), so
//! envelope - reference keeps every harmonic, scaled by G(k f_ref) - 1; those lines would
//! dominate the residual's spectrum and hide the weak modes the detector looks for. A fit
//! absorbs any gain and phase at each harmonic whatever the reference's shape; only what is
//! not periodic at f_ref is left. The reference itself serves as a check of K: its own
//! residual after the same fit ([`HarmonicResidual::reference_leftover_rms_rad`]) is the part
//! of its shape that K harmonics (or a wrong f_ref) miss, which would leak into the residual.

use std::f64::consts::TAU;

use super::BumpsError;
use super::input::{check_finite, check_positive, check_same_length, uniform_step};

/// Harmonics of the reference fitted by default: the paper's reference (a smoothed step
/// pattern of several seconds' period) has little beyond its 10th harmonic.
pub const DEFAULT_HARMONICS: usize = 10;

/// Smallest Cholesky pivot of the normalised normal equations: a smaller one means two
/// columns of the design are nearly collinear (a record barely longer than a period).
const MIN_PIVOT: f64 = 1e-10;

/// The harmonic design of a record: the columns [1, cos(w_1 t), sin(w_1 t), cos(w_2 t), ...]
/// with w_k = 2 pi k f_ref on t_i = i dt (the origin does not change their span), and the
/// Cholesky factor of its Gram matrix A^T A, which the detector's null model needs.
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicBasis {
    f_ref_hz: f64,
    harmonics: usize,
    dt_s: f64,
    len: usize,
    /// Lower-triangular Cholesky factor of A^T A, row-major, `columns()` squared.
    chol: Vec<f64>,
}

impl HarmonicBasis {
    /// The design of `len` samples `dt_s` apart; `Err` if it is singular.
    pub fn new(f_ref_hz: f64, harmonics: usize, dt_s: f64, len: usize) -> Result<Self, BumpsError> {
        let mut basis = HarmonicBasis {
            f_ref_hz,
            harmonics,
            dt_s,
            len,
            chol: Vec::new(),
        };
        let p = basis.columns();
        let mut gram = vec![0.0; p * p];
        let mut row = vec![0.0; p];
        for i in 0..len {
            basis.row(i, &mut row);
            for a in 0..p {
                for b in 0..=a {
                    gram[a * p + b] += row[a] * row[b];
                }
            }
        }
        basis.chol = cholesky(&gram, p).ok_or(BumpsError::SingularFit {
            harmonics,
            samples: len,
        })?;
        Ok(basis)
    }

    pub fn f_ref_hz(&self) -> f64 {
        self.f_ref_hz
    }

    /// K, the number of harmonics in the design.
    pub fn harmonics(&self) -> usize {
        self.harmonics
    }

    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Samples in the record.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// 2K + 1.
    pub fn columns(&self) -> usize {
        2 * self.harmonics + 1
    }

    /// Angular frequency of harmonic `k` [rad/s].
    pub fn omega(&self, k: usize) -> f64 {
        TAU * k as f64 * self.f_ref_hz
    }

    /// Row `i` of the design; harmonics by complex powers of the fundamental's phasor.
    fn row(&self, i: usize, row: &mut [f64]) {
        let theta = self.omega(1) * i as f64 * self.dt_s;
        let (s1, c1) = theta.sin_cos();
        let (mut c, mut s) = (1.0, 0.0);
        row[0] = 1.0;
        for k in 0..self.harmonics {
            (c, s) = (c * c1 - s * s1, s * c1 + c * s1);
            row[1 + 2 * k] = c;
            row[2 + 2 * k] = s;
        }
    }

    /// Solves L y = z in place (L the Cholesky factor): y^T y = z^T (A^T A)^-1 z.
    pub fn whiten(&self, z: &mut [f64]) {
        let p = self.columns();
        for a in 0..p.min(z.len()) {
            let row = &self.chol[a * p..a * p + a];
            let v = z[a] - row.iter().zip(&z[..a]).map(|(l, y)| l * y).sum::<f64>();
            z[a] = v / self.chol[a * p + a];
        }
    }

    /// x minus its least-squares fit on the design.
    pub fn remove_fit(&self, x: &[f64]) -> Vec<f64> {
        let p = self.columns();
        let mut row = vec![0.0; p];
        let mut atx = vec![0.0; p];
        for (i, v) in x.iter().enumerate() {
            self.row(i, &mut row);
            for (acc, r) in atx.iter_mut().zip(&row) {
                *acc += r * v;
            }
        }
        // (A^T A) c = A^T x: forward then back substitution through L.
        self.whiten(&mut atx);
        for a in (0..p).rev() {
            let below: f64 = (a + 1..p)
                .zip(&atx[a + 1..])
                .map(|(b, c)| self.chol[b * p + a] * c)
                .sum();
            atx[a] = (atx[a] - below) / self.chol[a * p + a];
        }
        x.iter()
            .enumerate()
            .map(|(i, v)| {
                self.row(i, &mut row);
                v - row.iter().zip(&atx).map(|(r, c)| r * c).sum::<f64>()
            })
            .collect()
    }
}

/// Cholesky factor of a symmetric positive-definite matrix (lower triangle read), or `None`
/// when a pivot falls below [`MIN_PIVOT`] of its diagonal entry.
fn cholesky(gram: &[f64], p: usize) -> Option<Vec<f64>> {
    let mut l = vec![0.0; p * p];
    for a in 0..p {
        for b in 0..=a {
            let mut v = gram[a * p + b];
            for c in 0..b {
                v -= l[a * p + c] * l[b * p + c];
            }
            if a == b {
                if v.is_nan() || v <= MIN_PIVOT * gram[a * p + a] {
                    return None;
                }
                l[a * p + a] = v.sqrt();
            } else {
                l[a * p + b] = v / l[b * p + b];
            }
        }
    }
    Some(l)
}

/// The residual of one trial's envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicResidual {
    /// Envelope minus its harmonic fit [rad], one value per sample.
    pub residual_rad: Vec<f64>,
    /// RMS of the residual [rad].
    pub residual_rms_rad: f64,
    /// RMS of the reference minus its own fit on the same design [rad]: near zero when K
    /// harmonics of f_ref describe the reference.
    pub reference_leftover_rms_rad: f64,
    /// The design (K as used: limited below Nyquist).
    pub basis: HarmonicBasis,
}

/// The harmonics that lie strictly below Nyquist, at most `requested`.
pub fn harmonics_below_nyquist(requested: usize, f_ref_hz: f64, dt_s: f64) -> usize {
    let nyquist_hz = 0.5 / dt_s;
    let below = ((nyquist_hz / f_ref_hz) * (1.0 - 1e-9)).ceil() as usize;
    requested.min(below.saturating_sub(1))
}

/// The envelope's residual after removing the reference's first `harmonics` harmonics (and a
/// constant). `time_s` uniformly sampled, the three records of one length, the record at least
/// half a reference period long (shorter, cos(2 pi f_ref t) is nearly the constant).
pub fn harmonic_residual(
    time_s: &[f64],
    envelope_rad: &[f64],
    reference_rad: &[f64],
    f_ref_hz: f64,
    harmonics: usize,
) -> Result<HarmonicResidual, BumpsError> {
    check_same_length("envelope and time", envelope_rad.len(), time_s.len())?;
    check_same_length("reference and time", reference_rad.len(), time_s.len())?;
    check_positive("reference frequency f_ref [Hz]", f_ref_hz)?;
    let dt_s = uniform_step(time_s)?;
    check_finite("envelope", envelope_rad)?;
    check_finite("reference", reference_rad)?;
    let n = time_s.len();
    let duration_s = n as f64 * dt_s;
    // Half a period at least: over less, cos and sin of the fundamental are nearly a line and
    // a constant. Between half a period and one (the paper's 20 s window of a 30 s reference)
    // the few harmonics a caller fits below its band stay well conditioned (the pivot check).
    if duration_s * f_ref_hz < 0.5 {
        return Err(BumpsError::ShorterThanReferencePeriod {
            duration_s,
            period_s: 1.0 / f_ref_hz,
        });
    }
    let k = harmonics_below_nyquist(harmonics, f_ref_hz, dt_s);
    if n <= 2 * k + 1 {
        return Err(BumpsError::TooShort {
            what: "record for the harmonic fit",
            have: n,
            need: 2 * k + 2,
        });
    }
    let basis = HarmonicBasis::new(f_ref_hz, k, dt_s, n)?;
    let residual_rad = basis.remove_fit(envelope_rad);
    let leftover = basis.remove_fit(reference_rad);
    Ok(HarmonicResidual {
        residual_rms_rad: rms(&residual_rad),
        reference_leftover_rms_rad: rms(&leftover),
        residual_rad,
        basis,
    })
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A periodic reference of no particular shape: a slow rise and fall with harmonics 1-7.
    fn reference(t: f64, f_ref: f64) -> f64 {
        let w = TAU * f_ref * t;
        0.2 + 0.30 * w.sin()
            + 0.08 * (2.0 * w + 0.3).cos()
            + 0.05 * (3.0 * w - 1.0).sin()
            + 0.02 * (5.0 * w).cos()
            + 0.01 * (7.0 * w + 0.5).sin()
    }

    /// The plant's response to it: gain 0.9 - 0.05 k and a lag of 0.15 k rad at harmonic k.
    fn tracked(t: f64, f_ref: f64) -> f64 {
        let w = TAU * f_ref * t;
        let g = |k: f64| 0.9 - 0.05 * k;
        let lag = |k: f64| 0.15 * k;
        0.21 + 0.30 * g(1.0) * (w - lag(1.0)).sin()
            + 0.08 * g(2.0) * (2.0 * w + 0.3 - lag(2.0)).cos()
            + 0.05 * g(3.0) * (3.0 * w - 1.0 - lag(3.0)).sin()
            + 0.02 * g(5.0) * (5.0 * w - lag(5.0)).cos()
            + 0.01 * g(7.0) * (7.0 * w + 0.5 - lag(7.0)).sin()
    }

    fn record(seconds: f64, fs: f64, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
        let n = (seconds * fs).round() as usize;
        let t: Vec<f64> = (0..n).map(|i| 1.5 + i as f64 / fs).collect();
        let x = t.iter().map(|&t| f(t)).collect();
        (t, x)
    }

    #[test]
    fn a_tracked_reference_leaves_nothing_while_envelope_minus_reference_keeps_its_harmonics() {
        let (t, env) = record(35.0, 100.0, |t| tracked(t, 0.1));
        let (_, r) = record(35.0, 100.0, |t| reference(t, 0.1));
        let fit = harmonic_residual(&t, &env, &r, 0.1, DEFAULT_HARMONICS).unwrap();
        assert_eq!(fit.basis.harmonics(), 10);
        assert!(fit.residual_rms_rad < 1e-10, "{}", fit.residual_rms_rad);
        assert!(fit.reference_leftover_rms_rad < 1e-10);
        let difference: Vec<f64> = env.iter().zip(&r).map(|(e, r)| e - r).collect();
        assert!(rms(&difference) > 0.03, "{}", rms(&difference));
    }

    #[test]
    fn a_mode_between_harmonics_is_kept_and_too_few_harmonics_show_in_the_reference_leftover() {
        // 0.27 Hz over 300 s lies 2.7 bins of 1/T from the 0.3 Hz harmonic: the fit takes
        // sinc(pi 0.03 300)^2 = 1e-3 of its power at most, so its RMS stays within 0.1 %.
        let mode = |t: f64| 0.01 * (TAU * 0.27 * t + 0.4).sin();
        let (t, env) = record(300.0, 100.0, |t| tracked(t, 0.1) + mode(t));
        let (_, r) = record(300.0, 100.0, |t| reference(t, 0.1));
        let fit = harmonic_residual(&t, &env, &r, 0.1, 10).unwrap();
        let kept = fit.residual_rms_rad / (0.01 / 2f64.sqrt());
        assert!((kept - 1.0).abs() < 1e-3, "{kept}");
        let short = harmonic_residual(&t, &env, &r, 0.1, 4).unwrap();
        assert!(
            short.reference_leftover_rms_rad > 0.005,
            "{}",
            short.reference_leftover_rms_rad
        );
    }

    #[test]
    fn harmonics_stop_below_nyquist() {
        assert_eq!(harmonics_below_nyquist(10, 1.0, 0.1), 4);
        assert_eq!(harmonics_below_nyquist(10, 0.9, 0.1), 5);
        assert_eq!(harmonics_below_nyquist(3, 0.1, 0.01), 3);
        let (t, env) = record(20.0, 10.0, |t| (TAU * t).sin());
        let fit = harmonic_residual(&t, &env, &env, 1.0, 10).unwrap();
        assert_eq!(fit.basis.harmonics(), 4);
    }

    #[test]
    fn bad_records_are_refused_naming_the_cause() {
        let (t, env) = record(30.0, 100.0, |t| tracked(t, 0.1));
        let short = harmonic_residual(&t, &env, &env, 0.016, 10);
        assert!(
            matches!(short, Err(BumpsError::ShorterThanReferencePeriod { .. })),
            "{short:?}"
        );
        let mismatch = harmonic_residual(&t, &env[1..], &env, 0.1, 10);
        assert!(matches!(mismatch, Err(BumpsError::LengthMismatch { .. })));
        let mut nan = env.clone();
        nan[17] = f64::NAN;
        let bad = harmonic_residual(&t, &env, &nan, 0.1, 10);
        assert!(matches!(
            bad,
            Err(BumpsError::NotFinite {
                what: "reference",
                index: 17,
                ..
            })
        ));
        let mut jump = t.clone();
        jump[100] += 0.5;
        let bad = harmonic_residual(&jump, &env, &env, 0.1, 10);
        assert!(matches!(bad, Err(BumpsError::NonUniformTime { .. })));
        let bad = harmonic_residual(&t, &env, &env, f64::INFINITY, 10);
        assert!(matches!(bad, Err(BumpsError::InvalidParameter { .. })));
    }
}
