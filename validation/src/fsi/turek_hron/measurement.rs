//! The benchmark's quantities from a run's history: mean and amplitude as Turek & Hron report
//! them, over whole periods of u_y(A).

/// One rod step's record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub time_s: f64,
    /// Displacement of point A [m].
    pub displacement_m: [f64; 2],
    /// Drag and lift (cylinder plus bar) [N/m].
    pub force_n: [f64; 2],
    /// The bar's part of them [N/m].
    pub bar_n: [f64; 2],
}

/// A coupled run's history.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    /// One sample per rod step.
    pub samples: Vec<Sample>,
    /// Lattice steps taken.
    pub lattice_steps: u64,
    /// Largest no-slip error of the bar's markers (relative to the bar's fastest point).
    pub worst_no_slip: f64,
    /// Largest momentum-balance error between the markers and the lattice.
    pub worst_balance: f64,
    /// Markers forced (the last interval).
    pub markers: usize,
    /// Wall-clock time of the run [s].
    pub wall_s: f64,
    /// Lattice passes per rod step (1 for the staggered coupling): mean and largest.
    pub passes: [f64; 2],
    /// Rod steps whose sub-iterations stopped at the limit, and the largest residual left
    /// (fraction of the step).
    pub unconverged: (usize, f64),
}

/// The benchmark's quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Mean and amplitude of u_x(A) [m].
    pub ux_m: [f64; 2],
    /// Mean and amplitude of u_y(A) [m].
    pub uy_m: [f64; 2],
    /// Frequency of u_y(A) [Hz].
    pub uy_frequency_hz: f64,
    /// Mean and amplitude of the drag [N/m].
    pub drag_n: [f64; 2],
    /// Mean and amplitude of the lift [N/m].
    pub lift_n: [f64; 2],
    /// Periods measured.
    pub periods: usize,
}

impl Measured {
    /// Every quantity NaN: what a run that failed gives.
    #[must_use]
    pub const fn missing() -> Self {
        Self {
            ux_m: [f64::NAN; 2],
            uy_m: [f64::NAN; 2],
            uy_frequency_hz: f64::NAN,
            drag_n: [f64::NAN; 2],
            lift_n: [f64::NAN; 2],
            periods: 0,
        }
    }
}

impl History {
    /// Mean and amplitude over the last `periods` periods of u_y(A) (whole periods between its
    /// upward crossings through the mean of the run's second half).
    ///
    /// # Errors
    /// Fewer than `periods + 1` crossings (no periodic flapping).
    pub fn measure(&self, periods: usize) -> Result<Measured, String> {
        let s = &self.samples;
        let tail = &s[s.len() / 2..];
        let mean = tail.iter().map(|p| p.displacement_m[1]).sum::<f64>() / tail.len().max(1) as f64;
        let mut crossings = Vec::new();
        for (k, w) in s.windows(2).enumerate() {
            let (a, b) = (w[0].displacement_m[1] - mean, w[1].displacement_m[1] - mean);
            if a < 0.0 && b >= 0.0 {
                let f = a / (a - b);
                crossings.push((k, w[0].time_s + f * (w[1].time_s - w[0].time_s)));
            }
        }
        if periods == 0 || crossings.len() < periods + 1 {
            return Err(format!(
                "no periodic flapping: {} upward crossings of u_y(A) in {:.2} s (need {})",
                crossings.len(),
                s.last().map_or(0.0, |p| p.time_s),
                periods + 1
            ));
        }
        let last = &crossings[crossings.len() - 1 - periods..];
        let frequency = periods as f64 / (last[periods].1 - last[0].1);
        let window = &s[last[0].0..=last[periods].0];
        let stats = |f: &dyn Fn(&Sample) -> f64| {
            let (lo, hi) = window
                .iter()
                .map(f)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
            [0.5 * (hi + lo), 0.5 * (hi - lo)]
        };
        Ok(Measured {
            ux_m: stats(&|p| p.displacement_m[0]),
            uy_m: stats(&|p| p.displacement_m[1]),
            uy_frequency_hz: frequency,
            drag_n: stats(&|p| p.force_n[0]),
            lift_n: stats(&|p| p.force_n[1]),
            periods,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measure_reads_mean_amplitude_and_frequency_over_whole_periods() {
        let (f, dt) = (2.0, 1e-3);
        let samples = (0..5000)
            .map(|k| {
                let t = k as f64 * dt;
                let w = 2.0 * std::f64::consts::PI * f * t;
                Sample {
                    time_s: t,
                    displacement_m: [-0.01 + 0.005 * (2.0 * w).cos(), 0.001 + 0.08 * w.sin()],
                    force_n: [200.0 + 70.0 * (2.0 * w).sin(), 230.0 * w.cos()],
                    bar_n: [0.0; 2],
                }
            })
            .collect();
        let h = History {
            samples,
            lattice_steps: 0,
            worst_no_slip: 0.0,
            worst_balance: 0.0,
            markers: 0,
            wall_s: 0.0,
            passes: [1.0; 2],
            unconverged: (0, 0.0),
        };
        let m = h.measure(3).unwrap();
        assert!(
            (m.uy_frequency_hz - f).abs() < 1e-6,
            "{}",
            m.uy_frequency_hz
        );
        assert!((m.uy_m[0] - 0.001).abs() < 1e-5 && (m.uy_m[1] - 0.08).abs() < 1e-5);
        assert!((m.ux_m[0] + 0.01).abs() < 1e-6 && (m.ux_m[1] - 0.005).abs() < 1e-6);
        assert!((m.drag_n[0] - 200.0).abs() < 0.01 && (m.lift_n[1] - 230.0).abs() < 0.01);
        assert!(h.measure(20).is_err());
    }
}
