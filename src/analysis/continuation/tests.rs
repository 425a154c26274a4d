#![allow(clippy::unwrap_used)] // tests may panic on what they check

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};

const RATE_HZ: f64 = 1000.0;
const FLAP_HZ: f64 = 1.2;

fn gaussian(rng: &mut ChaCha8Rng, sigma: f64) -> f64 {
    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
    sigma * (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

/// A dwell of `duration_s`: the tail a sine of amplitude `tail_m` about 2 mm, the bending
/// angle `deflection_rad` plus a 0.5 rad sine in phase, the envelope 0.6 rad plus a slow line
/// of `bump_rad` at `bump_hz`, and white noise of `noise_rad` on the angle.
struct Dwell {
    t: Vec<f64>,
    angle: Vec<f64>,
    envelope: Vec<f64>,
    tail: Vec<f64>,
}

impl Dwell {
    #[allow(clippy::too_many_arguments)]
    fn new(
        duration_s: f64,
        deflection_rad: f64,
        tail_m: f64,
        bump_rad: f64,
        bump_hz: f64,
        noise_rad: f64,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let n = (duration_s * RATE_HZ).round() as usize;
        let t: Vec<f64> = (0..n).map(|k| 100.0 + k as f64 / RATE_HZ).collect();
        let phase = |t: f64| TAU * FLAP_HZ * t + 0.3;
        Self {
            angle: t
                .iter()
                .map(|&t| deflection_rad + 0.5 * phase(t).sin() + gaussian(rng, noise_rad))
                .collect(),
            envelope: t
                .iter()
                .map(|&t| 0.6 + bump_rad * (TAU * bump_hz * t).sin())
                .collect(),
            tail: t.iter().map(|&t| 0.002 + tail_m * phase(t).sin()).collect(),
            t,
        }
    }

    fn signals(&self, direction: Direction, flow_speed_m_s: f64) -> StepSignals<'_> {
        StepSignals {
            direction,
            flow_speed_m_s,
            time_s: &self.t,
            bending_angle_rad: &self.angle,
            envelope_rad: &self.envelope,
            reference_rad: None,
            tail_lateral_m: &self.tail,
        }
    }
}

#[test]
fn known_signals_give_their_deflection_envelope_amplitude_frequency_and_bump() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let d = Dwell::new(40.0, 0.07, 0.03, 0.01, 0.25, 0.0, &mut rng);
    let s = summarise_step(3, &d.signals(Direction::Up, 0.12)).unwrap();
    assert_eq!((s.step, s.direction), (3, Direction::Up));
    // 40 s at 1.2 Hz: 48 crossings, 47 whole cycles, 5 blocks
    assert_eq!(s.flapping_cycles, 47);
    assert_eq!(s.mean_deflection_rad.blocks, 5);
    // whole cycles: the flapping sine integrates to zero (to the trapezoid's error)
    let deflection = s.mean_deflection_rad.value.unwrap();
    assert!((deflection - 0.07).abs() < 1e-6, "{deflection}");
    assert!(s.mean_deflection_rad.standard_error.unwrap() < 1e-6);
    // the slow line over a non-whole number of its periods: at most b / (pi f_b T)
    let envelope = s.mean_envelope_rad.value.unwrap();
    assert!(
        (envelope - 0.6).abs() <= 0.01 / (PI * 0.25 * 39.0),
        "{envelope}"
    );
    // the sampled extremes miss the true ones by at most a (1 - cos(pi f dt)) each
    let amplitude = s.tail_amplitude_m.value.unwrap();
    let sampling = 2.0 * 0.03 * (1.0 - (PI * FLAP_HZ / RATE_HZ).cos());
    assert!(
        amplitude <= 0.06 && amplitude >= 0.06 - sampling - 1e-15,
        "{amplitude}"
    );
    let f = s.flapping_frequency_hz.value.unwrap();
    assert!((f / FLAP_HZ - 1.0).abs() < 1e-6, "{f}");
    let b = s.bump.unwrap();
    assert!((b.resolution_hz - 0.05).abs() < 1e-12 && b.segments == 3);
    assert!((b.frequency_hz - 0.25).abs() < 2e-3, "{b:?}");
    assert!((b.band_power_rad2 / 5e-5 - 1.0).abs() < 1e-2, "{b:?}");
    assert!(b.line_resolved, "{b:?}");
    assert!(s.notes.is_empty(), "{:?}", s.notes);
}

#[test]
fn a_floor_that_peaks_at_the_band_edge_is_no_line_and_keeps_the_frequency_in_the_band() {
    // a strong line at 0.05 Hz, below the band: its main lobe reaches the 0.1 Hz edge bin
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let d = Dwell::new(40.0, 0.0, 0.03, 0.05, 0.05, 0.0, &mut rng);
    let b = summarise_step(0, &d.signals(Direction::Up, 0.0))
        .unwrap()
        .bump
        .unwrap();
    assert!(!b.line_resolved, "{b:?}");
    assert!(b.frequency_hz >= 0.1 && b.frequency_hz <= 0.6, "{b:?}");
}

#[test]
fn a_dwell_shorter_than_the_welch_segment_uses_the_dwell_and_says_the_resolution() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    // 4 s at 1.2 Hz: 4.8 periods, 3 whole cycles between the first and last upward
    // crossings: one block, no standard error
    let d = Dwell::new(4.0, 0.0, 0.03, 0.01, 0.25, 0.0, &mut rng);
    let s = summarise_step(0, &d.signals(Direction::Down, 0.0)).unwrap();
    assert_eq!((s.flapping_cycles, s.tail_amplitude_m.blocks), (3, 0));
    assert_eq!(s.tail_amplitude_m.standard_error, None);
    assert_eq!(s.notes.len(), 1, "{:?}", s.notes);
    let b = s.bump.unwrap();
    assert!(
        (b.resolution_hz - 0.25).abs() < 1e-12 && b.segments == 1,
        "{b:?}"
    );
    // 5 s: 5 whole cycles, blocks of three and two; bins 0.2 Hz apart
    let d = Dwell::new(5.0, 0.0, 0.03, 0.01, 0.25, 0.0, &mut rng);
    let s = summarise_step(0, &d.signals(Direction::Down, 0.0)).unwrap();
    assert_eq!((s.flapping_cycles, s.tail_amplitude_m.blocks), (5, 2));
    let b = s.bump.unwrap();
    assert!((b.resolution_hz - 0.2).abs() < 1e-12, "{b:?}");
    // three bins in 0.1-0.6 Hz cannot hold a line above their own mean by chi2_2(1 - 0.05/3)/2
    assert!(!b.line_resolved);
    // 1 s: no whole cycles, no bin in the band
    let d = Dwell::new(1.0, 0.1, 0.03, 0.0, 0.25, 0.0, &mut rng);
    let s = summarise_step(0, &d.signals(Direction::Up, 0.0)).unwrap();
    assert_eq!(s.tail_amplitude_m.value, None);
    assert!((s.mean_deflection_rad.value.unwrap() - 0.1).abs() < 0.1);
    assert!(s.bump.is_none() && s.notes.len() == 2, "{:?}", s.notes);
}

#[test]
fn the_block_standard_error_covers_the_mean_of_white_noise_at_its_t_quantile() {
    // 5 blocks: |mean - true| / SE is t with 4 degrees of freedom; t_4(0.975) = 2.776.
    let t4 = upper_quantile(&StudentsT::new(0.0, 1.0, 4.0).unwrap(), 0.025).unwrap();
    assert!((t4 - 2.776_445).abs() < 1e-5, "{t4}");
    let z = upper_quantile(&Normal::new(0.0, 1.0).unwrap(), 0.025).unwrap();
    assert!((z - 1.959_964).abs() < 1e-6, "{z}");
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let runs = 200;
    let outside = (0..runs)
        .filter(|_| {
            let d = Dwell::new(10.0, 0.05, 0.03, 0.0, 0.25, 0.02, &mut rng);
            let s = summarise_step(0, &d.signals(Direction::Up, 0.1)).unwrap();
            let e = s.mean_deflection_rad;
            assert_eq!(e.blocks, 5);
            (e.value.unwrap() - 0.05).abs() > t4 * e.standard_error.unwrap()
        })
        .count();
    // 5 % expected; binomial sd 1.5 %
    assert!(outside <= 20, "{outside} of {runs} outside");
}

#[test]
fn the_band_power_standard_error_matches_the_spread_of_white_noise_realisations() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let rate = 50.0;
    let n = 1000; // 20 s: one segment, nu = 2
    let t: Vec<f64> = (0..n).map(|k| k as f64 / rate).collect();
    let (mut powers, mut errors) = (Vec::new(), Vec::new());
    for _ in 0..400 {
        let envelope: Vec<f64> = (0..n).map(|_| 0.6 + gaussian(&mut rng, 0.01)).collect();
        let zeros = vec![0.0; n];
        let s = StepSignals {
            direction: Direction::Up,
            flow_speed_m_s: 0.0,
            time_s: &t,
            bending_angle_rad: &zeros,
            envelope_rad: &envelope,
            reference_rad: None,
            tail_lateral_m: &zeros,
        };
        let b = bump(&s, t[n - 1] - t[0]).unwrap();
        powers.push(b.band_power_rad2);
        errors.push(b.band_power_standard_error_rad2);
    }
    let m = powers.len() as f64;
    let mean = powers.iter().sum::<f64>() / m;
    let sd = (powers.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (m - 1.0)).sqrt();
    // flat in the band: 11 bins of nu = 2, neighbours correlated 4/9 and 1/36:
    // sd / mean = sqrt(11 + 20 (4/9) + 18 / 36) / 11 = 0.41
    let flat = (11.0 + 20.0 * 4.0 / 9.0 + 18.0 / 36.0_f64).sqrt() / 11.0;
    assert!(
        (sd / mean / flat - 1.0).abs() < 0.15,
        "{} against {flat}",
        sd / mean
    );
    // the plug-in SE (the estimate standing in for S) scatters about it
    let se = errors.iter().sum::<f64>() / m;
    assert!((se / sd - 1.0).abs() < 0.2, "plug-in {se}, spread {sd}");
}

/// A continuation over `speeds` up and down, the down sweep's deflection moved by `shift`
/// at speeds of at least `from_m_s`.
fn sweep(rng: &mut ChaCha8Rng, speeds: &[f64], shift: f64, from_m_s: f64) -> Vec<StepSummary> {
    let mut steps = Vec::new();
    for direction in [Direction::Up, Direction::Down] {
        for &u in speeds {
            let moved = direction == Direction::Down && u >= from_m_s;
            let deflection = 0.05 + if moved { shift } else { 0.0 };
            let d = Dwell::new(10.0, deflection, 0.03, 0.0, 0.25, 0.02, rng);
            steps.push(summarise_step(steps.len(), &d.signals(direction, u)).unwrap());
        }
    }
    steps
}

#[test]
fn hysteresis_flags_a_moved_branch_and_rarely_the_noise() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let speeds: Vec<f64> = (0..6).map(|k| 0.02 * k as f64).collect();
    let h = hysteresis(&sweep(&mut rng, &speeds, 0.01, 0.06));
    assert_eq!(h.rows.len(), 6);
    assert!((h.per_comparison_tail - 0.05 / 12.0).abs() < 1e-15);
    for r in &h.rows {
        let d = r.mean_deflection_rad.unwrap();
        assert_eq!(d.branch_change, r.flow_speed_m_s >= 0.06, "{r:?}");
        assert_eq!(r.down_step, r.up_step + 6);
    }
    // the same branch both ways: the family-wise rate per quantity is at most 5 %
    let runs = 40;
    let alarms = (0..runs)
        .filter(|_| {
            let h = hysteresis(&sweep(&mut rng, &speeds, 0.0, 1.0));
            h.rows
                .iter()
                .any(|r| r.mean_deflection_rad.unwrap().branch_change)
        })
        .count();
    // 5 % of 40 expected at most; binomial sd 3.4 %
    assert!(alarms <= 6, "{alarms} of {runs} runs raised a false alarm");
}

#[test]
fn bad_signals_are_refused_with_what_is_wrong() {
    fn signals<'a>(t: &'a [f64], angle: &'a [f64], ok: &'a [f64]) -> StepSignals<'a> {
        StepSignals {
            direction: Direction::Up,
            flow_speed_m_s: 0.0,
            time_s: t,
            bending_angle_rad: angle,
            envelope_rad: ok,
            reference_rad: None,
            tail_lateral_m: ok,
        }
    }
    let t = [0.0, 0.001, 0.002];
    let ok = [0.0; 3];
    assert!(matches!(
        summarise_step(0, &signals(&t, &[0.0, 0.0], &ok)),
        Err(AnalysisError::LengthMismatch {
            left: 3,
            right: 2,
            ..
        })
    ));
    assert!(matches!(
        summarise_step(0, &signals(&t, &[0.0, f64::NAN, 0.0], &ok)),
        Err(AnalysisError::NotFinite { .. })
    ));
    assert!(matches!(
        summarise_step(0, &signals(&t[..1], &[0.0], &ok[..1])),
        Err(AnalysisError::Empty { .. })
    ));
}
