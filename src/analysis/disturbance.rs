//! How large a disturbance of the regulator's output pressure would explain what a plant,
//! driven by the recorded command, leaves of the recorded envelope (docs/signal-chain.md §8).
//!
//! With the loop opened the residual r = recorded − simulated envelope is the disturbance the
//! real stroke carried plus the model's own error. The envelope's response d to a reference
//! disturbance (the same trial with and without it) scales with the disturbance's spread, so in
//! each band the spread that gives a response as large as the residual is
//! `reference_std · rms(r) / rms(d)`: an upper bound, since r holds the model's error too. The
//! bands are the slow oscillations' (0.1–0.6 Hz) and three sub-bands of 0.1–0.9 Hz, each taken
//! after the decomposition's mean and reference harmonics ([`super::decomposition`]).

use super::comparison::{TrialSignals, envelope_residual};
use super::decomposition::{Bands, DecompositionError};
use serde::Serialize;

/// The bands sized: the low band first, then the three sub-bands [Hz].
pub const SIZING_BANDS_HZ: [[f64; 2]; 4] = [[0.1, 0.6], [0.1, 0.3], [0.3, 0.6], [0.6, 0.9]];

/// One band's sizing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandSizing {
    pub band_hz: [f64; 2],
    /// RMS of recorded − simulated envelope in the band [rad].
    pub residual_rms_rad: f64,
    /// RMS of the envelope's response to the reference disturbance in the band [rad].
    pub response_rms_rad: f64,
    /// The spread whose response matches the residual [Pa].
    pub std_pa: f64,
}

/// The disturbance that would explain the residual.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DisturbanceSizing {
    /// Spread of the reference disturbance simulated [Pa].
    pub reference_std_pa: f64,
    /// Its correlation time [s].
    pub correlation_time_s: f64,
    /// [`SIZING_BANDS_HZ`], in order.
    pub bands: Vec<BandSizing>,
}

impl DisturbanceSizing {
    /// The spread sized on the low band (0.1–0.6 Hz) [Pa].
    #[must_use]
    pub fn std_pa(&self) -> f64 {
        self.bands.first().map_or(f64::NAN, |b| b.std_pa)
    }
}

/// Sizes the disturbance from the recording, the plant without disturbance (`deterministic`)
/// and the same trial with the reference disturbance of `reference_std_pa` (`disturbed`), all
/// on the recording's clock, over `window_s`.
///
/// # Errors
/// A window too short to decompose, or signals not on the same clock.
pub fn size_disturbance(
    recorded: &TrialSignals,
    deterministic: &TrialSignals,
    disturbed: &TrialSignals,
    window_s: [f64; 2],
    reference_std_pa: f64,
    correlation_time_s: f64,
) -> Result<DisturbanceSizing, DecompositionError> {
    let mut bands = Vec::with_capacity(SIZING_BANDS_HZ.len());
    for band_hz in SIZING_BANDS_HZ {
        // the flapping band narrowed clear of 0.9 Hz (1.2 - 0.3 rounds below it); only the
        // low band is read here
        let b = Bands {
            low_band_hz: band_hz,
            flapping_half_width_hz: 0.25,
            ..Bands::paper()
        };
        let residual = envelope_residual(recorded, deterministic, window_s, b)?.low_band_rms;
        let response = envelope_residual(disturbed, deterministic, window_s, b)?.low_band_rms;
        bands.push(BandSizing {
            band_hz,
            residual_rms_rad: residual,
            response_rms_rad: response,
            // a response of zero (no disturbance reaches the envelope) sizes nothing
            std_pa: if response > 0.0 {
                reference_std_pa * residual / response
            } else {
                f64::INFINITY
            },
        });
    }
    Ok(DisturbanceSizing {
        reference_std_pa,
        correlation_time_s,
        bands,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn signals(envelope: impl Fn(f64) -> f64) -> TrialSignals {
        let mut s = TrialSignals::default();
        for k in 0..52_000 {
            let t = 12.0 + k as f64 * 1e-3;
            s.time_s.push(t);
            s.envelope_rad.push(envelope(t));
            s.reference_rad.push(0.6);
            s.command.push(0.8);
        }
        s
    }

    /// A residual that is exactly k times the reference response is sized at k times the
    /// reference spread in every band, whatever the plant's own envelope does (here a flapping
    /// ripple and the reference's harmonics, which the decomposition removes from both).
    #[test]
    fn a_residual_k_times_the_response_is_sized_at_k_times_the_reference() {
        let plant = |t: f64| 0.5 + 0.02 * (TAU * 1.2 * t).sin() + 0.03 * (TAU * t / 30.0).sin();
        // a response with energy in every sub-band
        let response = |t: f64| {
            0.004 * (TAU * 0.17 * t).sin()
                + 0.002 * (TAU * 0.41 * t + 1.0).sin()
                + 0.001 * (TAU * 0.77 * t + 2.0).sin()
        };
        let deterministic = signals(plant);
        let disturbed = signals(|t| plant(t) + response(t));
        let recorded = signals(|t| plant(t) + 2.5 * response(t));
        let s = size_disturbance(
            &recorded,
            &deterministic,
            &disturbed,
            [12.0, 63.9],
            1000.0,
            1.0,
        )
        .unwrap();
        assert_eq!(s.bands.len(), 4);
        for b in &s.bands {
            assert!(b.response_rms_rad > 1e-4, "{b:?}");
            assert!((b.std_pa - 2500.0).abs() < 1e-6 * 2500.0, "{b:?}");
        }
        assert!((s.std_pa() - 2500.0).abs() < 1e-3);
    }

    /// Each band sees only its own part: a residual with energy in 0.1–0.3 Hz alone sizes the
    /// upper sub-bands near zero.
    #[test]
    fn a_residual_in_one_sub_band_sizes_only_that_band() {
        let response = |t: f64| 0.004 * (TAU * 0.2 * t).sin() + 0.002 * (TAU * 0.75 * t).sin();
        let deterministic = signals(|_| 0.5);
        let disturbed = signals(|t| 0.5 + response(t));
        let recorded = signals(|t| 0.5 + 0.004 * (TAU * 0.2 * t).sin());
        // 50 s: whole periods of the 0.2 Hz line, so that it does not leak out of its band
        let s = size_disturbance(
            &recorded,
            &deterministic,
            &disturbed,
            [12.0, 62.0],
            1000.0,
            1.0,
        )
        .unwrap();
        assert!(
            (s.bands[1].std_pa - 1000.0).abs() < 20.0,
            "{:?}",
            s.bands[1]
        );
        assert!(s.bands[3].std_pa < 50.0, "{:?}", s.bands[3]);
    }
}
