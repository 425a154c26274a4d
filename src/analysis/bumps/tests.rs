//! The per-trial and per-condition analyses on synthetic records of known content.

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::f64::consts::TAU;

const FS: f64 = 100.0;
const F_REF: f64 = 0.1;
const F_FLAP: f64 = 1.25;
const MODE_HZ: f64 = 0.27;
const MODE_RAD: f64 = 0.01;
const NOISE_RAD: f64 = 0.005;

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
    (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

/// A periodic reference with harmonics 1-7 (no particular shape).
fn reference(t: f64) -> f64 {
    let w = TAU * F_REF * t;
    0.2 + 0.30 * w.sin()
        + 0.08 * (2.0 * w + 0.3).cos()
        + 0.05 * (3.0 * w - 1.0).sin()
        + 0.02 * (5.0 * w).cos()
        + 0.01 * (7.0 * w + 0.5).sin()
}

/// The loop's tracking of it: gain 0.9 - 0.05 k and a lag of 0.15 k rad at harmonic k.
fn tracked(t: f64) -> f64 {
    let w = TAU * F_REF * t;
    let g = |k: f64| 0.9 - 0.05 * k;
    0.21 + 0.30 * g(1.0) * (w - 0.15).sin()
        + 0.08 * g(2.0) * (2.0 * w + 0.3 - 0.30).cos()
        + 0.05 * g(3.0) * (3.0 * w - 1.0 - 0.45).sin()
        + 0.02 * g(5.0) * (5.0 * w - 0.75).cos()
        + 0.01 * g(7.0) * (7.0 * w + 0.5 - 1.05).sin()
}

/// Time, envelope and reference of a trial: the tracked reference, `extra(t)` and white
/// noise of NOISE_RAD.
fn trial(seconds: f64, seed: u64, extra: impl Fn(f64) -> f64) -> [Vec<f64>; 3] {
    let n = (seconds * FS).round() as usize;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let t: Vec<f64> = (0..n).map(|i| 2.0 + i as f64 / FS).collect();
    let env = t
        .iter()
        .map(|&t| tracked(t) + extra(t) + NOISE_RAD * gaussian(&mut rng))
        .collect();
    let r = t.iter().map(|&t| reference(t)).collect();
    [t, env, r]
}

/// The amplitude the detector's estimate has in expectation: its main-lobe power sum for the
/// residual of the noise-free envelope (the estimate is that plus a zero-mean cross term with
/// the noise plus noise-only terms, which the floor subtraction removes).
fn noise_free_amplitude(seconds: f64, mode: impl Fn(f64) -> f64) -> f64 {
    let n = (seconds * FS).round() as usize;
    let t: Vec<f64> = (0..n).map(|i| 2.0 + i as f64 / FS).collect();
    let env: Vec<f64> = t.iter().map(|&t| tracked(t) + mode(t)).collect();
    let r: Vec<f64> = t.iter().map(|&t| reference(t)).collect();
    let fit = harmonic_residual(&t, &env, &r, F_REF, DEFAULT_HARMONICS).unwrap();
    let psd = welch_psd(&fit.residual_rad, FS, &WelchOptions::default()).unwrap();
    let band = psd.bins_in(0.1, 0.6).unwrap();
    let peak = band
        .max_by(|&a, &b| psd.density[a].total_cmp(&psd.density[b]))
        .unwrap();
    (2.0 * psd.density[peak - 2..=peak + 2].iter().sum::<f64>() * psd.df_hz).sqrt()
}

/// The fit's pull on the estimate: it removes the mode's projection on each harmonic, a
/// sinusoid of sqrt(sum_k sinc^2(pi (f - k f_ref) T)) of the mode's amplitude (0.12 at 30 s,
/// mostly the 0.3 Hz harmonic 0.9/T away; exactly 0 at 300 s, where the mode and every
/// harmonic make whole cycles), which lies in the mode's lobe: by the triangle inequality the
/// lobe's amplitude is within that fraction of A, whatever the segments' phases.
fn fit_pull(seconds: f64) -> f64 {
    let sinc2 = |x: f64| {
        let px = std::f64::consts::PI * x;
        if px.abs() < 1e-12 {
            1.0
        } else {
            (px.sin() / px).powi(2)
        }
    };
    (1..=DEFAULT_HARMONICS)
        .map(|k| sinc2((MODE_HZ - k as f64 * F_REF) * seconds))
        .sum::<f64>()
        .sqrt()
}

/// The noise's spread of the amplitude estimate. The lobe's power estimate is P plus a cross
/// term 2 <s, n>_w plus noise terms; the cross term's variance per segment is
/// 4 s2 P sum w^4 / (sum w^2)^2 = 4 s2 P (35/18) / L for Hann, adjacent segments correlated
/// sum w_t^2 w_(t+L/2)^2 / sum w^4 = 3/35, so var(P^)/P^2 = 4 s2 (35/18) / (L P) (1 + 2 (1 -
/// 1/N_B) 3/35) / N_B, and sd(A^)/A = sd(P^) / (2 P): 1.6 % at 30 s, 0.44 % at 300 s (the
/// noise-only terms, 1e-3 of P here, are neglected). Tolerance 4 sd, plus 0.3 % for the
/// floor's error, which the lobe's five bins subtract.
fn noise_tolerance(psd: &Psd) -> f64 {
    let (l, nb) = (psd.segment_len as f64, psd.segments as f64);
    let p = MODE_RAD * MODE_RAD / 2.0;
    let var = 4.0 * NOISE_RAD.powi(2) * (35.0 / 18.0) / (l * p)
        * (1.0 + 2.0 * (1.0 - 1.0 / nb) * 3.0 / 35.0)
        / nb;
    4.0 * 0.5 * var.sqrt() + 0.003
}

#[test]
fn an_injected_mode_is_found_at_its_frequency_and_amplitude_in_30_s_and_300_s() {
    for (seconds, seed) in [(30.0, 1u64), (300.0, 2)] {
        let mode = |t: f64| MODE_RAD * (TAU * MODE_HZ * t + 0.7).sin();
        let flap = |t: f64| 0.004 * (TAU * F_FLAP * t).sin();
        let [t, env, r] = trial(seconds, seed, |t| mode(t) + flap(t));
        let b = trial_bumps(&t, &env, &r, F_REF, F_FLAP, &TrialOptions::default()).unwrap();
        assert_eq!(b.modes.len(), 1, "{seconds} s: {:?}", b.modes);
        let m = b.modes[0];
        let df = b.psd.df_hz;
        assert!((m.frequency_hz - MODE_HZ).abs() <= df, "{seconds} s: {m:?}");
        // The estimate's expectation lies within the fit's pull of A (and 0.1 % for what leaks
        // past the main lobe, 0.05 % of the power), the estimate within the noise's spread of
        // its expectation. Measured over 200 seeds: expectation -3.4 % at 30 s, -0.02 % at
        // 300 s; spread 1.4 % and 0.45 %.
        let expected = noise_free_amplitude(seconds, mode);
        let pull = fit_pull(seconds) + 1e-3;
        assert!(
            (expected / MODE_RAD - 1.0).abs() <= pull,
            "{seconds} s: {expected}"
        );
        let tol = noise_tolerance(&b.psd);
        assert!(
            (m.amplitude - expected).abs() / MODE_RAD < tol,
            "{seconds} s: {m:?}, {expected}, {tol}"
        );
        assert!((b.band.dominant_hz - MODE_HZ).abs() <= df, "{:?}", b.band);
        // The flapping line (power 8e-6 rad^2) dominates its window; the noise there adds
        // 5 bins x 0.05 Hz x 5e-7 /Hz = 1.25e-7.
        assert!(
            (b.flapping.dominant_hz - F_FLAP).abs() <= df,
            "{:?}",
            b.flapping
        );
        assert!(
            (b.flapping.power / 8.125e-6 - 1.0).abs() < 0.1,
            "{:?}",
            b.flapping
        );
        assert!(b.reference_leftover_rms_rad < 1e-9);
        assert_eq!(b.harmonics, 10);
        let expected_rms =
            (MODE_RAD.powi(2) / 2.0 + 0.004f64.powi(2) / 2.0 + NOISE_RAD.powi(2)).sqrt();
        assert!(
            (b.residual_rms_rad / expected_rms - 1.0).abs() < 0.05,
            "{}",
            b.residual_rms_rad
        );
    }
}

/// The 99.9 % central interval of Binomial(n, p): the smallest k with P(X <= k) > 0.0005 and
/// the smallest with P(X <= k) >= 0.9995.
pub(super) fn binomial_interval(n: usize, p: f64) -> (usize, usize) {
    let mut pmf = (1.0 - p).powi(n as i32);
    let (mut cdf, mut lo) = (0.0, None);
    for k in 0..=n {
        cdf += pmf;
        if lo.is_none() && cdf > 0.0005 {
            lo = Some(k);
        }
        if cdf >= 0.9995 {
            return (lo.unwrap_or(k), k);
        }
        pmf *= (n - k) as f64 / (k + 1) as f64 * p / (1.0 - p);
    }
    (lo.unwrap_or(n), n)
}

/// In pure noise (the tracked reference, which the fit removes, plus white noise) the share
/// of records with any detection is the family-wise false-alarm rate, alpha at most: with
/// 400 records at alpha = 0.05, the count must lie in Binomial(400, 0.05)'s 99.9 % interval,
/// [7, 36]. (Measured on 8000 records of 30 s and 1500 of 300 s: 0.035 and 0.027 at
/// alpha = 0.05, 0.0079 and 0.0093 at alpha = 0.01; these 400 give 10 and 13.)
#[test]
fn pure_noise_gives_false_alarms_at_the_stated_rate() {
    let options = TrialOptions {
        alpha: 0.05,
        ..TrialOptions::default()
    };
    let (lo, hi) = binomial_interval(400, options.alpha);
    assert_eq!((lo, hi), (7, 36));
    for (seconds, base) in [(30.0, 1000u64), (300.0, 5000)] {
        let alarms: usize = (0..400u64)
            .into_par_iter()
            .map(|s| {
                let [t, env, r] = trial(seconds, base + s, |_| 0.0);
                let b = trial_bumps(&t, &env, &r, F_REF, F_FLAP, &options).unwrap();
                usize::from(!b.modes.is_empty())
            })
            .sum();
        assert!((lo..=hi).contains(&alarms), "{seconds} s: {alarms} of 400");
    }
}

#[test]
fn a_condition_with_one_error_mode_has_one_lobe_and_one_with_two_has_two() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let one: Vec<f64> = (0..500).map(|_| 0.01 * gaussian(&mut rng)).collect();
    let two: Vec<f64> = (0..500)
        .map(|i| 0.01 * gaussian(&mut rng) + if i % 2 == 0 { -0.03 } else { 0.03 })
        .collect();
    let a = condition_lobes(&one, &ConditionOptions::default()).unwrap();
    assert_eq!(a.lobe_count, 1, "{a:?}");
    assert!(a.dip_p_value > 0.05, "{a:?}");
    let b = condition_lobes(&two, &ConditionOptions::default()).unwrap();
    assert_eq!(b.lobe_count, 2, "{:?}", b.lobes);
    assert_eq!(b.prominences.len(), 2);
    assert!(b.dip_p_value < 0.01, "{b:?}");
}

#[test]
fn bad_trials_are_refused_naming_the_cause() {
    let [t, env, r] = trial(15.0, 3, |_| 0.0);
    let short = trial_bumps(&t, &env, &r, F_REF, F_FLAP, &TrialOptions::default());
    assert!(
        matches!(
            short,
            Err(BumpsError::TooShort {
                what: "record for one Welch segment",
                ..
            })
        ),
        "{short:?}"
    );
    let [t, mut env, r] = trial(30.0, 3, |_| 0.0);
    let beyond = trial_bumps(&t, &env, &r, F_REF, 60.0, &TrialOptions::default());
    assert!(
        matches!(beyond, Err(BumpsError::NoBins { .. })),
        "{beyond:?}"
    );
    let zero = trial_bumps(&t, &env, &r, F_REF, 0.0, &TrialOptions::default());
    assert!(
        matches!(zero, Err(BumpsError::InvalidParameter { .. })),
        "{zero:?}"
    );
    env[123] = f64::NAN;
    let nan = trial_bumps(&t, &env, &r, F_REF, F_FLAP, &TrialOptions::default());
    assert!(matches!(
        nan,
        Err(BumpsError::NotFinite {
            what: "envelope",
            index: 123,
            ..
        })
    ));
    let err = nan.unwrap_err().to_string();
    assert!(err.contains("envelope") && err.contains("123"), "{err}");
    let few = condition_lobes(&[0.1, 0.2], &ConditionOptions::default());
    assert!(matches!(few, Err(BumpsError::TooShort { .. })), "{few:?}");
}
