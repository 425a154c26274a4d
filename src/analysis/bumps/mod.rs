//! Bumps: low-amplitude modes on a trial's bending envelope and lobes of a condition's
//! per-sample tracking-error distribution (issue 17).
//!
//! The paper reads the small bumps on the envelopes and the side lobes of the error violins
//! as body-fluid, bifurcation-like modes rather than control artefacts. This module makes
//! that reading testable with a stated false-alarm rate:
//!
//! - per trial ([`trial_bumps`]): the envelope's residual after a least-squares fit on the
//!   reference's harmonics ([`residual`]), its Welch PSD ([`spectrum`]), the power and
//!   dominant frequency in 0.1-0.6 Hz and around the flapping frequency, and the modes that
//!   stand above the noise floor by a Bonferroni-corrected chi-square threshold ([`null`],
//!   [`threshold`], [`detect`]), each with its frequency and amplitude;
//! - per condition ([`condition_lobes`]): the lobes of a Gaussian KDE with Silverman's
//!   bandwidth and their prominences ([`lobes`]), and Hartigan's dip test of unimodality with
//!   a Monte Carlo p-value ([`dip`]).
//!
//! Per-sample errors are serially correlated (a 100 Hz record of a loop with a bandwidth of a
//! few Hz): the dip test's p-value assumes independent samples and is liberal for them. Thin
//! the errors to about one sample per correlation time before testing a condition.
//!
//! References: Welch (1967), IEEE Trans. Audio Electroacoust. 15:70; Percival & Walden
//! (1993), Spectral Analysis for Physical Applications, §6.17; Silverman (1986), Density
//! Estimation, §3.4.2; Hartigan & Hartigan (1985), Ann. Statist. 13:70; Hartigan (1985),
//! Appl. Statist. 34:320 (AS 217).

pub mod attribution;
pub mod detect;
pub mod dip;
pub mod input;
pub mod lobes;
pub mod metrics;
pub mod null;
pub mod residual;
pub mod spectrum;
pub mod threshold;

use serde::Serialize;

pub use detect::{DEFAULT_ALPHA, DetectedMode, Detection, detect_modes};
pub use dip::{DEFAULT_SEED, DEFAULT_SIMULATIONS, DipTest, dip_statistic, dip_test};
pub use lobes::{KdeLobes, KdeOptions, Lobe, kde_lobes};
pub use metrics::{BumpMetrics, TrialWindow, condition_metrics, trial_metrics};
pub use null::NullModel;
pub use residual::{DEFAULT_HARMONICS, HarmonicResidual, harmonic_residual};
pub use spectrum::{BandSummary, Psd, WelchOptions, band_summary, welch_psd};

/// The slow band of the paper's bumps [Hz].
pub const DEFAULT_BAND_HZ: (f64, f64) = (0.1, 0.6);

/// Half-width of the window around the flapping frequency, as a fraction of it.
pub const DEFAULT_FLAPPING_HALF_WIDTH: f64 = 0.1;

/// Why a bump analysis could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BumpsError {
    #[error("{what}: sample {index} is not finite ({value})")]
    NotFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },
    #[error("{what}: the lengths differ ({left} and {right})")]
    LengthMismatch {
        what: &'static str,
        left: usize,
        right: usize,
    },
    #[error(
        "time is not uniformly sampled: step {index} is {step_s} s, the median step {typical_step_s} s"
    )]
    NonUniformTime {
        index: usize,
        step_s: f64,
        typical_step_s: f64,
    },
    #[error("{what}: {have} samples, at least {need} needed")]
    TooShort {
        what: &'static str,
        have: usize,
        need: usize,
    },
    #[error(
        "the record ({duration_s} s) is shorter than half a reference period ({period_s} s): the harmonic fit is undetermined"
    )]
    ShorterThanReferencePeriod { duration_s: f64, period_s: f64 },
    #[error("{what} must be {expected}, got {value}")]
    InvalidParameter {
        what: &'static str,
        expected: &'static str,
        value: f64,
    },
    #[error(
        "no frequency bin in [{lo_hz}, {hi_hz}] Hz (bins every {df_hz} Hz up to {nyquist_hz} Hz)"
    )]
    NoBins {
        lo_hz: f64,
        hi_hz: f64,
        df_hz: f64,
        nyquist_hz: f64,
    },
    #[error("the harmonic design ({harmonics} harmonics over {samples} samples) is singular")]
    SingularFit { harmonics: usize, samples: usize },
    #[error("{what}: every value is {value}")]
    Degenerate { what: &'static str, value: f64 },
}

/// The per-trial analysis' parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrialOptions {
    /// K, harmonics of f_ref fitted (limited below Nyquist).
    pub harmonics: usize,
    pub welch: WelchOptions,
    /// The band searched for modes [Hz].
    pub band_hz: (f64, f64),
    /// The flapping window is f_flap (1 +- this).
    pub flapping_half_width: f64,
    /// Family-wise false-alarm rate of the detection in Gaussian noise.
    pub alpha: f64,
}

impl Default for TrialOptions {
    fn default() -> Self {
        TrialOptions {
            harmonics: DEFAULT_HARMONICS,
            welch: WelchOptions::default(),
            band_hz: DEFAULT_BAND_HZ,
            flapping_half_width: DEFAULT_FLAPPING_HALF_WIDTH,
            alpha: DEFAULT_ALPHA,
        }
    }
}

/// What a trial's envelope holds besides the tracked reference.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialBumps {
    /// K as used.
    pub harmonics: usize,
    /// RMS of the residual [rad].
    pub residual_rms_rad: f64,
    /// RMS of what the harmonic fit misses of the reference itself [rad] (K too small or
    /// f_ref wrong when it is not near zero).
    pub reference_leftover_rms_rad: f64,
    /// Power [rad^2] and dominant frequency in the band.
    pub band: BandSummary,
    /// Power [rad^2] and dominant frequency in the flapping window.
    pub flapping: BandSummary,
    /// The detected modes (frequency [Hz], amplitude [rad], ...), strongest first.
    pub modes: Vec<DetectedMode>,
    /// The estimated white noise level of the residual [rad^2 / Hz].
    pub noise_floor_rad2_per_hz: f64,
    /// Mean equivalent degrees of freedom of the band's bins.
    pub dof: f64,
    pub alpha: f64,
    /// The residual's PSD [rad^2 / Hz].
    pub psd: Psd,
}

/// One trial: residual, spectrum, band and flapping-window summaries, detected modes.
pub fn trial_bumps(
    time_s: &[f64],
    envelope_rad: &[f64],
    reference_rad: &[f64],
    f_ref_hz: f64,
    f_flap_hz: f64,
    options: &TrialOptions,
) -> Result<TrialBumps, BumpsError> {
    input::check_positive("flapping frequency [Hz]", f_flap_hz)?;
    let fit = harmonic_residual(
        time_s,
        envelope_rad,
        reference_rad,
        f_ref_hz,
        options.harmonics,
    )?;
    let fs = 1.0 / fit.basis.dt_s();
    let psd = welch_psd(&fit.residual_rad, fs, &options.welch)?;
    let (lo, hi) = options.band_hz;
    let band = band_summary(&psd, lo, hi)?;
    let (flo, fhi) = spectrum::flapping_window(f_flap_hz, options.flapping_half_width);
    let flapping = band_summary(&psd, flo, fhi)?;
    let null = NullModel::after_fit(&psd, &fit.basis, lo, hi)?;
    let detection = detect_modes(&psd, &null, options.alpha)?;
    Ok(TrialBumps {
        harmonics: fit.basis.harmonics(),
        residual_rms_rad: fit.residual_rms_rad,
        reference_leftover_rms_rad: fit.reference_leftover_rms_rad,
        band,
        flapping,
        modes: detection.modes,
        noise_floor_rad2_per_hz: detection.noise_floor,
        dof: detection.dof,
        alpha: options.alpha,
        psd,
    })
}

/// The per-condition analysis' parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConditionOptions {
    pub kde: KdeOptions,
    pub dip_simulations: usize,
    pub seed: u64,
}

impl Default for ConditionOptions {
    fn default() -> Self {
        ConditionOptions {
            kde: KdeOptions::default(),
            dip_simulations: DEFAULT_SIMULATIONS,
            seed: DEFAULT_SEED,
        }
    }
}

/// The shape of a condition's per-sample error distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConditionLobes {
    pub samples: usize,
    /// The KDE's bandwidth (Silverman) [rad].
    pub bandwidth_rad: f64,
    /// Lobes whose prominence reaches the stated fraction of the highest peak.
    pub lobe_count: usize,
    /// Those lobes, in order of position.
    pub lobes: Vec<Lobe>,
    /// Their prominences [1/rad], in the same order.
    pub prominences: Vec<f64>,
    pub dip: f64,
    pub dip_p_value: f64,
}

/// One condition: the KDE's lobes and the dip test of the per-sample errors.
pub fn condition_lobes(
    errors_rad: &[f64],
    options: &ConditionOptions,
) -> Result<ConditionLobes, BumpsError> {
    let kde = kde_lobes(errors_rad, &options.kde)?;
    let dip = dip_test(errors_rad, options.dip_simulations, options.seed)?;
    Ok(ConditionLobes {
        samples: errors_rad.len(),
        bandwidth_rad: kde.bandwidth,
        lobe_count: kde.lobes.len(),
        prominences: kde.lobes.iter().map(|l| l.prominence).collect(),
        lobes: kde.lobes,
        dip: dip.dip,
        dip_p_value: dip.p_value,
    })
}

#[cfg(test)]
mod tests;
