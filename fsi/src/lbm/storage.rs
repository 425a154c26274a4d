//! Structure-of-arrays population storage, generic over the floating-point type.
//!
//! Layout: nine planes, plane `i` holds `f_i` for every cell, row-major (`x` fastest):
//! `data[i * stride + y * nx + x]`. The plane stride is `nx * ny` plus a pad of three cache
//! lines: with power-of-two planes (1024², 2048²) the 18 concurrent streams of the kernel fall
//! onto the same cache sets and the kernel runs 1.5-2.7x slower (docs/lbm.md §3).

use super::lattice::Q;
use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// The floating-point type the populations are stored and collided in (`f32` or `f64`).
pub trait Real:
    Copy
    + Send
    + Sync
    + Default
    + Debug
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + 'static
{
    /// Zero.
    const ZERO: Self;
    /// One.
    const ONE: Self;
    /// The precision tag of this type.
    const PRECISION: Precision;
    /// Conversion from f64 (rounding for f32).
    fn from_f64(v: f64) -> Self;
    /// Conversion to f64 (exact).
    fn to_f64(self) -> f64;
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const PRECISION: Precision = Precision::F32;
    #[inline(always)]
    #[allow(clippy::cast_possible_truncation)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const PRECISION: Precision = Precision::F64;
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
}

/// Storage precision, as a run-time value (benchmarks, reports, scenarios: `"f32"`, `"f64"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// 4-byte IEEE single.
    F32,
    /// 8-byte IEEE double.
    F64,
    /// 2-byte IEEE half: GPU storage only (`f_i - w_i` packed in pairs, arithmetic in f32).
    F16,
}

impl Precision {
    /// Bytes per stored population.
    #[must_use]
    pub const fn bytes(self) -> usize {
        match self {
            Self::F16 => 2,
            Self::F32 => 4,
            Self::F64 => 8,
        }
    }
}

/// Pad added to every plane, in bytes (three 64-byte cache lines).
pub const PLANE_PAD_BYTES: usize = 192;

/// One lattice worth of populations (the kernel reads one and writes another).
#[derive(Debug)]
pub struct Populations<T> {
    nx: usize,
    ny: usize,
    stride: usize,
    data: Vec<T>,
}

/// Splits the first `n` elements off each of `N` plane slices: the next row (2D) or layer (3D)
/// of every population plane in a sweep's block, and the rest.
#[must_use]
pub fn split_planes<T, const N: usize>(
    planes: [&mut [T]; N],
    n: usize,
) -> ([&mut [T]; N], [&mut [T]; N]) {
    let mut pairs = planes.map(|p| {
        let (head, tail) = p.split_at_mut(n);
        (Some(head), Some(tail))
    });
    let heads = core::array::from_fn(|i| pairs[i].0.take().unwrap_or_default());
    let tails = core::array::from_fn(|i| pairs[i].1.take().unwrap_or_default());
    (heads, tails)
}

/// The sum of every value of `planes` in f64, reduced deterministically: fixed chunks of
/// `chunk` values per plane summed in parallel and combined in a fixed order (bit-identical
/// for any thread count; a rayon float `sum()` is not, its splitting depends on the threads).
#[must_use]
pub fn deterministic_sum<T: Real>(planes: &[&[T]], chunk: usize) -> f64 {
    use rayon::prelude::*;
    let partial: Vec<f64> = planes
        .iter()
        .flat_map(|p| p.chunks(chunk.max(1)))
        .collect::<Vec<_>>()
        .par_iter()
        .map(|c| c.iter().map(|v| v.to_f64()).sum::<f64>())
        .collect();
    partial.iter().sum()
}

impl<T: Clone> Clone for Populations<T> {
    fn clone(&self) -> Self {
        Self {
            nx: self.nx,
            ny: self.ny,
            stride: self.stride,
            data: self.data.clone(),
        }
    }

    /// Copies into the allocation already there (a coupled run's restore, every sub-iteration).
    fn clone_from(&mut self, source: &Self) {
        self.nx = source.nx;
        self.ny = source.ny;
        self.stride = source.stride;
        self.data.clone_from(&source.data);
    }
}

impl<T: Real> Populations<T> {
    /// Zero-filled populations for an `nx` x `ny` lattice.
    #[must_use]
    pub fn new(nx: usize, ny: usize) -> Self {
        let pad = PLANE_PAD_BYTES / core::mem::size_of::<T>();
        let stride = nx * ny + pad;
        Self {
            nx,
            ny,
            stride,
            data: vec![T::ZERO; Q * stride],
        }
    }

    /// Cells along x.
    #[must_use]
    pub const fn nx(&self) -> usize {
        self.nx
    }

    /// Cells along y.
    #[must_use]
    pub const fn ny(&self) -> usize {
        self.ny
    }

    /// Distance between two planes, in elements (never a power of two for the usual sizes).
    #[must_use]
    pub const fn plane_stride(&self) -> usize {
        self.stride
    }

    /// The nine planes, each `nx * ny` long.
    #[must_use]
    pub fn planes(&self) -> [&[T]; Q] {
        let n = self.nx * self.ny;
        let mut it = self.data.chunks_exact(self.stride);
        core::array::from_fn(|_| it.next().map(|p| &p[..n]).unwrap_or_default())
    }

    /// The nine planes, mutable.
    pub fn planes_mut(&mut self) -> [&mut [T]; Q] {
        let n = self.nx * self.ny;
        let mut it = self.data.chunks_exact_mut(self.stride);
        core::array::from_fn(|_| it.next().map(|p| &mut p[..n]).unwrap_or_default())
    }

    /// `f_i` at cell (`x`, `y`).
    #[must_use]
    pub fn get(&self, i: usize, x: usize, y: usize) -> T {
        self.data[i * self.stride + y * self.nx + x]
    }

    /// Sets `f_i` at cell (`x`, `y`).
    pub fn set(&mut self, i: usize, x: usize, y: usize, v: T) {
        self.data[i * self.stride + y * self.nx + x] = v;
    }
}
