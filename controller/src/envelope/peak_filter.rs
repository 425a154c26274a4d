//! The envelope estimator of the lab's real-time target: the newest peak of |angle|, smoothed.
//!
//! Read from the lab's LabVIEW source (`New sensor.vi`, which its main panel calls; the
//! evidence and the constants are in docs/signal-chain.md §1). At every new sensor sample
//! (the target's sensor loop runs every 10 ms):
//! 1. `y1 = (1 - a1) y1 + a1 |angle|`, `a1 = Ts / (Tf1 + Ts)` (Ts = 0.01 s, Tf1 = 0.001 s: a
//!    light pre-filter, a1 = 0.909);
//! 2. peaks of `y1` are found by a least-squares quadratic over the last `width` samples (NI
//!    Peak Detector: width 10, threshold 4.898 deg); a peak is reported when the quadratic's
//!    vertex lies at the window's middle sample, about width/2 samples after the peak, with
//!    the vertex's value as its amplitude;
//! 3. the newest peak's amplitude is held (0 before the first) and smoothed,
//!    `y2 = (1 - a2) y2 + a2 peak`, `a2 = Ts / (Tf2 + Ts)` (Tf2 = 0.8 s, a2 = 0.0123);
//! 4. the envelope is the mean of the last `mean_samples` values of `y2` (50: 0.5 s).
//!
//! Because |angle| peaks on both sides of the stroke, a body that bends further one way than
//! the other makes the held peak alternate at the flapping frequency: the smoothing leaves a
//! ripple of about a tenth of that difference, as the recorded envelope shows. Steps 3 and 4
//! lag the envelope by about 1 s; the loop closes around that lag.

use crate::error::{ControllerError, check_range};
use alloc::vec;
use alloc::vec::Vec;

/// The target's constants (docs/signal-chain.md §1).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(default, deny_unknown_fields))]
pub struct PeakFilterParams {
    /// The filters' step Ts as the target's code has it [s] (its sensor loop's period).
    pub filter_step_s: f64,
    /// Time constant Tf1 of the pre-filter of |angle| [s].
    pub prefilter_s: f64,
    /// Smallest peak reported [rad] (4.898 deg).
    pub threshold_rad: f64,
    /// Samples of each quadratic fit (NI Peak Detector's width, at least 3).
    pub width: usize,
    /// Time constant Tf2 of the held peak's smoothing [s].
    pub smoothing_s: f64,
    /// Samples of the final running mean.
    pub mean_samples: usize,
}

impl Default for PeakFilterParams {
    fn default() -> Self {
        Self {
            filter_step_s: 0.01,
            prefilter_s: 0.001,
            threshold_rad: 4.898 * core::f64::consts::PI / 180.0,
            width: 10,
            smoothing_s: 0.8,
            mean_samples: 50,
        }
    }
}

impl PeakFilterParams {
    /// Rejects non-physical constants, naming the scenario key under `control.envelope`.
    pub fn validate(&self) -> Result<(), ControllerError> {
        let p = self;
        check_range(
            "envelope.filter_step_s",
            p.filter_step_s,
            p.filter_step_s > 0.0,
            "> 0 s",
        )?;
        check_range(
            "envelope.prefilter_s",
            p.prefilter_s,
            p.prefilter_s >= 0.0,
            ">= 0 s",
        )?;
        check_range(
            "envelope.threshold_rad",
            p.threshold_rad,
            p.threshold_rad >= 0.0,
            ">= 0 rad",
        )?;
        check_range(
            "envelope.width",
            p.width as f64,
            (3..=1000).contains(&p.width),
            "between 3 and 1000 samples",
        )?;
        check_range(
            "envelope.smoothing_s",
            p.smoothing_s,
            p.smoothing_s >= 0.0,
            ">= 0 s",
        )?;
        check_range(
            "envelope.mean_samples",
            p.mean_samples as f64,
            (1..=100_000).contains(&p.mean_samples),
            "between 1 and 100000 samples",
        )
    }
}

/// The target's envelope estimator.
#[derive(Debug, Clone)]
pub struct PeakFilterEnvelope {
    params: PeakFilterParams,
    a1: f64,
    a2: f64,
    prefiltered: f64,
    /// The last `width` pre-filtered samples.
    window: Ring,
    peak: f64,
    smoothed: f64,
    /// The last `mean_samples` smoothed values.
    history: Ring,
    value: f64,
    last_sample_time_s: f64,
    /// Fixed sums of the quadratic fit over u = j - (width - 1) / 2, j = 0..width.
    s0: f64,
    s2: f64,
    s4: f64,
}

impl PeakFilterEnvelope {
    /// A fresh estimator (its filters at 0, as the target's start from 0).
    pub fn new(params: PeakFilterParams) -> Result<Self, ControllerError> {
        params.validate()?;
        let c = (params.width as f64 - 1.0) / 2.0;
        let (mut s0, mut s2, mut s4) = (0.0, 0.0, 0.0);
        for j in 0..params.width {
            let u = j as f64 - c;
            s0 += 1.0;
            s2 += u * u;
            s4 += u * u * u * u;
        }
        Ok(Self {
            a1: params.filter_step_s / (params.prefilter_s + params.filter_step_s),
            a2: params.filter_step_s / (params.smoothing_s + params.filter_step_s),
            prefiltered: 0.0,
            window: Ring::new(params.width),
            peak: 0.0,
            smoothed: 0.0,
            history: Ring::new(params.mean_samples),
            value: 0.0,
            last_sample_time_s: f64::NEG_INFINITY,
            s0,
            s2,
            s4,
            params,
        })
    }

    /// The constants.
    pub fn params(&self) -> &PeakFilterParams {
        &self.params
    }

    /// Forgets every sample (the filters back at 0).
    pub fn reset(&mut self) {
        // Safe: the parameters were validated at construction.
        if let Ok(fresh) = Self::new(self.params) {
            *self = fresh;
        }
    }

    /// Time stamp of the newest sample pushed so far.
    pub fn last_sample_time_s(&self) -> f64 {
        self.last_sample_time_s
    }

    /// Pushes a sensor sample; one that is not newer than the last (the held value read again
    /// by the loop) is ignored.
    pub fn push(&mut self, time_s: f64, angle_rad: f64) {
        if time_s.is_nan() || time_s <= self.last_sample_time_s || !angle_rad.is_finite() {
            return;
        }
        self.last_sample_time_s = time_s;
        self.prefiltered += self.a1 * (libm::fabs(angle_rad) - self.prefiltered);
        self.window.push(self.prefiltered);
        if let Some(p) = self.peak_at_middle() {
            self.peak = p;
        }
        self.smoothed += self.a2 * (self.peak - self.smoothed);
        self.history.push(self.smoothed);
        let n = self.history.len();
        self.value = (0..n).map(|k| self.history.get(k)).sum::<f64>() / n as f64;
    }

    /// The envelope (held between samples) [rad].
    pub fn value_rad(&self) -> f64 {
        self.value
    }

    /// The quadratic `a u^2 + b u + d` fitted over the full window (u = 0 at its middle); a
    /// peak when it opens downwards with its vertex within half a sample of the middle and at
    /// or above the threshold.
    fn peak_at_middle(&self) -> Option<f64> {
        let w = self.window.capacity();
        if self.window.len() < w {
            return None;
        }
        let c = (w as f64 - 1.0) / 2.0;
        let (mut sx, mut sux, mut su2x) = (0.0, 0.0, 0.0);
        for j in 0..w {
            let x = self.window.get(j);
            let u = j as f64 - c;
            sx += x;
            sux += u * x;
            su2x += u * u * x;
        }
        // Normal equations with the odd sums zero: b = sum(u x) / S2, and
        // [S4 S2; S2 S0] [a; d] = [sum(u^2 x); sum(x)].
        let b = sux / self.s2;
        let det = self.s4 * self.s0 - self.s2 * self.s2;
        let a = (su2x * self.s0 - self.s2 * sx) / det;
        let d = (self.s4 * sx - self.s2 * su2x) / det;
        if a >= 0.0 {
            return None;
        }
        let vertex = -b / (2.0 * a);
        let height = d - b * b / (4.0 * a);
        ((-0.5..0.5).contains(&vertex) && height >= self.params.threshold_rad).then_some(height)
    }
}

/// A fixed-capacity ring of the newest values, oldest first.
#[derive(Debug, Clone)]
struct Ring {
    values: Vec<f64>,
    len: usize,
    head: usize,
}

impl Ring {
    fn new(capacity: usize) -> Self {
        Self {
            values: vec![0.0; capacity],
            len: 0,
            head: 0,
        }
    }

    fn capacity(&self) -> usize {
        self.values.len()
    }

    fn len(&self) -> usize {
        self.len
    }

    /// The `k`-th value, oldest first.
    fn get(&self, k: usize) -> f64 {
        self.values[(self.head + k) % self.values.len()]
    }

    fn push(&mut self, x: f64) {
        let cap = self.values.len();
        if self.len < cap {
            self.values[(self.head + self.len) % cap] = x;
            self.len += 1;
        } else {
            self.values[self.head] = x;
            self.head = (self.head + 1) % cap;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The estimator fed a 100 Hz sensor for `seconds` of a flapping angle `angle(t)`.
    fn run(
        params: PeakFilterParams,
        seconds: f64,
        angle: impl Fn(f64) -> f64,
    ) -> (PeakFilterEnvelope, Vec<f64>) {
        let mut e = PeakFilterEnvelope::new(params).unwrap();
        let mut values = Vec::new();
        for k in 0..(seconds * 100.0) as usize {
            let t = k as f64 * 0.01;
            e.push(t, angle(t));
            values.push(e.value_rad());
        }
        (e, values)
    }

    /// The estimator restated sample by sample, with a general 3 x 3 least-squares solve
    /// on the window's own abscissas: the independent reference of [`PeakFilterEnvelope`].
    fn brute(params: PeakFilterParams, angles: &[f64]) -> Vec<f64> {
        let (a1, a2) = (
            params.filter_step_s / (params.prefilter_s + params.filter_step_s),
            params.filter_step_s / (params.smoothing_s + params.filter_step_s),
        );
        let w = params.width;
        let (mut y1, mut y2, mut peak) = (0.0, 0.0, 0.0);
        let (mut pre, mut smooth, mut out) = (Vec::new(), Vec::new(), Vec::new());
        for &x in angles {
            y1 = (1.0 - a1) * y1 + a1 * x.abs();
            pre.push(y1);
            if pre.len() >= w {
                let win = &pre[pre.len() - w..];
                // fit x(j) = p0 + p1 j + p2 j^2 by the normal equations, j = 0..w
                let mut m = [[0.0; 3]; 3];
                let mut r = [0.0; 3];
                for (j, &v) in win.iter().enumerate() {
                    let basis = [1.0, j as f64, (j * j) as f64];
                    for i in 0..3 {
                        r[i] += basis[i] * v;
                        for k in 0..3 {
                            m[i][k] += basis[i] * basis[k];
                        }
                    }
                }
                let det = |m: &[[f64; 3]; 3]| {
                    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
                };
                let d = det(&m);
                let cramer = |i: usize| {
                    let mut mi = m;
                    for row in 0..3 {
                        mi[row][i] = r[row];
                    }
                    det(&mi) / d
                };
                let (p0, p1, p2) = (cramer(0), cramer(1), cramer(2));
                let vertex = -p1 / (2.0 * p2);
                let middle = (w as f64 - 1.0) / 2.0;
                let height = p0 + p1 * vertex + p2 * vertex * vertex;
                if p2 < 0.0
                    && vertex >= middle - 0.5
                    && vertex < middle + 0.5
                    && height >= params.threshold_rad
                {
                    peak = height;
                }
            }
            y2 = (1.0 - a2) * y2 + a2 * peak;
            smooth.push(y2);
            let tail = &smooth[smooth.len().saturating_sub(params.mean_samples)..];
            out.push(tail.iter().sum::<f64>() / tail.len() as f64);
        }
        out
    }

    #[test]
    fn the_estimator_equals_its_sample_by_sample_restatement() {
        // an amplitude-modulated, lopsided stroke with deterministic jitter
        let angles: Vec<f64> = (0..3000)
            .map(|k| {
                let t = k as f64 * 0.01;
                let a = 0.55 + 0.1 * (0.25 * core::f64::consts::TAU * t).sin();
                let s = (core::f64::consts::TAU * 1.2 * t).sin();
                a * if s > 0.0 { 1.1 * s } else { 0.9 * s }
                    + 0.004 * ((k * 7919 % 13) as f64 - 6.0) / 6.0
            })
            .collect();
        let params = PeakFilterParams::default();
        let expected = brute(params, &angles);
        let (_, got) = run(params, 30.0, |t| angles[(t * 100.0).round() as usize]);
        for (k, (g, e)) in got.iter().zip(&expected).enumerate() {
            assert!((g - e).abs() < 1e-9, "sample {k}: {g} vs {e}");
        }
        // and it is an envelope: within the stroke's range once settled
        assert!(got[2999] > 0.4 && got[2999] < 0.75, "{}", got[2999]);
    }

    #[test]
    fn a_lopsided_stroke_leaves_a_ripple_at_the_flapping_frequency() {
        // 0.7 rad one way, 0.5 the other: the held peak is a 1.2 Hz square wave of amplitude
        // 0.1 (fundamental 4/pi x 0.1 = 0.127). At 100 Hz the smoothing passes
        // a2 / |1 - (1 - a2) e^{-j w Ts}| = 0.163 of it and the 50-sample mean
        // |sin(25 w Ts) / (50 sin(w Ts / 2))| = 0.505: a ripple of 2 x 0.127 x 0.082 = 0.021
        // rad peak to peak (the odd harmonics add under 0.001; the fit reads the peaks a few
        // per cent low, which scales the ripple alike)
        let f = 1.2;
        let (_, v) = run(PeakFilterParams::default(), 30.0, |t| {
            let s = (core::f64::consts::TAU * f * t).sin();
            if s > 0.0 { 0.7 * s } else { 0.5 * s }
        });
        let tail = &v[v.len() - 250..];
        let (lo, hi) = tail
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        let ripple = hi - lo;
        assert!((ripple - 0.021).abs() < 0.003, "{ripple}");
    }

    #[test]
    fn held_samples_are_pushed_once_and_peaks_below_threshold_are_ignored() {
        let mut e = PeakFilterEnvelope::new(PeakFilterParams::default()).unwrap();
        for k in 0..3000 {
            // the loop reads the 100 Hz sample every 1 ms tick
            let t = (k / 10) as f64 * 0.01;
            e.push(t, 0.05 * (core::f64::consts::TAU * 1.2 * t).sin());
        }
        // 0.05 rad < 4.898 deg: no peak, the envelope stays at its start
        assert_eq!(e.value_rad(), 0.0);
        assert!((e.last_sample_time_s() - 2.99).abs() < 1e-12);
        let bad = PeakFilterParams {
            width: 2,
            ..PeakFilterParams::default()
        };
        assert!(PeakFilterEnvelope::new(bad).is_err());
    }
}
