//! The device's population storage: the host's planes (`f`) encoded as the shifted populations
//! `g = f - w` the kernels hold, in f32 (one word per population) or f16 (opposite pairs packed
//! per word, `shaders/lbm_storage_f16.wgsl`), and decoded back into the host mirror's f32 or
//! exactly into f64.

use super::shaders::DeviceStorage;
use crate::lbm::lattice::{Q, W};

/// The storage's pairing of populations into f16 words: word `k` holds `(lo, hi)`
/// (`lbm_storage_f16.wgsl`; `hi = None`: the unused half).
const F16_PAIRS: [(usize, Option<usize>); 5] = [
    (1, Some(3)),
    (2, Some(4)),
    (5, Some(7)),
    (6, Some(8)),
    (0, None),
];

/// `f_i - w_i`, the shifted population the device stores (difference taken in f64).
fn shifted(f: f32, i: usize) -> f32 {
    (f64::from(f) - W[i]) as f32
}

/// `g_i + w_i` back in the host's f32.
fn unshifted(g: f32, i: usize) -> f32 {
    (f64::from(g) + W[i]) as f32
}

/// Host planes (`f`) to device words (`g = f - w`).
pub(super) fn encode_planes(
    storage: DeviceStorage,
    planes: &[&[f32]; Q],
    n: usize,
) -> Vec<Vec<u32>> {
    match storage {
        DeviceStorage::F32 => planes
            .iter()
            .enumerate()
            .map(|(i, p)| p[..n].iter().map(|&v| shifted(v, i).to_bits()).collect())
            .collect(),
        DeviceStorage::F16 => F16_PAIRS
            .iter()
            .map(|&(lo, hi)| {
                (0..n)
                    .map(|c| {
                        let a = half::f16::from_f32(shifted(planes[lo][c], lo)).to_bits();
                        let b = hi.map_or(0, |h| {
                            half::f16::from_f32(shifted(planes[h][c], h)).to_bits()
                        });
                        u32::from(a) | (u32::from(b) << 16)
                    })
                    .collect()
            })
            .collect(),
    }
}

/// Device words (`g`) to f64 planes (`f = g + w`, exact).
pub(super) fn decode_planes_f64(
    storage: DeviceStorage,
    words: &[Vec<u32>],
    planes: &mut [&mut [f64]; Q],
    n: usize,
) {
    match storage {
        DeviceStorage::F32 => {
            for (i, (p, w)) in planes.iter_mut().zip(words).enumerate() {
                for c in 0..n {
                    p[c] = f64::from(f32::from_bits(w[c])) + W[i];
                }
            }
        }
        DeviceStorage::F16 => {
            for (&(lo, hi), w) in F16_PAIRS.iter().zip(words) {
                for c in 0..n {
                    let a = half::f16::from_bits((w[c] & 0xffff) as u16).to_f32();
                    planes[lo][c] = f64::from(a) + W[lo];
                    if let Some(h) = hi {
                        let b = half::f16::from_bits((w[c] >> 16) as u16).to_f32();
                        planes[h][c] = f64::from(b) + W[h];
                    }
                }
            }
        }
    }
}

/// Device words (`g`) to host planes (`f = g + w`).
pub(super) fn decode_planes(
    storage: DeviceStorage,
    words: &[Vec<u32>],
    planes: &mut [&mut [f32]; Q],
    n: usize,
) {
    match storage {
        DeviceStorage::F32 => {
            for (i, (p, w)) in planes.iter_mut().zip(words).enumerate() {
                for c in 0..n {
                    p[c] = unshifted(f32::from_bits(w[c]), i);
                }
            }
        }
        DeviceStorage::F16 => {
            for (&(lo, hi), w) in F16_PAIRS.iter().zip(words) {
                for c in 0..n {
                    let a = half::f16::from_bits((w[c] & 0xffff) as u16).to_f32();
                    planes[lo][c] = unshifted(a, lo);
                    if let Some(h) = hi {
                        let b = half::f16::from_bits((w[c] >> 16) as u16).to_f32();
                        planes[h][c] = unshifted(b, h);
                    }
                }
            }
        }
    }
}
