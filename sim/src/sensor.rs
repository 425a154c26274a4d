//! The sensors: the embedded capacitive bend sensor and the six-axis F/T transducer.
//!
//! Both are sampled-and-held: each has its own sample clock (sample `k` due at
//! `phase_s + k / rate`), and between samples the last value is held, the way the measured
//! trial in `data/static-water-pid.csv` shows a ~100 Hz bend sensor read by a 1 kHz loop.
//! Noise is Gaussian from a seeded `ChaCha8Rng` (one stream per sensor, so a run is
//! reproducible from its scenario seed), then the value is quantised to the resolution.

use flowtank_controller::block::SensorSample;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::SimError;

/// Tolerance for "this sample is due now" [s]: a loop at 1 kHz reaches 0.01 k only up to
/// floating-point rounding.
const SAMPLE_TIME_TOLERANCE_S: f64 = 1e-9;

/// The angle between the tangents at the two ends of a planar curve: the integral of its
/// curvature, `theta = sum_i kappa_i ds_i` (midpoint rule on the rod's segments). This is what
/// the sensor sees, its two ends resting above the front and tail cuffs (paper section
/// "Embedded soft proprioceptive feedback").
pub fn integrated_bend_angle_rad(
    curvature_per_m: &[f64],
    segment_length_m: &[f64],
) -> Result<f64, SimError> {
    if curvature_per_m.len() != segment_length_m.len() {
        return Err(SimError::invalid(
            "sensor.curvature_samples",
            curvature_per_m.len() as f64,
            &format!(
                "as many as the segment lengths ({})",
                segment_length_m.len()
            ),
        ));
    }
    Ok(curvature_per_m
        .iter()
        .zip(segment_length_m)
        .map(|(k, ds)| k * ds)
        .sum())
}

/// A sample clock: sample `k` is due at `phase_s + k / rate_hz`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SampleClock {
    rate_hz: f64,
    phase_s: f64,
    next_index: u64,
}

impl SampleClock {
    fn due_time_s(&self) -> f64 {
        self.phase_s + self.next_index as f64 / self.rate_hz
    }

    /// Whether a sample is due at `time_s`; if so, moves past every instant up to `time_s`.
    fn take_if_due(&mut self, time_s: f64) -> bool {
        if time_s + SAMPLE_TIME_TOLERANCE_S < self.due_time_s() {
            return false;
        }
        let elapsed = ((time_s + SAMPLE_TIME_TOLERANCE_S - self.phase_s) * self.rate_hz).floor();
        self.next_index = (elapsed.max(0.0) as u64 + 1).max(self.next_index + 1);
        true
    }
}

fn check(name: &str, value: f64, ok: bool, expected: &str) -> Result<(), SimError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SimError::invalid(name, value, expected))
    }
}

/// Rounds `value` to a multiple of `step` (no quantisation when `step` is 0).
fn quantise(value: f64, step: f64) -> f64 {
    if step > 0.0 {
        (value / step).round() * step
    } else {
        value
    }
}

/// The capacitive bend sensor (Nitto Bend Technologies 1-axis soft flex sensor class).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BendSensorParams {
    /// New samples per second [Hz]. Default 100 Hz (the measured trial's envelope changes
    /// every ~10 samples of the 1 kHz loop).
    pub update_rate_hz: f64,
    /// Time of sample 0 [s].
    pub phase_s: f64,
    /// Standard deviation of the additive Gaussian noise [rad]. Default 0.
    pub noise_std_rad: f64,
    /// Quantisation step [rad] (0 = none). Default 0.
    pub resolution_rad: f64,
    /// Time constant of a first-order lag on the true angle [s] (0 = none). Default 0.
    pub lag_time_constant_s: f64,
    /// Calibration gain (reported = gain x angle + offset). Default 1.
    pub gain: f64,
    /// Calibration offset [rad]. Default 0.
    pub offset_rad: f64,
    /// Seed of the noise stream.
    pub seed: u64,
}

impl Default for BendSensorParams {
    fn default() -> Self {
        Self {
            update_rate_hz: 100.0,
            phase_s: 0.0,
            noise_std_rad: 0.0,
            resolution_rad: 0.0,
            lag_time_constant_s: 0.0,
            gain: 1.0,
            offset_rad: 0.0,
            seed: 0,
        }
    }
}

impl BendSensorParams {
    /// Checks every field (`sensor.bend.<field>`).
    pub fn validate(&self) -> Result<(), SimError> {
        let r = self.update_rate_hz;
        check("sensor.bend.update_rate_hz", r, r > 0.0, "> 0 Hz")?;
        check("sensor.bend.phase_s", self.phase_s, true, "finite")?;
        let s = self.noise_std_rad;
        check(
            "sensor.bend.noise_std_rad",
            s,
            (0.0..=1.0).contains(&s),
            "in [0, 1] rad (a 57 degree spread is no longer a bend sensor)",
        )?;
        let q = self.resolution_rad;
        check("sensor.bend.resolution_rad", q, q >= 0.0, ">= 0 rad")?;
        let tau = self.lag_time_constant_s;
        check("sensor.bend.lag_time_constant_s", tau, tau >= 0.0, ">= 0 s")?;
        check("sensor.bend.gain", self.gain, true, "finite")?;
        check("sensor.bend.offset_rad", self.offset_rad, true, "finite")
    }
}

/// The bend sensor's state.
#[derive(Debug, Clone)]
pub struct BendSensor {
    params: BendSensorParams,
    clock: SampleClock,
    rng: ChaCha8Rng,
    /// The lagged true angle [rad] and when it was last advanced [s].
    filtered_rad: Option<(f64, f64)>,
    held: SensorSample,
}

impl BendSensor {
    /// A sensor that has not sampled yet; until its first sample it holds angle 0 stamped one
    /// period before `phase_s`.
    pub fn new(params: BendSensorParams) -> Result<Self, SimError> {
        params.validate()?;
        Ok(Self {
            params,
            clock: SampleClock {
                rate_hz: params.update_rate_hz,
                phase_s: params.phase_s,
                next_index: 0,
            },
            rng: ChaCha8Rng::seed_from_u64(params.seed),
            filtered_rad: None,
            held: SensorSample {
                sample_time_s: params.phase_s - 1.0 / params.update_rate_hz,
                angle_rad: 0.0,
            },
        })
    }

    /// The parameters.
    pub fn params(&self) -> &BendSensorParams {
        &self.params
    }

    /// Period between new samples [s].
    pub fn update_period_s(&self) -> f64 {
        1.0 / self.params.update_rate_hz
    }

    /// Feeds the true signed bending angle at `time_s` (call it every body or controller step,
    /// in non-decreasing time) and returns the held output.
    pub fn update(&mut self, time_s: f64, true_angle_rad: f64) -> Result<SensorSample, SimError> {
        if !(time_s.is_finite() && true_angle_rad.is_finite()) {
            return Err(SimError::Diverged {
                time_s,
                cause: format!("non-finite bend angle {true_angle_rad} rad at the sensor"),
            });
        }
        let tau = self.params.lag_time_constant_s;
        let filtered = match self.filtered_rad {
            Some((y, t_last)) if tau > 0.0 => {
                // Exact first-order lag for an input held over the interval.
                let decay = (-(time_s - t_last).max(0.0) / tau).exp();
                true_angle_rad + (y - true_angle_rad) * decay
            }
            _ => true_angle_rad,
        };
        self.filtered_rad = Some((filtered, time_s));
        if self.clock.take_if_due(time_s) {
            let noise = if self.params.noise_std_rad > 0.0 {
                let z: f64 = self.rng.sample(StandardNormal);
                self.params.noise_std_rad * z
            } else {
                0.0
            };
            let raw = self.params.gain * filtered + self.params.offset_rad + noise;
            self.held = SensorSample {
                sample_time_s: time_s,
                angle_rad: quantise(raw, self.params.resolution_rad),
            };
        }
        Ok(self.held)
    }

    /// The held output (the last sample).
    pub fn sample(&self) -> SensorSample {
        self.held
    }
}

/// Per-axis noise, resolution and range of the F/T transducer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ForceTorqueSensorParams {
    /// Samples per second [Hz]. Default 1 kHz (the control-loop rate; the Nano17's DAQ can go
    /// faster).
    pub sample_rate_hz: f64,
    /// Time of sample 0 [s].
    pub phase_s: f64,
    /// Gaussian noise on each force axis [N]. Default 0.
    pub force_noise_std_n: f64,
    /// Gaussian noise on each torque axis [N m]. Default 0.
    pub torque_noise_std_n_m: f64,
    /// Force resolution [N]. Default 1/320 N (ATI Nano17, SI-12-0.12 calibration).
    pub force_resolution_n: f64,
    /// Torque resolution [N m]. Default 1/64 N mm = 1.5625e-5 N m (same calibration).
    pub torque_resolution_n_m: f64,
    /// Sensing range per force axis [N] (readings saturate). Default (12, 12, 17) N.
    pub force_range_n: [f64; 3],
    /// Sensing range per torque axis [N m]. Default 0.12 N m on each axis.
    pub torque_range_n_m: [f64; 3],
    /// Seed of the noise stream.
    pub seed: u64,
}

impl Default for ForceTorqueSensorParams {
    fn default() -> Self {
        Self {
            sample_rate_hz: 1000.0,
            phase_s: 0.0,
            force_noise_std_n: 0.0,
            torque_noise_std_n_m: 0.0,
            force_resolution_n: 1.0 / 320.0,
            torque_resolution_n_m: 1.0 / 64.0 * 1e-3,
            force_range_n: [12.0, 12.0, 17.0],
            torque_range_n_m: [0.12, 0.12, 0.12],
            seed: 1,
        }
    }
}

impl ForceTorqueSensorParams {
    /// Checks every field (`sensor.force_torque.<field>`).
    pub fn validate(&self) -> Result<(), SimError> {
        let p = "sensor.force_torque";
        let r = self.sample_rate_hz;
        check(&format!("{p}.sample_rate_hz"), r, r > 0.0, "> 0 Hz")?;
        check(&format!("{p}.phase_s"), self.phase_s, true, "finite")?;
        for (field, v) in [
            ("force_noise_std_n", self.force_noise_std_n),
            ("torque_noise_std_n_m", self.torque_noise_std_n_m),
            ("force_resolution_n", self.force_resolution_n),
            ("torque_resolution_n_m", self.torque_resolution_n_m),
        ] {
            check(&format!("{p}.{field}"), v, v >= 0.0, ">= 0")?;
        }
        for v in self.force_range_n {
            check(
                &format!("{p}.force_range_n"),
                v,
                v > 0.0,
                "> 0 N on each axis",
            )?;
        }
        for v in self.torque_range_n_m {
            check(
                &format!("{p}.torque_range_n_m"),
                v,
                v > 0.0,
                "> 0 N m on each axis",
            )?;
        }
        Ok(())
    }
}

/// One F/T reading in the sensor frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct WrenchSample {
    /// When it was sampled [s].
    pub sample_time_s: f64,
    /// Force [N].
    pub force_n: [f64; 3],
    /// Torque [N m].
    pub torque_n_m: [f64; 3],
    /// Whether any axis was clipped to its range.
    pub saturated: bool,
}

/// The six-axis F/T transducer (ATI Nano17 class) at the mast attachment.
#[derive(Debug, Clone)]
pub struct ForceTorqueSensor {
    params: ForceTorqueSensorParams,
    clock: SampleClock,
    rng: ChaCha8Rng,
    held: WrenchSample,
}

impl ForceTorqueSensor {
    /// A sensor that has not sampled yet (holds a zero wrench).
    pub fn new(params: ForceTorqueSensorParams) -> Result<Self, SimError> {
        params.validate()?;
        Ok(Self {
            params,
            clock: SampleClock {
                rate_hz: params.sample_rate_hz,
                phase_s: params.phase_s,
                next_index: 0,
            },
            rng: ChaCha8Rng::seed_from_u64(params.seed),
            held: WrenchSample {
                sample_time_s: params.phase_s - 1.0 / params.sample_rate_hz,
                ..WrenchSample::default()
            },
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ForceTorqueSensorParams {
        &self.params
    }

    /// Feeds the true wrench transmitted at the sensor, in the sensor frame (e.g.
    /// [`crate::rigid::RigidMount::mast_wrench`]), and returns the held reading.
    pub fn update(
        &mut self,
        time_s: f64,
        force_n: [f64; 3],
        torque_n_m: [f64; 3],
    ) -> Result<WrenchSample, SimError> {
        if !(time_s.is_finite()
            && force_n.iter().all(|x| x.is_finite())
            && torque_n_m.iter().all(|x| x.is_finite()))
        {
            return Err(SimError::Diverged {
                time_s,
                cause: format!(
                    "non-finite wrench {force_n:?} N, {torque_n_m:?} N m at the F/T sensor"
                ),
            });
        }
        if self.clock.take_if_due(time_s) {
            let mut saturated = false;
            let mut read = |value: f64, std: f64, step: f64, range: f64| {
                let noise = if std > 0.0 {
                    let z: f64 = self.rng.sample(StandardNormal);
                    std * z
                } else {
                    0.0
                };
                let v = quantise(value + noise, step);
                if v.abs() > range {
                    saturated = true;
                }
                v.clamp(-range, range)
            };
            let p = self.params;
            let force = [0, 1, 2].map(|i| {
                read(
                    force_n[i],
                    p.force_noise_std_n,
                    p.force_resolution_n,
                    p.force_range_n[i],
                )
            });
            let torque = [0, 1, 2].map(|i| {
                read(
                    torque_n_m[i],
                    p.torque_noise_std_n_m,
                    p.torque_resolution_n_m,
                    p.torque_range_n_m[i],
                )
            });
            self.held = WrenchSample {
                sample_time_s: time_s,
                force_n: force,
                torque_n_m: torque,
                saturated,
            };
        }
        Ok(self.held)
    }

    /// The held reading.
    pub fn sample(&self) -> WrenchSample {
        self.held
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bend_sensor_holds_each_sample_for_ten_ticks_of_a_1_khz_loop() {
        let mut s = BendSensor::new(BendSensorParams::default()).expect("valid");
        let mut new_samples = 0;
        let mut last = f64::NAN;
        let mut held_ticks = Vec::new();
        let mut run = 0;
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            let out = s.update(t, (2.0 * t).sin()).expect("finite");
            if out.sample_time_s != last {
                new_samples += 1;
                if k > 0 {
                    held_ticks.push(run);
                }
                run = 0;
                last = out.sample_time_s;
            }
            run += 1;
        }
        assert_eq!(new_samples, 100);
        assert!(held_ticks.iter().all(|&n| n == 10), "{held_ticks:?}");
    }

    #[test]
    fn noiseless_sensor_reports_the_true_angle_at_its_sample_time() {
        let mut s = BendSensor::new(BendSensorParams::default()).expect("valid");
        for k in 0..50 {
            let t = k as f64 * 1e-3;
            let out = s.update(t, 0.3 * t).expect("finite");
            assert!((out.angle_rad - 0.3 * out.sample_time_s).abs() < 1e-15);
        }
    }

    #[test]
    fn noise_is_reproducible_from_the_seed_and_has_the_requested_spread() {
        let params = BendSensorParams {
            noise_std_rad: 0.01,
            update_rate_hz: 1000.0,
            seed: 42,
            ..BendSensorParams::default()
        };
        let run = || {
            let mut s = BendSensor::new(params).expect("valid");
            (0..20_000)
                .map(|k| s.update(k as f64 * 1e-3, 0.5).expect("finite").angle_rad - 0.5)
                .collect::<Vec<_>>()
        };
        let a = run();
        assert_eq!(a, run());
        let var = a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64;
        assert!((var.sqrt() - 0.01).abs() < 3e-4, "{}", var.sqrt());
    }

    #[test]
    fn resolution_quantises_and_lag_reaches_63_percent_after_tau() {
        let mut q = BendSensor::new(BendSensorParams {
            resolution_rad: 0.01,
            ..BendSensorParams::default()
        })
        .expect("valid");
        assert!((q.update(0.0, 0.123_4).expect("finite").angle_rad - 0.12).abs() < 1e-12);
        let mut lag = BendSensor::new(BendSensorParams {
            lag_time_constant_s: 0.05,
            update_rate_hz: 1000.0,
            ..BendSensorParams::default()
        })
        .expect("valid");
        lag.update(0.0, 0.0).expect("finite");
        let mut out = 0.0;
        for k in 1..=50 {
            out = lag.update(k as f64 * 1e-3, 1.0).expect("finite").angle_rad;
        }
        assert!((out - (1.0 - (-1.0f64).exp())).abs() < 1e-12, "{out}");
    }

    #[test]
    fn integrated_angle_of_constant_curvature_is_kappa_times_length() {
        let kappa = vec![6.0; 20];
        let ds = vec![0.005; 20];
        let theta = integrated_bend_angle_rad(&kappa, &ds).expect("same lengths");
        assert!((theta - 0.6).abs() < 1e-12);
        assert!(integrated_bend_angle_rad(&kappa, &ds[..3]).is_err());
    }

    #[test]
    fn ft_sensor_quantises_to_nano17_resolution_and_flags_saturation() {
        let mut s = ForceTorqueSensor::new(ForceTorqueSensorParams::default()).expect("valid");
        let w = s
            .update(0.0, [0.1, -20.0, 0.0], [1e-3, 0.0, 0.0])
            .expect("finite");
        assert!((w.force_n[0] - 32.0 / 320.0).abs() < 1e-12);
        assert_eq!(w.force_n[1], -12.0);
        assert!(w.saturated);
        assert!((w.torque_n_m[0] - 64.0 / 64.0 * 1e-3).abs() < 1e-12);
        // Held until the next 1 ms sample.
        let held = s.update(0.0005, [0.0; 3], [0.0; 3]).expect("finite");
        assert_eq!(held, w);
        assert!(s.update(f64::NAN, [0.0; 3], [0.0; 3]).is_err());
    }
}
