//! Per-trial seeds: every random source of every trial derives its own stream from the
//! scenario's base seed, so a trial's numbers do not depend on which trials ran before it.

/// SplitMix64 (Steele, Lea & Flood 2014): a bijective mixer, used here to derive seeds.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of stream `stream` of trial (condition, controller, repetition).
pub fn trial_seed(
    base: u64,
    condition: usize,
    controller: usize,
    repetition: usize,
    stream: u64,
) -> u64 {
    let mut s = mix(base);
    for part in [
        condition as u64,
        controller as u64,
        repetition as u64,
        stream,
    ] {
        s = mix(s ^ part);
    }
    s
}

/// A uniform number in [0, 1) from a seed.
pub fn unit_interval(seed: u64) -> f64 {
    (mix(seed) >> 11) as f64 / (1u64 << 53) as f64
}

/// Streams of a trial.
pub const SENSOR_NOISE: u64 = 1;
pub const TURBULENCE: u64 = 2;
pub const START_PHASE: u64 = 3;
pub const FORCE_TORQUE_NOISE: u64 = 4;
pub const PRESSURE_DISTURBANCE: u64 = 5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_differ_per_trial_and_stream_and_repeat_exactly() {
        let a = trial_seed(2026, 1, 0, 3, SENSOR_NOISE);
        assert_eq!(a, trial_seed(2026, 1, 0, 3, SENSOR_NOISE));
        assert_ne!(a, trial_seed(2026, 1, 1, 3, SENSOR_NOISE));
        assert_ne!(a, trial_seed(2026, 1, 0, 3, TURBULENCE));
        let u = unit_interval(a);
        assert!((0.0..1.0).contains(&u));
    }
}
