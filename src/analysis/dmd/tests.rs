//! Tests of the exact DMD against synthetic fields of known modes.
use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

const POINTS: usize = 400;
const FRAMES: usize = 300;
const DT_S: f64 = 0.01;
const F1_HZ: f64 = 1.3;
const F2_HZ: f64 = 3.1;
const G_1_S: f64 = -0.2;
const K_1_M: f64 = 3.0 * PI;

fn x(p: usize) -> f64 {
    p as f64 / (POINTS - 1) as f64
}

/// A travelling wave cos(k x - 2π f1 t) (a conjugate pair of rms amplitude 1/2) plus a
/// decaying mode whose shape turns from sin(πx) to sin(2πx), 0.5 e^(g t) Re[(sin πx - i
/// sin 2πx) e^(i 2π f2 t)]: rank 4, with `standing` the decaying part is sin(πx) cos(2π f2
/// t) e^(g t) (rank 1).
fn field(standing: bool) -> Vec<Vec<f64>> {
    (0..FRAMES)
        .map(|k| {
            let t = k as f64 * DT_S;
            let (c, s) = ((TAU * F2_HZ * t).cos(), (TAU * F2_HZ * t).sin());
            (0..POINTS)
                .map(|p| {
                    let x = x(p);
                    let second = if standing {
                        (PI * x).sin() * c
                    } else {
                        0.5 * ((PI * x).sin() * c + (TAU * x).sin() * s)
                    };
                    (K_1_M * x - TAU * F1_HZ * t).cos() + (G_1_S * t).exp() * second
                })
                .collect()
        })
        .collect()
}

fn views<T>(frames: &[Vec<T>]) -> Vec<&[T]> {
    frames.iter().map(Vec::as_slice).collect()
}

fn options(rank: RankChoice) -> DmdOptions {
    DmdOptions {
        subtract_mean: false,
        rank,
        hankel_delays: 1,
    }
}

/// |ω_estimated - ω_true| / |ω_true| for ω = growth + i 2π f.
fn omega_error(m: &DmdMode, f_hz: f64, g_1_s: f64) -> f64 {
    let (est, truth) = (
        c64::new(m.growth_rate_1_s, TAU * m.frequency_hz),
        c64::new(g_1_s, TAU * f_hz),
    );
    (est - truth).norm() / truth.norm()
}

#[test]
fn noise_free_modes_are_recovered_to_round_off_and_sorted_by_amplitude() {
    let frames = field(false);
    let d = dmd(&views(&frames), DT_S, &options(RankChoice::Fixed(4))).unwrap();
    // exact DMD is exact for data that span the dynamics (Tu Theorem 1): only round-off
    // of O(ε / (σ_4 / σ_1)) remains, so 1e-6 is a loose bound
    assert_eq!(d.rank.rank, 4);
    assert_eq!(d.rank.numerical_rank, 4, "{:?}", d.singular_values);
    let expected = [(F1_HZ, 0.0), (-F1_HZ, 0.0), (F2_HZ, G_1_S), (-F2_HZ, G_1_S)];
    for (m, &(f, g)) in d.modes.iter().zip(&expected) {
        assert!(omega_error(m, f, g) < 1e-6, "{m:?} vs {f} Hz {g} 1/s");
    }
    assert_eq!(d.modes[0].conjugate, Some(1));
    assert_eq!(d.modes[3].conjugate, Some(2));
    // rms amplitudes of the first snapshot: 1/2 for the wave, 1/4 sqrt(mean(sin² πx + sin²
    // 2πx)) for the turning mode
    let mean_sq = (0..POINTS)
        .map(|p| (PI * x(p)).sin().powi(2) + (TAU * x(p)).sin().powi(2))
        .sum::<f64>()
        / POINTS as f64;
    let amplitudes = [0.5, 0.5, 0.25 * mean_sq.sqrt(), 0.25 * mean_sq.sqrt()];
    for (m, a) in d.modes.iter().zip(amplitudes) {
        assert!((m.amplitude_rms - a).abs() < 1e-9, "{m:?} vs {a}");
    }
    // the Gram route to the error loses half the digits (see `Dmd::reconstruction_error`)
    assert!(d.reconstruction_error < 1e-6, "{}", d.reconstruction_error);
    // the wave keeps its energy over the window, the decaying mode loses it
    assert_eq!(
        d.modes.iter().map(|m| m.energy_rank).collect::<Vec<_>>(),
        [1, 1, 2, 2]
    );

    // the exact modes reproduce the first snapshot, x_0 = Σ Φ_j b_j, to round-off
    let phi = d.modes(&views(&frames), &[0, 1, 2, 3]).unwrap();
    for (p, &x0) in frames[0].iter().enumerate() {
        let sum: c64 = d
            .modes
            .iter()
            .zip(&phi)
            .map(|(m, phi)| phi[p] * c64::from_polar(m.amplitude, m.amplitude_phase_rad))
            .sum();
        assert!((sum - x0).norm() < 1e-9, "point {p}: {sum} vs {x0}");
    }
    assert_eq!(phi.len(), 4);
    assert!(phi.iter().all(|p| p.len() == POINTS));
    for p in &phi {
        let norm = p.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        assert!(
            (norm - 1.0).abs() < 1e-6,
            "exact modes are U_r w (unit norm): {norm}"
        );
    }
}

/// Gaussian noise of standard deviation `sigma` (Box-Muller on a seeded ChaCha stream).
fn gaussian(rng: &mut ChaCha8Rng, sigma: f64) -> f64 {
    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
    sigma * (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

#[test]
fn one_percent_noise_keeps_eigenvalues_within_the_first_order_noise_bound_and_the_true_rank() {
    let clean = field(false);
    let rms =
        (clean.iter().flatten().map(|v| v * v).sum::<f64>() / (POINTS * FRAMES) as f64).sqrt();
    let sigma = 0.01 * rms;
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let noisy: Vec<Vec<f32>> = clean
        .iter()
        .map(|f| {
            f.iter()
                .map(|&v| (v + gaussian(&mut rng, sigma)) as f32)
                .collect()
        })
        .collect();
    let d = dmd(
        &views(&noisy),
        DT_S,
        &options(RankChoice::OptimalHardThreshold),
    )
    .unwrap();
    // two real oscillations: two conjugate pairs, far above the noise's singular values
    // σ (sqrt(n) + sqrt(m)) ≈ 0.28 (Marchenko-Pastur edge)
    assert_eq!(d.rank.rank, 4, "{}", d.rank.reason);
    // Bound: a mode Re[φ e^((g + iω) t)] with Re φ ⟂ Im φ of equal norm is one complex POD
    // coordinate z_k = a ρ^k e^(iωk dt) + e_k, |a| = |φ| / sqrt(2), E|e|² = 2σ². To first
    // order DMD's λ = Σ z_(k+1) z̄_k / Σ |z_k|², whose noise terms telescope to the two end
    // snapshots: std(δ ln λ) per step = (2σ / |φ|) sqrt((1 + ρ^(2(N-1))) / 2) / Σ_(k<N-1)
    // ρ^(2k), for both Im (frequency) and Re (growth). (This is larger than the Cramér-Rao
    // bound, ~σ / (|φ| N^(3/2)): the one-step fit is not efficient.) Σ|e_k|² in the
    // denominator shrinks |λ|: bias 4σ² (N - 1) / (|φ|² Σ ρ^(2k)) per step (Dawson et al.
    // 2016). Five standard deviations: a false failure is a 6e-7 event per estimate.
    let n = FRAMES as f64;
    let turning_sq: f64 = (0..POINTS)
        .map(|p| 0.25 * ((PI * x(p)).sin().powi(2) + (TAU * x(p)).sin().powi(2)))
        .sum();
    for (pair, (f, g, phi_sq)) in [(F1_HZ, 0.0, POINTS as f64), (F2_HZ, G_1_S, turning_sq)]
        .into_iter()
        .enumerate()
    {
        let rho_sq = (2.0 * g * DT_S).exp();
        let sum_rho: f64 = (0..FRAMES - 1).map(|k| rho_sq.powi(k as i32)).sum();
        let ends = ((1.0 + rho_sq.powf(n - 1.0)) / 2.0).sqrt();
        let std_step = 2.0 * sigma / phi_sq.sqrt() * ends / sum_rho;
        let (std_f_hz, std_g_1_s) = (std_step / (TAU * DT_S), std_step / DT_S);
        let bias_g_1_s = 4.0 * sigma * sigma * (n - 1.0) / (phi_sq * sum_rho) / DT_S;
        for (m, sign) in d.modes[2 * pair..2 * pair + 2].iter().zip([1.0, -1.0]) {
            let (ef, eg) = (
                m.frequency_hz - sign * f,
                m.growth_rate_1_s - g + bias_g_1_s,
            );
            assert!(
                ef.abs() < 5.0 * std_f_hz,
                "{m:?}: {ef} Hz vs std {std_f_hz}"
            );
            assert!(
                eg.abs() < 5.0 * std_g_1_s,
                "{m:?}: {eg} 1/s vs std {std_g_1_s}"
            );
        }
    }
    // the residual is the noise, 1 % of the RMS (less the 4 / 400 of it that the kept
    // subspace absorbs); 5 % covers that and the fit's error
    assert!(
        (d.reconstruction_error - 0.01).abs() < 5e-4,
        "{}",
        d.reconstruction_error
    );
}

#[test]
fn standing_oscillation_is_recovered_with_time_delay_embedding() {
    // sin(πx) cos(2π f2 t) e^(g t) spans one spatial vector: without delays the data have
    // rank 3 with the wave, too few for two conjugate pairs
    let frames = field(true);
    let plain = dmd(&views(&frames), DT_S, &options(RankChoice::Fixed(4)));
    assert_eq!(
        plain,
        Err(DmdError::RankTooLarge {
            requested: 4,
            available: 3
        })
    );
    // two delays make each column [x_k; x_(k+1)]: rank 4, exact again (Tu Theorem 1)
    let delayed = DmdOptions {
        hankel_delays: 2,
        ..options(RankChoice::Fixed(4))
    };
    let d = dmd(&views(&frames), DT_S, &delayed).unwrap();
    let mut found: Vec<(f64, f64)> = d
        .modes
        .iter()
        .map(|m| (m.frequency_hz, m.growth_rate_1_s))
        .collect();
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    let expected = [(-F2_HZ, G_1_S), (-F1_HZ, 0.0), (F1_HZ, 0.0), (F2_HZ, G_1_S)];
    for (&(f, g), &(fe, ge)) in found.iter().zip(&expected) {
        let (est, truth) = (c64::new(g, TAU * f), c64::new(ge, TAU * fe));
        assert!((est - truth).norm() < 1e-6 * truth.norm(), "{f} Hz {g} 1/s");
    }
    let phi = d.modes(&views(&frames), &[0]).unwrap();
    assert_eq!(phi[0].len(), 2 * POINTS);

    // a scalar envelope, e^(g t) cos(2π f2 t) + 0.3, needs ten delays and the mean removed
    let scalar: Vec<[f64; 1]> = (0..FRAMES)
        .map(|k| {
            let t = k as f64 * DT_S;
            [(G_1_S * t).exp() * (TAU * F2_HZ * t).cos() + 0.3]
        })
        .collect();
    let scalar_views: Vec<&[f64]> = scalar.iter().map(|f| f.as_slice()).collect();
    let envelope = DmdOptions {
        subtract_mean: false,
        rank: RankChoice::Fixed(3),
        hankel_delays: 10,
    };
    let d = dmd(&scalar_views, DT_S, &envelope).unwrap();
    let pair = d.modes.iter().find(|m| m.frequency_hz > 0.0).unwrap();
    assert!(omega_error(pair, F2_HZ, G_1_S) < 1e-6, "{pair:?}");
    let constant = d.modes.iter().find(|m| m.conjugate.is_none()).unwrap();
    assert!(constant.growth_rate_1_s.abs() < 1e-6 && constant.frequency_hz == 0.0);
}

#[test]
fn mean_subtraction_removes_the_offset_mode() {
    // offset 2 plus a wave of whole periods over the window (2 Hz, 6 periods), so that the
    // temporal mean is the offset exactly and the centred data are the wave (rank 2)
    let frames: Vec<Vec<f64>> = (0..FRAMES)
        .map(|k| {
            let t = k as f64 * DT_S;
            (0..POINTS)
                .map(|p| 2.0 + (K_1_M * x(p) - TAU * 2.0 * t).cos())
                .collect()
        })
        .collect();
    let all = RankChoice::EnergyFraction(1.0);
    let centred = DmdOptions {
        subtract_mean: true,
        ..options(all)
    };
    let d = dmd(&views(&frames), DT_S, &centred).unwrap();
    assert_eq!(d.rank.numerical_rank, 2);
    // only the wave is left: round-off of the offset (ε · 2 per value) stays far below 1e-9
    for m in &d.modes {
        assert!((m.frequency_hz.abs() - 2.0).abs() < 1e-6, "{m:?}");
        assert!((m.amplitude_rms - 0.5).abs() < 1e-9, "{m:?}");
    }

    // without it, a mode at 0 Hz on the unit circle carries the offset: rms amplitude 2
    let d = dmd(&views(&frames), DT_S, &options(all)).unwrap();
    assert_eq!(d.rank.rank, 3, "{}", d.rank.reason);
    let offset = &d.modes[0];
    assert_eq!(offset.frequency_hz, 0.0);
    assert!((offset.eigenvalue_abs - 1.0).abs() < 1e-9, "{offset:?}");
    assert!((offset.amplitude_rms - 2.0).abs() < 1e-9, "{offset:?}");
    assert_eq!(offset.conjugate, None);
}

/// 10 frames of 20 points of a smooth but not low-rank field.
fn small_stack() -> Vec<Vec<f64>> {
    let value = |k: usize, p: usize| ((k * 20 + p) as f64 * 0.37).sin();
    (0..10)
        .map(|k| (0..20).map(|p| value(k, p)).collect())
        .collect()
}

fn refusal<T: Copy + Into<f64> + Sync>(frames: &[Vec<T>], dt_s: f64, rank: RankChoice) -> String {
    let err = dmd(
        &views(frames),
        dt_s,
        &DmdOptions {
            rank,
            ..DmdOptions::default()
        },
    );
    format!("{:?}", err.expect_err("refused"))
}

const AUTO: RankChoice = RankChoice::OptimalHardThreshold;

#[test]
fn refuses_frames_of_unequal_length() {
    let mut frames = small_stack();
    frames[4].pop();
    let expected = "UnequalFrames { frame: 4, len: 19, expected: 20 }";
    assert_eq!(refusal(&frames, DT_S, AUTO), expected);
}

#[test]
fn refuses_a_non_finite_value_naming_its_frame_and_point() {
    let mut frames = small_stack();
    frames[3][17] = f64::NAN;
    let err = dmd(&views(&frames), DT_S, &DmdOptions::default()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "DMD: frame 3, point 17 is not finite (NaN)"
    );
}

#[test]
fn refuses_a_time_step_that_is_not_finite_and_positive() {
    for dt_s in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        let err = refusal(&small_stack(), dt_s, AUTO);
        assert!(err.starts_with("InvalidTimeStep"), "{dt_s}: {err}");
    }
}

#[test]
fn refuses_fewer_than_three_frames_or_fewer_than_the_delays_need() {
    let frames = small_stack();
    let two = refusal(&frames[..2], DT_S, AUTO);
    assert_eq!(two, "TooFewFrames { frames: 2, needed: 3 }");
    assert_eq!(
        refusal::<f64>(&[], DT_S, AUTO),
        "TooFewFrames { frames: 0, needed: 3 }"
    );
    let delayed = DmdOptions {
        hankel_delays: 9,
        ..DmdOptions::default()
    };
    let err = dmd(&views(&frames), DT_S, &delayed).unwrap_err();
    assert_eq!(
        err,
        DmdError::TooFewFrames {
            frames: 10,
            needed: 11
        }
    );
}

#[test]
fn refuses_a_rank_of_zero_or_beyond_the_data() {
    // 9 snapshot pairs: at most 9 singular values
    let err = refusal(&small_stack(), DT_S, RankChoice::Fixed(10));
    assert!(
        err.starts_with("RankTooLarge { requested: 10, available: "),
        "{err}"
    );
    let err = refusal(&small_stack(), DT_S, RankChoice::Fixed(0));
    assert!(err.starts_with("RankZero"), "{err}");
    let err = refusal(&small_stack(), DT_S, RankChoice::EnergyFraction(1.5));
    assert_eq!(err, "InvalidEnergyFraction(1.5)");
}

#[test]
fn refuses_empty_frames_and_an_all_zero_stack() {
    assert_eq!(
        refusal(&vec![Vec::<f32>::new(); 5], DT_S, AUTO),
        "EmptyFrames"
    );
    let zero = refusal(&vec![vec![0.0_f32; 8]; 5], DT_S, AUTO);
    assert!(zero.starts_with("DegenerateStack"), "{zero}");
    // a constant field is all zero once its mean is removed
    let constant = vec![vec![1.5_f32; 8]; 5];
    let removed = dmd(
        &views(&constant),
        DT_S,
        &DmdOptions {
            subtract_mean: true,
            ..DmdOptions::default()
        },
    );
    assert!(
        format!("{:?}", removed.expect_err("refused")).starts_with("DegenerateStack"),
        "a constant field with its mean removed"
    );
    // kept, it is the one mode at lambda = 1 with the constant's amplitude
    let kept = dmd(&views(&constant), DT_S, &DmdOptions::default()).unwrap();
    assert_eq!(kept.modes.len(), 1);
    assert!(
        (kept.modes[0].eigenvalue_abs - 1.0).abs() < 1e-12,
        "{kept:?}"
    );
    assert!(
        (kept.modes[0].amplitude_rms - 1.5).abs() < 1e-12,
        "{kept:?}"
    );
}

#[test]
fn serialises_without_the_mode_coefficients_and_checks_mode_indices() {
    let frames = small_stack();
    let d = dmd(&views(&frames), DT_S, &options(RankChoice::Fixed(2))).unwrap();
    let json = serde_json::to_value(&d).unwrap();
    assert_eq!(json["rank"]["rank"], 2);
    assert!(json.get("coefficients").is_none());
    let err = d.modes(&views(&frames), &[2]);
    assert_eq!(err, Err(DmdError::ModeIndex { index: 2, modes: 2 }));
}
