//! Optimized DMD (variable projection, Askham & Kutz 2018) and BOP-DMD (Sashidhar & Kutz
//! 2022) on fields of known eigenvalues: exact recovery without noise, at any sampling times;
//! no bias under noise where exact DMD decays too fast; bagged spreads against the spread over
//! noise realisations; and PyDMD's `BOPDMD` on the same data.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

mod common {
    pub mod python;
}
use faer::c64 as C;
use flowtank::analysis::dmd::{
    BopDmdOptions, DmdError, DmdOptions, Initialisation, OptimizedDmd, OptimizedDmdError,
    OptimizedDmdMode, OptimizedDmdOptions, RankChoice, StopReason, bop_dmd, dmd, optimized_dmd,
};
use flowtank::record::write_npy;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};
use std::path::PathBuf;
use std::process::Command;

const DT_S: f64 = 0.01;
const F1_HZ: f64 = 1.3;
const G1_1_S: f64 = -0.1;
const F2_HZ: f64 = 3.1;
const G2_1_S: f64 = -0.3;
/// The noise studies: few points, so that the noise left in the POD subspace is large enough
/// to bias exact DMD well beyond its seed-to-seed spread (the bias falls as 1 / points).
const NOISY_POINTS: usize = 16;
const NOISY_FRAMES: usize = 400;
const NOISE_FRACTION: f64 = 0.05;
const SEEDS: u64 = 20;

/// A mean 1 + 0.5 cos(πx) plus two damped oscillations with two shapes each (so each spans a
/// conjugate pair without delays): rank 5, α = 0, g1 ± i 2π f1, g2 ± i 2π f2.
fn clean(points: usize, times: &[f64]) -> Vec<Vec<f64>> {
    times
        .iter()
        .map(|&t| {
            let (w1, w2) = (TAU * F1_HZ * t, TAU * F2_HZ * t);
            let (e1, e2) = ((G1_1_S * t).exp(), (G2_1_S * t).exp());
            (0..points)
                .map(|p| {
                    let x = (p as f64 + 0.5) / points as f64;
                    1.0 + 0.5 * (PI * x).cos()
                        + e1 * ((PI * x).sin() * w1.cos() + (TAU * x).sin() * w1.sin())
                        + 0.6
                            * e2
                            * ((3.0 * PI * x).sin() * w2.cos() + (4.0 * PI * x).sin() * w2.sin())
                })
                .collect()
        })
        .collect()
}

fn truth() -> [C; 5] {
    [
        C::new(0.0, 0.0),
        C::new(G1_1_S, TAU * F1_HZ),
        C::new(G1_1_S, -TAU * F1_HZ),
        C::new(G2_1_S, TAU * F2_HZ),
        C::new(G2_1_S, -TAU * F2_HZ),
    ]
}

fn uniform_times(frames: usize) -> Vec<f64> {
    (0..frames).map(|k| k as f64 * DT_S).collect()
}

fn views(frames: &[Vec<f64>]) -> Vec<&[f64]> {
    frames.iter().map(Vec::as_slice).collect()
}

fn options(rank: usize) -> OptimizedDmdOptions {
    OptimizedDmdOptions {
        rank: RankChoice::Fixed(rank),
        ..OptimizedDmdOptions::default()
    }
}

fn alpha(m: &OptimizedDmdMode) -> C {
    C::new(m.growth_rate_1_s, TAU * m.frequency_hz)
}

/// The mode nearest α (in 1/s).
fn nearest(d: &OptimizedDmd, a: C) -> &OptimizedDmdMode {
    d.modes
        .iter()
        .min_by(|x, y| (alpha(x) - a).norm().total_cmp(&(alpha(y) - a).norm()))
        .unwrap()
}

/// |α_est - α| / |α| for the oscillations, |α_est| / |α_1| for the mean's α = 0.
fn worst_relative_error(d: &OptimizedDmd) -> f64 {
    let scale = truth()[1].norm();
    truth()
        .iter()
        .map(|&a| (alpha(nearest(d, a)) - a).norm() / a.norm().max(scale))
        .fold(0.0, f64::max)
}

/// Gaussian noise of standard deviation `sigma` (Box-Muller on a seeded ChaCha stream).
fn gaussian(rng: &mut ChaCha8Rng, sigma: f64) -> f64 {
    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
    sigma * (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

/// The noise study's stack with noise of 5 % of the clean signal's RMS, seeded.
fn noisy(seed: u64) -> Vec<Vec<f64>> {
    let frames = clean(NOISY_POINTS, &uniform_times(NOISY_FRAMES));
    let count = (NOISY_POINTS * NOISY_FRAMES) as f64;
    let rms = (frames.iter().flatten().map(|x| x * x).sum::<f64>() / count).sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    frames
        .into_iter()
        .map(|f| {
            f.into_iter()
                .map(|x| x + gaussian(&mut rng, NOISE_FRACTION * rms))
                .collect()
        })
        .collect()
}

fn mean_se(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

#[test]
fn noise_free_damped_oscillations_and_a_mean_are_recovered_to_1e_8() {
    let times = uniform_times(300);
    let frames = clean(40, &times);
    let d = optimized_dmd(&views(&frames), &times, &options(5)).unwrap();
    eprintln!(
        "noise-free: {} iterations, stop {:?}, residual {:.2e}, worst α error {:.2e} (start {:?})",
        d.iterations,
        d.stop,
        d.residual,
        worst_relative_error(&d),
        d.initialisation
    );
    assert_eq!(d.initialisation, Initialisation::ExactDmd);
    assert!(d.converged, "{:?}", d.stop);
    assert!(worst_relative_error(&d) < 1e-8, "{:?}", d.modes);
    assert!(d.residual < 1e-10 && d.reconstruction_error < 1e-6, "{d:?}");
    // sorted like exact DMD: by amplitude, pairs adjacent with the positive frequency first
    assert_eq!(d.modes.len(), 5);
    assert!(
        d.modes
            .windows(2)
            .all(|w| w[0].amplitude >= w[1].amplitude - 1e-9)
    );
    for (j, m) in d.modes.iter().enumerate() {
        if let Some(c) = m.conjugate {
            assert_eq!(d.modes[c].conjugate, Some(j));
            assert!((c as isize - j as isize).abs() == 1);
            assert!((d.modes[c].frequency_hz + m.frequency_hz).abs() < 1e-8);
            assert!(m.frequency_hz > 0.0 || j > c);
        }
    }
    // the modes are unit vectors that rebuild the first frame: x_0 = Σ_j Φ_j b_j
    let all: Vec<usize> = (0..5).collect();
    let phi = d.modes(&views(&frames), &all).unwrap();
    for (p, &x0) in frames[0].iter().enumerate() {
        let sum: C = d
            .modes
            .iter()
            .zip(&phi)
            .map(|(m, f)| f[p] * m.amplitude)
            .sum();
        assert!((sum - x0).norm() < 1e-8, "point {p}: {sum} vs {x0}");
    }
    for f in &phi {
        let norm = f.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-9, "{norm}");
    }
    // serialisable like Dmd
    let json = serde_json::to_value(&d).unwrap();
    assert_eq!(json["modes"].as_array().unwrap().len(), 5);
}

#[test]
fn frames_at_random_times_are_fitted_as_exactly_where_exact_dmd_fails() {
    // drop 40 % of 400 frames at random: steps of 0.01 to 0.06 s
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let times: Vec<f64> = uniform_times(400)
        .into_iter()
        .filter(|_| rng.random::<f64>() > 0.4)
        .collect();
    let frames = clean(40, &times);
    let d = optimized_dmd(&views(&frames), &times, &options(5)).unwrap();
    let error = worst_relative_error(&d);
    eprintln!(
        "random times ({} frames): {} iterations, stop {:?}, worst α error {error:.2e}",
        times.len(),
        d.iterations,
        d.stop
    );
    assert_eq!(d.initialisation, Initialisation::TrapezoidalRule);
    assert!(d.uniform_dt_s.is_none());
    assert!(d.converged, "{:?}", d.stop);
    assert!(error < 1e-8, "{:?}", d.modes);
    // exact DMD takes the frames as equally spaced, at their mean step, and misses
    let dt = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
    let exact = dmd(
        &views(&frames),
        dt,
        &DmdOptions {
            rank: RankChoice::Fixed(5),
            ..DmdOptions::default()
        },
    )
    .unwrap();
    let target = truth()[1];
    let exact_error = exact
        .modes
        .iter()
        .map(|m| (C::new(m.growth_rate_1_s, TAU * m.frequency_hz) - target).norm() / target.norm())
        .fold(f64::INFINITY, f64::min);
    eprintln!("exact DMD at the mean step: f1 error {exact_error:.2e}");
    assert!(exact_error > 1e-3, "{exact_error}");
}

#[test]
fn optimized_growth_rates_are_unbiased_under_noise_where_exact_dmds_decay_too_fast() {
    let times = uniform_times(NOISY_FRAMES);
    let exact_options = DmdOptions {
        rank: RankChoice::Fixed(5),
        ..DmdOptions::default()
    };
    // growth-rate errors of the two oscillations, per seed
    let (mut exact_err, mut opt_err) = ([vec![], vec![]], [vec![], vec![]]);
    let mut iterations = vec![];
    for seed in 0..SEEDS {
        let frames = noisy(seed);
        let d = optimized_dmd(&views(&frames), &times, &options(5)).unwrap();
        assert!(d.converged, "seed {seed}: {:?}", d.stop);
        iterations.push(d.iterations);
        let e = dmd(&views(&frames), DT_S, &exact_options).unwrap();
        for (o, (f, g)) in [(F1_HZ, G1_1_S), (F2_HZ, G2_1_S)].into_iter().enumerate() {
            opt_err[o].push(nearest(&d, C::new(g, TAU * f)).growth_rate_1_s - g);
            let m = e
                .modes
                .iter()
                .min_by(|a, b| {
                    (a.frequency_hz - f)
                        .abs()
                        .total_cmp(&(b.frequency_hz - f).abs())
                })
                .unwrap();
            exact_err[o].push(m.growth_rate_1_s - g);
        }
    }
    eprintln!(
        "iterations {}..{}",
        iterations.iter().min().unwrap(),
        iterations.iter().max().unwrap()
    );
    for o in 0..2 {
        let (exact_mean, exact_se) = mean_se(&exact_err[o]);
        let (opt_mean, opt_se) = mean_se(&opt_err[o]);
        eprintln!(
            "oscillation {}: growth-rate error over {SEEDS} seeds, exact {exact_mean:+.3e} ± \
             {exact_se:.1e}, optimized {opt_mean:+.3e} ± {opt_se:.1e} 1/s",
            o + 1
        );
        // exact DMD: biased toward decay by many standard errors (Dawson et al. 2016)
        assert!(exact_mean < -5.0 * exact_se, "{exact_mean} ± {exact_se}");
        // optimized: no bias within 3 standard errors, and smaller than exact DMD's
        assert!(opt_mean.abs() < 3.0 * opt_se, "{opt_mean} ± {opt_se}");
        assert!(opt_mean.abs() < exact_mean.abs());
    }
}

#[test]
fn bagged_frequency_spread_matches_the_spread_over_noise_realisations() {
    let times = uniform_times(NOISY_FRAMES);
    let bag_options = BopDmdOptions {
        optimized: options(5),
        ..BopDmdOptions::default()
    };
    let targets = [C::new(G1_1_S, TAU * F1_HZ), C::new(G2_1_S, TAU * F2_HZ)];
    let (mut reference_f, mut bagged_std, mut bagged_se) =
        ([vec![], vec![]], [vec![], vec![]], [vec![], vec![]]);
    for seed in 0..SEEDS {
        let frames = noisy(seed);
        let b = bop_dmd(&views(&frames), &times, &bag_options).unwrap();
        assert_eq!(b.fitted_trials, b.trials);
        assert_eq!(b.eigenvalues.len(), b.reference.modes.len());
        for (o, &a) in targets.iter().enumerate() {
            let j = b
                .reference
                .modes
                .iter()
                .position(|m| std::ptr::eq(m, nearest(&b.reference, a)))
                .unwrap();
            let e = &b.eigenvalues[j];
            reference_f[o].push(b.reference.modes[j].frequency_hz);
            bagged_std[o].push(e.frequency_hz_std);
            bagged_se[o].push(e.frequency_hz_se);
            if seed == 0 {
                let f = a.im / TAU;
                eprintln!(
                    "seed 0, f{}: bagged {:.6} ± {:.2e} Hz (se {:.2e}), truth {f}, {} of {} \
                     trials converged",
                    o + 1,
                    e.frequency_hz_mean,
                    e.frequency_hz_std,
                    e.frequency_hz_se,
                    b.converged_trials,
                    b.trials
                );
                assert!((e.frequency_hz_mean - f).abs() < 3.0 * e.frequency_hz_std);
            }
        }
    }
    for o in 0..2 {
        let (_, se) = mean_se(&reference_f[o]);
        let spread = se * (SEEDS as f64).sqrt();
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        let (std_ratio, se_ratio) = (rms(&bagged_std[o]) / spread, rms(&bagged_se[o]) / spread);
        eprintln!(
            "f{}: spread over {SEEDS} seeds {spread:.3e} Hz; bagged std / spread {std_ratio:.3}, \
             bagged se / spread {se_ratio:.3}",
            o + 1
        );
        // the trials' spread is sqrt(M/p - 1) = 0.82 of the estimate's spread at p = 0.6 M
        // (bagging.rs); the seed spread itself is known to ±16 % from 20 seeds: within 2
        assert!((0.5..2.0).contains(&std_ratio), "{std_ratio}");
        // the jackknife's standard error undoes that factor
        assert!((1.0 / 1.5..1.5).contains(&se_ratio), "{se_ratio}");
    }
}

#[test]
fn bagging_is_fixed_by_its_seed_whatever_the_thread_count() {
    let times = uniform_times(NOISY_FRAMES);
    let frames = noisy(99);
    let opts = BopDmdOptions {
        optimized: options(5),
        trials: 24,
        ..BopDmdOptions::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| bop_dmd(&views(&frames), &times, &opts).unwrap())
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
    let other = bop_dmd(
        &views(&frames),
        &times,
        &BopDmdOptions {
            seed: opts.seed + 1,
            ..opts.clone()
        },
    )
    .unwrap();
    assert_ne!(one.eigenvalues, other.eigenvalues);
}

#[test]
fn bad_input_is_refused_with_its_cause() {
    let times = uniform_times(60);
    let frames = clean(12, &times);
    let v = views(&frames);
    let err = |frames: &[&[f64]], times: &[f64], o: &OptimizedDmdOptions| {
        optimized_dmd(frames, times, o).unwrap_err()
    };
    let mut poisoned = frames.clone();
    poisoned[7][3] = f64::NAN;
    assert!(matches!(
        err(&views(&poisoned), &times, &options(5)),
        OptimizedDmdError::Dmd(DmdError::NotFinite {
            frame: 7,
            point: 3,
            ..
        })
    ));
    let mut back = times.clone();
    back[10] = back[9];
    assert!(matches!(
        err(&v, &back, &options(5)),
        OptimizedDmdError::TimesNotIncreasing { index: 10, .. }
    ));
    assert!(matches!(
        err(&v, &times[1..], &options(5)),
        OptimizedDmdError::TimesMismatch { .. }
    ));
    // the field has rank 5: a sixth exponential is not in the data
    assert!(matches!(
        err(&v, &times, &options(8)),
        OptimizedDmdError::Dmd(DmdError::RankTooLarge { .. })
    ));
    assert!(matches!(
        err(&v[..6], &times[..6], &options(5)),
        OptimizedDmdError::TooFewFramesForRank {
            rank: 5,
            frames: 6,
            needed: 7
        }
    ));
    // a start whose exponentials overflow
    let blow_up = OptimizedDmdOptions {
        initial_alpha: Some(vec![C::new(1e6, 0.0); 5]),
        ..options(5)
    };
    assert_eq!(err(&v, &times, &blow_up), OptimizedDmdError::Start);
    let short = OptimizedDmdOptions {
        initial_alpha: Some(vec![C::new(0.0, 0.0); 4]),
        ..options(5)
    };
    assert!(matches!(
        err(&v, &times, &short),
        OptimizedDmdError::InitialCount { given: 4, rank: 5 }
    ));
    let bag = |trials, fraction| {
        bop_dmd(
            &v,
            &times,
            &BopDmdOptions {
                optimized: options(5),
                trials,
                fraction,
                seed: 1,
            },
        )
        .unwrap_err()
    };
    assert_eq!(bag(1, 0.6), OptimizedDmdError::TooFewTrials(1));
    assert_eq!(bag(10, 1.0), OptimizedDmdError::InvalidFraction(1.0));
    assert!(matches!(
        bag(10, 0.1),
        OptimizedDmdError::SubsetSize { subset: 6, .. }
    ));
    // an iteration cap stops short and says so
    let noisy_frames = noisy(3);
    let capped = optimized_dmd(
        &views(&noisy_frames),
        &uniform_times(NOISY_FRAMES),
        &OptimizedDmdOptions {
            max_iterations: 1,
            ..options(5)
        },
    )
    .unwrap();
    assert_eq!(
        (capped.iterations, capped.stop, capped.converged),
        (1, StopReason::MaxIterations, false)
    );
}

/// Whether the pydmd cross-check runs (CI installs it and sets FLOWTANK_REQUIRE_PYTHON_PYDMD=1).
fn pydmd_available() -> bool {
    common::python::module_available("pydmd", "FLOWTANK_REQUIRE_PYTHON_PYDMD")
}

/// PyDMD's `BOPDMD` with `num_trials=0` is optimized DMD by the same variable projection
/// (`varpro2`). Set up to solve the same problem: `svd_rank=5` and `use_proj=True` project on
/// the stack's 5 leading POD modes as here, no eigenvalue constraints, our start as
/// `init_alpha`, and its stall test (`eps_stall`, the relative change of the residual) at
/// 1e-12 with its absolute `tol` off and room for 200 iterations. Both then sit at the same
/// local minimum; ours stops at a relative change of 1e-10, which leaves α within about
/// sqrt(2e-10) × 0.05 / |∂ρ/∂α| ~ 1e-8 relative of it, so 1e-6 is a safe bound that a wrong
/// Jacobian, projection or start (each moves α by the noise's effect, ~1e-3) would break.
#[test]
fn the_eigenvalues_agree_with_pydmds_bopdmd_on_noisy_data() {
    if !pydmd_available() {
        return;
    }
    let dir: PathBuf =
        std::env::temp_dir().join(format!("flowtank-dmd-optimized-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // both read the same float32 values
    let stack: Vec<f32> = noisy(2026)
        .into_iter()
        .flatten()
        .map(|x| x as f32)
        .collect();
    let path = dir.join("noisy.npy");
    write_npy(&path, &[NOISY_FRAMES, NOISY_POINTS], &stack).unwrap();
    let frames: Vec<Vec<f64>> = stack
        .chunks_exact(NOISY_POINTS)
        .map(|f| f.iter().map(|&x| f64::from(x)).collect())
        .collect();
    let times = uniform_times(NOISY_FRAMES);
    let d = optimized_dmd(&views(&frames), &times, &options(5)).unwrap();
    assert!(d.converged, "{:?}", d.stop);
    let init: Vec<String> = d
        .initial
        .iter()
        .map(|e| {
            format!(
                "complex({:?}, {:?})",
                e.growth_rate_1_s,
                TAU * e.frequency_hz
            )
        })
        .collect();
    let script = format!(
        "import json, warnings, numpy as np\n\
         warnings.simplefilter('ignore')\n\
         from pydmd import BOPDMD\n\
         a = np.load({:?}).astype(np.float64)\n\
         X = a.reshape(a.shape[0], -1).T\n\
         t = np.arange(X.shape[1]) * {DT_S:?}\n\
         d = BOPDMD(svd_rank=5, num_trials=0, use_proj=True, eig_constraints=None,\n\
                    init_alpha=np.array([{}]),\n\
                    varpro_opts_dict={{'tol': 0.0, 'eps_stall': 1e-12, 'maxiter': 200}})\n\
         d.fit(X, t)\n\
         print(json.dumps([[float(z.real), float(z.imag)] for z in d.eigs]))\n",
        path.to_str().unwrap(),
        init.join(", ")
    );
    let py = Command::new("python3")
        .args(["-c", &script])
        .output()
        .unwrap();
    assert!(
        py.status.success(),
        "{}",
        String::from_utf8_lossy(&py.stderr)
    );
    let theirs: Vec<C> = serde_json::from_slice::<Vec<[f64; 2]>>(&py.stdout)
        .unwrap()
        .into_iter()
        .map(|[re, im]| C::new(re, im))
        .collect();
    assert_eq!(theirs.len(), 5, "{theirs:?}");
    let scale = truth()[1].norm();
    let mut worst: f64 = 0.0;
    for a in &theirs {
        let ours = alpha(nearest(&d, *a));
        worst = worst.max((ours - a).norm() / a.norm().max(scale));
    }
    let start: f64 = d
        .initial
        .iter()
        .zip(&d.modes)
        .map(|(e, m)| (e.alpha() - alpha(m)).norm() / e.alpha().norm().max(scale))
        .fold(0.0, f64::max);
    eprintln!(
        "PyDMD BOPDMD against ours: worst relative α difference {worst:.2e} (the fit moved α \
         by up to {start:.2e} from the exact-DMD start)"
    );
    assert!(worst < 1e-6, "PyDMD {theirs:?} against ours {:?}", d.modes);
    let _ = std::fs::remove_dir_all(&dir);
}
