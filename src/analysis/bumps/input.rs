//! Checks of the input records: finite samples, equal lengths, uniform sampling. Every stage
//! calls them, so that bad data come back as a [`BumpsError`] naming the cause, never a panic.

use super::BumpsError;

/// Largest departure of one time step from the median step, as a fraction of it. Time stored as
/// f32 (a recording's `.npy`) carries 3e-5 s of rounding at 300 s, 0.3 % of a 10 ms step; a
/// timing error of 1 % of a sample shifts the phase at 0.6 Hz by 4e-5 rad, which no spectrum
/// here can see, while a dropped sample (100 %) is caught.
pub const MAX_STEP_DEVIATION: f64 = 0.01;

/// `Err` at the first sample that is NaN or infinite.
pub fn check_finite(what: &'static str, samples: &[f64]) -> Result<(), BumpsError> {
    match samples.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(BumpsError::NotFinite {
            what,
            index,
            value: samples[index],
        }),
        None => Ok(()),
    }
}

/// `Err` unless the two records have the same length.
pub fn check_same_length(what: &'static str, left: usize, right: usize) -> Result<(), BumpsError> {
    if left == right {
        Ok(())
    } else {
        Err(BumpsError::LengthMismatch { what, left, right })
    }
}

/// `Err` unless `value` is finite and strictly positive.
pub fn check_positive(what: &'static str, value: f64) -> Result<(), BumpsError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(BumpsError::InvalidParameter {
            what,
            expected: "finite and > 0",
            value,
        })
    }
}

/// The sample interval [s] of increasing, uniformly sampled times: every step within
/// [`MAX_STEP_DEVIATION`] of the median step (robust to the one bad step it must find), and
/// the interval the mean step (span / steps, which averages out the times' rounding).
pub fn uniform_step(time_s: &[f64]) -> Result<f64, BumpsError> {
    check_finite("time", time_s)?;
    let (first, last) = match time_s {
        [first, .., last] => (*first, *last),
        _ => {
            return Err(BumpsError::TooShort {
                what: "time",
                have: time_s.len(),
                need: 2,
            });
        }
    };
    let mut steps: Vec<f64> = time_s.windows(2).map(|p| p[1] - p[0]).collect();
    steps.sort_by(f64::total_cmp);
    let typical_step_s = steps[steps.len() / 2];
    for (index, pair) in time_s.windows(2).enumerate() {
        let step_s = pair[1] - pair[0];
        let uniform = (step_s - typical_step_s).abs() <= MAX_STEP_DEVIATION * typical_step_s;
        if typical_step_s <= 0.0 || !uniform {
            return Err(BumpsError::NonUniformTime {
                index,
                step_s,
                typical_step_s,
            });
        }
    }
    Ok((last - first) / (time_s.len() - 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_clock_gives_its_step_and_f32_rounding_is_accepted() {
        let t: Vec<f64> = (0..30_000)
            .map(|i| f64::from((i as f64 * 0.01) as f32))
            .collect();
        let dt = uniform_step(&t);
        assert!(matches!(dt, Ok(d) if (d - 0.01).abs() < 1e-9), "{dt:?}");
    }

    #[test]
    fn a_dropped_sample_a_backward_step_and_a_nan_are_refused_naming_the_place() {
        let mut t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        t.remove(40);
        assert!(matches!(
            uniform_step(&t),
            Err(BumpsError::NonUniformTime { index: 39, .. })
        ));
        let back = [0.0, 0.01, 0.0, 0.03];
        assert!(matches!(
            uniform_step(&back),
            Err(BumpsError::NonUniformTime { .. })
        ));
        let nan = [0.0, f64::NAN, 0.02];
        assert!(matches!(
            uniform_step(&nan),
            Err(BumpsError::NotFinite { index: 1, .. })
        ));
        assert!(matches!(
            uniform_step(&[1.0]),
            Err(BumpsError::TooShort { .. })
        ));
    }
}
