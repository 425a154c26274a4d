//! The sliding maximum of |angle| over one flapping period (the paper's envelope).
//!
//! The paper takes "the cycle-wise maximum of the absolute bending angle". Here that is a sliding
//! maximum of |angle| over the last flapping period, so the envelope is defined at every tick
//! and not only at cycle ends. A monotonic deque makes it O(1) amortised per sample; the deque
//! lives in a ring buffer sized at construction, so pushing never allocates.
//!
//! The sensor may deliver samples more slowly than the control loop (the real capacitive sensor
//! updates at about 100 Hz under a 1 kHz loop, see `shared/data/README.md`): only new samples
//! are pushed, and between them the envelope is held.

use crate::error::{ControllerError, check_range};
use alloc::vec;
use alloc::vec::Vec;

/// Sliding maximum of |bending angle| over one flapping period.
#[derive(Debug, Clone)]
pub struct EnvelopeReconstructor {
    window_s: f64,
    /// Ring buffer of (sample time, |angle|) with strictly decreasing |angle| from head to tail.
    buffer: Vec<(f64, f64)>,
    head: usize,
    len: usize,
    last_sample_time_s: f64,
}

impl EnvelopeReconstructor {
    /// `window_s` is the flapping period 1/f_flap; `min_sample_interval_s` the shortest interval
    /// between two sensor samples (the loop period is a safe bound).
    pub fn new(window_s: f64, min_sample_interval_s: f64) -> Result<Self, ControllerError> {
        check_range("envelope.window_s", window_s, window_s > 0.0, "> 0 s")?;
        check_range(
            "envelope.min_sample_interval_s",
            min_sample_interval_s,
            min_sample_interval_s > 0.0 && min_sample_interval_s <= window_s,
            "> 0 s and no longer than the window",
        )?;
        // At most window/interval + 1 samples can lie in the window; one more for the new one.
        let capacity = libm::ceil(window_s / min_sample_interval_s) as usize + 2;
        Ok(Self {
            window_s,
            buffer: vec![(0.0, 0.0); capacity],
            head: 0,
            len: 0,
            last_sample_time_s: f64::NEG_INFINITY,
        })
    }

    /// Length of the sliding window [s].
    pub fn window_s(&self) -> f64 {
        self.window_s
    }

    /// Forgets all samples.
    pub fn reset(&mut self) {
        self.head = 0;
        self.len = 0;
        self.last_sample_time_s = f64::NEG_INFINITY;
    }

    /// Time stamp of the newest sample pushed so far.
    pub fn last_sample_time_s(&self) -> f64 {
        self.last_sample_time_s
    }

    /// Pushes a sensor sample taken at `time_s`. Samples that are not newer than the last one
    /// (the sensor's held value read again by the loop) are ignored, so the loop may call this
    /// every tick with the sensor's current output and time stamp.
    pub fn push(&mut self, time_s: f64, angle_rad: f64) {
        if time_s.is_nan() || time_s <= self.last_sample_time_s || !angle_rad.is_finite() {
            return;
        }
        self.last_sample_time_s = time_s;
        let magnitude = libm::fabs(angle_rad);
        let cap = self.buffer.len();
        // Drop samples that can never be the maximum again (smaller and older than this one).
        while self.len > 0 {
            let tail = (self.head + self.len - 1) % cap;
            if self.buffer[tail].1 <= magnitude {
                self.len -= 1;
            } else {
                break;
            }
        }
        self.evict_older_than(time_s - self.window_s, 0);
        if self.len == cap {
            // Only reachable if samples arrive faster than declared; the oldest goes first.
            self.head = (self.head + 1) % cap;
            self.len -= 1;
        }
        let slot = (self.head + self.len) % cap;
        self.buffer[slot] = (time_s, magnitude);
        self.len += 1;
    }

    fn evict_older_than(&mut self, cutoff_s: f64, keep: usize) {
        let cap = self.buffer.len();
        while self.len > keep && self.buffer[self.head].0 <= cutoff_s {
            self.head = (self.head + 1) % cap;
            self.len -= 1;
        }
    }

    /// The envelope at `time_s`: max |angle| over samples in (time_s - window, time_s]; the last
    /// value is held if the window has emptied (sensor silent for a whole period).
    pub fn value_rad(&mut self, time_s: f64) -> f64 {
        // Keep at least the newest sample so that a silent sensor holds its last envelope.
        self.evict_older_than(time_s - self.window_s, 1);
        if self.len == 0 {
            return 0.0;
        }
        self.buffer[self.head].1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force sliding maximum over the same samples, the independent reference.
    fn brute(samples: &[(f64, f64)], t: f64, w: f64) -> f64 {
        samples
            .iter()
            .filter(|(ts, _)| *ts > t - w && *ts <= t)
            .map(|(_, a)| a.abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn sliding_max_equals_brute_force_for_a_100hz_sensor_under_a_1khz_loop() {
        let window = 1.0 / 1.2;
        let mut env = EnvelopeReconstructor::new(window, 1e-3).unwrap();
        let mut pushed = Vec::new();
        let mut held = (0.0, 0.0);
        for k in 0..5000 {
            let t = k as f64 * 1e-3;
            if k % 10 == 0 {
                // Amplitude-modulated flapping angle with a little deterministic jitter.
                let a = (0.5 + 0.1 * (0.2 * t).sin()) * (core::f64::consts::TAU * 1.2 * t).sin()
                    + 0.01 * ((k * 7919 % 13) as f64 - 6.0) / 6.0;
                held = (t, a);
                pushed.push(held);
            }
            env.push(held.0, held.1); // the loop re-reads the held sample every tick
            let v = env.value_rad(t);
            let b = brute(&pushed, t, window);
            assert!((v - b).abs() < 1e-15, "t = {t}: {v} vs {b}");
        }
    }

    #[test]
    fn envelope_of_a_pure_sine_is_its_amplitude_after_one_period() {
        let f = 1.2;
        let mut env = EnvelopeReconstructor::new(1.0 / f, 1e-3).unwrap();
        let mut v = 0.0;
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            env.push(t, -0.7 * (core::f64::consts::TAU * f * t).sin());
            v = env.value_rad(t);
        }
        assert!((v - 0.7).abs() < 1e-4);
    }

    #[test]
    fn capacity_is_never_exceeded_even_when_samples_come_every_tick() {
        let mut env = EnvelopeReconstructor::new(0.05, 1e-3).unwrap();
        let mut pushed = Vec::new();
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            pushed.push((t, 1.0 - t)); // strictly decreasing: the deque is always full
            env.push(t, 1.0 - t);
            assert_eq!(env.value_rad(t), brute(&pushed, t, 0.05));
        }
    }
}
