//! The device lattice's population storage ([`DeviceStorage3`]) and the host side of its
//! encoding: f32 as the host holds it, or packed f16 of the shifted populations
//! `g_i = f_i - w_i` (`shaders/lbm3d_storage_f16.wgsl`).
//!
//! Why shifted: at rest `f_i = w_i` (1/3, 1/18, 1/36), and a flow of amplitude `u` moves the
//! populations by about `3 w_i u`; an f16 of `f_i` would spend its 11 significant bits on
//! `w_i` and resolve the flow to `2^-11 w_i`, an f16 of `g_i` resolves it to `2^-11 g_i`
//! ("DDF shifting", Lehmann, Krause, Amati, Sega, Harting & Gekle, Phys. Rev. E 106, 015308,
//! 2022). Why scaled by `2^15` (their FP16S): `g_i` of a slow flow is small (the quadratic
//! equilibrium terms of `u = 1e-2` are about `1e-5`), below f16's smallest normal `2^-14`;
//! scaled, `g_i` stays normal down to `2^-29` and the range `|g_i| < 65504 / 2^15 = 1.999`
//! still holds every physical state (`-w_i <= g_i`, `f_i < 1`).

use crate::lbm::Real;
use crate::lbm3d::lattice::{Q, W};
use crate::lbm3d::storage::Populations3;

/// The scale of the stored f16 (`2^15`, FluidX3D's FP16S).
pub const F16_SCALE: f64 = 32768.0;

/// Words (u32 planes) of the f16 storage: the rest population and the nine opposite pairs.
pub const F16_PLANES: usize = 10;

/// How a device lattice stores its populations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DeviceStorage3 {
    /// IEEE single, `f_i` as the host holds it: nineteen planes, 76 bytes per cell and
    /// lattice.
    #[default]
    F32,
    /// IEEE half of `2^15 (f_i - w_i)`, computed in f32: word plane 0 holds the rest population
    /// in its low half, word plane `k` (1..=9) the pair `(2k - 1, 2k)` (low, high): 40 bytes
    /// per cell and lattice.
    F16,
}

impl DeviceStorage3 {
    /// u32 (or f32) planes per lattice.
    #[must_use]
    pub const fn planes(self) -> usize {
        match self {
            Self::F32 => Q,
            Self::F16 => F16_PLANES,
        }
    }

    /// Bytes per cell of the two lattices the step reads and writes (152 for f32, 80 for
    /// f16), the pads left out.
    #[must_use]
    pub const fn bytes_per_cell(self) -> usize {
        2 * 4 * self.planes()
    }

    /// Short name (`"f32"`, `"f16"`).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::F32 => "f32",
            Self::F16 => "f16",
        }
    }
}

/// The shift the device applies, `w_i` rounded to f32 (the shader's constants), so that
/// encoding here and decoding there (and back) use the same value.
fn shift(i: usize) -> f64 {
    f64::from(W[i] as f32)
}

/// `2^15 (f - w_i)` to the bits of the nearest f16 (one rounding, from f64).
fn to_f16_bits(f: f64, i: usize) -> u32 {
    u32::from(half::f16::from_f64((f - shift(i)) * F16_SCALE).to_bits())
}

/// The f16 in the low (`high = false`) or high half of `word`, unscaled and unshifted for
/// population `i` (exact in f64 up to the final addition).
fn from_f16_bits(word: u32, high: bool, i: usize) -> f64 {
    let bits = if high { word >> 16 } else { word & 0xffff };
    half::f16::from_bits(bits as u16).to_f64() / F16_SCALE + shift(i)
}

/// The device words of `f` in `storage`, `stride` words per plane (a plane's cells first, the
/// rest of the stride zero).
pub(super) fn encode<T: Real>(
    storage: DeviceStorage3,
    f: &Populations3<T>,
    stride: usize,
) -> Vec<u32> {
    let (data, host, n) = (f.data(), f.plane_stride(), f.cells());
    let plane = |i: usize| &data[i * host..i * host + n];
    let mut words = vec![0_u32; storage.planes() * stride];
    match storage {
        DeviceStorage3::F32 => {
            for i in 0..Q {
                for (w, v) in words[i * stride..i * stride + n].iter_mut().zip(plane(i)) {
                    *w = (v.to_f64() as f32).to_bits();
                }
            }
        }
        DeviceStorage3::F16 => {
            for (w, v) in words[..n].iter_mut().zip(plane(0)) {
                *w = to_f16_bits(v.to_f64(), 0);
            }
            for k in 1..F16_PLANES {
                let (lo, hi) = (2 * k - 1, 2 * k);
                let pairs = plane(lo).iter().zip(plane(hi));
                for (w, (a, b)) in words[k * stride..k * stride + n].iter_mut().zip(pairs) {
                    *w = to_f16_bits(a.to_f64(), lo) | (to_f16_bits(b.to_f64(), hi) << 16);
                }
            }
        }
    }
    words
}

/// Device words (`stride` per plane) back into `f`'s planes.
pub(super) fn decode<T: Real>(
    storage: DeviceStorage3,
    words: &[u32],
    stride: usize,
    f: &mut Populations3<T>,
) {
    let (host, n) = (f.plane_stride(), f.cells());
    let data = f.data_mut();
    for i in 0..Q {
        let p = &mut data[i * host..i * host + n];
        match storage {
            DeviceStorage3::F32 => {
                for (v, w) in p.iter_mut().zip(&words[i * stride..i * stride + n]) {
                    *v = T::from_f64(f64::from(f32::from_bits(*w)));
                }
            }
            DeviceStorage3::F16 => {
                let (k, high) = (i.div_ceil(2), i != 0 && i % 2 == 0);
                for (v, w) in p.iter_mut().zip(&words[k * stride..k * stride + n]) {
                    *v = T::from_f64(from_f16_bits(*w, high, i));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests may panic on what they check
    use super::*;
    use crate::lbm3d::lattice::equilibrium;

    #[test]
    fn f16_storage_round_trips_the_shifted_populations_to_its_unit_roundoff() {
        let mut f = Populations3::<f64>::new(5, 4, 3).unwrap();
        let cells = f.cells();
        for c in 0..cells {
            let u = [0.01 * (c as f64).sin(), -0.02, 3e-4 * c as f64];
            let feq = equilibrium(1.0 + 1e-3 * (c as f64).cos(), u);
            for (i, v) in feq.iter().enumerate() {
                f.set(i, c, *v);
            }
        }
        let stride = f.plane_stride() + 7;
        let words = encode(DeviceStorage3::F16, &f, stride);
        assert_eq!(words.len(), F16_PLANES * stride);
        let mut back = Populations3::<f64>::new(5, 4, 3).unwrap();
        decode(DeviceStorage3::F16, &words, stride, &mut back);
        for i in 0..Q {
            for c in 0..cells {
                let g = f.get(i, c) - shift(i);
                let err = (back.get(i, c) - f.get(i, c)).abs();
                // round to nearest: |error| <= 2^-11 |g| (normal range), plus f64 rounding
                assert!(
                    err <= (2.0_f64).powi(-11) * g.abs() + 1e-16,
                    "{i} {c}: {err:e}"
                );
            }
        }
        // f32 storage: exact for f32 values
        let words = encode(DeviceStorage3::F32, &f, stride);
        decode(DeviceStorage3::F32, &words, stride, &mut back);
        for i in 0..Q {
            for c in 0..cells {
                assert_eq!(back.get(i, c), f64::from(f.get(i, c) as f32));
            }
        }
    }
}
